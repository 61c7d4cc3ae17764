//! The run queue: experiments started from the page, their progress and cancellation.
//!
//! Each run is `topograsp_pipeline::engine::run` on a blocking thread with an observer that
//! turns the engine's calls (stage, tick, item, warn) into a [`RunInfo`] snapshot published
//! on a `watch` channel: the progress stream sends snapshots, so a page that reloads gets the
//! whole state at once and reattaches. One run at a time per output folder (a fair lock per
//! folder; others wait in order); at most `max_queued` runs wait, more are refused. Cancel sets
//! a flag the engine reads between work units; the cache stays valid and a rerun resumes.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use axum::http::StatusCode;
use serde::Serialize;
use tokio::sync::watch;
use topograsp_pipeline::engine::{self, fmt_count, Entry, Progress};
use topograsp_pipeline::{Experiment, PipelineError};

use crate::ApiError;
use topograsp_io::causes::one_line;

/// The stages in the order the engine runs them.
pub(crate) const STAGES: [&str; 5] = ["clouds", "grids", "features", "models", "results"];
/// Warnings kept per run (the first ones; a count says how many there were).
const MAX_WARNINGS: usize = 200;
/// Finished runs remembered.
const MAX_FINISHED: usize = 100;

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Status {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl Status {
    pub(crate) fn finished(self) -> bool {
        matches!(self, Status::Done | Status::Failed | Status::Cancelled)
    }
}

/// A run as the API shows it (the progress stream's events are these).
#[derive(Debug, Clone, Serialize)]
pub(crate) struct RunInfo {
    pub(crate) id: u64,
    pub(crate) status: Status,
    /// Output folder, relative to the root.
    pub(crate) output: String,
    /// Entry point (`pcd`, `grids`, `features`, `model`).
    pub(crate) from: String,
    /// Runs of the matrix (feature sets x learners).
    pub(crate) matrix: usize,
    pub(crate) queued_unix_ms: u64,
    pub(crate) started_unix_ms: Option<u64>,
    pub(crate) ended_unix_ms: Option<u64>,
    /// The current stage and its number (1-based) of [`STAGES`].
    pub(crate) stage: Option<String>,
    pub(crate) stage_number: usize,
    pub(crate) stages: usize,
    /// Units of the current stage: done of total.
    pub(crate) done: u64,
    pub(crate) total: u64,
    /// Percentage of the current stage.
    pub(crate) percent: f64,
    /// Seconds left in the current stage, from its rate so far.
    pub(crate) eta_seconds: Option<f64>,
    /// What it is on (`grids train: 1,204 / 2,869 clouds`).
    pub(crate) item: String,
    pub(crate) warnings: Vec<String>,
    pub(crate) warning_count: usize,
    /// Why it failed (the CLI's message).
    pub(crate) error: Option<serde_json::Value>,
    /// The experiment file's text it was started with, and where that file is (relative to
    /// the root): a page that reattaches shows the form of the run.
    pub(crate) toml: String,
    pub(crate) path: String,
    /// Runs ahead of it for its output folder.
    pub(crate) waiting_for: Option<u64>,
}

fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// One run.
#[derive(Debug)]
pub(crate) struct Run {
    pub(crate) id: u64,
    pub(crate) output: PathBuf,
    cancel: AtomicBool,
    /// The stage's item text is ours (`stage: done / total`) until the engine names one.
    auto_item: AtomicBool,
    tx: watch::Sender<RunInfo>,
    stage_started: Mutex<Instant>,
}

impl Run {
    pub(crate) fn info(&self) -> RunInfo {
        self.tx.borrow().clone()
    }

    pub(crate) fn subscribe(&self) -> watch::Receiver<RunInfo> {
        self.tx.subscribe()
    }

    fn update(&self, f: impl FnOnce(&mut RunInfo)) {
        self.tx.send_modify(f);
    }
}

/// The engine's observer for one run.
struct Observer(Arc<Run>);

impl Progress for Observer {
    fn stage(&self, name: &str, total: u64) {
        *self.0.stage_started.lock().expect("stage clock") = Instant::now();
        self.0.auto_item.store(true, Ordering::Relaxed);
        self.0.update(|s| {
            s.stage = Some(name.to_string());
            let first = name.split_whitespace().next().unwrap_or(name);
            // Generating a simulated dataset is how the clouds stage gets its clouds.
            let first = if first == "synth" { "clouds" } else { first };
            s.stage_number = STAGES.iter().position(|x| *x == first).map_or(0, |k| k + 1);
            // Until the engine names an item, the stage and its count say where it is.
            s.item = format!("{name}: 0 / {}", fmt_count(total));
            s.total = total;
            s.done = 0;
            s.percent = 0.0;
            s.eta_seconds = None;
        });
    }

    fn tick(&self, n: u64) {
        let elapsed = self
            .0
            .stage_started
            .lock()
            .expect("stage clock")
            .elapsed()
            .as_secs_f64();
        let auto_item = self.0.auto_item.load(Ordering::Relaxed);
        self.0.update(|s| {
            s.done += n;
            if auto_item {
                if let Some(stage) = &s.stage {
                    s.item = format!("{stage}: {} / {}", fmt_count(s.done), fmt_count(s.total));
                }
            }
            if s.total > 0 {
                s.percent = (100.0 * s.done as f64 / s.total as f64).min(100.0);
                s.eta_seconds = (s.done > 0)
                    .then(|| elapsed / s.done as f64 * s.total.saturating_sub(s.done) as f64);
            }
        });
    }

    fn item(&self, text: &str) {
        self.0.auto_item.store(false, Ordering::Relaxed);
        self.0.update(|s| s.item = text.to_string());
    }

    fn stage_done(&self) {
        self.0.update(|s| {
            s.done = s.total;
            s.percent = 100.0;
            s.eta_seconds = Some(0.0);
        });
    }

    fn warn(&self, message: &str) {
        self.0.update(|s| {
            s.warning_count += 1;
            if s.warnings.len() < MAX_WARNINGS {
                s.warnings.push(message.to_string());
            }
        });
    }

    fn cancelled(&self) -> bool {
        self.0.cancel.load(Ordering::Relaxed)
    }
}

/// Every run of this server.
#[derive(Debug)]
pub(crate) struct Runs {
    list: Mutex<Vec<Arc<Run>>>,
    folders: Mutex<HashMap<PathBuf, Arc<tokio::sync::Mutex<()>>>>,
    next_id: AtomicU64,
    max_queued: usize,
}

impl Runs {
    pub(crate) fn new(max_queued: usize) -> Runs {
        Runs {
            list: Mutex::new(Vec::new()),
            folders: Mutex::new(HashMap::new()),
            next_id: AtomicU64::new(1),
            max_queued,
        }
    }

    /// Every run, newest first.
    pub(crate) fn all(&self) -> Vec<RunInfo> {
        let list = self.list.lock().expect("run list");
        list.iter().rev().map(|r| r.info()).collect()
    }

    pub(crate) fn get(&self, id: u64) -> Result<Arc<Run>, ApiError> {
        self.list
            .lock()
            .expect("run list")
            .iter()
            .find(|r| r.id == id)
            .cloned()
            .ok_or_else(|| ApiError::not_found(format!("no run {id} on this server")))
    }

    /// Queues `exp` from `from`; it starts when no other run of this server uses its output
    /// folder. `output` is the folder relative to the root, for display.
    pub(crate) fn submit(
        &self,
        exp: Experiment,
        from: Entry,
        output: String,
        (toml, path): (String, String),
    ) -> Result<RunInfo, ApiError> {
        // The folder lock is taken here, under the list lock, when it is free: a run that can
        // start is `running` before this returns, so only runs that truly wait count against
        // `max_queued`, however late the runtime schedules the run's task.
        let (run, held) = {
            let mut list = self.list.lock().expect("run list");
            let waiting = list
                .iter()
                .filter(|r| r.info().status == Status::Queued)
                .count();
            if waiting >= self.max_queued {
                return Err(ApiError::new(
                    StatusCode::TOO_MANY_REQUESTS,
                    "queue full",
                    format!(
                        "{waiting} runs are already waiting (the limit is {}); wait for one to finish or cancel one",
                        self.max_queued
                    ),
                ));
            }
            let ahead = list
                .iter()
                .filter(|r| r.output == exp.output && !r.info().status.finished())
                .count() as u64;
            let lock = self
                .folders
                .lock()
                .expect("folder locks")
                .entry(exp.output.clone())
                .or_default()
                .clone();
            // Only when no earlier run is waiting: one whose task has not yet asked for the
            // lock keeps its place.
            let held = if ahead == 0 {
                lock.clone().try_lock_owned().ok()
            } else {
                None
            };
            let id = self.next_id.fetch_add(1, Ordering::Relaxed);
            let queued_unix_ms = now_ms();
            let info = RunInfo {
                id,
                status: if held.is_some() {
                    Status::Running
                } else {
                    Status::Queued
                },
                output,
                from: from.as_str().into(),
                matrix: exp.runs().len(),
                queued_unix_ms,
                started_unix_ms: held.as_ref().map(|_| queued_unix_ms),
                ended_unix_ms: None,
                stage: None,
                stage_number: 0,
                stages: STAGES.len(),
                done: 0,
                total: 0,
                percent: 0.0,
                eta_seconds: None,
                item: if ahead > 0 {
                    format!("waiting for {ahead} earlier run(s) on the same output folder")
                } else {
                    "starting".into()
                },
                warnings: Vec::new(),
                warning_count: 0,
                error: None,
                toml,
                path,
                waiting_for: (ahead > 0).then_some(ahead),
            };
            let (tx, _) = watch::channel(info);
            let run = Arc::new(Run {
                id,
                output: exp.output.clone(),
                cancel: AtomicBool::new(false),
                auto_item: AtomicBool::new(false),
                tx,
                stage_started: Mutex::new(Instant::now()),
            });
            list.push(run.clone());
            let finished: Vec<u64> = list
                .iter()
                .filter(|r| r.info().status.finished())
                .map(|r| r.id)
                .collect();
            if finished.len() > MAX_FINISHED {
                let drop: Vec<u64> = finished[..finished.len() - MAX_FINISHED].to_vec();
                list.retain(|r| !drop.contains(&r.id));
            }
            (run, held.ok_or(lock))
        };
        let info = run.info();
        tokio::spawn(async move {
            let _held = match held {
                Ok(held) => held,
                Err(lock) => {
                    let held = lock.lock_owned().await;
                    if run.cancel.load(Ordering::Relaxed) {
                        run.update(|s| {
                            s.status = Status::Cancelled;
                            s.ended_unix_ms = Some(now_ms());
                            s.item = "cancelled before it started".into();
                            s.waiting_for = None;
                        });
                        return;
                    }
                    run.update(|s| {
                        s.status = Status::Running;
                        s.started_unix_ms = Some(now_ms());
                        s.item = "starting".into();
                        s.waiting_for = None;
                    });
                    held
                }
            };
            let observer = Observer(run.clone());
            let outcome =
                tokio::task::spawn_blocking(move || engine::run(&exp, from, &observer)).await;
            run.update(|s| {
                s.ended_unix_ms = Some(now_ms());
                s.eta_seconds = None;
                match outcome {
                    Ok(Ok(_)) => {
                        s.status = Status::Done;
                        s.item = "done".into();
                    }
                    Ok(Err(PipelineError::Cancelled)) => {
                        s.status = Status::Cancelled;
                        s.item = "cancelled: finished artifacts are cached, a rerun resumes".into();
                    }
                    Ok(Err(e)) => {
                        s.status = Status::Failed;
                        s.error = Some(ApiError::invalid("run failed", &e).body());
                        s.item = "failed".into();
                    }
                    Err(join) => {
                        s.status = Status::Failed;
                        s.error = Some(
                            ApiError::new(
                                StatusCode::INTERNAL_SERVER_ERROR,
                                "run failed",
                                format!("the run stopped unexpectedly: {}", one_line(&join)),
                            )
                            .body(),
                        );
                        s.item = "failed".into();
                    }
                }
            });
        });
        Ok(info)
    }

    /// Asks every unfinished run to stop (the server is shutting down).
    pub(crate) fn cancel_all(&self) {
        let list = self.list.lock().expect("run list").clone();
        for run in list {
            if !run.info().status.finished() {
                run.cancel.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Asks run `id` to stop (a queued run does not start).
    pub(crate) fn cancel(&self, id: u64) -> Result<RunInfo, ApiError> {
        let run = self.get(id)?;
        if !run.info().status.finished() {
            run.cancel.store(true, Ordering::Relaxed);
            run.update(|s| s.item = format!("{} (cancelling)", s.item));
        }
        Ok(run.info())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> Arc<Run> {
        let info = RunInfo {
            id: 1,
            status: Status::Running,
            output: "out".into(),
            from: "pcd".into(),
            matrix: 1,
            queued_unix_ms: 0,
            started_unix_ms: None,
            ended_unix_ms: None,
            stage: None,
            stage_number: 0,
            stages: STAGES.len(),
            done: 0,
            total: 0,
            percent: 0.0,
            eta_seconds: None,
            item: String::new(),
            warnings: Vec::new(),
            warning_count: 0,
            error: None,
            toml: String::new(),
            path: String::new(),
            waiting_for: None,
        };
        Arc::new(Run {
            id: 1,
            output: PathBuf::from("out"),
            cancel: AtomicBool::new(false),
            auto_item: AtomicBool::new(false),
            tx: watch::channel(info).0,
            stage_started: Mutex::new(Instant::now()),
        })
    }

    /// A runtime that never polls the spawned tasks: what the queue says must not depend on
    /// when a run's task first runs (in CI the second POST once arrived before the first
    /// run's task had started, and was refused as if the queue were full).
    #[test]
    fn a_run_on_a_free_folder_starts_at_once_and_only_waiting_runs_fill_the_queue() {
        let rt = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap();
        let _in_runtime = rt.enter();
        let runs = Runs::new(1);
        let submit = |output: &str| {
            let toml = format!("output = \"{output}\"\n[data]\nsynth = {{ preset = \"small\" }}\n[features]\nsets = [\"cf\"]\n[[learner]]\nname = \"knn\"\n");
            let exp = Experiment::parse(&toml, std::path::Path::new("q.toml")).unwrap();
            runs.submit(exp, Entry::Pcd, output.into(), (toml, "q.toml".into()))
        };
        let a = submit("q").unwrap();
        assert_eq!((a.status, a.waiting_for), (Status::Running, None));
        assert!(a.started_unix_ms.is_some());
        // Another folder is free: it starts too, and does not count as waiting.
        let d = submit("other").unwrap();
        assert_eq!(d.status, Status::Running);
        let b = submit("q").unwrap();
        assert_eq!((b.status, b.waiting_for), (Status::Queued, Some(1)));
        let c = submit("q").unwrap_err();
        assert_eq!(c.status, StatusCode::TOO_MANY_REQUESTS);
    }

    #[test]
    fn the_observer_turns_engine_calls_into_the_runs_state() {
        let r = run();
        let o = Observer(r.clone());
        o.stage("synth", 1200);
        assert_eq!(
            (r.info().stage_number, r.info().item.as_str()),
            (1, "synth: 0 / 1,200")
        );
        o.tick(600);
        let i = r.info();
        assert_eq!(
            (i.done, i.percent, i.item.as_str()),
            (600, 50.0, "synth: 600 / 1,200")
        );
        assert!(i.eta_seconds.is_some());
        o.stage("grids train", 4);
        o.item("grids train: 1 / 4 clouds");
        o.tick(1);
        let i = r.info();
        assert_eq!(
            (i.stage_number, i.item.as_str(), i.done),
            (2, "grids train: 1 / 4 clouds", 1)
        );
        o.warn("skipped a.pcd: bad header");
        o.stage_done();
        let i = r.info();
        assert_eq!(
            (i.percent, i.warnings.len(), i.warning_count),
            (100.0, 1, 1)
        );
        assert!(!o.cancelled());
        r.cancel.store(true, Ordering::Relaxed);
        assert!(o.cancelled());
    }
}
