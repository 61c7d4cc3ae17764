//! Sharded experiment runs: every stage's shards 1..N, then the merge, give the results of one
//! `engine::run` (timings aside) for several N (more shards than units included); a shard that
//! was stopped and is run again reuses what it had finished; missing shards are named.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;
use topograsp_pipeline::engine::{self, Entry, NoProgress, Progress};
use topograsp_pipeline::results::{without_timing, CacheStatus};
use topograsp_pipeline::shard::{Shard, Stage};
use topograsp_pipeline::{Experiment, PipelineError};

/// 2 feature sets x 2 learners, 2-fold cross-validation: 8 model units.
const KFOLD: &str = "output = \"out\"\nseed = 4\n[data]\n\
    synth = { preset = \"small\", seed = 9, scenes = 40, test_scenes = 4 }\n\
    [test]\nprotocol = \"kfold\"\ntest_portion = 0.5\n\
    [features]\nsets = [\"cf\", \"dicf,bcf\"]\n\
    [[learner]]\nname = \"knn\"\n[[learner]]\nname = \"tree\"\n";

/// A separate test set and a grasp benchmark on 2 tables: 2 roles, 4 runs.
const GRASPS: &str = "output = \"out\"\nseed = 4\n[data]\n\
    synth = { preset = \"small\", seed = 9, scenes = 16, test_scenes = 8 }\n\
    [features]\nsets = [\"cf\", \"bcf\"]\n\
    [[learner]]\nname = \"tree\"\nparams = { max_depth = 3 }\n[[learner]]\nname = \"logistic\"\n\
    [grasp_benchmark]\ntables = 2\nseed = 1\ntop_k = 2\nroll_step_deg = 45\nruns = [\"*/tree\"]\n";

fn experiment(dir: &Path, text: &str) -> Experiment {
    let file = dir.join("exp.toml");
    std::fs::write(&file, text).unwrap();
    Experiment::read(&file).unwrap()
}

/// results.json without timings (and the cache log, the entry point, the timing-dependent
/// planner pick), with the output folder's path replaced by `OUT`; results.csv without its
/// `*_seconds` columns.
fn comparable(exp: &Experiment) -> (String, String) {
    let out = &exp.output;
    let text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let json = serde_json::to_string_pretty(&without_timing(v))
        .unwrap()
        .replace(&*exp.file.parent().unwrap().to_string_lossy(), "DIR");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !h.ends_with("_seconds")).collect();
    assert!(keep.iter().any(|k| !k), "results.csv has timing columns");
    let params = header.iter().position(|h| *h == "params").unwrap();
    let tail = header.len() - params - 1;
    let mut rows = vec![header
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(h, _)| *h)
        .collect::<Vec<_>>()
        .join(",")];
    for line in lines {
        // cut from the right up to `params`, the last column that may hold commas
        let mut cells: Vec<&str> = line.rsplitn(tail + 1, ',').collect();
        cells.reverse();
        let mut head: Vec<&str> = cells[0].splitn(params + 1, ',').collect();
        head.extend(&cells[1..]);
        assert_eq!(head.len(), header.len(), "{line}");
        rows.push(
            head.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| *c)
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    (json, rows.join("\n"))
}

fn stages(exp: &Experiment) -> Vec<Stage> {
    Stage::ALL
        .into_iter()
        .filter(|s| *s != Stage::Grasps || exp.grasp_benchmark.is_some())
        .collect()
}

/// Runs every stage's shards 1..=n (in reverse order, to show order does not matter), then
/// the merge; returns the units each stage computed.
fn sharded(exp: &Experiment, n: usize) -> Vec<(Stage, usize)> {
    let mut computed = Vec::new();
    for stage in stages(exp) {
        let mut total = 0;
        for k in (1..=n).rev() {
            let shard = Shard::new(k, n).unwrap();
            let r = engine::run_stage_shard(exp, &exp.output, stage, shard, &NoProgress).unwrap();
            assert_eq!((r.stage, r.shard), (stage, shard));
            assert_eq!(r.reused(), 0, "{stage} {shard}: {:?}", r.units);
            // the report is on disk too
            let marker = exp.output.join(format!("shards/{stage}-{}of{n}.json", k));
            let on_disk: Value = serde_json::from_slice(&std::fs::read(marker).unwrap()).unwrap();
            assert_eq!(on_disk["shard"], format!("{k}/{n}"));
            assert_eq!(on_disk["units"].as_array().unwrap().len(), r.units.len());
            total += r.computed();
        }
        computed.push((stage, total));
    }
    engine::merge(exp, &exp.output, &NoProgress).unwrap();
    computed
}

#[test]
fn shards_of_every_stage_merged_equal_one_run_for_several_n() {
    let one = tempfile::tempdir().unwrap();
    let exp = experiment(one.path(), KFOLD);
    let r = engine::run(&exp, Entry::Pcd, &NoProgress).unwrap();
    assert_eq!(r.runs.len(), 4);
    let expected = comparable(&exp);
    for n in [1, 2, 3, 9] {
        let dir = tempfile::tempdir().unwrap();
        let exp = experiment(dir.path(), KFOLD);
        let computed = sharded(&exp, n);
        // every unit computed exactly once over the shards: 3 blocks of scenes (train 0-31,
        // 32-39, test 0-3), 1 role, 1 role x 2 sets, 4 runs x 2 folds
        assert_eq!(
            computed,
            [
                (Stage::Data, 3),
                (Stage::Grids, 1),
                (Stage::Features, 2),
                (Stage::Models, 8)
            ],
            "n = {n}"
        );
        let got = comparable(&exp);
        assert_eq!(got.0, expected.0, "results.json, n = {n}");
        assert_eq!(got.1, expected.1, "results.csv, n = {n}");
        // the merge computed no artifact but the results
        let v: Value =
            serde_json::from_slice(&std::fs::read(exp.output.join("results.json")).unwrap())
                .unwrap();
        for e in v["cache"].as_array().unwrap() {
            if e["stage"] != "results" {
                assert_eq!(e["status"], "reused", "{e}");
            }
        }
    }
}

#[test]
fn the_grasps_stage_shards_too() {
    let one = tempfile::tempdir().unwrap();
    let exp = experiment(one.path(), GRASPS);
    engine::run(&exp, Entry::Pcd, &NoProgress).unwrap();
    let expected = comparable(&exp);
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), GRASPS);
    let computed = sharded(&exp, 2);
    // the heuristic and the 2 tree runs; train and test grids; 2 roles x 2 sets; 4 models;
    // one block of each split
    assert_eq!(
        computed,
        [
            (Stage::Data, 2),
            (Stage::Grids, 2),
            (Stage::Features, 4),
            (Stage::Models, 4),
            (Stage::Grasps, 3)
        ]
    );
    assert_eq!(comparable(&exp), expected);
}

/// Asks to stop once `after` model items have started.
struct StopAfter {
    models: AtomicUsize,
    after: usize,
}

impl Progress for StopAfter {
    fn stage(&self, _: &str, _: u64) {}
    fn tick(&self, _: u64) {}
    fn item(&self, text: &str) {
        if text.starts_with("models: ") {
            self.models.fetch_add(1, Ordering::SeqCst);
        }
    }
    fn stage_done(&self) {}
    fn warn(&self, _: &str) {}
    fn cancelled(&self) -> bool {
        self.models.load(Ordering::SeqCst) >= self.after
    }
}

#[test]
fn a_stopped_shard_run_again_reuses_what_it_finished_and_missing_shards_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), KFOLD);
    for stage in [Stage::Data, Stage::Grids, Stage::Features] {
        engine::run_stage_shard(&exp, &exp.output, stage, Shard::WHOLE, &NoProgress).unwrap();
    }
    // shard 1/2 owns models 1, 3, 5, 7 (of 8); it is stopped after finishing two of them
    let s1 = Shard::new(1, 2).unwrap();
    let stop = StopAfter {
        models: AtomicUsize::new(0),
        after: 2,
    };
    let e = engine::run_stage_shard(&exp, &exp.output, Stage::Models, s1, &stop).unwrap_err();
    assert!(matches!(e, PipelineError::Cancelled), "{e}");
    let again = engine::run_stage_shard(&exp, &exp.output, Stage::Models, s1, &NoProgress).unwrap();
    let statuses: Vec<(&str, CacheStatus)> = again
        .units
        .iter()
        .map(|u| (u.item.as_str(), u.status))
        .collect();
    assert_eq!(
        statuses,
        [
            ("CF/knn fold 1", CacheStatus::Reused),
            ("CF/tree fold 1", CacheStatus::Reused),
            ("DICF-BCF/knn fold 1", CacheStatus::Computed),
            ("DICF-BCF/tree fold 1", CacheStatus::Computed),
        ]
    );
    assert_eq!((again.computed(), again.reused()), (2, 2));

    // shard 2/2 has not run: the merge names its units and the shard
    let e = engine::merge(&exp, &exp.output, &NoProgress)
        .unwrap_err()
        .to_string();
    let out = exp.output.display();
    assert_eq!(
        e,
        format!(
            "cannot merge: 4 units of stage models not in the cache {out}/cache/models: CF/knn \
             fold 2, CF/tree fold 2, DICF-BCF/knn fold 2, DICF-BCF/tree fold 2; shard 2/2 of \
             stage models did not finish (there is no {out}/shards/models-2of2.json); run \
             `topograsp run {} --stage models --shard 2/2`",
            exp.file.display()
        )
    );
    assert!(!exp.output.join("results.json").exists());
}

#[test]
fn a_shard_needs_the_stages_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), KFOLD);
    // the data stage's units are blocks of 32 scenes: shard 1/2 makes train 0-31 and test 0-3
    let r = engine::run_stage_shard(
        &exp,
        &exp.output,
        Stage::Data,
        Shard::new(1, 2).unwrap(),
        &NoProgress,
    )
    .unwrap();
    let items: Vec<&str> = r.units.iter().map(|u| u.item.as_str()).collect();
    assert_eq!(
        items,
        [
            "synth small seed 9 train scenes 0-31",
            "synth small seed 9 test scenes 0-3"
        ]
    );
    let e = engine::run_stage_shard(&exp, &exp.output, Stage::Grids, Shard::WHOLE, &NoProgress)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "shard 1/1 of stage grids needs every artifact of stage data, and 1 unit of stage \
             data not in the cache {}/cache/clouds-blocks: synth small seed 9 train scenes 32-39; run \
             `topograsp run {} --stage data --shard K/N` for every K first (or a whole \
             `topograsp run`)",
            exp.output.display(),
            exp.file.display()
        )
    );
    engine::run_stage_shard(
        &exp,
        &exp.output,
        Stage::Data,
        Shard::new(2, 2).unwrap(),
        &NoProgress,
    )
    .unwrap();
    let shard = Shard::new(2, 3).unwrap();
    let e = engine::run_stage_shard(&exp, &exp.output, Stage::Features, shard, &NoProgress)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "shard 2/3 of stage features needs every artifact of stage grids, and 1 unit of \
             stage grids not in the cache {}/cache/grids: train; run `topograsp run {} --stage \
             grids --shard K/N` for every K first (or a whole `topograsp run`)",
            exp.output.display(),
            exp.file.display()
        )
    );
    // an empty shard (more shards than units) is fine and computes nothing
    let r = engine::run_stage_shard(
        &exp,
        &exp.output,
        Stage::Grids,
        Shard::new(2, 2).unwrap(),
        &NoProgress,
    )
    .unwrap();
    assert!(r.units.is_empty());
    // without a [grasp_benchmark] there is no grasps stage
    let e = engine::run_stage_shard(&exp, &exp.output, Stage::Grasps, Shard::WHOLE, &NoProgress)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}: --stage grasps: the experiment has no [grasp_benchmark] table, so no grasps stage",
            exp.file.display()
        )
    );
}
