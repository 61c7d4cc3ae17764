//! The run's observer: item lines, warnings, and cooperative cancellation that leaves the cache
//! valid so the next run resumes (what the web app's progress stream and stop button use).

use std::path::Path;
use std::sync::Mutex;

use topograsp_pipeline::engine::{run, run_holding, Entry, NoProgress, Progress};
use topograsp_pipeline::lock::RunLock;
use topograsp_pipeline::results::CacheStatus;
use topograsp_pipeline::{Experiment, PipelineError};

/// Records every item line; once `stop_at` models have started, asks to stop (the engine
/// asks before each unit of work, so the next one does not start).
struct Recorder {
    items: Mutex<Vec<String>>,
    stop_at: Option<usize>,
}

impl Recorder {
    fn new(stop_at: Option<usize>) -> Self {
        Recorder {
            items: Mutex::new(Vec::new()),
            stop_at,
        }
    }

    fn items(&self) -> Vec<String> {
        self.items.lock().unwrap().clone()
    }
}

impl Progress for Recorder {
    fn stage(&self, _: &str, _: u64) {}
    fn tick(&self, _: u64) {}
    fn item(&self, text: &str) {
        self.items.lock().unwrap().push(text.to_string());
    }
    fn stage_done(&self) {}
    fn warn(&self, message: &str) {
        self.items
            .lock()
            .unwrap()
            .push(format!("warning: {message}"));
    }
    fn cancelled(&self) -> bool {
        let started = self
            .items
            .lock()
            .unwrap()
            .iter()
            .filter(|i| i.starts_with("models: "))
            .count();
        self.stop_at.is_some_and(|n| started >= n)
    }
}

fn experiment(dir: &Path) -> Experiment {
    let text = "output = \"out\"\nseed = 2\n[data]\n\
                synth = { preset = \"small\", seed = 5, scenes = 20, test_scenes = 8 }\n\
                [features]\nsets = [\"cf\"]\n\
                [[learner]]\nname = \"tree\"\n[[learner]]\nname = \"knn\"\n";
    // parsed from a string: the path names the file in errors and anchors relative paths
    Experiment::parse(text, &dir.join("exp.toml")).unwrap()
}

#[test]
fn a_cancelled_run_keeps_what_it_finished_and_the_rerun_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path());
    // stop after the first model, before the second
    let first = Recorder::new(Some(1));
    let e = run(&exp, Entry::Pcd, &first).unwrap_err();
    assert!(matches!(e, PipelineError::Cancelled), "{e}");
    assert_eq!(
        e.to_string(),
        "the run was cancelled; artifacts finished before are kept, a rerun resumes there"
    );
    let items = first.items();
    // one line per generated scene (the order of the parallel generation), the last with all
    assert_eq!(
        items.iter().filter(|i| i.starts_with("synth: ")).count(),
        28,
        "{items:?}"
    );
    assert!(
        items.iter().any(|i| i == "synth: 28 / 28 scenes"),
        "{items:?}"
    );
    assert!(
        items.iter().any(|i| i == "grids train: 20 / 20 clouds"),
        "{items:?}"
    );
    assert!(items.iter().any(|i| i == "features: train/CF"), "{items:?}");
    assert!(items.iter().any(|i| i == "features: test/CF"), "{items:?}");
    assert_eq!(
        items
            .iter()
            .filter(|i| i.starts_with("models: "))
            .collect::<Vec<_>>(),
        ["models: CF/tree fold 1 (1 / 2)"]
    );
    assert!(!dir.path().join("out/results.json").exists());

    // the rerun reuses everything finished before the stop and computes the rest
    let second = Recorder::new(None);
    let r = run(&exp, Entry::Pcd, &second).unwrap();
    let status = |stage: &str, item: &str| {
        r.cache
            .iter()
            .find(|e| e.stage == stage && e.item == item)
            .map(|e| e.status)
    };
    assert_eq!(status("grids", "train"), Some(CacheStatus::Reused));
    assert_eq!(status("features", "test/CF"), Some(CacheStatus::Reused));
    assert_eq!(
        status("models", "CF/tree fold 1"),
        Some(CacheStatus::Reused)
    );
    assert_eq!(
        status("models", "CF/knn fold 1"),
        Some(CacheStatus::Computed)
    );
    assert_eq!(r.runs.len(), 2);
    assert!(second
        .items()
        .iter()
        .any(|i| i == "results: CF/knn (2 / 2)"));
}

#[test]
fn experiment_errors_from_a_string_name_the_key_and_line() {
    let text = "[data]\nsynth = { preset = \"small\" }\n[test]\nprotocol = \"kfold\"\n\
                test_portion = 0.7\n[features]\nsets = [\"cf\"]\n[[learner]]\nname = \"tree\"\n";
    let e = Experiment::parse(text, Path::new("web/exp.toml"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "web/exp.toml: line 5: bad value 0.7 for key `test.test_portion` of protocol \"kfold\": \
         a test portion of 0.7 gives k = floor(1/p) = 1 fold; k-fold cross-validation needs a \
         portion of at most 0.5"
    );
}

/// A front end that queues runs takes the folder's lock itself and runs holding it; a plain
/// `run` meanwhile refuses, and a lock of another folder is not taken for this one's.
#[test]
fn a_run_holding_the_lock_of_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path());
    let lock = RunLock::try_acquire(&exp.output).unwrap();
    let e = run(&exp, Entry::Pcd, &NoProgress).unwrap_err();
    assert!(matches!(e, PipelineError::Locked { .. }), "{e}");
    let other = RunLock::try_acquire(&dir.path().join("elsewhere")).unwrap();
    let e = run_holding(&exp, Entry::Pcd, &NoProgress, &other).unwrap_err();
    assert_eq!(
        std::error::Error::source(&e).unwrap().to_string(),
        format!(
            "the lock held is {}, not this output folder's {}",
            dir.path().join("elsewhere/run.lock").display(),
            exp.output.join("run.lock").display()
        )
    );
    let r = run_holding(&exp, Entry::Pcd, &NoProgress, &lock).unwrap();
    assert_eq!(r.runs.len(), 2);
    drop(lock);
    assert_eq!(run(&exp, Entry::Pcd, &NoProgress).unwrap().runs.len(), 2);
}
