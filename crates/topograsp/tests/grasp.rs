//! `topograsp grasp`: JSON and text output, exit codes, pictures, bad clouds, libsvm models.
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;
use topograsp_cloud::pcd::{encode_pcd, PcdEncoding};
use topograsp_cloud::Cloud;

/// A table (z = 0, every 4 mm over +-0.25 m) with boxes (x, y, half x, half y, height).
fn scene(boxes: &[(f32, f32, f32, f32, f32)]) -> Cloud {
    let mut pts = Vec::new();
    for a in -62..=62 {
        for b in -62..=62 {
            let (x, y) = (a as f32 * 0.004, b as f32 * 0.004);
            let mut z = 0.0f32;
            for &(bx, by, hx, hy, h) in boxes {
                if (x - bx).abs() <= hx && (y - by).abs() <= hy {
                    z = z.max(h);
                }
            }
            pts.push([x, y, z]);
        }
    }
    Cloud::from_points(pts)
}

fn write(dir: &Path, name: &str, cloud: &Cloud) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, encode_pcd(cloud, PcdEncoding::Binary)).unwrap();
    p
}

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

#[test]
fn json_output_has_the_documented_fields_and_the_grasp_is_on_the_box() {
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(
        dir.path(),
        "box.pcd",
        &scene(&[(0.03, -0.02, 0.02, 0.03, 0.06)]),
    );
    let png = dir.path().join("grasps.png");
    let out = topograsp()
        .args([
            "grasp",
            pcd.to_str().unwrap(),
            "--center",
            "0,0,0",
            "--format",
            "json",
        ])
        .arg("--picture")
        .arg(&png)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert!(v["seconds"].as_f64().unwrap() > 0.0);
    let grasps = v["grasps"].as_array().unwrap();
    assert!(!grasps.is_empty() && grasps.len() <= 5);
    let g = &grasps[0];
    let c: Vec<f64> = serde_json::from_value(g["center"].clone()).unwrap();
    assert!(
        (c[0] - 0.03).abs() <= 0.02 && (c[1] + 0.02).abs() <= 0.03,
        "{c:?}"
    );
    let f: Vec<Vec<f64>> = serde_json::from_value(g["finger_points"].clone()).unwrap();
    assert_eq!(f.len(), 2);
    assert_eq!(g["approach"], serde_json::json!([0.0, 0.0, 1.0]));
    let o = g["opening_m"].as_f64().unwrap();
    assert!(o > 0.04 && o <= 0.14, "{o}");
    assert!(g["roll_deg"].as_f64().unwrap() >= 0.0 && g["roll_deg"].as_f64().unwrap() < 180.0);
    assert!(g["score"].as_f64().unwrap() > 0.0);
    let scores: Vec<f64> = grasps
        .iter()
        .map(|g| g["score"].as_f64().unwrap())
        .collect();
    assert!(scores.windows(2).all(|w| w[0] >= w[1]), "{scores:?}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn nothing_graspable_exits_1_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(dir.path(), "flat.pcd", &scene(&[]));
    topograsp()
        .args(["grasp", pcd.to_str().unwrap()])
        .assert()
        .code(1)
        .stdout(predicate::str::contains("no grasp above the threshold 0"));
}

#[test]
fn bad_inputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let empty = write(dir.path(), "empty.pcd", &Cloud::from_points(vec![]));
    topograsp()
        .args(["grasp", empty.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("the point cloud is empty"));
    let pcd = write(
        dir.path(),
        "box.pcd",
        &scene(&[(0.0, 0.0, 0.02, 0.03, 0.06)]),
    );
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--area", "18by30"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("expected XxY in centimetres"));
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--kernel", "1:1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("expected d_row:d_col:weight"));
    // a roll step finer than a degree would search more rolls than memory holds (issue 16)
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--roll-step", "0.0000001"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "expected [pi/180, pi] (1 to 180 degrees",
        ));
    // a huge one prints in exponent form, not as 301 digits
    let out = topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--roll-step", "1e300"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "error: --roll-step 1e300: expected degrees in (0, 180]\n"
    );
    let junk = dir.path().join("junk.model");
    std::fs::write(&junk, "not a model").unwrap();
    topograsp()
        .args([
            "grasp",
            pcd.to_str().unwrap(),
            "--model",
            junk.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("needs --features"));
}

#[test]
fn libsvm_model_with_range_file_and_features_txt_in_haf_grasping_mode() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(
        shared.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        shared.display()
    );
    let haf = shared.join("haf");
    // A linear SVM over haf_grasping's 323 features, as libsvm text, with its real range file.
    let file = topograsp_learn::model_file::ModelFile::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../topograsp-planner/models/svm-linear-haf-shaf.tgm"),
    )
    .unwrap();
    let topograsp_learn::learners::AnyModel::SvmLinear(m) = file.model else {
        panic!("expected svm-linear");
    };
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(
        dir.path(),
        "box.pcd",
        &scene(&[(0.03, -0.02, 0.02, 0.03, 0.06)]),
    );
    // The model was trained on topograsp's [0, 1] scaling, not on this range file, so its own
    // decisions here mean little; shifting its intercept makes every decision positive (or
    // negative), which the vote evaluation must then show exactly.
    let run = |shift: f64| {
        let mut shifted = m.clone();
        shifted.intercept += shift;
        let model = dir.path().join(format!("all_features{shift}.model"));
        topograsp_learn::libsvm_model::write_libsvm_linear(&model, &shifted).unwrap();
        topograsp()
            .args(["grasp", pcd.to_str().unwrap(), "--center", "0,0,0"])
            .args(["--format", "json", "--top", "1"])
            .args(["--haf-grasping-compat", "--model", model.to_str().unwrap()])
            .arg("--features")
            .arg(haf.join("Features.txt"))
            .arg("--range")
            .arg(haf.join("range21062012_allfeatures"))
            .output()
            .unwrap()
    };
    let yes = run(1000.0);
    assert_eq!(yes.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&yes.stdout).unwrap();
    let g = &v["grasps"][0];
    // Every window around the box votes +1: the vote sum is the kernel's whole weight, 123;
    // haf_grasping's fixed 6 cm opening.
    assert_eq!(g["score"].as_f64().unwrap(), 123.0);
    assert!((g["opening_m"].as_f64().unwrap() - 0.06).abs() < 1e-9);
    // Every window votes -1: nothing above the threshold, exit 1.
    let no = run(-1000.0);
    assert_eq!(no.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&no.stdout).unwrap();
    assert_eq!(v["grasps"], serde_json::json!([]));
}

#[test]
fn built_in_model_is_the_demos_planner_pick() {
    // The built-in model is the demo's `planner-model.tgm` (the pick on the thesis preset:
    // BCF with the demo's forest, see docs/planner.md). Its learner, parameters, seed, feature
    // set and scaling must be those the demo's experiment gives that run.
    use topograsp_learn::model_file::ModelFile;
    use topograsp_learn::Scaler;
    let file = ModelFile::from_bytes(
        topograsp_planner::DEFAULT_MODEL_BYTES,
        Path::new("<built-in default model>"),
    )
    .unwrap();
    let exp = topograsp_pipeline::Experiment::parse(
        topograsp_pipeline::config::EXAMPLE,
        Path::new("experiment.toml"),
    )
    .unwrap();
    let forest = exp.learners.iter().find(|l| l.name == "forest").unwrap();
    assert_eq!(file.learner, "forest");
    assert_eq!(file.feature_spec, "bcf");
    assert!(exp.feature_sets.iter().any(|s| s.spec == "bcf"));
    assert!(matches!(file.scaler, Scaler::MinMax { .. }));
    let param = |k: &str| -> String {
        file.params
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| panic!("no parameter {k} in {:?}", file.params))
    };
    for (k, v) in &forest.params {
        assert_eq!(&param(k), v, "parameter {k}");
    }
    assert_eq!(param("seed"), exp.seed.to_string());
}

#[test]
fn max_opening_drops_wider_grasps() {
    // A 4 x 6 cm box: grasps across x open about 5 cm, across y about 7 cm.
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(
        dir.path(),
        "box.pcd",
        &scene(&[(0.03, -0.02, 0.02, 0.03, 0.06)]),
    );
    let openings = |max: &str| -> Vec<f64> {
        let out = topograsp()
            .args(["grasp", pcd.to_str().unwrap(), "--center", "0,0,0"])
            .args(["--format", "json", "--top", "5", "--max-opening", max])
            .output()
            .unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["grasps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g["opening_m"].as_f64().unwrap())
            .collect()
    };
    let all = openings("14");
    assert!(all.iter().any(|&o| o > 0.055), "{all:?}");
    let narrow = openings("5.5");
    assert!(!narrow.is_empty());
    assert!(narrow.iter().all(|&o| o <= 0.055 + 1e-9), "{narrow:?}");
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--center", "0,0,0"])
        .args(["--max-opening", "3"])
        .assert()
        .code(1);
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--max-opening=-2"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--max-opening -2: expected centimetres > 0",
        ));
}

#[test]
fn reader_warnings_name_the_file_once() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("extra.pcd");
    std::fs::write(
        &p,
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n\
         POINTS 1\nDATA ascii\n0 0 0\n0.1 0.1 0.1\n",
    )
    .unwrap();
    let out = topograsp()
        .args(["grasp", p.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    let line = err
        .lines()
        .find(|l| l.starts_with("warning:"))
        .unwrap_or_else(|| panic!("no warning in {err}"));
    assert_eq!(line.matches("extra.pcd").count(), 1, "{line}");
    assert!(
        line.contains("line 11: data after the 1 points of POINTS ignored"),
        "{line}"
    );
}

#[test]
fn issue15_a_scene_whose_only_object_is_too_wide_gives_no_grasp() {
    // A 40 x 10 cm slab, 8 cm high, turned by 60 degrees, on a table sampled every 4 mm:
    // across it the fitted opening is 11 cm, along it the slab runs past the window's edge.
    let (s, c) = 60f32.to_radians().sin_cos();
    let mut pts = Vec::new();
    for a in -75..=75 {
        for b in -75..=75 {
            let (x, y) = (a as f32 * 0.004, b as f32 * 0.004);
            let (u, v) = (c * x + s * y, -s * x + c * y);
            let on = u.abs() <= 0.2 && v.abs() <= 0.05;
            pts.push([x, y, if on { 0.08 } else { 0.0 }]);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(dir.path(), "slab.pcd", &Cloud::from_points(pts));
    topograsp()
        .args(["grasp", pcd.to_str().unwrap(), "--center", "0,0,0"])
        .args(["--max-opening", "10"])
        .assert()
        .code(1)
        .stdout(predicate::str::contains("no grasp above the threshold"));
}

#[test]
fn centre_on_object_closes_across_the_middle_of_a_long_box() {
    // A 6 x 24 cm box, 5 cm high, long along y, centred on (0.02, -0.03).
    let dir = tempfile::tempdir().unwrap();
    let pcd = write(
        dir.path(),
        "long.pcd",
        &scene(&[(0.02, -0.03, 0.03, 0.12, 0.05)]),
    );
    let best = |extra: &[&str]| -> serde_json::Value {
        let out = topograsp()
            .args([
                "grasp",
                pcd.to_str().unwrap(),
                "--center",
                "0,0,0",
                "--area",
                "30x40",
            ])
            .args(["--format", "json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["grasps"][0].clone()
    };
    // centring is the default; the bare flag and an explicit `true` say the same
    let centred = best(&[]);
    assert_eq!(best(&["--centre-on-object"]), centred);
    assert_eq!(best(&["--centre-on-object", "true"]), centred);
    let c = |g: &serde_json::Value, k: usize| g["center"][k].as_f64().unwrap();
    assert!((c(&centred, 1) + 0.03).abs() <= 0.005 + 1e-9, "{centred}");
    assert!((c(&centred, 0) - 0.02).abs() <= 0.005 + 1e-9, "{centred}");
    // without it the same window is returned where the search found it, off the middle
    let plain = best(&["--centre-on-object", "false"]);
    assert_eq!(plain["score"], centred["score"]);
    assert!((c(&plain, 1) + 0.03).abs() > 0.02, "{plain}");
}
