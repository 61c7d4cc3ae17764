//! `topograsp synth` from the command line.

use assert_cmd::Command;
use predicates::str::contains;

fn synth(dir: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("topograsp")
        .unwrap()
        .args([
            "synth",
            "--preset",
            "small",
            "--scenes",
            "10",
            "--test-scenes",
            "5",
        ])
        .args(["--seed", "3", "-o"])
        .arg(dir)
        .args(extra)
        .assert()
}

#[test]
fn writes_train_and_test_with_manifests_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = synth(dir.path(), &[]).success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        stdout.contains("train: 10 scenes (40 instances once flipped 4 ways)"),
        "{stdout}"
    );
    assert!(stdout.contains("test: 5 scenes"), "{stdout}");
    // round(10 * 0.36) = 4 graspable training scenes
    assert!(stdout.contains("label  +1 (graspable)      4"), "{stdout}");
    for (split, n) in [("train", 10), ("test", 5)] {
        let d = dir.path().join(split);
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
        let scenes = m["scenes"].as_array().unwrap();
        assert_eq!(scenes.len(), n);
        for s in scenes {
            let file = s["file"].as_str().unwrap();
            assert!(d.join(file).is_file(), "{file}");
            let chunk = s["chunk"].as_u64().unwrap();
            assert!((1..=5).contains(&chunk));
        }
        let pcds = ["positive", "negative"]
            .iter()
            .map(|f| std::fs::read_dir(d.join(f)).unwrap().count())
            .sum::<usize>();
        assert_eq!(pcds, n);
    }
}

#[test]
fn same_seed_same_bytes_and_json_summary() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    synth(a.path(), &[]).success();
    let out = synth(b.path(), &["--format", "json"]).success();
    let manifest = |d: &std::path::Path| std::fs::read(d.join("train/manifest.json")).unwrap();
    assert_eq!(manifest(a.path()), manifest(b.path()));
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["seed"], 3);
    assert_eq!(v["splits"][0]["split"], "train");
    assert_eq!(v["splits"][0]["positive"], 4);
    assert_eq!(v["splits"][0]["negative"], 6);
    assert_eq!(v["splits"][1]["scenes"], 5);
}

#[test]
fn bad_options_are_errors_that_name_the_option() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), &["--positive-fraction", "1.5"])
        .code(2)
        .stderr(contains("positive_fraction: 1.5 is not in 0..=1"));
    synth(dir.path(), &["--cause-shares", "too_tall=1"])
        .code(2)
        .stderr(contains("unknown cause \"too_tall\""));
    synth(dir.path(), &["--camera-elevation", "30"])
        .code(2)
        .stderr(contains(
            "--camera-elevation: expected 2 comma-separated numbers",
        ));
    assert!(!dir.path().join("train/manifest.json").exists());
}
