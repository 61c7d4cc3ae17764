//! The workspace's shape, checked (issue 12): imports go one way between the rooms (top-level
//! modules) of every crate, no source file holds two topics (~800 lines, its own tests
//! excluded), and `topograsp-features` does not depend on the learners.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Known exceptions, each to be removed by the work that owns it. Imports among the rooms listed
/// for a crate are ignored; every other import is checked. Nothing may be added here without an
/// issue. None is left: issue 15's synth circle and long `scene.rs` were split up, and the
/// planner's `search` / `compat` circle of issue 20 was broken by issue 21 (both import the
/// shared `choice`, and `planner` imports both). No file is exempt from the length check.
const KNOWN_CIRCLES: &[(&str, &[&str])] = &[];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without its `#[cfg(test)] mod tests` and without comments.
fn code_of(text: &str) -> String {
    let body = text.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
    body.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn crates() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(workspace().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    v
}

/// Room -> the rooms it names as `crate::ROOM`.
fn room_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(src).unwrap();
        let room = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if room == "lib" || room == "main" {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(f).unwrap());
        let deps = g.entry(room.clone()).or_default();
        let mut rest = code.as_str();
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + 7..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                .collect();
            if !name.is_empty() && name != room {
                deps.insert(name);
            }
        }
    }
    let rooms: BTreeSet<String> = g.keys().cloned().collect();
    for deps in g.values_mut() {
        deps.retain(|d| rooms.contains(d));
    }
    g
}

fn find_cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        n: &str,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == n) {
            let mut c = stack[i..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        stack.push(n.to_string());
        for d in &g[n] {
            if let Some(c) = visit(g, d, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for n in g.keys() {
        if let Some(c) = visit(g, n, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_import_circle_crosses_a_room() {
    for src in crates() {
        let mut g = room_graph(&src);
        let name = src.parent().unwrap().file_name().unwrap().to_string_lossy();
        for (krate, rooms) in KNOWN_CIRCLES {
            if *krate == name {
                for (room, deps) in g.iter_mut() {
                    if rooms.contains(&room.as_str()) {
                        deps.retain(|d| !rooms.contains(&d.as_str()));
                    }
                }
            }
        }
        assert_eq!(find_cycle(&g), None, "an import circle in {name}");
    }
    // the detector itself finds a circle
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    g.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "a".into()])
    );
}

#[test]
fn no_source_file_holds_two_topics() {
    for src in crates() {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let lines = text
                .split("#[cfg(test)]\nmod tests")
                .next()
                .unwrap()
                .lines()
                .count();
            let with_tests = text.lines().count();
            assert!(
                with_tests <= 820,
                "{} has {with_tests} lines ({lines} without its tests): split it by topic",
                f.display()
            );
        }
    }
}

#[test]
fn features_do_not_depend_on_the_learners() {
    let toml =
        std::fs::read_to_string(workspace().join("crates/topograsp-features/Cargo.toml")).unwrap();
    assert!(!toml.contains("topograsp-learn"), "{toml}");
    assert!(toml.contains("topograsp-data"));
}
