//! What the crash, full-disk and run-lock tests share: the small experiment, starting
//! `topograsp` with its stderr read line by line, killing it at a moment anchored on its plain
//! progress, and the checks of what a run leaves behind.
#![allow(dead_code)] // each test file uses its part

use std::io::{BufRead, BufReader};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use serde_json::Value;
use topograsp_pipeline::cache::{Cache, Key, Lookup};
use topograsp_pipeline::results::without_timing;

pub const EXPERIMENT: &str = r#"output = "out"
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

/// The phases of a run from its plain progress lines: its stages in the order they start (the
/// first word of `stage: grids train (40)`), then `finish`, which follows the last stage's end
/// (for `run`: the McNemar table, the planner model, results.json and .csv, report.html). A
/// stage added to the pipeline is a phase of its own with no change here.
pub fn phases_of(lines: &[String]) -> Vec<String> {
    let mut phases: Vec<String> = Vec::new();
    for line in lines {
        if let Some(rest) = line.strip_prefix("stage: ") {
            let name = rest.split([' ', '(']).next().unwrap().to_string();
            if !phases.contains(&name) {
                phases.push(name);
            }
        }
    }
    phases.push("finish".into());
    phases
}

pub fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("topograsp")
}

/// Starts `cmd` with stderr piped; its lines arrive on the channel until it ends.
pub fn start(mut cmd: Command) -> (Child, Receiver<String>) {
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

pub fn run_cmd(dir: &Path) -> Command {
    let mut c = Command::new(bin());
    c.current_dir(dir)
        .args(["run", "exp.toml", "--progress", "plain"]);
    c
}

/// Follows a run's phase (an index into [`phases_of`]'s list) through its progress lines.
pub struct Tracker<'a> {
    phases: &'a [String],
    phase: Option<usize>,
    lines: usize,
}

impl<'a> Tracker<'a> {
    pub fn new(phases: &'a [String]) -> Self {
        Tracker {
            phases,
            phase: None,
            lines: 0,
        }
    }

    /// The phase and the line number inside it of an anchor line; `None` for other lines
    /// (warnings, the ends of other stages, anything before the first stage).
    pub fn see(&mut self, line: &str) -> Option<(usize, usize)> {
        let finish = self.phases.len() - 1;
        if let Some(rest) = line.strip_prefix("stage: ") {
            let name = rest.split([' ', '(']).next().unwrap();
            let i = self
                .phases
                .iter()
                .position(|p| p == name)
                .unwrap_or_else(|| panic!("a stage the uninterrupted run did not show: {line:?}"));
            if self.phase != Some(i) {
                self.phase = Some(i);
                self.lines = 0;
            }
        } else if line == "stage done" && finish > 0 && self.phase == Some(finish - 1) {
            self.phase = Some(finish);
            self.lines = 0;
        } else if line == "stage done"
            || line.starts_with("warning: ")
            || self.phase == Some(finish)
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
pub struct Moment {
    pub phase: usize,
    pub line: usize,
    pub delay: Duration,
}

/// How a started process ended.
pub enum Ended {
    /// Killed in this phase (the phase of the last anchor seen).
    Killed(usize),
    /// It exited by itself, with its stderr.
    Exited(std::process::ExitStatus, Vec<String>),
}

/// Runs `cmd`; kills it at `moment` (of `phases`) unless it ends first. Every stderr line goes
/// to `log`.
pub fn run_until(
    cmd: Command,
    moment: Option<(Moment, &[String])>,
    log: &mut Vec<String>,
) -> Ended {
    let (mut child, rx) = start(cmd);
    let Some((m, phases)) = moment else {
        return wait_for_end(child, rx, log);
    };
    let mut tracker = Tracker::new(phases);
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
    wait_for_end(child, rx, log)
}

/// Waits for `child` to end; its remaining stderr lines go to `log` and into the answer.
fn wait_for_end(mut child: Child, rx: Receiver<String>, log: &mut Vec<String>) -> Ended {
    let status = child.wait().unwrap();
    let rest: Vec<String> = rx.iter().collect();
    log.extend(rest.iter().cloned());
    Ended::Exited(status, rest)
}

/// report.html of a finished run with what depends on timing masked, so that two runs of the
/// same work compare equal: the cells of the results table's timing columns (a header ending
/// in "(s)" or "(&micro;s)"), the paragraph of the planner pick (the run with the lowest
/// measured cost per window) and the total time.
pub fn comparable_report(out: &Path) -> String {
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let cut = |html: &str, from: &str, to: &str| -> (usize, usize) {
        let a = html
            .find(from)
            .unwrap_or_else(|| panic!("no {from:?} in report.html"));
        let b = a + html[a..].find(to).expect("its end") + to.len();
        (a, b)
    };
    let (a, b) = cut(&html, "<p class=\"pick\">", "</p>");
    let html = format!("{}<p class=\"pick\">(masked)</p>{}", &html[..a], &html[b..]);
    let (a, b) = cut(&html, "<table", "</table>");
    let table = &html[a..b];
    let head = table.split("</thead>").next().unwrap();
    let mut heads: Vec<&str> = head.split("</th>").collect();
    heads.pop(); // after the last header
    let timing: Vec<bool> = heads
        .iter()
        .map(|h| h.ends_with("(s)") || h.ends_with("(&micro;s)"))
        .collect();
    assert!(
        timing.iter().any(|t| *t),
        "no timing column in report.html's results table"
    );
    let mut masked = String::new();
    for (k, row) in table.split("<tr>").enumerate() {
        if k > 0 {
            masked.push_str("<tr>");
        }
        let mut cells = row.split("<td");
        masked.push_str(cells.next().unwrap());
        for (c, cell) in cells.enumerate() {
            masked.push_str("<td");
            match (timing.get(c), cell.find('>'), cell.find("</td>")) {
                (Some(true), Some(open), Some(close)) => {
                    masked.push_str(&cell[..=open]);
                    masked.push_str("(masked)");
                    masked.push_str(&cell[close..]);
                }
                _ => masked.push_str(cell),
            }
        }
    }
    let html = format!("{}{masked}{}", &html[..a], &html[b..]);
    let (a, b) = cut(&html, "Total time ", " s.");
    format!("{}Total time (masked) s.{}", &html[..a], &html[b..])
}

/// The results of a finished run, as compared: results.json without timings, the cache log,
/// the entry point and the (timing-dependent) planner pick, pretty-printed; results.csv
/// without its `*_seconds` columns.
pub fn comparable(out: &Path) -> (String, String) {
    let v: Value = serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap())
        .expect("results.json is JSON");
    let json = serde_json::to_string_pretty(&without_timing(v)).unwrap();
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    // Cells are cut from the right up to `params` (the last column that may hold a comma), so
    // every later column, named by the header, is a cell of its own.
    let header: Vec<&str> = csv
        .lines()
        .next()
        .expect("results.csv has a header")
        .split(',')
        .collect();
    let params = header
        .iter()
        .position(|h| *h == "params")
        .expect("a params column");
    let tail = header.len() - params - 1;
    let timing: Vec<bool> = header[params + 1..]
        .iter()
        .map(|h| h.ends_with("_seconds"))
        .collect();
    assert!(
        timing.iter().any(|t| *t),
        "no *_seconds column in {header:?}"
    );
    let mut lines = Vec::new();
    for line in csv.lines() {
        let mut cut: Vec<&str> = line.rsplitn(tail + 1, ',').collect();
        cut.reverse();
        assert_eq!(cut.len(), tail + 1, "{line}");
        let mut kept = vec![cut[0]];
        kept.extend(
            cut[1..]
                .iter()
                .zip(&timing)
                .filter(|(_, t)| !**t)
                .map(|(c, _)| *c),
        );
        lines.push(kept.join(","));
    }
    (json, lines.join("\n"))
}

/// What a kill may leave: temporary folders (`.tmp-*`) and files (`.topograsp-*.tmp`), which
/// nothing takes for complete; every other artifact folder passes its manifest's check, and
/// every JSON file of the output folder parses.
pub fn check_leftovers(out: &Path) {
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
pub fn check_clean(out: &Path) {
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

pub fn setup(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("exp.toml"), EXPERIMENT).unwrap();
}

pub fn copy_dir(from: &Path, to: &Path) {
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
pub fn files_of(dir: &Path) -> Vec<String> {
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

pub fn tg(args: &[&str]) -> Command {
    let mut c = Command::new(bin());
    c.args(args);
    c
}

pub fn timed_ok(cmd: Command) -> Duration {
    let t = Instant::now();
    let mut log = Vec::new();
    let Ended::Exited(status, stderr) = run_until(cmd, None, &mut log) else {
        unreachable!()
    };
    assert!(status.success(), "{stderr:?}");
    t.elapsed()
}
