//! Experiments: `topograsp run` from Python, with a progress callback and cancellation
//! (the callback raising, or Ctrl-C, stops the run cleanly; the cache stays valid); and the
//! sharded run (`run_stage_shard`, `merge`) that `topograsp.ray` spreads over a cluster.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use topograsp_pipeline::config::EXAMPLE;
use topograsp_pipeline::engine::{self, Entry, Progress};
use topograsp_pipeline::shard::{Shard, Stage};
use topograsp_pipeline::{Experiment, PipelineError};

use crate::errors::{detached, py_err, value_err, Failure};

/// The observer of a run: forwards every event to the Python callback (with the GIL), asks
/// Python for pending signals between work units, and keeps the first exception raised.
struct PyProgress {
    callback: Option<Py<PyAny>>,
    stopped: AtomicBool,
    error: Mutex<Option<PyErr>>,
    /// Current stage, units done, units in the stage.
    stage: Mutex<(String, u64, u64)>,
}

impl PyProgress {
    fn keep(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
        self.stopped.store(true, Ordering::SeqCst);
    }

    fn emit(&self, kind: &str, text: &str) {
        let Some(cb) = &self.callback else {
            return;
        };
        if self.stopped.load(Ordering::SeqCst) {
            return;
        }
        let (stage, done, total) = self.stage.lock().unwrap_or_else(|p| p.into_inner()).clone();
        Python::attach(|py| {
            let r = (|| -> PyResult<()> {
                let d = PyDict::new(py);
                d.set_item("kind", kind)?;
                d.set_item("stage", stage)?;
                d.set_item("done", done)?;
                d.set_item("total", total)?;
                d.set_item("text", text)?;
                cb.call1(py, (d,))?;
                Ok(())
            })();
            if let Err(e) = r {
                self.keep(e);
            }
        });
    }
}

impl Progress for PyProgress {
    fn stage(&self, name: &str, total: u64) {
        *self.stage.lock().unwrap_or_else(|p| p.into_inner()) = (name.to_string(), 0, total);
        self.emit("stage", name);
    }

    fn tick(&self, n: u64) {
        self.stage.lock().unwrap_or_else(|p| p.into_inner()).1 += n;
        self.emit("tick", "");
    }

    fn item(&self, text: &str) {
        self.emit("item", text);
    }

    fn stage_done(&self) {
        self.emit("stage_done", "");
    }

    fn warn(&self, message: &str) {
        if self.callback.is_some() {
            self.emit("warn", message);
        } else {
            Python::attach(|py| {
                let r = py
                    .import("warnings")
                    .and_then(|w| w.call_method1("warn", (message.to_string(),)).map(|_| ()));
                if let Err(e) = r {
                    self.keep(e);
                }
            });
        }
    }

    fn cancelled(&self) -> bool {
        if !self.stopped.load(Ordering::SeqCst) {
            // Runs Python's signal handlers (on the main thread): Ctrl-C raises
            // KeyboardInterrupt here, which stops the run.
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.keep(e);
            }
        }
        self.stopped.load(Ordering::SeqCst)
    }
}

/// The commented example experiment (`topograsp init`).
#[pyfunction]
pub fn example_experiment() -> &'static str {
    EXAMPLE
}

/// Checks an experiment (TOML text; `path` names it in errors and anchors relative paths) and
/// returns it as JSON (paths resolved), or raises the CLI's error.
#[pyfunction]
pub fn check_experiment(text: &str, path: PathBuf) -> PyResult<String> {
    let exp = Experiment::parse(text, &path).map_err(py_err)?;
    serde_json::to_string(&exp).map_err(py_err)
}

/// A JSON object as TOML text (for experiments given as dicts).
#[pyfunction]
pub fn json_to_toml(text: &str) -> PyResult<String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(py_err)?;
    toml::to_string(&v)
        .map_err(|e| value_err(format!("the experiment is not expressible as TOML: {e}")))
}

/// Runs an experiment from `entry` (`pcd`, `grids`, `features`, `model`): writes what `topograsp
/// run` writes and returns `(results.json's text, the summary table)`.
#[pyfunction]
#[pyo3(signature = (text, path, entry="pcd", output=None, progress=None))]
pub fn run_experiment(
    py: Python<'_>,
    text: &str,
    path: PathBuf,
    entry: &str,
    output: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, String)> {
    let from = Entry::parse(entry).ok_or_else(|| {
        value_err(format!(
            "entry {entry:?} is not one of pcd, grids, features, model"
        ))
    })?;
    let mut exp = Experiment::parse(text, &path).map_err(py_err)?;
    if let Some(o) = output {
        exp.output = o;
    }
    let observer = PyProgress {
        callback: progress,
        stopped: AtomicBool::new(false),
        error: Mutex::new(None),
        stage: Mutex::new((String::new(), 0, 0)),
    };
    let result = detached(py, || match engine::run(&exp, from, &observer) {
        Ok(r) => Ok(Ok(r)),
        Err(PipelineError::Cancelled) => Ok(Err(())),
        Err(e) => Err(Failure::of(&e)),
    });
    let kept = observer
        .error
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take();
    if let Some(e) = kept {
        return Err(e);
    }
    match result? {
        Ok(r) => {
            let json = serde_json::to_string(&r).map_err(py_err)?;
            Ok((json, r.summary_table()))
        }
        Err(()) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            PipelineError::Cancelled.to_string(),
        )),
    }
}

impl PyProgress {
    fn new(callback: Option<Py<PyAny>>) -> PyProgress {
        PyProgress {
            callback,
            stopped: AtomicBool::new(false),
            error: Mutex::new(None),
            stage: Mutex::new((String::new(), 0, 0)),
        }
    }

    /// The exception the callback raised (or Ctrl-C), if any: it wins over the run's result.
    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

/// The experiment of `text` with its output folder `output` when given.
fn experiment_at(
    text: &str,
    path: &std::path::Path,
    output: Option<PathBuf>,
) -> PyResult<Experiment> {
    let mut exp = Experiment::parse(text, path).map_err(py_err)?;
    if let Some(o) = output {
        exp.output = o;
    }
    Ok(exp)
}

fn cancelled_err() -> PyErr {
    pyo3::exceptions::PyKeyboardInterrupt::new_err(PipelineError::Cancelled.to_string())
}

/// Computes the units of `stage` (`data`, `grids`, `features`, `models`, `grasps`) that shard
/// `shard` (`"K/N"`) owns into the output folder's cache, as `topograsp run --stage STAGE
/// --shard K/N` does; returns the shard's report (`shards/<stage>-<K>of<N>.json`) as JSON text.
/// The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (text, path, stage, shard, output=None, progress=None))]
pub fn run_stage_shard(
    py: Python<'_>,
    text: &str,
    path: PathBuf,
    stage: &str,
    shard: &str,
    output: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let stage: Stage = stage.parse().map_err(|e| value_err(format!("{e}")))?;
    let shard: Shard = shard.parse().map_err(|e| value_err(format!("{e}")))?;
    let exp = experiment_at(text, &path, output)?;
    let observer = PyProgress::new(progress);
    let result = detached(py, || {
        match engine::run_stage_shard(&exp, &exp.output, stage, shard, &observer) {
            Ok(r) => Ok(Ok(r)),
            Err(PipelineError::Cancelled) => Ok(Err(())),
            Err(e) => Err(Failure::of(&e)),
        }
    });
    if let Some(e) = observer.take_error() {
        return Err(e);
    }
    match result? {
        Ok(r) => serde_json::to_string(&r).map_err(py_err),
        Err(()) => Err(cancelled_err()),
    }
}

/// The merge of shard runs (`topograsp run --merge`): the whole run with every unit cached;
/// returns `(results.json's text, the summary table)`, or raises naming the missing units.
#[pyfunction]
#[pyo3(signature = (text, path, output=None, progress=None))]
pub fn merge_experiment(
    py: Python<'_>,
    text: &str,
    path: PathBuf,
    output: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, String)> {
    let exp = experiment_at(text, &path, output)?;
    let observer = PyProgress::new(progress);
    let result = detached(py, || match engine::merge(&exp, &exp.output, &observer) {
        Ok(r) => Ok(Ok(r)),
        Err(PipelineError::Cancelled) => Ok(Err(())),
        Err(e) => Err(Failure::of(&e)),
    });
    if let Some(e) = observer.take_error() {
        return Err(e);
    }
    match result? {
        Ok(r) => {
            let json = serde_json::to_string(&r).map_err(py_err)?;
            Ok((json, r.summary_table()))
        }
        Err(()) => Err(cancelled_err()),
    }
}
