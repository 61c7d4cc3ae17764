//! Shards: splitting a stage's work units over N independent processes (or machines, or Ray
//! tasks) that share nothing but an output folder.
//!
//! A [`Shard`] is "K of N" (1-based, written `K/N`). Every sharded command first lists its
//! work units in one stable order that depends only on its inputs, never on the machine, the
//! thread count or the number of shards: a synth split's scenes by scene index, a grid batch's
//! scenes in the order [`crate::scenes`] gives them (positives then negatives, by file name;
//! a synth manifest's scene order), a feature extraction's grids in dataset row order, and an
//! experiment stage's units in the engine's loop order (roles, then feature sets; runs in the
//! experiment's feature set x learner order, then folds).
//!
//! **Ownership is round robin:** shard K of N owns the units at positions
//! `K-1, K-1+N, K-1+2N, ...` ([`Shard::owns`]). Round robin rather than contiguous blocks
//! because neighbouring units tend to cost alike (one learner's folds, one feature set's
//! learners): interleaving gives every shard a similar mix, and ownership needs no unit count.
//! With more shards than units some shards own nothing, which is fine (they finish at once).
//!
//! Shard outputs are ordinary outputs of the same formats (a synth folder, a grid dataset, a
//! feature file, content-addressed cache artifacts); [`crate::merge`] (stand-alone commands)
//! and [`crate::engine::merge`] (experiments) assemble them into the bytes one process writes.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// One shard of a sharded job: `index` of `count`, 1-based (`1/1` is the whole job).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Shard {
    /// K, in `1..=count`.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

/// Why a `K/N` text is not a shard.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("shard {text}: {problem}")]
pub struct ShardParseError {
    /// The text as given.
    pub text: String,
    /// What is wrong with it.
    pub problem: String,
}

impl Shard {
    /// The whole job in one shard (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count`; the error (as [`FromStr`]'s) when `index` is not in
    /// `1..=count`.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardParseError> {
        let text = format!("{index}/{count}");
        if count == 0 {
            return Err(ShardParseError {
                text,
                problem: "N must be at least 1".into(),
            });
        }
        if index == 0 || index > count {
            return Err(ShardParseError {
                text,
                problem: "K must be 1..=N".into(),
            });
        }
        Ok(Shard { index, count })
    }

    /// Whether this shard owns the unit at `position` (0-based) of the stable unit order:
    /// round robin, `position % count == index - 1`.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }

    /// The positions this shard owns among `total` units, in order.
    pub fn positions(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index - 1..total).step_by(self.count)
    }

    /// How many of `total` units this shard owns.
    pub fn len_of(&self, total: usize) -> usize {
        total.saturating_sub(self.index - 1).div_ceil(self.count)
    }

    /// The shard owning `position`.
    pub fn owner_of(position: usize, count: usize) -> Shard {
        Shard {
            index: position % count + 1,
            count,
        }
    }

    /// Every shard of `count`, 1 to N.
    pub fn all(count: usize) -> impl Iterator<Item = Shard> {
        (1..=count).map(move |index| Shard { index, count })
    }

    /// `K/N` as a file-name part: `2of3`.
    pub fn file_part(&self) -> String {
        format!("{}of{}", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardParseError;

    /// Parses `K/N` (1-based K of N shards, e.g. `2/3`).
    fn from_str(s: &str) -> Result<Shard, ShardParseError> {
        let bad = |problem: &str| ShardParseError {
            text: s.to_string(),
            problem: problem.to_string(),
        };
        let Some((k, n)) = s.split_once('/') else {
            return Err(bad("expected K/N, e.g. 2/3 (shard K of N, K = 1..=N)"));
        };
        let parse = |part: &str, what: &str| {
            part.trim().parse::<usize>().map_err(|_| {
                bad(&format!(
                    "{what} {:?} is not a whole number; expected K/N, e.g. 2/3",
                    part.trim()
                ))
            })
        };
        let (index, count) = (parse(k, "K")?, parse(n, "N")?);
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(bad("K must be 1..=N"));
        }
        Ok(Shard { index, count })
    }
}

impl TryFrom<String> for Shard {
    type Error = ShardParseError;
    fn try_from(s: String) -> Result<Shard, ShardParseError> {
        s.parse()
    }
}

impl From<Shard> for String {
    fn from(s: Shard) -> String {
        s.to_string()
    }
}

/// The stages of an experiment that shard ([`crate::engine::run_stage_shard`]), in run order.
/// The results stage is not one: it is cheap, and [`crate::engine::merge`] runs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    /// The point clouds: a synth source's generation, one unit per block of
    /// `SYNTH_BLOCK_SCENES` (32) scenes of each split; other sources are read where they are
    /// and have no unit.
    Data,
    /// One grid dataset per role (`train`, and `test` with a separate test set).
    Grids,
    /// One feature matrix per (role, feature set).
    Features,
    /// One model per (feature set, learner, parameter set, fold).
    Models,
    /// With `[grasp_benchmark]`: the heuristic's benchmark, then one per selected run.
    Grasps,
}

impl Stage {
    /// Every stage, in run order.
    pub const ALL: [Stage; 5] = [
        Stage::Data,
        Stage::Grids,
        Stage::Features,
        Stage::Models,
        Stage::Grasps,
    ];

    /// The name on the command line: `data`, `grids`, `features`, `models`, `grasps`.
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Data => "data",
            Stage::Grids => "grids",
            Stage::Features => "features",
            Stage::Models => "models",
            Stage::Grasps => "grasps",
        }
    }

    /// The cache folder (and `results.json` cache-log stage) of its artifacts.
    pub fn cache_stage(self) -> &'static str {
        match self {
            Stage::Data => "clouds",
            other => other.as_str(),
        }
    }

    /// The stages before this one.
    pub fn before(self) -> impl Iterator<Item = Stage> {
        Stage::ALL.into_iter().take_while(move |s| *s != self)
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a text is not a stage.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown stage {text:?}; expected one of data, grids, features, models, grasps{}", .suggestion.map(|s| format!(" (did you mean {s}?)")).unwrap_or_default())]
pub struct StageParseError {
    /// The text as given.
    pub text: String,
    /// The nearest stage name, if any is near.
    pub suggestion: Option<&'static str>,
}

impl FromStr for Stage {
    type Err = StageParseError;

    /// A stage by name; `synth` names `data`, `grasp-benchmark` (or `grasp_benchmark`) `grasps`.
    fn from_str(s: &str) -> Result<Stage, StageParseError> {
        let t = s.trim().to_ascii_lowercase().replace('_', "-");
        let alias = match t.as_str() {
            "synth" | "clouds" => Some(Stage::Data),
            "grasp-benchmark" => Some(Stage::Grasps),
            _ => None,
        };
        if let Some(a) = alias.or_else(|| Stage::ALL.into_iter().find(|x| x.as_str() == t)) {
            return Ok(a);
        }
        let names: Vec<&'static str> = Stage::ALL.iter().map(|x| x.as_str()).collect();
        Err(StageParseError {
            text: s.to_string(),
            suggestion: topograsp_learn::did_you_mean(&t, &names),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_of_n_parses_and_prints_back() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!(s.to_string(), "2/3");
        assert_eq!(s.file_part(), "2of3");
        assert_eq!(" 1 / 1 ".trim().parse::<Shard>().unwrap(), Shard::WHOLE);
        assert_eq!(
            serde_json::to_string(&s).unwrap(),
            "\"2/3\"",
            "JSON holds the text"
        );
        assert_eq!(serde_json::from_str::<Shard>("\"2/3\"").unwrap(), s);
    }

    #[test]
    fn bad_shards_say_what_is_expected() {
        let e = |t: &str| t.parse::<Shard>().unwrap_err().to_string();
        assert_eq!(e("0/3"), "shard 0/3: K must be 1..=N");
        assert_eq!(e("4/3"), "shard 4/3: K must be 1..=N");
        assert_eq!(e("1/0"), "shard 1/0: N must be at least 1");
        assert_eq!(
            e("3"),
            "shard 3: expected K/N, e.g. 2/3 (shard K of N, K = 1..=N)"
        );
        assert_eq!(
            e("a/3"),
            "shard a/3: K \"a\" is not a whole number; expected K/N, e.g. 2/3"
        );
        assert_eq!(
            e("1/-2"),
            "shard 1/-2: N \"-2\" is not a whole number; expected K/N, e.g. 2/3"
        );
        assert_eq!(
            Shard::new(0, 2).unwrap_err().to_string(),
            "shard 0/2: K must be 1..=N"
        );
        assert!(serde_json::from_str::<Shard>("\"5/2\"").is_err());
    }

    #[test]
    fn stages_parse_by_name_and_alias_with_a_did_you_mean() {
        for s in Stage::ALL {
            assert_eq!(s.as_str().parse::<Stage>().unwrap(), s);
        }
        assert_eq!("synth".parse::<Stage>().unwrap(), Stage::Data);
        assert_eq!("grasp_benchmark".parse::<Stage>().unwrap(), Stage::Grasps);
        assert_eq!(Stage::Data.cache_stage(), "clouds");
        assert_eq!(
            Stage::Models.before().collect::<Vec<_>>(),
            [Stage::Data, Stage::Grids, Stage::Features]
        );
        assert_eq!(
            "modles".parse::<Stage>().unwrap_err().to_string(),
            "unknown stage \"modles\"; expected one of data, grids, features, models, grasps \
             (did you mean models?)"
        );
        assert_eq!(
            "x".parse::<Stage>().unwrap_err().to_string(),
            "unknown stage \"x\"; expected one of data, grids, features, models, grasps"
        );
    }

    #[test]
    fn ownership_is_round_robin_and_covers_every_position_once() {
        let s = Shard::new(2, 3).unwrap();
        let owned: Vec<usize> = (0..10).filter(|&p| s.owns(p)).collect();
        assert_eq!(owned, [1, 4, 7]);
        assert_eq!(s.positions(10).collect::<Vec<_>>(), [1, 4, 7]);
        assert_eq!(s.len_of(10), 3);
        assert_eq!(s.len_of(1), 0, "more shards than units: an empty shard");
        for n in 1..6 {
            for total in 0..12 {
                let mut seen = vec![0; total];
                for sh in Shard::all(n) {
                    for p in sh.positions(total) {
                        assert!(sh.owns(p));
                        assert_eq!(Shard::owner_of(p, n), sh);
                        seen[p] += 1;
                    }
                }
                assert!(seen.iter().all(|&c| c == 1), "n {n} total {total}");
            }
        }
    }
}
