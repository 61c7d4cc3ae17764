//! The run's context: the experiment, the cache, the progress observer, and the record of
//! what each stage did (cache events, stage times); JSON helpers for the artifacts' metadata.

use super::*;

pub(super) struct Ctx<'a> {
    pub(super) exp: &'a Experiment,
    pub(super) cache: Cache,
    pub(super) progress: &'a dyn Progress,
    pub(super) events: Vec<CacheEvent>,
    pub(super) stage_seconds: Vec<(String, f64)>,
    /// What this run may compute ([`Plan::Full`] for `topograsp run`).
    pub(super) plan: Plan,
    /// Units needed and not computed under `plan`, reported at the end of their stage.
    pub(super) missing: Vec<MissingUnit>,
    /// The distinct synth datasets met so far, with the position of their first block among
    /// the data stage's units.
    pub(super) data_keys: Vec<(Key, usize)>,
    /// The number of blocks of the last of `data_keys`.
    pub(super) data_last_len: usize,
}

impl Ctx<'_> {
    /// [`PipelineError::Cancelled`] when the observer asks the run to stop.
    pub(super) fn check_cancelled(&self) -> Result<()> {
        if self.progress.cancelled() {
            return Err(PipelineError::Cancelled);
        }
        Ok(())
    }

    pub(super) fn event(&mut self, stage: &str, item: &str, key: &Key, status: CacheStatus) {
        self.events.push(CacheEvent {
            stage: stage.into(),
            item: item.into(),
            key: key.0.clone(),
            status,
        });
    }

    /// Looks up `stage/key`; returns the folder when valid, or `None` (after a warning when
    /// corrupt) with the status a recompute will have.
    pub(super) fn find(
        &self,
        stage: &str,
        item: &str,
        key: &Key,
    ) -> std::result::Result<PathBuf, CacheStatus> {
        match self.cache.lookup(stage, key) {
            Lookup::Valid(p) => Ok(p),
            Lookup::Missing => Err(CacheStatus::Computed),
            Lookup::Corrupt(reason) => {
                self.progress.warn(&format!(
                    "cached {stage} artifact for {item} is damaged ({reason}); recomputing it"
                ));
                Err(CacheStatus::Recomputed)
            }
        }
    }

    /// The folder of a saved artifact that must exist (entry points after `pcd`).
    pub(super) fn saved(
        &self,
        stage: &'static str,
        item: &str,
        key: &Key,
        from: Entry,
    ) -> Result<PathBuf> {
        match self.cache.lookup(stage, key) {
            Lookup::Valid(p) => Ok(p),
            Lookup::Missing => Err(PipelineError::stage(
                stage,
                item,
                format!(
                    "the saved {stage} artifact {} is missing; it cannot be recomputed with --from {} (run with an earlier --from)",
                    self.cache.dir(stage, key).display(),
                    from.as_str()
                ),
            )),
            Lookup::Corrupt(r) => Err(PipelineError::stage(
                stage,
                item,
                format!(
                    "the saved {stage} artifact is damaged ({r}); it cannot be recomputed with --from {} (run with an earlier --from)",
                    from.as_str()
                ),
            )),
        }
    }

    pub(super) fn timed<T>(
        &mut self,
        stage: &str,
        f: impl FnOnce(&mut Self) -> Result<T>,
    ) -> Result<T> {
        let t = Instant::now();
        let r = f(self);
        self.progress.stage_done();
        self.stage_seconds
            .push((stage.to_string(), t.elapsed().as_secs_f64()));
        r
    }
}

pub(super) fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<()> {
    let bytes = serde_json::to_vec_pretty(v).expect("serialises");
    topograsp_io::write_bytes_atomic(path, &bytes).map_err(|e| PipelineError::io(path, e))
}

pub(super) fn read_json<T: for<'de> Deserialize<'de>>(
    path: &Path,
    stage: &'static str,
) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| PipelineError::io(path, e))?;
    serde_json::from_slice(&bytes)
        .map_err(|e| PipelineError::stage(stage, path.display().to_string(), e))
}
