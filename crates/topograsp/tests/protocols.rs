//! `topograsp cv` and `topograsp run` share one protocol module: on the same feature file,
//! protocol, folds and seed they give identical fold metrics, mean and standard deviation
//! (issue 12). One test per protocol that splits.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn bin() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

fn json_file(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// A synth split, its grid dataset (with chunks) and its CF feature file, made once per test.
struct Data {
    dir: tempfile::TempDir,
    grids: PathBuf,
    features: PathBuf,
}

fn data() -> Data {
    let dir = tempfile::tempdir().unwrap();
    let synth = dir.path().join("synth");
    bin()
        .args([
            "synth",
            "--preset",
            "small",
            "--scenes",
            "30",
            "--test-scenes",
            "5",
        ])
        .args(["--seed", "4", "-o"])
        .arg(&synth)
        .assert()
        .success();
    let grids = dir.path().join("grids");
    bin()
        .args(["grids", "--augment", "flips", "--dataset"])
        .arg(synth.join("train"))
        .arg("-o")
        .arg(&grids)
        .assert()
        .success();
    let features = dir.path().join("f.svm");
    bin()
        .args(["features", "extract", "--defs", "cf", "--grids"])
        .arg(&grids)
        .arg("-o")
        .arg(&features)
        .assert()
        .success();
    Data {
        dir,
        grids,
        features,
    }
}

/// The metrics both front ends report for one fold.
const KEYS: [&str; 6] = [
    "precision",
    "recall",
    "f1",
    "accuracy",
    "auroc",
    "confusion_matrix",
];

fn pick(v: &Value) -> Vec<Value> {
    KEYS.iter().map(|k| v[k].clone()).collect()
}

/// Runs `protocol` (an experiment's `[test]` body) with `run` and the same protocol with `cv`
/// (`cv_args`) on the same rows, seed 3, a seeded learner (forest): every fold's metrics and
/// the summary are equal, bit for bit.
fn same_in_cv_and_run(test_table: &str, cv_args: &[&str], n_folds: usize) {
    let d = data();
    let name = cv_args.join("_").replace(['-', '.'], "");
    let exp = d.dir.path().join(format!("{name}.toml"));
    std::fs::write(
        &exp,
        format!(
            "output = \"out-{name}\"\nseed = 3\n[data]\ngrids = {:?}\n[test]\n{test_table}\n\
             [features]\nsets = [\"cf\"]\n[[learner]]\nname = \"forest\"\n\
             params = {{ n_estimators = 4 }}\n",
            d.grids.display().to_string()
        ),
    )
    .unwrap();
    bin().arg("run").arg(&exp).assert().success();
    let results = json_file(&d.dir.path().join(format!("out-{name}/results.json")));
    let run = &results["runs"][0];

    let out = bin()
        .arg("cv")
        .arg("--features")
        .arg(&d.features)
        .args([
            "--learner",
            "forest",
            "--param",
            "n_estimators=4",
            "--seed",
            "3",
        ])
        .args(cv_args)
        .args(["--format", "json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let cv: Value = serde_json::from_slice(&out).unwrap();

    assert_eq!(cv["protocol"], run["protocol"], "one text for the protocol");
    let cv_folds = cv["folds"].as_array().unwrap();
    assert_eq!(cv_folds.len(), n_folds);
    if n_folds == 1 {
        // one fold: the run's scores are that fold's
        assert_eq!(pick(&cv_folds[0]), pick(&run["scores"]));
        assert!(run["folds"].is_null());
    } else {
        let run_folds = run["per_fold"].as_array().unwrap();
        assert_eq!(run_folds.len(), n_folds);
        for (c, r) in cv_folds.iter().zip(run_folds) {
            assert_eq!(pick(c), pick(r), "fold {}", c["fold"]);
        }
        // mean and (population) std of every metric, and the pooled confusion matrix
        assert_eq!(cv["summary"], run["folds"]);
        assert_eq!(
            run["folds"]["std_convention"],
            "population (divisor k, as numpy.std)"
        );
        let acc: Vec<f64> = cv_folds
            .iter()
            .map(|f| f["accuracy"].as_f64().unwrap())
            .collect();
        let k = acc.len() as f64;
        let mean = acc.iter().sum::<f64>() / k;
        let std = (acc.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / k).sqrt();
        assert!((run["folds"]["accuracy"]["mean"].as_f64().unwrap() - mean).abs() < 1e-15);
        assert!((run["folds"]["accuracy"]["std"].as_f64().unwrap() - std).abs() < 1e-15);
    }
}

#[test]
fn holdout_is_the_same_in_cv_and_run() {
    same_in_cv_and_run(
        "protocol = \"holdout\"\ntest_portion = 0.3",
        &["--test-portion", "0.3", "--holdout"],
        1,
    );
}

#[test]
fn grouped_holdout_is_the_same_in_cv_and_run() {
    same_in_cv_and_run(
        "protocol = \"grouped-holdout\"\ntest_portion = 0.3",
        &["--test-portion", "0.3", "--holdout", "--grouped"],
        1,
    );
}

#[test]
fn kfold_is_the_same_in_cv_and_run() {
    same_in_cv_and_run(
        "protocol = \"kfold\"\ntest_portion = 0.25",
        &["--test-portion", "0.25"],
        4,
    );
}

#[test]
fn grouped_kfold_is_the_same_in_cv_and_run() {
    same_in_cv_and_run(
        "protocol = \"grouped-kfold\"\ntest_portion = 0.3",
        &["--folds", "3", "--grouped"],
        3,
    );
}

/// `cv --protocol NAME` takes every experiment-file name, so a new protocol needs no new flag.
#[test]
fn protocol_by_name_is_the_same_in_cv_and_run() {
    same_in_cv_and_run(
        "protocol = \"grouped-holdout\"\ntest_portion = 0.4",
        &["--protocol", "grouped-holdout", "--test-portion", "0.4"],
        1,
    );
}

#[test]
fn leave_one_chunk_out_is_the_same_in_cv_and_run() {
    same_in_cv_and_run("protocol = \"leave-one-chunk-out\"", &["--chunks"], 5);
}
