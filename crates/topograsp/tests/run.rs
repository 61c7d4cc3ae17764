//! CLI tests of `topograsp init`, `run` and `demo`: staged, cached, resumable experiments.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::Stdio;

use assert_cmd::Command;
use serde_json::Value;
use topograsp_pipeline::results::without_timing;

fn bin() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

/// A small synth experiment: 2 feature sets x 3 learners, a separate test set.
fn synth_experiment(dir: &Path, knn_k: usize) -> PathBuf {
    let text = format!(
        r#"output = "out"
seed = 5
[data]
synth = {{ preset = "small", seed = 3, scenes = 40, test_scenes = 16 }}
[augment]
flips = true
[features]
sets = ["cf", "dicf,bcf"]
[[learner]]
name = "knn"
params = {{ k = {knn_k} }}
[[learner]]
name = "tree"
[[learner]]
name = "sgd"
"#
    );
    let p = dir.join("exp.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(exp: &Path, from: &str) -> std::process::Output {
    let out = bin()
        .args(["run", exp.to_str().unwrap(), "--from", from])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "run --from {from} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn results(out_dir: &Path) -> Value {
    let text = std::fs::read_to_string(out_dir.join("results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Everything that must not change between runs: no timings, no cache log, no paths.
fn comparable(v: &Value) -> Value {
    let mut v = without_timing(v.clone());
    v.as_object_mut().unwrap().remove("experiment");
    v
}

/// `(stage, status) -> count` from the `cache` section.
fn count(v: &Value, stage: &str, status: &str) -> usize {
    v["cache"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["stage"] == stage && e["status"] == status)
        .count()
}

fn rm(p: PathBuf) {
    if p.exists() {
        std::fs::remove_dir_all(&p).unwrap();
    }
}

#[test]
fn init_writes_the_commented_example_and_it_parses() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("e.toml");
    bin()
        .args(["init", "-o", p.to_str().unwrap()])
        .assert()
        .success();
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(text, topograsp_pipeline::config::EXAMPLE);
    let e = topograsp_pipeline::Experiment::read(&p).unwrap();
    assert_eq!(e.feature_sets.len(), 6);
    assert_eq!(e.learners.len(), 6);
    // no silent overwrite
    let out = bin()
        .args(["init", "-o", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    // stdout without -o
    let out = bin().arg("init").output().unwrap();
    assert_eq!(String::from_utf8(out.stdout).unwrap(), text);
}

#[test]
fn a_misspelt_key_is_an_error_with_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let p = synth_experiment(dir.path(), 3);
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("[augment]\nflips", "[augment]\nflip");
    std::fs::write(&p, text).unwrap();
    let out = bin().args(["run", p.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 6: unknown key `augment.flip`; did you mean `flips`?"),
        "{err}"
    );
    assert!(
        !dir.path().join("out").exists(),
        "nothing runs on a bad file"
    );
}

#[test]
fn every_entry_point_gives_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let exp = synth_experiment(dir.path(), 3);
    let out_dir = dir.path().join("out");
    let cache = out_dir.join("cache");

    let first = run(&exp, "pcd");
    let base = results(&out_dir);
    let runs = base["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 6);
    assert_eq!(runs[0]["id"], "CF/knn");
    assert_eq!(runs[0]["n_features"], 7);
    assert_eq!(runs[3]["id"], "DICF-BCF/knn");
    assert_eq!(runs[3]["n_features"], 13);
    // 40 training scenes and 16 test scenes, four grids each
    assert_eq!(base["train"]["instances"], 160);
    assert_eq!(base["test"]["instances"], 64);
    assert_eq!(runs[0]["n_test"], 64);
    for r in runs {
        let c = &r["scores"]["confusion_matrix"];
        let total: u64 = (0..2)
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| c[i][j].as_u64().unwrap())
            .sum();
        assert_eq!(total, 64);
        let acc = r["scores"]["accuracy"].as_f64().unwrap();
        let expected = (c[0][0].as_u64().unwrap() + c[1][1].as_u64().unwrap()) as f64 / 64.0;
        assert_eq!(acc, expected);
    }
    assert_eq!(count(&base, "clouds", "computed"), 1);
    assert_eq!(count(&base, "grids", "computed"), 2);
    assert_eq!(count(&base, "features", "computed"), 4);
    assert_eq!(count(&base, "models", "computed"), 6);
    assert_eq!(count(&base, "results", "computed"), 6);
    let stdout = String::from_utf8(first.stdout).unwrap();
    assert!(stdout.starts_with("FD"), "{stdout}");
    assert!(stdout.contains("DICF-BCF"));
    assert!(stdout.contains("report.html"));
    let csv = std::fs::read_to_string(out_dir.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    let html = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert_eq!(html.matches("class=\"roc\"").count(), 3);

    // A second run from point clouds reuses everything.
    run(&exp, "pcd");
    let again = results(&out_dir);
    assert_eq!(comparable(&again), comparable(&base));
    assert_eq!(count(&again, "models", "reused"), 6);
    assert_eq!(count(&again, "results", "reused"), 6);

    // --from model: test the saved models on the saved test set.
    rm(cache.join("results"));
    run(&exp, "model");
    let v = results(&out_dir);
    assert_eq!(comparable(&v), comparable(&base));
    assert_eq!(count(&v, "models", "loaded"), 6);
    assert_eq!(count(&v, "results", "computed"), 6);

    // --from features: models trained again from the saved matrices.
    rm(cache.join("results"));
    rm(cache.join("models"));
    run(&exp, "features");
    let v = results(&out_dir);
    assert_eq!(comparable(&v), comparable(&base));
    assert_eq!(count(&v, "features", "loaded"), 4);
    assert_eq!(count(&v, "models", "computed"), 6);

    // --from grids: the point clouds are gone and are not needed.
    rm(cache.join("results"));
    rm(cache.join("models"));
    rm(cache.join("features"));
    rm(cache.join("clouds"));
    run(&exp, "grids");
    let v = results(&out_dir);
    assert_eq!(comparable(&v), comparable(&base));
    assert_eq!(count(&v, "grids", "loaded"), 2);
    assert_eq!(count(&v, "features", "computed"), 4);

    // --from model with nothing saved is a clear error.
    let other = tempfile::tempdir().unwrap();
    let exp2 = synth_experiment(other.path(), 3);
    let out = bin()
        .args(["run", exp2.to_str().unwrap(), "--from", "model"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("run with --from pcd first"));
}

#[test]
fn a_killed_run_resumes_and_gives_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let exp_a = synth_experiment(&a, 3);
    let exp_b = synth_experiment(&b, 3);
    run(&exp_a, "pcd");
    let uninterrupted = results(&a.join("out"));

    // Pause in the middle of the third model's artifact (files written, no manifest yet).
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("topograsp"))
        .args(["run", exp_b.to_str().unwrap()])
        .env("TOPOGRASP_PIPELINE_PAUSE", "models:3")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let mut paused = false;
    for line in BufReader::new(stderr).lines() {
        let line = line.unwrap();
        if line.starts_with("topograsp-pause models 3") {
            paused = true;
            break;
        }
    }
    assert!(paused, "the run never reached the pause point");
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let models = b.join("out/cache/models");
    let names: Vec<String> = std::fs::read_dir(&models)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.iter().filter(|n| !n.starts_with(".tmp-")).count(), 2);
    assert_eq!(names.iter().filter(|n| n.starts_with(".tmp-")).count(), 1);
    assert!(!b.join("out/results.json").exists());

    run(&exp_b, "pcd");
    let resumed = results(&b.join("out"));
    assert_eq!(comparable(&resumed), comparable(&uninterrupted));
    assert_eq!(count(&resumed, "grids", "reused"), 2);
    assert_eq!(count(&resumed, "features", "reused"), 4);
    assert_eq!(count(&resumed, "models", "reused"), 2);
    assert_eq!(count(&resumed, "models", "computed"), 4);
    let left: Vec<_> = std::fs::read_dir(&models)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".tmp-"))
        .collect();
    assert!(left.is_empty(), "temporary folders left: {left:?}");
}

#[test]
fn a_corrupted_artifact_is_detected_and_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    let exp = synth_experiment(dir.path(), 3);
    let out_dir = dir.path().join("out");
    run(&exp, "pcd");
    let base = results(&out_dir);
    // damage one feature matrix: same size, one byte changed
    let feats = out_dir.join("cache/features");
    let victim = std::fs::read_dir(&feats)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_dir())
        .unwrap();
    let x = victim.join("x.npy");
    let mut bytes = std::fs::read(&x).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x55;
    std::fs::write(&x, bytes).unwrap();

    let out = run(&exp, "pcd");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("is damaged"), "{err}");
    assert!(err.contains("checksum mismatch"), "{err}");
    let v = results(&out_dir);
    assert_eq!(comparable(&v), comparable(&base));
    assert_eq!(count(&v, "features", "recomputed"), 1);
    assert_eq!(count(&v, "features", "reused"), 3);
    // the recomputed matrix has the same key and contents, so models are reused
    assert_eq!(count(&v, "models", "reused"), 6);
}

#[test]
fn changing_one_learner_parameter_recomputes_only_that_learner() {
    let dir = tempfile::tempdir().unwrap();
    let exp = synth_experiment(dir.path(), 3);
    let out_dir = dir.path().join("out");
    run(&exp, "pcd");
    let before = results(&out_dir);
    let exp = synth_experiment(dir.path(), 5);
    run(&exp, "pcd");
    let after = results(&out_dir);
    assert_eq!(count(&after, "grids", "reused"), 2);
    assert_eq!(count(&after, "features", "reused"), 4);
    assert_eq!(count(&after, "models", "reused"), 4);
    assert_eq!(count(&after, "models", "computed"), 2);
    assert_eq!(count(&after, "results", "computed"), 2);
    let computed: Vec<&str> = after["cache"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["stage"] == "models" && e["status"] == "computed")
        .map(|e| e["item"].as_str().unwrap())
        .collect();
    assert_eq!(computed, ["CF/knn fold 1", "DICF-BCF/knn fold 1"]);
    // the other learners' results are unchanged
    for i in [1, 2, 4, 5] {
        assert_eq!(
            without_timing(after["runs"][i].clone()),
            without_timing(before["runs"][i].clone())
        );
    }
    let k: Vec<&Value> = after["runs"][0]["params"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p[0] == "k")
        .collect();
    assert_eq!(k[0][1], "5");
}

/// Clouds in folders seen from a tilted camera: a 4 cm wide, 8 cm tall box at the centre
/// (graspable) or a 20 cm wide slab (not); a tree separates them perfectly.
#[test]
fn end_to_end_from_point_cloud_folders_with_grouped_kfold() {
    use topograsp_cloud::frames::CameraPose;
    use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
    use topograsp_cloud::Cloud;
    let dir = tempfile::tempdir().unwrap();
    let pose = CameraPose {
        translation_m: [0.1, -0.05, 0.6],
        roll_rad: 0.3,
        pitch_rad: -0.2,
        yaw_rad: 0.4,
    };
    let camera_from_table = pose.table_from_camera().inverse();
    for (label, half_w_m, height_m) in [("positive", 0.02f32, 0.08f32), ("negative", 0.10, 0.03)] {
        let folder = dir.path().join(label);
        std::fs::create_dir_all(&folder).unwrap();
        for k in 0..12 {
            let jitter = 0.002 * k as f32;
            let mut pts = Vec::new();
            for i in -35..35 {
                for j in -35..35 {
                    let (x, y) = (i as f32 * 0.002, j as f32 * 0.002);
                    let z = if x.abs() < half_w_m + jitter * 0.1 && y.abs() < 0.03 {
                        height_m + jitter
                    } else {
                        0.0
                    };
                    pts.push(camera_from_table.apply_f32([x, y, z]));
                }
            }
            let p = folder.join(format!("c{k:02}.pcd"));
            write_pcd(&p, &Cloud::from_points(pts), PcdEncoding::Binary).unwrap();
        }
    }
    let text = format!(
        r#"output = "out"
[data]
positive = "positive"
negative = "negative"
camera = {{ translation_m = [0.1, -0.05, 0.6], roll_deg = {}, pitch_deg = {}, yaw_deg = {} }}
[test]
protocol = "grouped-kfold"
test_portion = 0.5
[augment]
flips = true
[features]
sets = ["cf"]
[[learner]]
name = "tree"
"#,
        0.3f64.to_degrees(),
        (-0.2f64).to_degrees(),
        0.4f64.to_degrees()
    );
    let exp = dir.path().join("exp.toml");
    std::fs::write(&exp, text).unwrap();
    // one unreadable cloud: reported, skipped, exit status 1, the rest still runs
    std::fs::write(
        dir.path().join("negative/broken.pcd"),
        "FIELDS x y z\nDATA ascii\n",
    )
    .unwrap();
    let out = bin().args(["run", exp.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("skipped") && err.contains("broken.pcd"),
        "{err}"
    );
    let v = results(&dir.path().join("out"));
    assert_eq!(v["train"]["skipped"], 1);
    assert_eq!(v["train"]["instances"], 96);
    assert_eq!(v["train"]["groups"], 24);
    assert!(v["test"].is_null());
    let r = &v["runs"][0];
    assert_eq!(r["protocol"], "grouped-kfold k=2");
    assert_eq!(
        r["n_test"], 96,
        "pooled out-of-fold predictions cover every row"
    );
    assert_eq!(r["folds"]["folds"], 2);
    assert_eq!(r["scores"]["accuracy"], 1.0);
    assert_eq!(
        r["scores"]["confusion_matrix"],
        serde_json::json!([[48, 0], [0, 48]])
    );
}

#[test]
fn demo_quick_runs_the_thesis_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("demo");
    let out = bin()
        .args(["demo", "--quick", "-o", out_dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = results(&out_dir);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 36);
    let sets: Vec<&str> = runs
        .iter()
        .step_by(6)
        .map(|r| r["feature_set"].as_str().unwrap())
        .collect();
    assert_eq!(sets, ["HAF", "HAF-SHAF", "CF", "DICF", "BCF", "All"]);
    let attrs: Vec<u64> = runs
        .iter()
        .step_by(6)
        .map(|r| r["n_features"].as_u64().unwrap())
        .collect();
    assert_eq!(attrs, [302, 323, 7, 6, 7, 343]);
    assert_eq!(v["train"]["instances"], 1200);
    assert_eq!(v["test"]["instances"], 400);
    assert_eq!(v["mcnemar"]["rows"].as_array().unwrap().len(), 35);
    let html = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert_eq!(html.matches("class=\"roc\"").count(), 6);
    assert_eq!(html.matches("class=\"bar\"").count(), 72);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().filter(|l| l.contains("svm-rbf")).count(), 6);
    assert!(out_dir.join("experiment.toml").exists());
}
