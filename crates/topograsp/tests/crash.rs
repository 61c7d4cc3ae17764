//! Crash consistency of `topograsp run` (issue 16): killed with SIGKILL at seeded random
//! moments spread over every stage, the next run finishes with results byte-identical to an
//! uninterrupted run (timings aside), and every artifact a kill leaves that looks complete is
//! valid; damaged cache artifacts are reported, recomputed and never reused. (`synth` and
//! `grids`: `crash_datasets.rs`.)
//!
//! The kill moments of `run` are anchored on what the run shows (`--progress plain`): a
//! moment is a phase (a stage, or `finish` after the results stage), a line number inside it
//! and a delay after that line drawn from the time the uninterrupted run spent there, so
//! every stage gets kills whatever the machine's speed.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

mod support;
use support::*;

/// The phases of an uninterrupted run ([`phases_of`]) and what it spent after each anchor line
/// of each phase (the last line's gap runs to the process's end).
fn reference_gaps(dir: &Path) -> (Vec<String>, Vec<Vec<Duration>>) {
    let t0 = Instant::now();
    let (mut child, rx) = start(run_cmd(dir));
    let mut lines: Vec<(String, Instant)> = Vec::new();
    for line in rx.iter() {
        assert!(!line.starts_with("warning: "), "{line}");
        lines.push((line, Instant::now()));
    }
    assert!(child.wait().unwrap().success());
    let end = Instant::now();
    let text: Vec<String> = lines.iter().map(|l| l.0.clone()).collect();
    let phases = phases_of(&text);
    let mut tracker = Tracker::new(&phases);
    let anchors: Vec<(usize, Instant)> = lines
        .iter()
        .filter_map(|(l, t)| tracker.see(l).map(|(p, _)| (p, *t)))
        .collect();
    let mut gaps = vec![Vec::new(); phases.len()];
    for (i, (p, t)) in anchors.iter().enumerate() {
        let next = anchors.get(i + 1).map_or(end, |a| a.1);
        gaps[*p].push(next - *t);
    }
    for (p, g) in gaps.iter().enumerate() {
        assert!(
            !g.is_empty(),
            "phase {} showed no line: {gaps:?}",
            phases[p]
        );
    }
    eprintln!(
        "uninterrupted run: {:.2} s; phases {phases:?}, anchor lines {:?}",
        (end - t0).as_secs_f64(),
        gaps.iter().map(Vec::len).collect::<Vec<_>>()
    );
    (phases, gaps)
}

#[test]
fn issue16_run_killed_anywhere_resumes_with_identical_results() {
    let started = Instant::now();
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    setup(&reference);
    let (phases, gaps) = reference_gaps(&reference);
    // the stages on main when this was written, each a phase (a new stage adds its own)
    for p in ["synth", "grids", "features", "models", "results", "finish"] {
        assert!(phases.iter().any(|q| q == p), "{p} missing from {phases:?}");
    }
    let expected = comparable(&reference.join("out"));
    let expected_report = comparable_report(&reference.join("out"));

    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut kills = vec![0usize; phases.len()];
    let mut chains = 0;
    let mut log = Vec::new();
    // Chains of kills in one output folder: each run resumes what the one before left and is
    // killed later in the pipeline; the last runs to the end and is compared.
    while kills.iter().sum::<usize>() < 50 || kills.iter().any(|&k| k < 5) {
        assert!(chains < 60, "too few kills landed: {kills:?}");
        chains += 1;
        let dir = root.path().join(format!("chain{chains}"));
        setup(&dir);
        let n = rng.random_range(1..=5);
        let mut moments: Vec<Moment> = (0..n)
            .map(|_| {
                // the phase with the fewest kills so far half of the time, any phase otherwise
                let phase = if rng.random_bool(0.5) {
                    (0..phases.len()).min_by_key(|&p| kills[p]).unwrap()
                } else {
                    rng.random_range(0..phases.len())
                };
                let line = rng.random_range(0..gaps[phase].len());
                let gap = gaps[phase][line].max(Duration::from_millis(1));
                let delay = gap.mul_f64(rng.random_range(0.0..1.0));
                Moment { phase, line, delay }
            })
            .collect();
        moments.sort_by_key(|m| (m.phase, m.line, m.delay));
        let mut finished = false;
        for m in moments {
            match run_until(run_cmd(&dir), Some((m, &phases)), &mut log) {
                Ended::Killed(p) => {
                    kills[p] += 1;
                    check_leftovers(&dir.join("out"));
                }
                Ended::Exited(status, rest) => {
                    assert!(status.success(), "{status}: {rest:?}");
                    finished = true;
                    break;
                }
            }
        }
        if !finished {
            let Ended::Exited(status, rest) = run_until(run_cmd(&dir), None, &mut log) else {
                unreachable!()
            };
            assert!(status.success(), "{status}: {rest:?}");
        }
        let out = dir.join("out");
        let got = comparable(&out);
        assert_eq!(got.0, expected.0, "results.json of chain {chains}");
        assert_eq!(got.1, expected.1, "results.csv of chain {chains}");
        assert_eq!(
            comparable_report(&out),
            expected_report,
            "report.html of chain {chains}"
        );
        check_clean(&out);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // a killed run never leaves an artifact that the next one finds damaged
    let warnings: Vec<&String> = log.iter().filter(|l| l.starts_with("warning: ")).collect();
    assert!(warnings.is_empty(), "{warnings:?}");
    eprintln!(
        "{} kills in {chains} chains ({}), {:.1} s",
        kills.iter().sum::<usize>(),
        phases
            .iter()
            .zip(&kills)
            .map(|(p, k)| format!("{p} {k}"))
            .collect::<Vec<_>>()
            .join(", "),
        started.elapsed().as_secs_f64()
    );
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Damage {
    Flip,
    Truncate,
    Remove,
}

impl Damage {
    fn apply(self, file: &Path, rng: &mut ChaCha8Rng) {
        let mut bytes = std::fs::read(file).unwrap();
        let at = rng.random_range(0..bytes.len());
        match self {
            Damage::Flip => {
                bytes[at] ^= 1 << rng.random_range(0..8);
                std::fs::write(file, bytes).unwrap();
            }
            Damage::Truncate => std::fs::write(file, &bytes[..at]).unwrap(),
            Damage::Remove => std::fs::remove_file(file).unwrap(),
        }
    }
}

/// One artifact of every stage damaged at once (a flipped bit, a truncation, a removed file;
/// in a data file or in the manifest): each is reported with the file and how it is damaged,
/// recomputed, and the results are byte-identical to the undamaged run's.
#[test]
fn issue16_damaged_cache_artifacts_are_reported_and_recomputed_never_reused() {
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    setup(&reference);
    let mut log = Vec::new();
    let Ended::Exited(status, _) = run_until(run_cmd(&reference), None, &mut log) else {
        unreachable!()
    };
    assert!(status.success());
    let expected = comparable(&reference.join("out"));
    let stages = ["clouds", "grids", "features", "models", "results"];
    let mut rng = ChaCha8Rng::seed_from_u64(1616);
    let mut case = 0;
    for damage in [Damage::Flip, Damage::Truncate, Damage::Remove] {
        for in_manifest in [false, true] {
            case += 1;
            let dir = root.path().join(format!("case{case}"));
            copy_dir(&reference, &dir);
            let cache = dir.join("out/cache");
            let mut damaged = Vec::new();
            for stage in stages {
                let mut artifacts: Vec<PathBuf> = std::fs::read_dir(cache.join(stage))
                    .unwrap()
                    .map(|e| e.unwrap().path())
                    .collect();
                artifacts.sort();
                let artifact = artifacts[rng.random_range(0..artifacts.len())].clone();
                let name = if in_manifest {
                    "manifest.json".to_string()
                } else {
                    let files: Vec<String> = files_of(&artifact)
                        .into_iter()
                        .filter(|f| f != "manifest.json")
                        .collect();
                    files[rng.random_range(0..files.len())].clone()
                };
                damage.apply(&artifact.join(&name), &mut rng);
                damaged.push((stage, artifact.join(&name)));
            }
            let mut log = Vec::new();
            let Ended::Exited(status, stderr) = run_until(run_cmd(&dir), None, &mut log) else {
                unreachable!()
            };
            assert!(status.success(), "{stderr:?}");
            for (stage, file) in &damaged {
                let warning = stderr
                    .iter()
                    .find(|l| l.starts_with(&format!("warning: cached {stage} artifact for ")))
                    .unwrap_or_else(|| {
                        panic!("{damage:?} of {} not reported: {stderr:?}", file.display())
                    });
                assert!(warning.contains("is damaged ("), "{warning}");
                assert!(warning.ends_with("); recomputing it"), "{warning}");
                // the reason names the damaged file (a damaged manifest: the manifest, or the
                // file whose entry the damage changed)
                // the run names them relative to its folder, as its output path is
                let file = file.strip_prefix(&dir).unwrap();
                let artifact = file.iter().take(4).collect::<PathBuf>();
                let artifact = artifact.display().to_string();
                if !in_manifest {
                    assert!(warning.contains(&file.display().to_string()), "{warning}");
                    let how = match damage {
                        Damage::Flip => "checksum mismatch".to_string(),
                        Damage::Truncate => "bytes, the manifest says".to_string(),
                        Damage::Remove => "missing or not a regular file".to_string(),
                    };
                    assert!(warning.contains(&how), "{damage:?}: {warning}");
                } else {
                    assert!(warning.contains(&artifact), "{warning}");
                }
            }
            let v: Value =
                serde_json::from_slice(&std::fs::read(dir.join("out/results.json")).unwrap())
                    .unwrap();
            for stage in stages {
                let n = v["cache"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|e| e["stage"] == stage && e["status"] == "recomputed")
                    .count();
                assert_eq!(
                    n, 1,
                    "{damage:?} ({in_manifest}): {stage} recomputed {n} times"
                );
            }
            let got = comparable(&dir.join("out"));
            assert_eq!(got.0, expected.0, "results.json after {damage:?}");
            assert_eq!(got.1, expected.1, "results.csv after {damage:?}");
            // every artifact is whole again
            check_leftovers(&dir.join("out"));
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
