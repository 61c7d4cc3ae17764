//! Crash consistency (issue 16): `topograsp run`, `synth` and `grids` killed with SIGKILL at
//! seeded random moments spread over every stage. After a kill every artifact that looks
//! complete is valid, the next run finishes with results byte-identical to an uninterrupted
//! run (timings aside), and no file a kill leaves is taken for complete by a later command.
//!
//! The kill moments of `run` are anchored on what the run shows (`--progress plain`): a
//! moment is a phase (a stage, or `finish` after the results stage), a line number inside it
//! and a delay after that line drawn from the time the uninterrupted run spent there, so
//! every stage gets kills whatever the machine's speed.

use std::io::{BufRead, BufReader};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use topograsp_pipeline::cache::{Cache, Key, Lookup};
use topograsp_pipeline::results::without_timing;

const EXPERIMENT: &str = r#"output = "out"
seed = 5
[data]
synth = { preset = "small", seed = 3, scenes = 24, test_scenes = 8 }
[augment]
flips = true
[features]
sets = ["cf", "dicf,bcf"]
[[learner]]
name = "knn"
[[learner]]
name = "tree"
[[learner]]
name = "sgd"
"#;

/// A run's phases as its plain progress shows them, in order; `finish` follows the results
/// stage (McNemar table, planner model, results.json and .csv, report.html).
const PHASES: [&str; 6] = ["synth", "grids", "features", "models", "results", "finish"];

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("topograsp")
}

/// Starts `cmd` with stderr piped; its lines arrive on the channel until it ends.
fn start(mut cmd: Command) -> (Child, Receiver<String>) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            let _ = tx.send(line);
        }
    });
    (child, rx)
}

fn run_cmd(dir: &Path) -> Command {
    let mut c = Command::new(bin());
    c.current_dir(dir)
        .args(["run", "exp.toml", "--progress", "plain"]);
    c
}

/// Follows a run's phase through its progress lines.
#[derive(Default)]
struct Tracker {
    phase: Option<usize>,
    lines: usize,
}

impl Tracker {
    /// The phase and the line number inside it of an anchor line; `None` for other lines
    /// (warnings, the ends of other stages, anything before the first stage).
    fn see(&mut self, line: &str) -> Option<(usize, usize)> {
        let results = PHASES.iter().position(|p| *p == "results");
        if let Some(rest) = line.strip_prefix("stage: ") {
            let name = rest.split([' ', '(']).next().unwrap();
            let i = PHASES
                .iter()
                .position(|p| *p == name)
                .unwrap_or_else(|| panic!("unknown stage in {line:?}"));
            if self.phase != Some(i) {
                self.phase = Some(i);
                self.lines = 0;
            }
        } else if line == "stage done" && self.phase == results {
            self.phase = Some(PHASES.len() - 1);
            self.lines = 0;
        } else if line == "stage done"
            || line.starts_with("warning: ")
            || self.phase == Some(PHASES.len() - 1)
        {
            // in `finish`, only its start: the lines after it (the cache summary) are printed
            // once everything is written
            return None;
        }
        let p = self.phase?;
        self.lines += 1;
        Some((p, self.lines - 1))
    }
}

/// Where to kill: after line `line` of phase `phase` (or the first anchor of a later phase),
/// then `delay` later.
#[derive(Debug, Clone, Copy)]
struct Moment {
    phase: usize,
    line: usize,
    delay: Duration,
}

/// How a started process ended.
enum Ended {
    /// Killed in this phase (the phase of the last anchor seen).
    Killed(usize),
    /// It exited by itself, with its stderr.
    Exited(std::process::ExitStatus, Vec<String>),
}

/// Runs `cmd`; kills it at `moment` unless it ends first. Every stderr line goes to `log`.
fn run_until(cmd: Command, moment: Option<Moment>, log: &mut Vec<String>) -> Ended {
    let (mut child, rx) = start(cmd);
    let mut tracker = Tracker::default();
    if let Some(m) = moment {
        for line in rx.iter() {
            let anchor = tracker.see(&line);
            log.push(line);
            if let Some((p, n)) = anchor {
                if (p, n) >= (m.phase, m.line) {
                    std::thread::sleep(m.delay);
                    child.kill().unwrap(); // SIGKILL
                    let status = child.wait().unwrap();
                    if status.signal() == Some(9) {
                        log.extend(rx.try_iter());
                        return Ended::Killed(p);
                    }
                    break; // it had ended before the signal
                }
            }
        }
    }
    let status = child.wait().unwrap();
    let rest: Vec<String> = rx.iter().collect();
    log.extend(rest.iter().cloned());
    Ended::Exited(status, rest)
}

/// What an uninterrupted run spent after each anchor line, per phase (the last line's gap
/// runs to the process's end).
fn reference_gaps(dir: &Path) -> Vec<Vec<Duration>> {
    let t0 = Instant::now();
    let (mut child, rx) = start(run_cmd(dir));
    let mut tracker = Tracker::default();
    let mut anchors: Vec<(usize, Instant)> = Vec::new();
    for line in rx.iter() {
        assert!(!line.starts_with("warning: "), "{line}");
        if let Some((p, _)) = tracker.see(&line) {
            anchors.push((p, Instant::now()));
        }
    }
    assert!(child.wait().unwrap().success());
    let end = Instant::now();
    let mut gaps = vec![Vec::new(); PHASES.len()];
    for (i, (p, t)) in anchors.iter().enumerate() {
        let next = anchors.get(i + 1).map_or(end, |a| a.1);
        gaps[*p].push(next - *t);
    }
    for (p, g) in gaps.iter().enumerate() {
        assert!(
            !g.is_empty(),
            "phase {} showed no line: {gaps:?}",
            PHASES[p]
        );
    }
    eprintln!(
        "uninterrupted run: {:.2} s; anchor lines per phase: {:?}",
        (end - t0).as_secs_f64(),
        gaps.iter().map(Vec::len).collect::<Vec<_>>()
    );
    gaps
}

/// The results of a finished run, as compared: results.json without timings, the cache log,
/// the entry point and the (timing-dependent) planner pick, pretty-printed; results.csv
/// without its `*_seconds` columns (the last four).
fn comparable(out: &Path) -> (String, String) {
    let v: Value = serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap())
        .expect("results.json is JSON");
    let json = serde_json::to_string_pretty(&without_timing(v)).unwrap();
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = Vec::new();
    for (i, line) in csv.lines().enumerate() {
        let cut: Vec<&str> = line.rsplitn(5, ',').collect();
        if i == 0 {
            assert!(cut[..4].iter().all(|c| c.ends_with("_seconds")), "{line}");
        }
        lines.push(cut[4].to_string());
    }
    (json, lines.join("\n"))
}

/// What a kill may leave: temporary folders (`.tmp-*`) and files (`.topograsp-*.tmp`), which
/// nothing takes for complete; every other artifact folder passes its manifest's check, and
/// every JSON file of the output folder parses.
fn check_leftovers(out: &Path) {
    let cache = Cache::new(out.join("cache"));
    if let Ok(stages) = std::fs::read_dir(cache.root()) {
        for s in stages {
            let s = s.unwrap();
            let stage = s.file_name().to_string_lossy().into_owned();
            for a in std::fs::read_dir(s.path()).unwrap() {
                let name = a.unwrap().file_name().to_string_lossy().into_owned();
                if name.starts_with(".tmp-") {
                    continue;
                }
                match cache.lookup(&stage, &Key(name.clone())) {
                    Lookup::Valid(_) => {}
                    other => panic!("a kill left {stage}/{name}: {other:?}"),
                }
            }
        }
    }
    for f in ["results.json", "state.json"] {
        if let Ok(bytes) = std::fs::read(out.join(f)) {
            serde_json::from_slice::<Value>(&bytes)
                .unwrap_or_else(|e| panic!("a kill left a broken {f}: {e}"));
        }
    }
}

/// After a finished run: no temporaries anywhere.
fn check_clean(out: &Path) {
    let mut left = Vec::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(".tmp-") || name.starts_with(".topograsp-") {
                left.push(e.path());
            } else if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            }
        }
    }
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

fn setup(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("exp.toml"), EXPERIMENT).unwrap();
}

#[test]
fn issue16_run_killed_anywhere_resumes_with_identical_results() {
    let started = Instant::now();
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    setup(&reference);
    let gaps = reference_gaps(&reference);
    let expected = comparable(&reference.join("out"));

    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut kills = [0usize; PHASES.len()];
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
                    (0..PHASES.len()).min_by_key(|&p| kills[p]).unwrap()
                } else {
                    rng.random_range(0..PHASES.len())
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
            match run_until(run_cmd(&dir), Some(m), &mut log) {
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
        let report = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert!(report.trim_end().ends_with("</html>"));
        check_clean(&out);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // a killed run never leaves an artifact that the next one finds damaged
    let warnings: Vec<&String> = log.iter().filter(|l| l.starts_with("warning: ")).collect();
    assert!(warnings.is_empty(), "{warnings:?}");
    eprintln!(
        "{} kills in {chains} chains ({}), {:.1} s",
        kills.iter().sum::<usize>(),
        PHASES
            .iter()
            .zip(kills)
            .map(|(p, k)| format!("{p} {k}"))
            .collect::<Vec<_>>()
            .join(", "),
        started.elapsed().as_secs_f64()
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

/// The files of an artifact folder, sorted, relative names with `/`.
fn files_of(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            } else {
                let rel = e.path().strip_prefix(dir).unwrap().to_path_buf();
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out.sort();
    out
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

fn tg(args: &[&str]) -> Command {
    let mut c = Command::new(bin());
    c.args(args);
    c
}

fn timed_ok(cmd: Command) -> Duration {
    let t = Instant::now();
    let mut log = Vec::new();
    let Ended::Exited(status, stderr) = run_until(cmd, None, &mut log) else {
        unreachable!()
    };
    assert!(status.success(), "{stderr:?}");
    t.elapsed()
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
