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

/// The run `planner_pick` names, and the bytes of its (only) cached model file.
fn pick_and_model<'a>(v: &'a Value, out_dir: &Path) -> (&'a Value, Vec<u8>) {
    let id = v["planner_pick"]["run"].as_str().expect("a planner pick");
    let run = v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == id)
        .expect("the pick is one of the runs");
    let keys = run["model_keys"].as_array().unwrap();
    assert_eq!(keys.len(), 1, "one model per run for a separate test set");
    let model = out_dir
        .join("cache/models")
        .join(keys[0].as_str().unwrap())
        .join("model.bin");
    (run, std::fs::read(model).unwrap())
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
    // the planner pick's model is the cached model of that run, byte for byte
    let planner_model = out_dir.join("planner-model.tgm");
    let (pick, cached) = pick_and_model(&base, &out_dir);
    let first_pick = pick["id"].clone();
    let first_model = std::fs::read(&planner_model).unwrap();
    assert_eq!(first_model, cached);
    for r in runs {
        let f = r["feature_per_instance_seconds"].as_f64().unwrap();
        assert!(f > 0.0 && f.is_finite(), "{}: {f}", r["id"]);
    }

    // A second run from point clouds reuses everything.
    run(&exp, "pcd");
    let again = results(&out_dir);
    assert_eq!(comparable(&again), comparable(&base));
    assert_eq!(count(&again, "models", "reused"), 6);
    assert_eq!(count(&again, "results", "reused"), 6);

    // --from model: test the saved models on the saved test set.
    rm(cache.join("results"));
    std::fs::remove_file(&planner_model).unwrap();
    run(&exp, "model");
    let v = results(&out_dir);
    assert_eq!(comparable(&v), comparable(&base));
    assert_eq!(count(&v, "models", "loaded"), 6);
    assert_eq!(count(&v, "results", "computed"), 6);
    // it writes the pick's model too (the pick depends on measured costs, so it may differ)
    let (pick, cached) = pick_and_model(&v, &out_dir);
    let model = std::fs::read(&planner_model).unwrap();
    assert_eq!(model, cached);
    if pick["id"] == first_pick {
        assert_eq!(model, first_model);
    }
    // feature costs are those stored with the saved matrices
    for (a, b) in v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(base["runs"].as_array().unwrap())
    {
        assert_eq!(
            a["feature_per_instance_seconds"],
            b["feature_per_instance_seconds"]
        );
    }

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
    // a planner model left by an earlier run with a single model
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    std::fs::write(dir.path().join("out/planner-model.tgm"), "stale").unwrap();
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
    // one model per fold: the pick is named, no model file is saved, the stale one is gone
    assert_eq!(v["planner_pick"]["run"], "CF/tree");
    assert!(v["planner_pick"]["model_file"].is_null());
    assert!(!dir.path().join("out/planner-model.tgm").exists());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("planner pick: CF/tree (AUROC 1.000, F1 1.000, ")
            && stdout.contains("no model file saved: grouped-kfold k=2 trains one model per fold"),
        "{stdout}"
    );
    assert!(!stdout.contains("model: "), "{stdout}");
}

/// Leave-one-chunk-out on 20 synth scenes (chunks 1-5 of 4 scenes each, 4 grids a scene):
/// each fold tests exactly one chunk of the generated manifest, every grid once.
#[test]
fn leave_one_chunk_out_tests_each_synth_chunk_once() {
    let dir = tempfile::tempdir().unwrap();
    let exp = dir.path().join("exp.toml");
    std::fs::write(
        &exp,
        r#"output = "out"
seed = 5
[data]
synth = { preset = "small", seed = 3, scenes = 20, test_scenes = 1 }
[test]
protocol = "leave-one-chunk-out"
[augment]
flips = true
[features]
sets = ["cf"]
[[learner]]
name = "tree"
[[learner]]
name = "knn"
"#,
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let first = run(&exp, "pcd");
    let v = results(&out_dir);

    // the generated scenes' chunks: (grids, positive grids) per chunk 1..=5
    let clouds: Vec<PathBuf> = std::fs::read_dir(out_dir.join("cache/clouds"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .collect();
    assert_eq!(clouds.len(), 1);
    let manifest = topograsp_synth::Manifest::read(&clouds[0].join("train")).unwrap();
    assert_eq!(manifest.scenes.len(), 20);
    let mut per_chunk = [(0u64, 0u64); 5];
    for s in &manifest.scenes {
        let c = &mut per_chunk[s.chunk as usize - 1];
        c.0 += 4;
        c.1 += 4 * u64::from(s.label > 0);
    }

    assert_eq!(v["train"]["instances"], 80);
    assert!(v["test"].is_null());
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["protocol"], "leave-one-chunk-out");
        // pooled out-of-fold predictions: every grid tested once
        assert_eq!(r["n_test"], 80);
        let c = &r["scores"]["confusion_matrix"];
        let cell = |i: usize, j: usize| c[i][j].as_u64().unwrap();
        assert_eq!(cell(0, 0) + cell(0, 1) + cell(1, 0) + cell(1, 1), 80);
        assert_eq!(
            cell(1, 0) + cell(1, 1),
            per_chunk.iter().map(|c| c.1).sum::<u64>()
        );
        // fold f tests chunk f + 1: its grids and its positives
        assert_eq!(r["folds"]["folds"], 5);
        let per_fold = r["per_fold"].as_array().unwrap();
        assert_eq!(per_fold.len(), 5);
        for (f, s) in per_fold.iter().enumerate() {
            let m = &s["confusion_matrix"];
            let cell = |i: usize, j: usize| m[i][j].as_u64().unwrap();
            let total = cell(0, 0) + cell(0, 1) + cell(1, 0) + cell(1, 1);
            assert_eq!(
                (total, cell(1, 0) + cell(1, 1)),
                per_chunk[f],
                "{} fold {}",
                r["id"],
                f + 1
            );
        }
        assert_eq!(r["model_keys"].as_array().unwrap().len(), 5);
    }
    assert_eq!(count(&v, "models", "computed"), 10);
    assert!(v["mcnemar"]["rows"].as_array().unwrap().len() == 1);
    // one model per fold: a pick without a model file
    assert!(v["planner_pick"]["model_file"].is_null());
    assert!(!out_dir.join("planner-model.tgm").exists());
    let stdout = String::from_utf8(first.stdout).unwrap();
    assert!(
        stdout.contains("no model file saved: leave-one-chunk-out trains one model per fold"),
        "{stdout}"
    );
    let html = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert!(html.contains("protocol: leave-one-chunk-out"));

    // a grid dataset made by `topograsp grids --dataset` (with a chunk column) splits the same way
    let train = clouds[0].join("train");
    let chunk_grids = dir.path().join("chunk-grids");
    bin()
        .args(["grids", "--augment", "flips", "--dataset"])
        .arg(&train)
        .arg("-o")
        .arg(&chunk_grids)
        .assert()
        .success();
    let grids_exp = |name: &str, grids: &Path| {
        let p = dir.path().join(format!("{name}.toml"));
        let text = format!(
            "output = \"{name}-out\"\n[data]\ngrids = {:?}\n[test]\n\
             protocol = \"leave-one-chunk-out\"\n[features]\nsets = [\"cf\"]\n\
             [[learner]]\nname = \"tree\"\n",
            grids.display().to_string()
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    run(&grids_exp("chunks", &chunk_grids), "pcd");
    let g = results(&dir.path().join("chunks-out"));
    let per_fold = g["runs"][0]["per_fold"].as_array().unwrap();
    let sizes: Vec<(u64, u64)> = per_fold
        .iter()
        .map(|s| {
            let m = &s["confusion_matrix"];
            let cell = |i: usize, j: usize| m[i][j].as_u64().unwrap();
            (
                cell(0, 0) + cell(0, 1) + cell(1, 0) + cell(1, 1),
                cell(1, 0) + cell(1, 1),
            )
        })
        .collect();
    assert_eq!(sizes, per_chunk);
    // one made from folders of clouds has no chunks: a clear error
    let cloud_grids = dir.path().join("cloud-grids");
    bin()
        .args(["grids", "--positive"])
        .arg(train.join("positive"))
        .arg("--negative")
        .arg(train.join("negative"))
        .arg("-o")
        .arg(&cloud_grids)
        .assert()
        .success();
    let bad = grids_exp("clouds", &cloud_grids);
    let out = bin().args(["run", bad.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}: protocol \"leave-one-chunk-out\" in `test.protocol` needs each grid's chunk, \
             but the grid dataset {} in `data.grids` has none (its index.csv has no chunk ids",
            bad.display(),
            cloud_grids.display()
        )),
        "{err}"
    );
    assert!(
        err.contains("`topograsp grids --dataset SYNTH_DIR`"),
        "{err}"
    );

    // the models of every fold are cached: a second run reuses them all, same results
    run(&exp, "pcd");
    let again = results(&out_dir);
    assert_eq!(comparable(&again), comparable(&v));
    assert_eq!(count(&again, "models", "reused"), 10);
    // and the saved matrices carry the chunks: --from features splits the same way
    std::fs::remove_dir_all(out_dir.join("cache/models")).unwrap();
    std::fs::remove_dir_all(out_dir.join("cache/results")).unwrap();
    run(&exp, "features");
    let v2 = results(&out_dir);
    assert_eq!(comparable(&v2), comparable(&v));
    assert_eq!(count(&v2, "models", "computed"), 10);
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
    // 72 bars of accuracy and F1, 10 of grasp success (CF and BCF without the RBF SVM)
    assert_eq!(html.matches("class=\"bar\"").count(), 82);
    assert!(html.contains("<h2>Grasp success on simulated tables</h2>"));
    let benchmarked: Vec<&str> = runs
        .iter()
        .filter(|r| !r["grasps"].is_null())
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        benchmarked,
        [
            "CF/svm-linear",
            "CF/sgd",
            "CF/knn",
            "CF/tree",
            "CF/forest",
            "BCF/svm-linear",
            "BCF/sgd",
            "BCF/knn",
            "BCF/tree",
            "BCF/forest"
        ]
    );
    for r in runs.iter().filter(|r| !r["grasps"].is_null()) {
        assert_eq!(r["grasps"]["tables"], 4);
        assert_eq!(r["grasps"]["graspable"], v["grasp_heuristic"]["graspable"]);
    }
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().filter(|l| l.contains("svm-rbf")).count(), 6);
    assert!(out_dir.join("experiment.toml").exists());

    // The planner pick: the rule checked on results.json, independently of the code.
    let pick = &v["planner_pick"];
    let id = pick["run"].as_str().unwrap();
    assert_eq!(pick["model_file"], "planner-model.tgm");
    assert!(pick["rule"]
        .as_str()
        .unwrap()
        .starts_with("among the runs whose AUROC is within 0.01 of the best AUROC"));
    let auroc = |r: &Value| r["scores"]["auroc"].as_f64().unwrap();
    let f1 = |r: &Value| r["scores"]["f1"].as_f64().unwrap();
    let cost = |r: &Value| {
        r["feature_per_instance_seconds"].as_f64().unwrap()
            + r["predict_per_instance_seconds"].as_f64().unwrap()
    };
    let best_auroc = runs.iter().map(auroc).fold(f64::MIN, f64::max);
    let best_f1 = runs.iter().map(f1).fold(f64::MIN, f64::max);
    let near: Vec<&Value> = runs
        .iter()
        .filter(|r| best_auroc - auroc(r) <= 0.01 + 1e-9)
        .collect();
    let within = |reference: f64| -> Vec<&Value> {
        near.iter()
            .copied()
            .filter(|r| reference - f1(r) <= 0.03 + 1e-9)
            .collect()
    };
    let mut candidates = within(best_f1);
    let relaxed = candidates.is_empty();
    if relaxed {
        candidates = within(near.iter().map(|r| f1(r)).fold(f64::MIN, f64::max));
    }
    assert_eq!(pick["f1_relaxed"], relaxed);
    let picked = runs.iter().find(|r| r["id"] == id).unwrap();
    assert!(
        candidates.iter().any(|r| r["id"] == id),
        "{id} is no candidate"
    );
    let cheapest = candidates.iter().map(|r| cost(r)).fold(f64::MAX, f64::min);
    assert_eq!(cost(picked), cheapest);
    assert_eq!(pick["auroc"], picked["scores"]["auroc"]);
    assert_eq!(pick["f1"], picked["scores"]["f1"]);
    // named in the summary after the best run, with where its model went
    let lines: Vec<&str> = stdout.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.starts_with("best run: "))
        .unwrap();
    assert!(
        lines[at + 1].starts_with(&format!("planner pick: {id} (AUROC "))
            && lines[at + 1].ends_with(" per window) -> planner-model.tgm"),
        "{stdout}"
    );
    let model_path = out_dir.join("planner-model.tgm");
    assert!(
        stdout.contains(&format!("model:   {}", model_path.display())),
        "{stdout}"
    );
    let html = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert!(html.contains(&format!("Planner pick: <b>{id}</b>")));

    // planner-model.tgm is the pick's model: its learner and features, loadable
    let file = topograsp_learn::model_file::ModelFile::load(&model_path).unwrap();
    assert_eq!(file.learner, picked["learner"].as_str().unwrap());
    assert_eq!(file.feature_spec, picked["feature_spec"].as_str().unwrap());
    assert_eq!(
        file.feature_names.len() as u64,
        picked["n_features"].as_u64().unwrap()
    );
    let (_, cached) = pick_and_model(&v, &out_dir);
    assert_eq!(std::fs::read(&model_path).unwrap(), cached);

    // and `topograsp grasp --model` plans with it: a 4 cm box on a table, in the table frame
    let mut pts = Vec::new();
    for i in -100..100 {
        for j in -100..100 {
            let (x, y) = (i as f32 * 0.002, j as f32 * 0.002);
            let z = if x.abs() < 0.02 && y.abs() < 0.04 {
                0.08
            } else {
                0.0
            };
            pts.push([x, y, z]);
        }
    }
    let scene = dir.path().join("box.pcd");
    topograsp_cloud::pcd::write_pcd(
        &scene,
        &topograsp_cloud::Cloud::from_points(pts),
        topograsp_cloud::pcd::PcdEncoding::Binary,
    )
    .unwrap();
    let out = bin()
        .args(["grasp", scene.to_str().unwrap(), "--model"])
        .arg(&model_path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(matches!(out.status.code(), Some(0 | 1)), "{err}");
    assert!(
        err.contains(&format!(
            "model {} on {} (",
            file.learner, file.feature_spec
        )),
        "{err}"
    );
}
