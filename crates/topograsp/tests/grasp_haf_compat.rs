//! Issue 20: `topograsp grasp --haf-grasping-compat` gives haf_grasping's own answer on every
//! scene recorded in ../shared/haf/compat/haf-results.json (the real haf_grasping, run with the
//! same libsvm model, range file, Features.txt and search centre), in both roll modes:
//! `show_only_best_grasp` false (every roll) and true (`--haf-show-only-best-grasp`).
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn haf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf")
}

fn point(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("a point is an array");
    assert_eq!(a.len(), 3);
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

#[test]
fn issue20_compat_mode_returns_haf_grasping_s_grasp_on_every_recorded_scene() {
    let haf = haf();
    let results = haf.join("compat/haf-results.json");
    let text = std::fs::read_to_string(&results)
        .unwrap_or_else(|e| panic!("{}: {e}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place", results.display()));
    let rec: Value = serde_json::from_str(&text).unwrap();
    let settings = &rec["settings"];
    assert_eq!(settings["search_area_cm"], serde_json::json!([18, 30]));
    assert_eq!(settings["approach"], serde_json::json!([0, 0, 1]));
    assert_eq!(settings["roll_step_deg"], 15);
    let scenes = rec["scenes"].as_object().unwrap();
    assert!(scenes.len() >= 7, "{} scenes", scenes.len());
    let mut checked = 0;
    for (name, scene) in scenes {
        let c = point(&scene["center"]);
        let cloud = haf.join(scene["file"].as_str().unwrap());
        for (mode, flag) in [
            ("show_only_best_grasp_false", None),
            (
                "show_only_best_grasp_true",
                Some("--haf-show-only-best-grasp"),
            ),
        ] {
            let mut cmd = Command::cargo_bin("topograsp").unwrap();
            cmd.arg("grasp")
                .arg(&cloud)
                .arg("--haf-grasping-compat")
                .arg("--model")
                .arg(haf.join("compat/model_lin.model"))
                .arg("--range")
                .arg(haf.join("range21062012_allfeatures"))
                .arg("--features")
                .arg(haf.join("Features.txt"))
                .arg(format!("--center={},{},{}", c[0], c[1], c[2]))
                .args(["--area", "18x30", "--format", "json", "--top", "1"]);
            if let Some(f) = flag {
                cmd.arg(f);
            }
            let out = cmd.output().unwrap();
            assert_eq!(
                out.status.code(),
                Some(0),
                "{name} {mode}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let ours: Value = serde_json::from_slice(&out.stdout).unwrap();
            let ours = &ours["haf_grasping"];
            let want = &scene[mode];
            assert_eq!(
                ours["eval"].as_f64(),
                want["eval"].as_f64(),
                "{name} {mode}: eval"
            );
            let (r_ours, r_want) = (
                ours["roll"].as_f64().unwrap(),
                want["roll_rad"].as_f64().unwrap(),
            );
            assert!(
                (r_ours - r_want).abs() < 1e-6,
                "{name} {mode}: roll {r_ours} vs haf_grasping's {r_want}"
            );
            for key in ["graspPoint1", "graspPoint2", "averagedGraspPoint"] {
                let (a, b) = (point(&ours[key]), point(&want[key]));
                for k in 0..3 {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-4,
                        "{name} {mode}: {key} {a:?} vs haf_grasping's {b:?}"
                    );
                }
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * scenes.len());
}

#[test]
fn show_only_best_grasp_needs_compat_mode() {
    let out = Command::cargo_bin("topograsp")
        .unwrap()
        .args(["grasp", "scene.pcd", "--haf-show-only-best-grasp"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--haf-grasping-compat"), "{err}");
}

#[test]
fn help_says_which_haf_grasping_setting_each_mode_matches() {
    let out = Command::cargo_bin("topograsp")
        .unwrap()
        .args(["grasp", "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for want in [
        "--haf-show-only-best-grasp",
        "haf_grasping's action server with show_only_best_grasp = false",
        "show_only_best_grasp = true, the haf_grasping client's default",
        "topograsp's own planner; no haf_grasping setting",
    ] {
        assert!(help.contains(want), "--help lacks {want:?}:\n{help}");
    }
}
