//! CLI tests of `topograsp train`, `evaluate`, `cv`, `compare` and `predict`.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;

/// 40 training rows, 2 features, labels +1/-1 (values to one decimal, so k-NN has ties).
const TRAIN: &[&str] = &[
    "+1 1:1.7 2:1.7\n+1 1:0.3 2:0.3\n+1 1:0.8 2:0.5\n+1 1:1.3 2:0.7\n",
    "+1 1:1.2 2:0.0\n+1 1:-0.4 2:-1.2\n-1 1:-1.7 2:1.2\n+1 1:1.4 2:-0.1\n",
    "+1 1:1.5 2:1.1\n-1 1:0.4 2:0.7\n-1 1:-0.7 2:0.4\n+1 1:1.5 2:0.7\n",
    "-1 1:-0.6 2:-0.1\n-1 1:-0.6 2:-0.3\n-1 1:-0.2 2:-1.2\n-1 1:-1.6 2:-0.8\n",
    "-1 1:-0.5 2:2.2\n+1 1:-0.2 2:1.3\n+1 1:0.8 2:0.5\n-1 1:0.1 2:-1.8\n",
    "-1 1:-0.5 2:0.9\n-1 1:-0.8 2:-1.0\n-1 1:0.9 2:-0.9\n-1 1:1.2 2:0.1\n",
    "-1 1:1.5 2:-0.6\n+1 1:0.1 2:1.5\n+1 1:0.5 2:0.6\n+1 1:2.3 2:1.1\n",
    "+1 1:1.0 2:1.5\n-1 1:0.8 2:0.0\n-1 1:1.1 2:-1.7\n-1 1:-0.1 2:0.5\n",
    "+1 1:2.5 2:-1.2\n+1 1:1.3 2:1.1\n+1 1:-0.1 2:0.6\n+1 1:1.8 2:0.5\n",
    "+1 1:-0.8 2:-0.5\n-1 1:-1.1 2:-0.6\n-1 1:1.6 2:0.2\n-1 1:1.0 2:-1.8\n",
];
/// 30 test rows of the same distribution.
const TEST: &[&str] = &[
    "+1 1:0.7 2:0.8\n-1 1:0.3 2:-0.4\n+1 1:1.4 2:1.3\n+1 1:1.5 2:0.5\n",
    "+1 1:0.9 2:0.7\n-1 1:-0.3 2:-0.9\n+1 1:0.6 2:1.3\n+1 1:2.5 2:-2.1\n",
    "+1 1:0.7 2:0.5\n+1 1:0.7 2:1.2\n-1 1:0.1 2:-0.3\n-1 1:-0.4 2:-0.6\n",
    "-1 1:1.0 2:-0.3\n-1 1:0.8 2:-1.7\n+1 1:0.7 2:0.9\n-1 1:-1.4 2:-0.9\n",
    "+1 1:1.2 2:2.3\n-1 1:0.9 2:-1.9\n-1 1:-0.0 2:-1.2\n-1 1:-0.1 2:-0.3\n",
    "+1 1:0.9 2:1.3\n-1 1:0.8 2:-0.8\n-1 1:2.0 2:-0.7\n+1 1:1.1 2:1.2\n",
    "+1 1:1.3 2:1.8\n-1 1:0.5 2:-1.5\n-1 1:0.1 2:-0.9\n-1 1:1.2 2:-1.4\n",
    "-1 1:-0.5 2:-0.4\n-1 1:-0.7 2:1.1\n",
];

/// scikit-learn 1.9.1's metrics (`confusion_matrix`, `precision_score`, `recall_score`,
/// `f1_score`, `accuracy_score`, `roc_auc_score`) on the labels and scores that
/// `topograsp predict --truth` gives for knn (k = 3, no scaling) on TRAIN / TEST, computed by
/// `bench/compare_sklearn.py --metrics-reference --predictions FILE`. (scikit-learn's own
/// KNeighborsClassifier(3) predicts the same labels on this set.)
const SK_CONFUSION: [[u64; 2]; 2] = [[15, 2], [1, 12]];
const SK_PRECISION: f64 = 0.8571428571428571;
const SK_RECALL: f64 = 0.9230769230769231;
const SK_F1: f64 = 0.8888888888888888;
const SK_ACCURACY: f64 = 0.9;
const SK_AUROC: f64 = 0.9524886877828054;

fn tg() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

struct Files {
    dir: tempfile::TempDir,
    train: PathBuf,
    test: PathBuf,
}

fn files() -> Files {
    let dir = tempfile::tempdir().unwrap();
    let train = dir.path().join("train.svm");
    let test = dir.path().join("test.svm");
    std::fs::write(&train, TRAIN.concat()).unwrap();
    std::fs::write(&test, TEST.concat()).unwrap();
    Files { dir, train, test }
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn json_of(out: &[u8]) -> Value {
    serde_json::from_slice(out).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(out)))
}

/// The number after `"key":` in a JSON text, parsed exactly.
fn raw_number(json: &str, key: &str) -> f64 {
    let pat = format!("\"{key}\":");
    let at = json
        .find(&pat)
        .unwrap_or_else(|| panic!("no {key} in {json}"))
        + pat.len();
    let rest = &json[at..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

fn train_model(f: &Files, learner: &str, extra: &[&str]) -> PathBuf {
    let model = f.dir.path().join(format!("{learner}.model"));
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        learner,
        "-o",
        p(&model),
    ])
    .args(extra)
    .assert()
    .success()
    .stdout("")
    .stderr(predicate::str::contains(format!(
        "trained {learner} on 40 rows x 2 features"
    )))
    // and how long reading the file took, beside the fit (issue 21's read-vs-fit figure)
    .stderr(predicate::str::contains(format!("read {} (", p(&f.train))))
    .stderr(predicate::str::contains(" MB/s)"));
    model
}

#[test]
fn train_and_evaluate_reproduce_sklearn_metrics() {
    let f = files();
    let model = train_model(&f, "knn", &["--scale", "none"]);
    let out = tg()
        .args([
            "evaluate",
            "--model",
            p(&model),
            "--features",
            p(&f.test),
            "--format",
            "json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v = json_of(&out);
    let cm: Vec<Vec<u64>> = serde_json::from_value(v["confusion_matrix"].clone()).unwrap();
    assert_eq!(
        cm,
        SK_CONFUSION.iter().map(|r| r.to_vec()).collect::<Vec<_>>()
    );
    // Numbers are read from the JSON text with Rust's exact parser (serde_json's default
    // float parser may be off by one unit in the last place).
    let text = String::from_utf8(out.clone()).unwrap();
    assert_eq!(raw_number(&text, "precision"), SK_PRECISION);
    assert_eq!(raw_number(&text, "recall"), SK_RECALL);
    assert_eq!(raw_number(&text, "f1"), SK_F1);
    assert_eq!(raw_number(&text, "accuracy"), SK_ACCURACY);
    assert!((raw_number(&text, "auroc") - SK_AUROC).abs() < 1e-15);
    assert_eq!(v["n_instances"], 30);
    assert_eq!(v["learner"], "knn");
    assert_eq!(v["params"]["k"], "3");
    assert!(v["predict_seconds"].as_f64().unwrap() >= 0.0);
    assert!(v["build_seconds"].as_f64().unwrap() >= 0.0);
    let roc = v["roc"].as_array().unwrap();
    assert_eq!(roc.first().unwrap(), &serde_json::json!([0.0, 0.0]));
    assert_eq!(roc.last().unwrap(), &serde_json::json!([1.0, 1.0]));
    // The text form shows the same confusion matrix in the thesis's layout.
    tg().args(["evaluate", "--model", p(&model), "--features", p(&f.test)])
        .assert()
        .success()
        .stdout(predicate::str::contains("accuracy   0.9000"))
        .stdout(predicate::str::contains("-1 15   2   [TN FP]"))
        .stdout(predicate::str::contains("+1  1  12   [FN TP]"));
}

#[test]
fn predict_prints_label_and_score_per_instance() {
    let f = files();
    let model = train_model(&f, "knn", &[]);
    let out = tg()
        .args(["predict", "--model", p(&model), "--features", p(&f.test)])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 30);
    for l in &lines {
        let (label, score) = l.split_once(' ').unwrap();
        let s: f64 = score.parse().unwrap();
        assert_eq!(label, if s > 0.0 { "+1" } else { "-1" }, "{l}");
    }
    let out = tg()
        .args([
            "predict",
            "--model",
            p(&model),
            "--features",
            p(&f.test),
            "--truth",
        ])
        .output()
        .unwrap();
    let first = String::from_utf8(out.stdout).unwrap();
    assert!(first.starts_with(&TEST[0][..2]), "{first}");
}

#[test]
fn scaling_is_fitted_on_training_data_and_range_files_work() {
    let f = files();
    let range = f.dir.path().join("train.range");
    train_model(
        &f,
        "tree",
        &["--scale", "minmax-sym", "--save-range", p(&range)],
    );
    let text = std::fs::read_to_string(&range).unwrap();
    // Feature ranges of TRAIN.
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for row in TRAIN.concat().lines() {
        for (k, kv) in row.split_whitespace().skip(1).enumerate() {
            let v: f64 = kv.split_once(':').unwrap().1.parse().unwrap();
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    assert_eq!(
        text,
        format!("x\n-1 1\n1 {} {}\n2 {} {}\n", lo[0], hi[0], lo[1], hi[1])
    );
    // The same range file gives the same model when used instead of fitting.
    let a = f.dir.path().join("a.model");
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--range",
        p(&range),
        "-o",
        p(&a),
    ])
    .assert()
    .success()
    .stderr(predicate::str::contains("scaling minmax [-1, 1]"));
    let b = train_model(&f, "knn", &["--scale", "minmax-sym"]);
    let eval = |m: &Path| {
        tg().args(["predict", "--model", p(m), "--features", p(&f.test)])
            .output()
            .unwrap()
            .stdout
    };
    assert_eq!(eval(&a), eval(&b));
    // A range file with more features than the data is refused.
    let wide = f.dir.path().join("wide.range");
    std::fs::write(&wide, "x\n0 1\n1 0 1\n3 0 1\n").unwrap();
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--range",
        p(&wide),
        "-o",
        p(&a),
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains("does not fit the feature file"))
    .stderr(predicate::str::contains("fitted on 3 features but got 2"));
    // --scale and --range exclude each other.
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--range",
        p(&wide),
        "--scale",
        "none",
        "-o",
        p(&a),
    ])
    .assert()
    .code(2);
}

#[test]
fn shared_range_file_is_refused_for_other_features() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(
        shared.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        shared.display()
    );
    let f = files();
    let range = shared.join("haf/range21062012_allfeatures");
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--range",
        p(&range),
        "-o",
        p(&f.dir.path().join("m")),
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains("fitted on 323 features but got 2"));
}

fn cv_json(f: &Files, args: &[&str]) -> Value {
    let out = tg()
        .args([
            "cv",
            "--features",
            p(&f.train),
            "--learner",
            "tree",
            "--format",
            "json",
        ])
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    json_of(&out)
}

fn tested_rows(v: &Value) -> u64 {
    v["folds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["n_test"].as_u64().unwrap())
        .sum()
}

#[test]
fn every_protocol_runs_from_the_cli() {
    let f = files();
    let v = cv_json(&f, &["--folds", "4", "--seed", "3"]);
    assert_eq!(v["protocol"], "kfold k=4");
    assert_eq!(v["folds"].as_array().unwrap().len(), 4);
    assert_eq!(tested_rows(&v), 40);
    assert_eq!(v["summary"]["folds"], 4);
    let acc: Vec<f64> = v["folds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["accuracy"].as_f64().unwrap())
        .collect();
    let mean = acc.iter().sum::<f64>() / 4.0;
    let std = (acc.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / 4.0).sqrt();
    assert!((v["summary"]["accuracy"]["mean"].as_f64().unwrap() - mean).abs() < 1e-15);
    assert!((v["summary"]["accuracy"]["std"].as_f64().unwrap() - std).abs() < 1e-15);
    // Same seed, same folds and results (timings aside).
    let untimed = |v: &Value| -> Vec<Value> {
        v["folds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                let mut f = f.clone();
                let o = f.as_object_mut().unwrap();
                o.remove("build_seconds");
                o.remove("predict_seconds");
                f
            })
            .collect()
    };
    let again = cv_json(&f, &["--folds", "4", "--seed", "3"]);
    assert_eq!(untimed(&again), untimed(&v));
    // Test portion 0.3: floor(1 / 0.3) = 3 folds, as the thesis.
    let v = cv_json(&f, &["--test-portion", "0.3"]);
    assert_eq!(v["protocol"], "kfold k=3");
    assert_eq!(tested_rows(&v), 40);
    // Hold-out with the thesis's portion 0.5.
    let v = cv_json(&f, &["--test-portion", "0.5", "--holdout"]);
    assert_eq!(v["folds"].as_array().unwrap().len(), 1);
    assert_eq!(tested_rows(&v), 20);
    // Grouped (every row its own group without a sidecar).
    let v = cv_json(&f, &["--folds", "5", "--grouped"]);
    assert_eq!(v["protocol"], "grouped-kfold k=5");
    assert_eq!(tested_rows(&v), 40);
    // Leave-one-chunk-out from a file of chunk ids 1..5.
    let chunks = f.dir.path().join("chunks.txt");
    let ids: String = (0..40).map(|i| format!("{}\n", i % 5 + 1)).collect();
    std::fs::write(&chunks, ids).unwrap();
    let v = cv_json(&f, &["--chunks", p(&chunks)]);
    assert_eq!(v["protocol"], "leave-one-chunk-out");
    assert_eq!(v["folds"].as_array().unwrap().len(), 5);
    assert_eq!(tested_rows(&v), 40);
    // Without a file, the chunks are the sidecar's (as `features extract` writes those of a
    // grid dataset made by `grids --dataset`): chunk (i % 5) + 1, two rows per group.
    let sidecar = serde_json::json!({
        "format": "topograsp-feature-meta",
        "version": 2,
        "n_rows": 40,
        "feature_names": ["a", "b"],
        "labels": TRAIN.concat().lines().map(|l| if l.starts_with('+') { 1 } else { -1 }).collect::<Vec<i8>>(),
        "groups": (0..40).map(|i| i % 5 + 1).collect::<Vec<u64>>(),
        "chunks": (0..40).map(|i| i % 5 + 1).collect::<Vec<u8>>(),
        "sources": vec![""; 40],
    });
    let grouped = f.dir.path().join("grouped.svm");
    std::fs::copy(&f.train, &grouped).unwrap();
    std::fs::write(
        f.dir.path().join("grouped.svm.meta.json"),
        sidecar.to_string(),
    )
    .unwrap();
    let out = tg()
        .args([
            "cv",
            "--features",
            p(&grouped),
            "--learner",
            "tree",
            "--format",
            "json",
            "--chunks",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let by_groups = json_of(&out);
    assert_eq!(untimed(&by_groups), untimed(&v));
    // Grouped folds on those 5 groups: 5 folds of 8 rows each.
    let out = tg()
        .args([
            "cv",
            "--features",
            p(&grouped),
            "--learner",
            "tree",
            "--format",
            "json",
            "--folds",
            "5",
            "--grouped",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let g = json_of(&out);
    assert!(g["folds"]
        .as_array()
        .unwrap()
        .iter()
        .all(|f| f["n_test"] == 8));
    // Without a sidecar there are no chunks: the error says where to get them.
    tg().args([
        "cv",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--chunks",
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains(
        "--chunks without a file uses the chunk ids of the feature file's sidecar, but it records none",
    ));
    // Text output reports mean and population std.
    tg().args([
        "cv",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--folds",
        "2",
    ])
    .assert()
    .success()
    .stdout(predicate::str::contains(
        "mean ± std (population) over 2 folds",
    ));
}

#[test]
fn cv_errors_are_clear() {
    let f = files();
    tg().args([
        "cv",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--test-portion",
        "0.7",
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains("floor(1/p) = 1 fold"));
    tg().args(["cv", "--features", p(&f.train), "--learner", "knn"])
        .assert()
        .code(2);
    let chunks = f.dir.path().join("chunks.txt");
    std::fs::write(&chunks, "1\n2\nx\n").unwrap();
    tg().args([
        "cv",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--chunks",
        p(&chunks),
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains(
        "chunks.txt:3: \"x\" is not a chunk id",
    ));
    std::fs::write(&chunks, "1\n2\n").unwrap();
    tg().args([
        "cv",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--chunks",
        p(&chunks),
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains(
        "holds 2 chunk ids but the feature file has 40 rows",
    ));
}

#[test]
fn compare_reports_mcnemar_and_5x2cv() {
    let f = files();
    let a = train_model(&f, "knn", &[]);
    let b = train_model(&f, "tree", &[]);
    let out = tg()
        .args([
            "compare",
            "--model",
            p(&a),
            "--model",
            p(&b),
            "--features",
            p(&f.test),
            "--format",
            "json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v = json_of(&out);
    let (nb, nc) = (
        v["a_right_b_wrong"].as_u64().unwrap(),
        v["a_wrong_b_right"].as_u64().unwrap(),
    );
    let acc_diff = v["accuracy_a"].as_f64().unwrap() - v["accuracy_b"].as_f64().unwrap();
    assert!((acc_diff - (nb as f64 - nc as f64) / 30.0).abs() < 1e-12);
    let pv = v["p_value"].as_f64().unwrap();
    assert!(pv > 0.0 && pv <= 1.0);
    // A model against itself: no discordant instances, p = 1.
    tg().args([
        "compare",
        "--model",
        p(&a),
        "--model",
        p(&a),
        "--features",
        p(&f.test),
    ])
    .assert()
    .success()
    .stdout(predicate::str::contains("A right, B wrong: 0"))
    .stdout(predicate::str::contains("p-value (two-sided): 1.000000"));
    let out = tg()
        .args([
            "compare",
            "--learner",
            "knn",
            "--learner",
            "tree:max_depth=2",
            "--features",
            p(&f.train),
            "--format",
            "json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v = json_of(&out);
    assert_eq!(v["df"], 5.0);
    assert_eq!(v["error_rate_differences"].as_array().unwrap().len(), 5);
    let pv = v["p_value"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&pv));
    tg().args(["compare", "--model", p(&a), "--features", p(&f.test)])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--model must be given exactly twice",
        ));
}

#[test]
fn bad_input_gives_clear_errors() {
    let f = files();
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knm",
        "-o",
        "x.model",
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains("did you mean knn?"));
    tg().args([
        "train",
        "--features",
        p(&f.train),
        "--learner",
        "knn",
        "--param",
        "k",
        "-o",
        "x.model",
    ])
    .assert()
    .code(2)
    .stderr(predicate::str::contains("not of the form name=value"));
    let model = train_model(&f, "knn", &[]);
    let wide = f.dir.path().join("wide.svm");
    std::fs::write(&wide, "+1 1:1 2:2 3:3\n-1 1:0 2:1 3:0\n").unwrap();
    tg().args(["evaluate", "--model", p(&model), "--features", p(&wide)])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "wide.svm has 3 features but the model was trained on 2",
        ));
    let junk = f.dir.path().join("junk.model");
    std::fs::write(&junk, b"not a model").unwrap();
    tg().args(["evaluate", "--model", p(&junk), "--features", p(&f.test)])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("junk.model"));
}

/// Issue 1 of the feature-file gaps: features of an unlabelled grid carry label 0; `predict`
/// takes them, the commands that need labels name the file and line and point to `predict`.
#[test]
fn unlabelled_rows_are_predicted_and_refused_by_the_labelled_commands() {
    let f = files();
    let model = train_model(&f, "knn", &[]);
    let rows = "0 1:0.7 2:0.8\n0 1:-1.4 2:-0.9\n0 1:2.5 2:-2.1\n";
    let u = f.dir.path().join("u.svm");
    std::fs::write(&u, rows).unwrap();
    // The same rows labelled: predict ignores labels, so the answers are the same.
    let l = f.dir.path().join("l.svm");
    std::fs::write(&l, rows.replace("0 1:", "+1 1:")).unwrap();
    let predict = |file: &Path, extra: &[&str]| {
        let out = tg()
            .args(["predict", "--model", p(&model), "--features", p(file)])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let unlabelled = predict(&u, &[]);
    assert_eq!(unlabelled, predict(&l, &[]));
    assert_eq!(unlabelled.lines().count(), 3);
    // The 3 nearest TRAIN rows (min-max scaled) of (0.7, 0.8): 3 x +1; of (-1.4, -0.9):
    // 3 x -1; of (2.5, -2.1): (2.5, -1.2) +1 but (1.0, -1.8) and (1.1, -1.7) -1.
    let labels: Vec<&str> = unlabelled
        .lines()
        .map(|l| l.split(' ').next().unwrap())
        .collect();
    assert_eq!(labels, ["+1", "-1", "-1"]);
    let truth = predict(&u, &["--truth"]);
    for (t, plain) in truth.lines().zip(unlabelled.lines()) {
        assert_eq!(t, format!("0 {plain}"));
    }
    // A csv with a header of names only (what `features extract --grid` writes) is unlabelled.
    let c = f.dir.path().join("u.csv");
    std::fs::write(&c, "f1,f2\n0.7,0.8\n-1.4,-0.9\n2.5,-2.1\n").unwrap();
    assert_eq!(predict(&c, &[]), unlabelled);
    let why = format!(
        "{}:1: label 0: every row is unlabelled (3 rows); the file holds unlabelled rows (e.g. \
         the features of a grid from `features extract --grid`), which only `topograsp predict` \
         takes; train, evaluate, cv and compare need labels +1 (grasp succeeds) or -1 (fails)",
        u.display()
    );
    let refused = |args: &[&str], want: &str| {
        tg().args(args)
            .assert()
            .code(2)
            .stdout("")
            .stderr(predicate::str::contains(want));
    };
    let x = f.dir.path().join("x.model");
    refused(
        &[
            "train",
            "--learner",
            "knn",
            "--features",
            p(&u),
            "-o",
            p(&x),
        ],
        &why,
    );
    assert!(!x.exists());
    refused(
        &["evaluate", "--model", p(&model), "--features", p(&u)],
        &why,
    );
    refused(
        &[
            "cv",
            "--learner",
            "knn",
            "--folds",
            "2",
            "--features",
            p(&u),
        ],
        &why,
    );
    refused(
        &[
            "compare",
            "--learner",
            "knn",
            "--learner",
            "tree",
            "--features",
            p(&u),
        ],
        &why,
    );
    refused(
        &[
            "compare",
            "--model",
            p(&model),
            "--model",
            p(&model),
            "--features",
            p(&u),
        ],
        &why,
    );
    refused(
        &["evaluate", "--model", p(&model), "--features", p(&c)],
        &format!(
            "{}:2: the csv header has no `label` column, so every row is unlabelled (3 rows); \
             the file holds unlabelled rows",
            c.display()
        ),
    );
    // One unlabelled row among labelled ones is named by its line.
    let mixed = f.dir.path().join("mixed.svm");
    std::fs::write(&mixed, format!("{}0 1:1 2:1\n", TEST[0])).unwrap();
    refused(
        &["evaluate", "--model", p(&model), "--features", p(&mixed)],
        &format!(
            "{}:5: label 0: row 5 is unlabelled (1 of 5 rows are)",
            mixed.display()
        ),
    );
    // Labels other than +1, -1 and 0 are refused everywhere, predict included.
    let two = f.dir.path().join("two.svm");
    std::fs::write(&two, "2 1:1 2:1\n").unwrap();
    refused(
        &["predict", "--model", p(&model), "--features", p(&two)],
        &format!(
            "{}:1: label \"2\" is not +1, -1 or 0 (expected +1 = grasp succeeds, -1 = fails, \
             0 = unlabelled)",
            two.display()
        ),
    );
}

/// An svmlight file without sidecar has no width: rows whose last attributes are 0 read
/// narrower than the model, and are padded with zeros as libsvm reads them. A csv says its
/// width, so there a narrower file is an error.
#[test]
fn svmlight_rows_without_trailing_attributes_are_padded_with_zeros() {
    let f = files();
    let model = train_model(&f, "knn", &[]);
    let narrow = f.dir.path().join("narrow.svm");
    std::fs::write(&narrow, "+1 1:0.7\n-1 1:-1.4\n").unwrap();
    let wide = f.dir.path().join("wide.svm");
    std::fs::write(&wide, "+1 1:0.7 2:0\n-1 1:-1.4 2:0\n").unwrap();
    let run = |file: &Path| {
        tg().args([
            "predict",
            "--model",
            p(&model),
            "--truth",
            "--features",
            p(file),
        ])
        .assert()
        .success()
        .stderr("")
        .get_output()
        .stdout
        .clone()
    };
    // `2:0` is how a writer would spell the omitted zero: the same rows.
    assert_eq!(run(&narrow), run(&wide));
    assert_eq!(String::from_utf8(run(&narrow)).unwrap().lines().count(), 2);
    let csv = f.dir.path().join("narrow.csv");
    std::fs::write(&csv, "label,f1\n1,0.7\n").unwrap();
    tg().args(["predict", "--model", p(&model), "--features", p(&csv)])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{} has 1 features but the model was trained on 2",
            csv.display()
        )));
}
