//! The checker of experiment files: errors that name the key (`table.key`), its line and what
//! is accepted, with a did-you-mean; and paths relative to the file.

use std::path::{Path, PathBuf};

use super::raw::*;
use crate::error::{PipelineError, Result};

use topograsp_learn::did_you_mean;

pub(super) fn suggestion(word: &str, candidates: &[&str]) -> String {
    match did_you_mean(word, candidates) {
        Some(c) => format!("; did you mean `{c}`?"),
        None => String::new(),
    }
}

/// The 1-based line where `key` is set (`key =`, `key.`, or a `[table]`/`[[table]]` header),
/// looked for from the header of its top-level table on when there is one (so
/// `grasp_benchmark.preset` is not found in `[data]`'s `synth = { preset = ... }`).
pub(super) fn line_of(text: &str, key: &str) -> Option<usize> {
    let last = key.rsplit('.').next().unwrap_or(key);
    let start = match key.split_once('.') {
        Some((table, _)) => text
            .lines()
            .position(|l| {
                let t = l.trim();
                t == format!("[{table}]") || t == format!("[[{table}]]")
            })
            .unwrap_or(0),
        None => 0,
    };
    text.lines()
        .enumerate()
        .skip(start)
        .find(|(_, l)| {
            let t = l.trim_start();
            let t = t.trim_start_matches('[').trim_start_matches('{');
            if let Some(rest) = t.strip_prefix(last) {
                let rest = rest.trim_start();
                rest.starts_with('=') || rest.starts_with('.') || rest.starts_with(']')
            } else {
                // inline tables: `x = { key = ... }`
                l.contains(&format!("{{ {last} ")) || l.contains(&format!(", {last} "))
            }
        })
        .map(|(i, _)| i + 1)
}

pub(super) struct Checker<'a> {
    pub(super) path: &'a Path,
    pub(super) text: &'a str,
}

impl Checker<'_> {
    pub(super) fn err(&self, key: &str, message: String) -> PipelineError {
        let at = match line_of(self.text, key) {
            Some(l) => format!("line {l}: "),
            None => String::new(),
        };
        PipelineError::Config {
            path: self.path.to_path_buf(),
            message: format!("{at}{message}"),
        }
    }

    pub(super) fn keys(&self, table: &toml::Table, prefix: &str, known: &[&str]) -> Result<()> {
        for k in table.keys() {
            if !known.contains(&k.as_str()) {
                let full = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                let where_ = if prefix.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in [{prefix}]")
                };
                return Err(self.err(
                    &full,
                    format!(
                        "unknown key `{full}`{}; known keys {where_}: {}",
                        suggestion(k, known),
                        known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    pub(super) fn sub<'t>(&self, table: &'t toml::Table, key: &str) -> Option<&'t toml::Table> {
        table.get(key).and_then(|v| v.as_table())
    }

    /// Walks every table checking its keys (before typed parsing, for better messages).
    pub(super) fn walk(&self, top: &toml::Table) -> Result<()> {
        self.keys(top, "", TOP_KEYS)?;
        for (name, known) in [("data", DATA_KEYS), ("test", TEST_KEYS)] {
            if let Some(t) = self.sub(top, name) {
                self.keys(t, name, known)?;
                if let Some(s) = self.sub(t, "synth") {
                    self.keys(s, &format!("{name}.synth"), SYNTH_KEYS)?;
                }
                if let Some(c) = self.sub(t, "camera") {
                    self.keys(c, &format!("{name}.camera"), CAMERA_KEYS)?;
                }
            }
        }
        if let Some(t) = self.sub(top, "grid") {
            self.keys(t, "grid", GRID_KEYS)?;
        }
        if let Some(t) = self.sub(top, "inner_cv") {
            self.keys(t, "inner_cv", INNER_CV_KEYS)?;
        }
        if let Some(t) = self.sub(top, "augment") {
            self.keys(t, "augment", AUGMENT_KEYS)?;
        }
        if let Some(t) = self.sub(top, "features") {
            self.keys(t, "features", FEATURES_KEYS)?;
            if let Some(sets) = t.get("sets").and_then(|v| v.as_array()) {
                for s in sets {
                    if let Some(st) = s.as_table() {
                        self.keys(st, "features.sets", SET_KEYS)?;
                    }
                }
            }
        }
        if let Some(t) = self.sub(top, "grasp_benchmark") {
            self.keys(t, "grasp_benchmark", GRASP_BENCHMARK_KEYS)?;
            if let Some(g) = self.sub(t, "gripper") {
                self.keys(g, "grasp_benchmark.gripper", GRIPPER_KEYS)?;
            }
        }
        if let Some(ls) = top.get("learner").and_then(|v| v.as_array()) {
            for l in ls {
                if let Some(lt) = l.as_table() {
                    self.keys(lt, "learner", LEARNER_KEYS)?;
                }
            }
        }
        Ok(())
    }

    pub(super) fn choice<'c>(
        &self,
        key: &str,
        value: &str,
        allowed: &[&'c str],
    ) -> Result<&'c str> {
        allowed
            .iter()
            .find(|a| **a == value)
            .copied()
            .ok_or_else(|| {
                self.err(
                    key,
                    format!(
                        "bad value {value:?} for key `{key}`{}; expected one of {}",
                        suggestion(value, allowed),
                        allowed.join(", ")
                    ),
                )
            })
    }
}

pub(super) fn resolve(base: &Path, p: &Path) -> PathBuf {
    let joined = if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    };
    // drop `.` components: `dir/./x` -> `dir/x`
    let clean: PathBuf = joined
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect();
    if clean.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        clean
    }
}
