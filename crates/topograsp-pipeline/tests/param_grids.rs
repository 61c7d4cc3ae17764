//! Parameter grids in experiment files: list values expand to one run per set (without
//! `inner_cv`), or under `inner_cv` the inner cross-validation chooses each outer fold's set.
//!
//! The grid is built so that its best set is known: a tree whose `min_samples_leaf` exceeds
//! the data cannot split, so it predicts the majority class (failures) everywhere and scores
//! an F1 of exactly 0; the tree with leaves of one row scores above 0. The bad set comes first,
//! so a selection that kept the first set would be caught.

use std::path::Path;

use topograsp_pipeline::engine::{run, Entry, NoProgress};
use topograsp_pipeline::results::RunResult;
use topograsp_pipeline::Experiment;

fn experiment(dir: &Path, out: &str, protocol: &str, learner: &str, extra: &str) -> Experiment {
    let text = format!(
        "output = \"{out}\"\nseed = 2\n{extra}\n[data]\n\
         synth = {{ preset = \"small\", seed = 5, scenes = 24, test_scenes = 10 }}\n\
         [test]\nprotocol = \"{protocol}\"\n\
         [features]\nsets = [\"cf\"]\n{learner}"
    );
    Experiment::parse(&text, &dir.join("exp.toml")).unwrap()
}

const GRID: &str = "[[learner]]\nname = \"tree\"\nparams = { min_samples_leaf = [100000, 1] }\n";
const PLAIN: &str = "[[learner]]\nname = \"tree\"\nparams = { min_samples_leaf = 1 }\n";

/// Everything of a run that does not depend on timings or on which grid it came from.
fn same_scores(a: &RunResult, b: &RunResult) {
    assert_eq!(a.scores, b.scores, "{} vs {}", a.id, b.id);
    assert_eq!(a.roc, b.roc);
    assert_eq!(a.per_fold, b.per_fold);
    assert_eq!(a.params, b.params);
}

#[test]
fn without_inner_cv_every_set_of_the_grid_is_a_run_named_by_its_values() {
    let dir = tempfile::tempdir().unwrap();
    let r = run(
        &experiment(dir.path(), "grid", "separate", GRID, ""),
        Entry::Pcd,
        &NoProgress,
    )
    .unwrap();
    let ids: Vec<&str> = r.runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "CF/tree[min_samples_leaf=100000]",
            "CF/tree[min_samples_leaf=1]"
        ]
    );
    for run in &r.runs {
        assert_eq!(run.grid_of.as_deref(), Some("tree"));
        assert!(run.inner_cv.is_none());
    }
    // the leaf-less tree predicts failure everywhere
    let constant = &r.runs[0];
    assert_eq!(constant.scores.f1, 0.0);
    assert_eq!(constant.scores.recall, 0.0);
    assert_eq!(constant.scores.confusion_matrix[1][1], 0);
    assert_eq!(constant.scores.confusion_matrix[0][1], 0);
    // each set's run equals the same learner given that one value
    let plain = run(
        &experiment(dir.path(), "plain", "separate", PLAIN, ""),
        Entry::Pcd,
        &NoProgress,
    )
    .unwrap();
    same_scores(&r.runs[1], &plain.runs[0]);
    assert!(plain.runs[0].grid_of.is_none());
    // the report shows the grid's table
    let html = std::fs::read_to_string(dir.path().join("grid/report.html")).unwrap();
    assert!(html.contains("Parameter grid: tree"), "no grid table");
}

#[test]
fn inner_cv_chooses_the_set_with_the_best_inner_metric_in_every_outer_fold() {
    let dir = tempfile::tempdir().unwrap();
    let cv = "inner_cv = { folds = 3, metric = \"f1\" }";
    let exp = experiment(dir.path(), "cv", "grouped-kfold", GRID, cv);
    let r = run(&exp, Entry::Pcd, &NoProgress).unwrap();
    assert_eq!(r.runs.len(), 1);
    let run0 = &r.runs[0];
    assert_eq!(run0.id, "CF/tree");
    assert_eq!(run0.label, "tree");
    let icv = run0.inner_cv.as_ref().expect("inner_cv scores");
    assert_eq!(icv.metric, "f1");
    assert_eq!(icv.folds, 3);
    assert_eq!(
        icv.sets,
        ["tree[min_samples_leaf=100000]", "tree[min_samples_leaf=1]"]
    );
    // grouped-kfold with the default test portion 0.5: two outer folds
    assert_eq!(icv.scores.len(), 2);
    assert_eq!(icv.chosen, [1, 1]);
    for s in &icv.scores {
        assert_eq!(s[0], 0.0, "the constant tree's inner F1");
        assert!(s[1] > 0.0);
    }
    // the chosen set's models are the plain learner's: same scores
    let plain = run(
        &experiment(dir.path(), "cv-plain", "grouped-kfold", PLAIN, ""),
        Entry::Pcd,
        &NoProgress,
    )
    .unwrap();
    same_scores(run0, &plain.runs[0]);
    // each outer fold selected, then fitted its model
    let events = |r: &topograsp_pipeline::results::Results| -> Vec<(String, String, String)> {
        r.cache
            .iter()
            .filter(|e| e.stage == "select" || e.stage == "models")
            .map(|e| {
                (
                    e.stage.clone(),
                    e.item.clone(),
                    e.status.as_str().to_string(),
                )
            })
            .collect()
    };
    let ev = |s: &str, i: &str, st: &str| (s.to_string(), i.to_string(), st.to_string());
    assert_eq!(
        events(&r),
        [
            ev("select", "CF/tree fold 1", "computed"),
            ev("models", "CF/tree fold 1", "computed"),
            ev("select", "CF/tree fold 2", "computed"),
            ev("models", "CF/tree fold 2", "computed"),
        ]
    );
    // a rerun reuses the models, whose info keeps the selections: nothing is selected again
    let again = run(&exp, Entry::Pcd, &NoProgress).unwrap();
    assert_eq!(again.runs[0].inner_cv, run0.inner_cv);
    assert_eq!(
        events(&again),
        [
            ev("models", "CF/tree fold 1", "reused"),
            ev("models", "CF/tree fold 2", "reused"),
        ]
    );
    let html = std::fs::read_to_string(dir.path().join("cv/report.html")).unwrap();
    assert!(html.contains("Parameter grid: tree"), "no grid table");
}

#[test]
fn a_grid_under_inner_cv_sharded_over_two_merges_to_the_single_run() {
    use topograsp_pipeline::engine::{merge, run_stage_shard};
    use topograsp_pipeline::shard::{Shard, Stage};
    let dir = tempfile::tempdir().unwrap();
    let cv = "inner_cv = { folds = 2, metric = \"auroc\" }";
    let learners = format!("{GRID}[[learner]]\nname = \"knn\"\nparams = {{ k = [1, 5] }}\n");
    let one = run(
        &experiment(dir.path(), "one", "grouped-kfold", &learners, cv),
        Entry::Pcd,
        &NoProgress,
    )
    .unwrap();
    let exp = experiment(dir.path(), "sharded", "grouped-kfold", &learners, cv);
    for stage in [Stage::Data, Stage::Grids, Stage::Features, Stage::Models] {
        for k in 1..=2 {
            let shard = Shard::new(k, 2).unwrap();
            run_stage_shard(&exp, &exp.output, stage, shard, &NoProgress).unwrap();
        }
    }
    let merged = merge(&exp, &exp.output, &NoProgress).unwrap();
    assert_eq!(merged.runs.len(), 2);
    for (a, b) in one.runs.iter().zip(&merged.runs) {
        assert_eq!(a.id, b.id);
        same_scores(a, b);
        assert_eq!(a.inner_cv, b.inner_cv);
        assert!(a.inner_cv.is_some());
        assert_eq!(a.model_keys, b.model_keys);
        assert_eq!(a.result_key, b.result_key);
    }
}
