//! What the learn crate's benches and examples share, so none carries its own copy: the one
//! generator of their synthetic labelled data (each target picks a [`Recipe`]) and the process's
//! CPU time. A bench includes it as `mod common;`, an example as
//! `#[path = "../benches/common/mod.rs"] mod common;`.
//!
//! The recipes reproduce, value for value, the data each target generated with its own
//! generator before, so figures measured then (docs/benchmarks.md) stay comparable.

// Each target uses a part of it.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use topograsp_learn::Dataset;

/// Features per row: the thesis's size (the `all` feature set).
pub const D: usize = 343;

/// How a synthetic data set is drawn, row by row, from a seeded ChaCha8: the `informative`
/// columns (uniform in `range`), then the label's noise `u` (uniform in [-1, 1)), then the
/// other columns: `redundant` ones mixing informative ones (`mix(informative, column)`), the
/// rest noise (uniform in `range`). The label is +1 when `score(informative) + noise * u > 0`,
/// else -1 (like scikit-learn's `make_classification`: informative, redundant and noise
/// columns).
pub struct Recipe {
    /// Columns the label depends on (`D`: all of them, none redundant).
    pub informative: usize,
    /// Columns after the informative ones that mix them.
    pub redundant: usize,
    /// Where the informative and the noise columns lie.
    pub range: std::ops::Range<f64>,
    /// The label's score from the informative columns, before noise.
    pub score: fn(&[f64]) -> f64,
    /// The value of redundant column `k` from the informative columns.
    pub mix: fn(&[f64], usize) -> f64,
    /// The amplitude of the label's noise.
    pub noise: f64,
}

fn no_mix(_: &[f64], _: usize) -> f64 {
    unreachable!("a recipe without redundant columns mixes none")
}

/// Every column uniform in [-1, 1], the label from the first four (benches/predict.rs).
pub const UNIFORM: Recipe = Recipe {
    informative: D,
    redundant: 0,
    range: -1.0..1.0,
    score: |r| r[0] + 0.8 * r[1] - 0.6 * r[2] * r[3],
    mix: no_mix,
    noise: 0.3,
};

/// Every column uniform in [0, 1] (min-max scaled), the label from the first four
/// (examples/predict_cpu_time.rs).
pub const UNIFORM_MINMAX: Recipe = Recipe {
    informative: D,
    redundant: 0,
    range: 0.0..1.0,
    score: |r| r[0] + 0.8 * r[1] - 0.6 * r[2] * r[3] - 0.6,
    mix: no_mix,
    noise: 0.3,
};

/// 10 informative columns, 30 redundant, the rest noise, in [-1, 1] (benches/trees.rs).
pub const MIXED_10: Recipe = Recipe {
    informative: 10,
    redundant: 30,
    range: -1.0..1.0,
    score: |r| r[0] + 0.8 * r[1] - 0.6 * r[2] * r[3],
    mix: |r, k| 0.5 * r[k % 10] + 0.5 * r[(k + 3) % 10],
    noise: 0.3,
};

/// 12 informative columns, 48 redundant, the rest noise, in [-1, 1] (the thesis scales
/// features to [-1, 1]); noisier labels with a square term (benches/svm.rs).
pub const MIXED_12: Recipe = Recipe {
    informative: 12,
    redundant: 48,
    range: -1.0..1.0,
    score: |r| r[0] + 0.8 * r[1] - 0.6 * r[2] * r[3] + 0.4 * r[4] * r[4] - 0.2,
    mix: |r, k| 0.5 * r[k % 12] - 0.4 * r[(k + 5) % 12],
    noise: 0.5,
};

/// `n` rows of [`D`] features drawn by `recipe` with `seed`.
pub fn synthetic(recipe: &Recipe, n: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::with_capacity(n * D);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let inf: Vec<f64> = (0..recipe.informative)
            .map(|_| rng.random_range(recipe.range.clone()))
            .collect();
        let score = (recipe.score)(&inf) + recipe.noise * rng.random_range(-1.0..1.0);
        x.extend_from_slice(&inf);
        for k in recipe.informative..D {
            let v = if k < recipe.informative + recipe.redundant {
                (recipe.mix)(&inf, k)
            } else {
                rng.random_range(recipe.range.clone())
            };
            x.push(v);
        }
        y.push(if score > 0.0 { 1 } else { -1 });
    }
    Dataset::new(x, D, y).expect("valid synthetic data")
}

/// CPU seconds of this process so far (user + system, all threads, Linux `/proc/self/stat`;
/// 0 elsewhere), which a machine shared with other work disturbs far less than wall time.
pub fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / 100.0
}

/// The three load averages of `/proc/loadavg` (empty elsewhere).
pub fn load_average() -> String {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    load.split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}
