//! Simulated scenes in memory: the scenes `topograsp synth` writes, drawn in parallel batches
//! with the GIL released and handed out one at a time (points in the camera frame and the
//! manifest record).

use std::collections::VecDeque;

use numpy::PyArray2;
use pyo3::prelude::*;
use rayon::prelude::*;
use topograsp_synth::dataset::{split_scene, targets, ChunkDealer, SPLITS};
use topograsp_synth::label::Cause;
use topograsp_synth::{Preset, SceneRecord, SynthConfig};

use crate::arrays::out_points;
use crate::errors::{detached, py_err, value_err, Failure, OrFailure};

/// The scenes of one split, in index order.
#[pyclass(module = "topograsp._native", name = "SceneStream")]
pub struct SceneStream {
    cfg: SynthConfig,
    split_id: u64,
    targets: Vec<Cause>,
    next: usize,
    batch: usize,
    dealer: ChunkDealer,
    ready: VecDeque<(SceneRecord, Vec<[f32; 3]>)>,
}

/// The generator's parameters: `preset`'s, then `overrides` (a JSON object of
/// `SynthConfig` fields), then the seed; checked.
fn config(preset: &str, seed: u64, overrides: Option<&str>) -> PyResult<SynthConfig> {
    let p = Preset::from_name(preset).ok_or_else(|| {
        value_err(format!(
            "unknown synth preset {preset:?} (presets: thesis, small)"
        ))
    })?;
    let mut cfg = p.config();
    if let Some(text) = overrides {
        let mut v = serde_json::to_value(cfg).map_err(py_err)?;
        let extra: serde_json::Map<String, serde_json::Value> =
            serde_json::from_str(text).map_err(py_err)?;
        for (k, val) in extra {
            v[k.as_str()] = val;
        }
        cfg = serde_json::from_value(v).map_err(|e| value_err(format!("synth parameters: {e}")))?;
    }
    cfg.seed = seed;
    cfg.validate().map_err(py_err)?;
    Ok(cfg)
}

#[pymethods]
impl SceneStream {
    /// The scenes of split `split` (`train` or `test`) of `preset`, `n` of them (default: the
    /// preset's count for that split), from `seed`.
    #[new]
    #[pyo3(signature = (preset, n, seed, split="train", overrides=None, batch=32))]
    fn new(
        preset: &str,
        n: Option<usize>,
        seed: u64,
        split: &str,
        overrides: Option<&str>,
        batch: usize,
    ) -> PyResult<Self> {
        let mut cfg = config(preset, seed, overrides)?;
        let split_id = SPLITS
            .iter()
            .find(|(name, _)| *name == split)
            .map(|(_, id)| *id)
            .ok_or_else(|| value_err(format!("split {split:?}: expected train or test")))?;
        let n = n.unwrap_or(if split_id == 1 {
            cfg.train_scenes
        } else {
            cfg.test_scenes
        });
        if split_id == 1 {
            cfg.train_scenes = n;
        } else {
            cfg.test_scenes = n;
        }
        Ok(SceneStream {
            targets: targets(&cfg, split_id, n),
            cfg,
            split_id,
            next: 0,
            batch: batch.max(1),
            dealer: ChunkDealer::default(),
            ready: VecDeque::new(),
        })
    }

    /// The generator's parameters as JSON (what `manifest.json` records as `config`).
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.cfg).map_err(py_err)
    }

    fn __len__(&self) -> usize {
        self.targets.len()
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// The next scene: its manifest record as JSON and its points (camera frame).
    fn __next__<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<Option<(String, Bound<'py, PyArray2<f32>>)>> {
        if self.ready.is_empty() && self.next < self.targets.len() {
            let lo = self.next;
            let hi = (lo + self.batch).min(self.targets.len());
            let (cfg, id, targets) = (&self.cfg, self.split_id, &self.targets);
            let batch: Vec<(SceneRecord, Vec<[f32; 3]>)> = detached(py, || {
                Ok::<_, Failure>(
                    (lo..hi)
                        .into_par_iter()
                        .map(|i| {
                            let (r, p, _) = split_scene(cfg, id, i as u64, targets[i]);
                            (r, p)
                        })
                        .collect(),
                )
            })?;
            for (mut rec, pts) in batch {
                rec.chunk = self.dealer.next(rec.label);
                self.ready.push_back((rec, pts));
            }
            self.next = hi;
        }
        let Some((rec, pts)) = self.ready.pop_front() else {
            return Ok(None);
        };
        let text = serde_json::to_string(&rec)
            .or_failure()
            .map_err(PyErr::from)?;
        Ok(Some((text, out_points(py, pts)?)))
    }
}
