//! Crash consistency of `synth` and `grids` (issue 16): killed with SIGKILL at seeded moments
//! over an older complete dataset, they leave either a complete dataset (the old or the new
//! one, byte for byte) or one that later commands refuse as incomplete, naming it.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod support;
use support::*;

/// Whether `a` and `b` hold the same files with the same bytes (temporary files aside).
fn same_files(a: &Path, b: &Path) -> bool {
    let real = |d: &Path| -> Vec<String> {
        files_of(d)
            .into_iter()
            .filter(|f| !f.rsplit('/').next().unwrap().starts_with(".topograsp-"))
            .collect()
    };
    let fa = real(a);
    fa == real(b)
        && fa
            .iter()
            .all(|f| std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap())
}

/// Starts `cmd` and SIGKILLs it at a seeded moment: half of the time `delay` after `marker`
/// disappears (the command has begun replacing what was there), otherwise `delay` after the
/// start. Returns whether the kill landed (the command had not ended).
fn kill_at(cmd: Command, marker: &Path, watch: bool, delay: Duration) -> bool {
    let (mut child, _rx) = start(cmd);
    if watch {
        let t = Instant::now();
        while marker.exists() && t.elapsed() < Duration::from_secs(30) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    std::thread::sleep(delay);
    child.kill().unwrap();
    child.wait().unwrap().signal() == Some(9)
}

/// `synth` killed over an older complete dataset: a split with a manifest is exactly the old
/// or exactly the new one; a split without is refused by `grids --dataset` as incomplete; a
/// rerun gives the uninterrupted run's files.
#[test]
fn issue16_killed_synth_leaves_nothing_taken_for_complete() {
    let root = tempfile::tempdir().unwrap();
    let p = |n: &str| root.path().join(n).display().to_string();
    let synth = |seed: &str, out: &str| {
        tg(&[
            "synth",
            "--preset",
            "small",
            "--scenes",
            "12",
            "--test-scenes",
            "4",
            "--seed",
            seed,
            "-o",
            out,
        ])
    };
    timed_ok(synth("1", &p("old")));
    let t_ref = timed_ok(synth("2", &p("new")));
    let mut rng = ChaCha8Rng::seed_from_u64(161);
    let (mut kills, mut incomplete) = (0, 0);
    for i in 0..40 {
        if kills >= 12 {
            break;
        }
        let w = root.path().join(format!("w{i}"));
        copy_dir(&root.path().join("old"), &w);
        let delay = t_ref.mul_f64(rng.random_range(0.0..1.0));
        let watch = rng.random_bool(0.5);
        let marker = w.join("train/manifest.json");
        if !kill_at(synth("2", &w.display().to_string()), &marker, watch, delay) {
            continue;
        }
        kills += 1;
        for split in ["train", "test"] {
            let s = w.join(split);
            if s.join("manifest.json").exists() {
                let old = root.path().join("old").join(split);
                let new = root.path().join("new").join(split);
                assert!(
                    same_files(&s, &old) || same_files(&s, &new),
                    "kill {i}: {split} has a manifest but is neither the old nor the new split"
                );
            } else {
                incomplete += 1;
                let out = tg(&["grids", "--dataset", &s.display().to_string(), "-o"])
                    .arg(w.join("g"))
                    .output()
                    .unwrap();
                assert_eq!(out.status.code(), Some(2));
                let err = String::from_utf8_lossy(&out.stderr);
                assert!(err.contains("an incomplete synth split"), "{err}");
                assert!(err.contains(&s.display().to_string()), "{err}");
            }
        }
        timed_ok(synth("2", &w.display().to_string()));
        assert!(
            same_files(&w, &root.path().join("new")),
            "kill {i}: rerun differs"
        );
        let left: Vec<String> = files_of(&w)
            .into_iter()
            .filter(|f| f.contains(".topograsp-"))
            .collect();
        assert!(left.is_empty(), "kill {i}: temporaries left: {left:?}");
        std::fs::remove_dir_all(&w).unwrap();
    }
    assert!(kills >= 12, "only {kills} kills landed");
    assert!(
        incomplete > 0,
        "no kill landed while the splits were being written"
    );
}

/// `grids` killed over an older complete dataset: with a meta.json the folder is exactly
/// the old or the new dataset; without, `features extract` refuses it as incomplete; a
/// rerun gives the uninterrupted run's files.
#[test]
fn issue16_killed_grids_leaves_nothing_taken_for_complete() {
    let root = tempfile::tempdir().unwrap();
    let p = |n: &str| root.path().join(n).display().to_string();
    timed_ok(tg(&[
        "synth",
        "--preset",
        "small",
        "--scenes",
        "16",
        "--test-scenes",
        "6",
        "--seed",
        "4",
        "-o",
        &p("s"),
    ]));
    let grids = |split: &str, out: &str| {
        tg(&[
            "grids",
            "--dataset",
            &p(&format!("s/{split}")),
            "--augment",
            "flips",
            "-o",
            out,
        ])
    };
    timed_ok(grids("test", &p("old")));
    let t_ref = timed_ok(grids("train", &p("new")));
    let dataset_files = ["grids.npy", "index.csv", "meta.json"];
    let same = |a: &Path, b: &Path| {
        dataset_files
            .iter()
            .all(|f| std::fs::read(a.join(f)).ok() == std::fs::read(b.join(f)).ok())
    };
    let mut rng = ChaCha8Rng::seed_from_u64(162);
    let (mut kills, mut incomplete) = (0, 0);
    for i in 0..40 {
        if kills >= 12 {
            break;
        }
        let w = root.path().join(format!("w{i}"));
        copy_dir(&root.path().join("old"), &w);
        let watch = rng.random_bool(0.5);
        // after meta.json goes, the writing takes a small part of the run
        let delay = t_ref.mul_f64(rng.random_range(0.0..if watch { 0.2 } else { 1.0 }));
        if !kill_at(
            grids("train", &w.display().to_string()),
            &w.join("meta.json"),
            watch,
            delay,
        ) {
            continue;
        }
        kills += 1;
        if w.join("meta.json").exists() {
            assert!(
                same(&w, &root.path().join("old")) || same(&w, &root.path().join("new")),
                "kill {i}: a meta.json over a dataset that is neither the old nor the new one"
            );
        } else {
            incomplete += 1;
            let out = tg(&[
                "features",
                "extract",
                "--defs",
                "cf",
                "--grids",
                &w.display().to_string(),
                "-o",
            ])
            .arg(root.path().join("f.csv"))
            .output()
            .unwrap();
            assert_eq!(out.status.code(), Some(2));
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains(&format!(
                    "{}: missing: an incomplete grid dataset",
                    w.join("meta.json").display()
                )),
                "{err}"
            );
            assert!(!root.path().join("f.csv").exists());
        }
        timed_ok(grids("train", &w.display().to_string()));
        assert!(
            same(&w, &root.path().join("new")),
            "kill {i}: rerun differs"
        );
        std::fs::remove_dir_all(&w).unwrap();
    }
    assert!(kills >= 12, "only {kills} kills landed");
    assert!(
        incomplete > 0,
        "no kill landed while the dataset was being written"
    );
}
