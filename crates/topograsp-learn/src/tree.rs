//! `tree`: a CART decision tree that chooses splits exactly as scikit-learn's
//! `DecisionTreeClassifier` (best split, thresholds at midpoints), only faster.
//!
//! | parameter           | default | range                                   | meaning |
//! |---------------------|---------|-----------------------------------------|---------|
//! | `criterion`         | gini    | gini \| entropy                          | impurity a split minimises |
//! | `max_depth`         | none    | none \| 1, 2, ...                        | deepest level (root = 0) |
//! | `min_samples_split` | 2       | >= 2                                    | rows a node needs to be split |
//! | `min_samples_leaf`  | 1       | >= 1                                    | rows each child must keep |
//! | `max_features`      | none    | none \| sqrt \| log2 \| n >= 1 \| 0 < f <= 1 | features examined per split |
//! | `seed`              | 0       | >= 0                                    | seed of the per-split feature sampling |
//!
//! **Same rules as scikit-learn.** Features are used as `f32` (scikit-learn converts `X` to
//! float32 too), two values closer than `1e-7` count as equal, a threshold lies at the midpoint
//! `a/2 + b/2` of two neighbouring distinct values (or at `a` when the midpoint rounds up to `b`),
//! a row goes left when `value <= threshold`, the impurity proxy is computed with scikit-learn's
//! formula, and among equally good splits the first one found wins (the lowest threshold of a
//! feature; between features, the first examined). A node becomes a leaf when pure, at
//! `max_depth`, below `min_samples_split` rows, or when no feature varies. Every valid split is
//! taken even when it does not lower the impurity (so XOR is learnt).
//!
//! **Known difference.** scikit-learn examines the features of each node in a random order even
//! when `max_features` is none, so between two features whose best splits are *exactly* equally
//! good its choice depends on `random_state`; here the lower feature index wins (deterministic,
//! independent of `seed`). With `max_features` below the feature count, the sampled features
//! differ from scikit-learn's (another random generator), as between two scikit-learn seeds.
//!
//! **Speed.** Row indices are sorted once per feature; each split partitions every feature's
//! sorted list stably into the two children (no sorting below the root), and the split search
//! and the partition of large nodes run over features in parallel.
//!
//! `predict_proba` is the fraction of +1 (training) rows in the leaf; `decision_function` is
//! `proba - 0.5` (a tie predicts -1, as scikit-learn).

use crate::flat::FlatCache;
use crate::params::{
    bad_value, parse_choice, parse_u64, parse_usize, unknown_param, ParamInfo, Params,
};
use crate::{Dataset, Learner, MatRef, Model, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The impurity a split minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Criterion {
    /// Gini impurity.
    #[default]
    Gini,
    /// Shannon entropy (bits).
    Entropy,
}

/// How many features each split examines.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum MaxFeatures {
    /// All features.
    #[default]
    All,
    /// `max(1, floor(sqrt(n_features)))`.
    Sqrt,
    /// `max(1, floor(log2(n_features)))`.
    Log2,
    /// This many (at most the feature count).
    Count(usize),
    /// `max(1, floor(f * n_features))`, `0 < f <= 1`.
    Fraction(f64),
}

impl MaxFeatures {
    /// The number of features for `d` features in total (1..=d).
    pub fn resolve(&self, d: usize) -> usize {
        let m = match *self {
            MaxFeatures::All => d,
            MaxFeatures::Sqrt => (d as f64).sqrt() as usize,
            MaxFeatures::Log2 => (d as f64).log2() as usize,
            MaxFeatures::Count(n) => n,
            MaxFeatures::Fraction(f) => (f * d as f64) as usize,
        };
        m.clamp(1, d)
    }

    /// As text (`none`, `sqrt`, `log2`, `12`, `0.5`).
    pub fn text(&self) -> String {
        match self {
            MaxFeatures::All => "none".into(),
            MaxFeatures::Sqrt => "sqrt".into(),
            MaxFeatures::Log2 => "log2".into(),
            MaxFeatures::Count(n) => n.to_string(),
            MaxFeatures::Fraction(f) => format!("{f:?}"),
        }
    }

    /// Parses `none | sqrt | log2 | integer >= 1 | fraction in (0, 1]`.
    pub fn parse(learner: &str, name: &str, value: &str) -> Result<Self> {
        const EXPECTED: &str = "none | sqrt | log2 | a whole number >= 1 | a fraction 0 < f <= 1";
        Ok(match value {
            "none" | "all" => MaxFeatures::All,
            "sqrt" => MaxFeatures::Sqrt,
            "log2" => MaxFeatures::Log2,
            v if v.contains('.') || v.contains('e') => match v.parse::<f64>() {
                Ok(f) if f > 0.0 && f <= 1.0 => MaxFeatures::Fraction(f),
                _ => return Err(bad_value(learner, name, value, EXPECTED)),
            },
            v => match v.parse::<usize>() {
                Ok(n) if n >= 1 => MaxFeatures::Count(n),
                _ => return Err(bad_value(learner, name, value, EXPECTED)),
            },
        })
    }
}

/// Parameters of `tree` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeParams {
    /// Split criterion (default gini).
    pub criterion: Criterion,
    /// Deepest level; `None` = grow until pure (default).
    pub max_depth: Option<usize>,
    /// Rows a node needs to be split (default 2).
    pub min_samples_split: usize,
    /// Rows each child must keep (default 1).
    pub min_samples_leaf: usize,
    /// Features examined per split (default all).
    pub max_features: MaxFeatures,
    /// Seed of the feature sampling (default 0).
    pub seed: u64,
}

impl Default for TreeParams {
    fn default() -> Self {
        Self {
            criterion: Criterion::Gini,
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            max_features: MaxFeatures::All,
            seed: 0,
        }
    }
}

/// The parameter descriptions shared by `tree` and `forest` (`max_features` default differs).
pub(crate) fn describe_tree_params(max_features_default: &str) -> Vec<ParamInfo> {
    vec![
        ParamInfo {
            name: "criterion",
            default: "gini".into(),
            range: "gini | entropy",
            meaning: "impurity that a split minimises",
        },
        ParamInfo {
            name: "max_depth",
            default: "none".into(),
            range: "none | >= 1",
            meaning: "deepest level of a tree (root = 0); none grows until leaves are pure",
        },
        ParamInfo {
            name: "min_samples_split",
            default: "2".into(),
            range: ">= 2",
            meaning: "rows a node needs to be split",
        },
        ParamInfo {
            name: "min_samples_leaf",
            default: "1".into(),
            range: ">= 1",
            meaning: "rows each child of a split must keep",
        },
        ParamInfo {
            name: "max_features",
            default: max_features_default.into(),
            range: "none | sqrt | log2 | n >= 1 | 0 < f <= 1",
            meaning: "features examined per split, drawn at random when fewer than all",
        },
        ParamInfo {
            name: "seed",
            default: "0".into(),
            range: ">= 0",
            meaning: "seed of the random choices",
        },
    ]
}

impl TreeParams {
    /// Sets one of the shared tree parameters; `Ok(false)` when `name` is not one of them.
    pub(crate) fn set_shared(&mut self, learner: &str, name: &str, value: &str) -> Result<bool> {
        match name {
            "criterion" => {
                self.criterion = match parse_choice(learner, name, value, &["gini", "entropy"])? {
                    "gini" => Criterion::Gini,
                    _ => Criterion::Entropy,
                }
            }
            "max_depth" => {
                self.max_depth = if value == "none" {
                    None
                } else {
                    Some(parse_usize(
                        learner,
                        name,
                        value,
                        "none or a whole number >= 1",
                        |v| v >= 1,
                    )?)
                }
            }
            "min_samples_split" => {
                self.min_samples_split =
                    parse_usize(learner, name, value, "a whole number >= 2", |v| v >= 2)?
            }
            "min_samples_leaf" => {
                self.min_samples_leaf =
                    parse_usize(learner, name, value, "a whole number >= 1", |v| v >= 1)?
            }
            "max_features" => self.max_features = MaxFeatures::parse(learner, name, value)?,
            "seed" => self.seed = parse_u64(learner, name, value)?,
            _ => return Ok(false),
        }
        Ok(true)
    }

    pub(crate) fn shared_values(&self) -> Vec<(String, String)> {
        vec![
            (
                "criterion".into(),
                match self.criterion {
                    Criterion::Gini => "gini",
                    Criterion::Entropy => "entropy",
                }
                .into(),
            ),
            (
                "max_depth".into(),
                self.max_depth.map_or("none".to_string(), |d| d.to_string()),
            ),
            (
                "min_samples_split".into(),
                self.min_samples_split.to_string(),
            ),
            ("min_samples_leaf".into(), self.min_samples_leaf.to_string()),
            ("max_features".into(), self.max_features.text()),
            ("seed".into(), self.seed.to_string()),
        ]
    }

    /// Checks the values that `set` cannot (struct built in code).
    pub(crate) fn validate(&self, learner: &str, d: usize) -> Result<()> {
        if self.min_samples_split < 2 {
            return Err(bad_value(
                learner,
                "min_samples_split",
                &self.min_samples_split.to_string(),
                "a whole number >= 2",
            ));
        }
        if self.min_samples_leaf < 1 {
            return Err(bad_value(
                learner,
                "min_samples_leaf",
                "0",
                "a whole number >= 1",
            ));
        }
        if self.max_depth == Some(0) {
            return Err(bad_value(
                learner,
                "max_depth",
                "0",
                "none or a whole number >= 1",
            ));
        }
        match self.max_features {
            MaxFeatures::Count(n) if n == 0 || n > d => Err(bad_value(
                learner,
                "max_features",
                &n.to_string(),
                &format!("at most the {d} features of the data"),
            )),
            MaxFeatures::Fraction(f) if !(f > 0.0 && f <= 1.0) => Err(bad_value(
                learner,
                "max_features",
                &f.to_string(),
                "a fraction 0 < f <= 1",
            )),
            _ => Ok(()),
        }
    }
}

impl Params for TreeParams {
    const LEARNER: &'static str = "tree";

    fn describe() -> Vec<ParamInfo> {
        describe_tree_params("none")
    }

    fn set(&mut self, name: &str, value: &str) -> Result<()> {
        if self.set_shared(Self::LEARNER, name, value)? {
            Ok(())
        } else {
            Err(unknown_param::<Self>(name))
        }
    }

    fn values(&self) -> Vec<(String, String)> {
        self.shared_values()
    }
}

impl Learner for TreeParams {
    type Fitted = TreeModel;

    fn fit(&self, data: &Dataset) -> Result<TreeModel> {
        data.check_trainable()?;
        self.validate(Self::LEARNER, data.n_features())?;
        let pre = Presorted::new(data);
        let weights = vec![1.0; data.n_rows()];
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        Ok(build(&pre, &weights, self, &mut rng, true))
    }
}

/// One node of a fitted tree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Split feature (`u32::MAX` for a leaf).
    pub feature: u32,
    /// Rows with `value <= threshold` go left.
    pub threshold: f64,
    /// Left child index.
    pub left: u32,
    /// Right child index.
    pub right: u32,
    /// Weighted fraction of +1 training rows in the node.
    pub proba: f64,
}

/// A fitted decision tree: nodes in an array, the root first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TreeModel {
    n_features: usize,
    nodes: Vec<Node>,
    /// The nodes packed for prediction, built on first use.
    #[serde(skip)]
    flat: FlatCache,
}

impl TreeModel {
    /// The nodes (root = index 0).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Number of leaves.
    pub fn n_leaves(&self) -> usize {
        self.nodes.iter().filter(|n| n.feature == u32::MAX).count()
    }

    /// Depth (a lone leaf has depth 0).
    pub fn depth(&self) -> usize {
        fn rec(nodes: &[Node], i: usize) -> usize {
            let n = nodes[i];
            if n.feature == u32::MAX {
                0
            } else {
                1 + rec(nodes, n.left as usize).max(rec(nodes, n.right as usize))
            }
        }
        rec(&self.nodes, 0)
    }

    /// Checks the structure (for models read from files): children after their parent and in
    /// range, split features in range, probabilities in [0, 1].
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.nodes.is_empty() {
            return Err("a tree without nodes".into());
        }
        let n = self.nodes.len();
        for (i, node) in self.nodes.iter().enumerate() {
            if !(0.0..=1.0).contains(&node.proba) {
                return Err(format!("node {i} has probability {}", node.proba));
            }
            if node.feature == u32::MAX {
                continue;
            }
            let (l, r) = (node.left as usize, node.right as usize);
            if node.feature as usize >= self.n_features || l <= i || r <= i || l >= n || r >= n {
                return Err(format!("node {i} has an invalid split or children"));
            }
        }
        Ok(())
    }

    /// Leaf probability for one row (no checks): the node-by-node walk, kept as the reference
    /// the packed walk of [`crate::flat`] is tested against.
    #[cfg(test)]
    pub(crate) fn proba_row(&self, row: &[f64]) -> f64 {
        let mut i = 0usize;
        loop {
            let n = &self.nodes[i];
            if n.feature == u32::MAX {
                return n.proba;
            }
            // Compare as scikit-learn: the feature as float32, widened to the f64 threshold.
            let v = row[n.feature as usize] as f32 as f64;
            i = if v <= n.threshold {
                n.left as usize
            } else {
                n.right as usize
            };
        }
    }

    fn probas(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        x.check_finite()?;
        Ok(self
            .flat
            .get(std::slice::from_ref(self), self.n_features)
            .mean_probas(x))
    }
}

impl Model for TreeModel {
    fn n_features(&self) -> usize {
        self.n_features
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        Ok(self.probas(x)?.into_iter().map(|p| p - 0.5).collect())
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        Ok(Some(self.probas(x)?))
    }
}

/// A sorted (value, row) entry of one feature.
#[derive(Debug, Clone, Copy)]
struct Entry {
    v: f32,
    i: u32,
}

/// Every feature's rows sorted by value (float32, ties by row index), computed once per
/// dataset and shared by the trees of a forest.
pub(crate) struct Presorted {
    n: usize,
    d: usize,
    /// `d * n` entries, feature-major.
    entries: Vec<Entry>,
    /// `rank[f * n + i]`: position of row `i` in feature `f`'s sorted entries.
    rank: Vec<u32>,
    /// +1 / -1 per row.
    y: Vec<i8>,
}

impl Presorted {
    pub(crate) fn new(data: &Dataset) -> Self {
        let (n, d) = (data.n_rows(), data.n_features());
        let x = data.features();
        let mut entries = vec![Entry { v: 0.0, i: 0 }; n * d];
        entries
            .par_chunks_mut(n.max(1))
            .enumerate()
            .for_each(|(f, col)| {
                for (i, e) in col.iter_mut().enumerate() {
                    *e = Entry {
                        v: x.row(i)[f] as f32,
                        i: i as u32,
                    };
                }
                col.sort_unstable_by(|a, b| a.v.total_cmp(&b.v).then(a.i.cmp(&b.i)));
            });
        let mut rank = vec![0u32; n * d];
        rank.par_chunks_mut(n.max(1))
            .zip(entries.par_chunks(n.max(1)))
            .for_each(|(r, col)| {
                for (pos, e) in col.iter().enumerate() {
                    r[e.i as usize] = pos as u32;
                }
            });
        Self {
            n,
            d,
            entries,
            rank,
            y: data.labels().to_vec(),
        }
    }
}

/// Two float32 values closer than this count as equal (scikit-learn's FEATURE_THRESHOLD).
const FEATURE_THRESHOLD: f64 = 1e-7;

/// Nodes of at least this many rows times features search and partition in parallel.
const PARALLEL_WORK: usize = 1 << 16;

#[derive(Debug, Clone, Copy)]
struct Split {
    proxy: f64,
    /// Position (relative to the node start) of the first right row.
    pos: usize,
    threshold: f64,
}

#[inline]
fn gini(pos: f64, neg: f64, w: f64) -> f64 {
    // scikit-learn: classes in order (-1 then +1), 1 - sum(count^2) / w^2.
    let sq = neg * neg + pos * pos;
    1.0 - sq / (w * w)
}

#[inline]
fn entropy(pos: f64, neg: f64, w: f64) -> f64 {
    let mut e = 0.0;
    for c in [neg, pos] {
        if c > 0.0 {
            let p = c / w;
            e -= p * (p.ln() / std::f64::consts::LN_2);
        }
    }
    e
}

#[inline]
fn impurity(c: Criterion, pos: f64, neg: f64, w: f64) -> f64 {
    match c {
        Criterion::Gini => gini(pos, neg, w),
        Criterion::Entropy => entropy(pos, neg, w),
    }
}

/// Best split of one feature's sorted node entries (scikit-learn's scan).
/// Weighted count of positive and negative rows among `rows` (summed in the order given).
fn class_weights(rows: impl Iterator<Item = u32>, weights: &[f64], y: &[i8]) -> (f64, f64) {
    let (mut tp, mut tn) = (0.0, 0.0);
    for i in rows {
        let wi = weights[i as usize];
        if y[i as usize] > 0 {
            tp += wi;
        } else {
            tn += wi;
        }
    }
    (tp, tn)
}

/// Appends a node for the rows of class weights `tp` (+1) and `tn` (-1) as a leaf (a split
/// turns it into an inner node later), links it to its parent (`u32::MAX` for the root) and
/// returns its index. Both builders grow trees this way.
fn push_leaf(nodes: &mut Vec<Node>, parent: u32, is_left: bool, tp: f64, tn: f64) -> u32 {
    let id = nodes.len() as u32;
    if parent != u32::MAX {
        let p = &mut nodes[parent as usize];
        if is_left {
            p.left = id;
        } else {
            p.right = id;
        }
    }
    nodes.push(Node {
        feature: u32::MAX,
        threshold: 0.0,
        left: 0,
        right: 0,
        proba: tp / (tp + tn),
    });
    id
}

/// Whether a node of `n_node` rows at `depth` with class weights `tp`, `tn` becomes a leaf:
/// the depth limit, too few rows to split or to leave `min_samples_leaf` on each side, or pure.
fn stops_here(p: &TreeParams, depth: usize, n_node: usize, tp: f64, tn: f64) -> bool {
    p.max_depth.is_some_and(|md| depth >= md)
        || n_node < p.min_samples_split
        || n_node < 2 * p.min_samples_leaf
        || impurity(p.criterion, tp, tn, tp + tn) <= f64::EPSILON
}

fn best_split_of(
    seg: &[Entry],
    y: &[i8],
    w: &[f64],
    tot_pos: f64,
    tot_neg: f64,
    min_leaf: usize,
    crit: Criterion,
) -> Option<Split> {
    let n = seg.len();
    let (mut lp, mut ln) = (0.0f64, 0.0f64);
    let tot = tot_pos + tot_neg;
    let mut best: Option<Split> = None;
    for p in 1..n {
        let e = seg[p - 1];
        let wi = w[e.i as usize];
        let pos = f64::from(u8::from(y[e.i as usize] > 0));
        lp += wi * pos;
        ln += wi - wi * pos;
        let (a, b) = (e.v as f64, seg[p].v as f64);
        if b <= a + FEATURE_THRESHOLD {
            continue;
        }
        if p < min_leaf || n - p < min_leaf {
            continue;
        }
        let wl = lp + ln;
        let wr = tot - wl;
        let (rp, rn) = (tot_pos - lp, tot_neg - ln);
        let proxy = -wr * impurity(crit, rp, rn, wr) - wl * impurity(crit, lp, ln, wl);
        if best.is_none_or(|s| proxy > s.proxy) {
            let mut threshold = a / 2.0 + b / 2.0;
            if threshold == b || threshold.is_infinite() {
                threshold = a;
            }
            best = Some(Split {
                proxy,
                pos: p,
                threshold,
            });
        }
    }
    best
}

/// Grows one tree on the rows with weight > 0 (weights = bootstrap counts, or all 1).
pub(crate) fn build(
    pre: &Presorted,
    weights: &[f64],
    p: &TreeParams,
    rng: &mut ChaCha8Rng,
    parallel: bool,
) -> TreeModel {
    let (n_all, d) = (pre.n, pre.d);
    // The rows in this tree, in each feature's sorted order.
    let m = weights.iter().filter(|&&w| w > 0.0).count();
    let mut ent: Vec<Entry> = if m == n_all {
        pre.entries.clone()
    } else {
        let mut v = Vec::with_capacity(m * d);
        for f in 0..d {
            v.extend(
                pre.entries[f * n_all..(f + 1) * n_all]
                    .iter()
                    .filter(|e| weights[e.i as usize] > 0.0),
            );
        }
        v
    };
    let y = &pre.y;
    let mtry = p.max_features.resolve(d);
    let mut goes_left = vec![false; n_all];
    let mut scratch: Vec<Entry> = Vec::with_capacity(m);
    let mut features: Vec<usize> = (0..d).collect();
    let mut nodes: Vec<Node> = Vec::new();
    // (start, end, depth, parent, is_left)
    let mut stack: Vec<(usize, usize, usize, u32, bool)> = vec![(0, m, 0, u32::MAX, false)];
    while let Some((s, e, depth, parent, is_left)) = stack.pop() {
        let (tp, tn) = class_weights(ent[s..e].iter().map(|en| en.i), weights, y);
        let id = push_leaf(&mut nodes, parent, is_left, tp, tn);
        let n_node = e - s;
        if stops_here(p, depth, n_node, tp, tn) {
            continue;
        }
        // Which features to examine: all in order, or drawn without replacement until `mtry`
        // are drawn and at least one of them varies in the node.
        let varies = |f: usize| {
            let seg = &ent[f * m + s..f * m + e];
            (seg[n_node - 1].v as f64) > (seg[0].v as f64) + FEATURE_THRESHOLD
        };
        let visit: Vec<usize> = if mtry >= d {
            (0..d).filter(|&f| varies(f)).collect()
        } else {
            let mut chosen = Vec::with_capacity(mtry);
            let mut drawn = 0;
            let mut any_varies = false;
            while drawn < d && (drawn < mtry || !any_varies) {
                let j = rng.random_range(drawn..d);
                features.swap(drawn, j);
                let f = features[drawn];
                drawn += 1;
                if varies(f) {
                    any_varies = true;
                    chosen.push(f);
                }
            }
            chosen
        };
        if visit.is_empty() {
            continue;
        }
        let search = |f: usize| {
            best_split_of(
                &ent[f * m + s..f * m + e],
                y,
                weights,
                tp,
                tn,
                p.min_samples_leaf,
                p.criterion,
            )
            .map(|sp| (f, sp))
        };
        let found: Vec<Option<(usize, Split)>> =
            if parallel && n_node * visit.len() >= PARALLEL_WORK {
                visit.par_iter().map(|&f| search(f)).collect()
            } else {
                visit.iter().map(|&f| search(f)).collect()
            };
        // First examined wins among equals.
        let mut best: Option<(usize, Split)> = None;
        for (f, sp) in found.into_iter().flatten() {
            if best.is_none_or(|b| sp.proxy > b.1.proxy) {
                best = Some((f, sp));
            }
        }
        let Some((bf, sp)) = best else { continue };
        let pos = s + sp.pos;
        for (k, en) in ent[bf * m + s..bf * m + e].iter().enumerate() {
            goes_left[en.i as usize] = s + k < pos;
        }
        let part = |seg: &mut [Entry], scratch: &mut Vec<Entry>| {
            scratch.clear();
            let mut wl = 0;
            for k in 0..seg.len() {
                let en = seg[k];
                if goes_left[en.i as usize] {
                    seg[wl] = en;
                    wl += 1;
                } else {
                    scratch.push(en);
                }
            }
            seg[wl..].copy_from_slice(scratch);
        };
        if parallel && n_node * d >= PARALLEL_WORK * 4 {
            ent.par_chunks_mut(m).enumerate().for_each_init(
                || Vec::with_capacity(n_node),
                |scr, (f, col)| {
                    if f != bf {
                        part(&mut col[s..e], scr)
                    }
                },
            );
        } else {
            for f in 0..d {
                if f != bf {
                    part(&mut ent[f * m + s..f * m + e], &mut scratch);
                }
            }
        }
        let node = &mut nodes[id as usize];
        node.feature = bf as u32;
        node.threshold = sp.threshold;
        stack.push((pos, e, depth + 1, id, false));
        stack.push((s, pos, depth + 1, id, true));
    }
    TreeModel {
        n_features: d,
        nodes,
        flat: FlatCache::default(),
    }
}

/// Grows one tree like [`build`] (same random draws, same splits, the same tree) but without
/// presorted per-node lists: each node sorts only the features it examines (from the global
/// ranks), which is cheaper when `max_features` is much smaller than the feature count (forests).
pub(crate) fn build_sampled(
    pre: &Presorted,
    weights: &[f64],
    p: &TreeParams,
    rng: &mut ChaCha8Rng,
) -> TreeModel {
    let (n_all, d) = (pre.n, pre.d);
    let y = &pre.y;
    let mtry = p.max_features.resolve(d);
    let mut samples: Vec<u32> = (0..n_all as u32)
        .filter(|&i| weights[i as usize] > 0.0)
        .collect();
    let m = samples.len();
    let mut features: Vec<usize> = (0..d).collect();
    let mut nodes: Vec<Node> = Vec::new();
    let mut mark = vec![u32::MAX; n_all];
    let mut ranks: Vec<u32> = Vec::with_capacity(m);
    let mut seg: Vec<Entry> = Vec::with_capacity(m);
    let mut stack: Vec<(usize, usize, usize, u32, bool)> = vec![(0, m, 0, u32::MAX, false)];
    while let Some((s, e, depth, parent, is_left)) = stack.pop() {
        let (tp, tn) = class_weights(samples[s..e].iter().copied(), weights, y);
        let id = push_leaf(&mut nodes, parent, is_left, tp, tn);
        let n_node = e - s;
        if stops_here(p, depth, n_node, tp, tn) {
            continue;
        }
        // Big nodes filter the global sorted list; small ones sort their ranks.
        let filter = n_node * 16 >= n_all;
        if filter {
            for &i in &samples[s..e] {
                mark[i as usize] = id;
            }
        }
        let mut best: Option<(usize, Split)> = None;
        let mut drawn = 0;
        let mut any_varies = false;
        while drawn < d && (drawn < mtry || !any_varies) {
            let f = if mtry >= d {
                drawn
            } else {
                let j = rng.random_range(drawn..d);
                features.swap(drawn, j);
                features[drawn]
            };
            drawn += 1;
            let col = &pre.entries[f * n_all..(f + 1) * n_all];
            seg.clear();
            if filter {
                seg.extend(col.iter().filter(|en| mark[en.i as usize] == id));
            } else {
                ranks.clear();
                ranks.extend(
                    samples[s..e]
                        .iter()
                        .map(|&i| pre.rank[f * n_all + i as usize]),
                );
                ranks.sort_unstable();
                seg.extend(ranks.iter().map(|&r| col[r as usize]));
            }
            if (seg[n_node - 1].v as f64) <= (seg[0].v as f64) + FEATURE_THRESHOLD {
                continue;
            }
            any_varies = true;
            if let Some(sp) =
                best_split_of(&seg, y, weights, tp, tn, p.min_samples_leaf, p.criterion)
            {
                if best.is_none_or(|b| sp.proxy > b.1.proxy) {
                    best = Some((f, sp));
                }
            }
        }
        let Some((bf, sp)) = best else { continue };
        let col = &pre.entries[bf * n_all..(bf + 1) * n_all];
        let value = |i: u32| col[pre.rank[bf * n_all + i as usize] as usize].v as f64;
        // Stable partition keeps the children's sample order independent of the split path.
        let (left, right): (Vec<u32>, Vec<u32>) = samples[s..e]
            .iter()
            .partition(|&&i| value(i) <= sp.threshold);
        debug_assert_eq!(left.len(), sp.pos);
        let pos = s + left.len();
        samples[s..pos].copy_from_slice(&left);
        samples[pos..e].copy_from_slice(&right);
        let node = &mut nodes[id as usize];
        node.feature = bf as u32;
        node.threshold = sp.threshold;
        stack.push((pos, e, depth + 1, id, false));
        stack.push((s, pos, depth + 1, id, true));
    }
    TreeModel {
        n_features: d,
        nodes,
        flat: FlatCache::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LearnError;

    #[test]
    fn one_dimensional_threshold_is_the_midpoint() {
        // -1 up to 2.0, +1 from 3.5: the only split is at (2 + 3.5) / 2 = 2.75.
        let x = vec![0.0, 1.0, 2.0, 3.5, 4.0, 10.0];
        let data = Dataset::new(x, 1, vec![-1, -1, -1, 1, 1, 1]).unwrap();
        let m = TreeParams::default().fit(&data).unwrap();
        assert_eq!(m.nodes().len(), 3);
        assert_eq!(m.nodes()[0].feature, 0);
        assert_eq!(m.nodes()[0].threshold, 2.75);
        let q = MatRef::new(&[2.75, 2.76, -100.0, 100.0], 1).unwrap();
        assert_eq!(m.predict(q).unwrap(), vec![-1, 1, -1, 1]);
        assert_eq!(
            m.predict_proba(q).unwrap().unwrap(),
            vec![0.0, 1.0, 0.0, 1.0]
        );
    }

    #[test]
    fn both_builders_grow_the_same_tree() {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (n, d) = (300, 12);
        let x: Vec<f64> = (0..n * d)
            .map(|_| (rng.random_range(0..40) as f64) / 8.0)
            .collect();
        let y: Vec<i8> = (0..n)
            .map(|i| {
                if x[i * d] + x[i * d + 1] - x[i * d + 2] > 2.0 || rng.random_bool(0.1) {
                    1
                } else {
                    -1
                }
            })
            .collect();
        let data = Dataset::new(x, d, y).unwrap();
        let pre = Presorted::new(&data);
        let mut w = vec![0.0; n];
        for _ in 0..n {
            w[rng.random_range(0..n)] += 1.0;
        }
        for mf in [MaxFeatures::All, MaxFeatures::Sqrt, MaxFeatures::Count(5)] {
            for crit in [Criterion::Gini, Criterion::Entropy] {
                let p = TreeParams {
                    max_features: mf,
                    criterion: crit,
                    min_samples_leaf: 2,
                    ..Default::default()
                };
                let a = build(&pre, &w, &p, &mut ChaCha8Rng::seed_from_u64(9), true);
                let b = build_sampled(&pre, &w, &p, &mut ChaCha8Rng::seed_from_u64(9));
                assert_eq!(a, b, "{mf:?} {crit:?}");
                assert!(a.n_leaves() > 5);
            }
        }
    }

    #[test]
    fn learns_xor() {
        let x = vec![0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0];
        let data = Dataset::new(x.clone(), 2, vec![-1, 1, 1, -1]).unwrap();
        for crit in [Criterion::Gini, Criterion::Entropy] {
            let m = TreeParams {
                criterion: crit,
                ..Default::default()
            }
            .fit(&data)
            .unwrap();
            assert_eq!(
                m.predict(MatRef::new(&x, 2).unwrap()).unwrap(),
                vec![-1, 1, 1, -1]
            );
            assert_eq!(m.depth(), 2);
            assert_eq!(m.n_leaves(), 4);
        }
    }

    #[test]
    fn max_depth_and_min_samples_leaf_limit_the_tree() {
        let x: Vec<f64> = (0..8).map(|v| v as f64).collect();
        let data = Dataset::new(x, 1, vec![1, -1, 1, -1, 1, -1, 1, -1]).unwrap();
        let full = TreeParams::default().fit(&data).unwrap();
        assert_eq!(full.n_leaves(), 8);
        let shallow = TreeParams {
            max_depth: Some(1),
            ..Default::default()
        }
        .fit(&data)
        .unwrap();
        assert_eq!(shallow.depth(), 1);
        let leafy = TreeParams {
            min_samples_leaf: 3,
            ..Default::default()
        }
        .fit(&data)
        .unwrap();
        // 8 rows, each leaf >= 3 rows: at most 2 leaves.
        assert_eq!(leafy.n_leaves(), 2);
    }

    #[test]
    fn values_closer_than_1e7_are_not_split() {
        let data = Dataset::new(vec![1.0, 1.0 + 1e-8], 1, vec![-1, 1]).unwrap();
        let m = TreeParams::default().fit(&data).unwrap();
        assert_eq!(m.nodes().len(), 1);
        assert_eq!(m.nodes()[0].proba, 0.5);
    }

    #[test]
    fn parameter_text() {
        let mut p = TreeParams::default();
        p.set("max_features", "0.5").unwrap();
        assert_eq!(p.max_features, MaxFeatures::Fraction(0.5));
        p.set("max_features", "7").unwrap();
        assert_eq!(p.max_features.resolve(5), 5);
        assert_eq!(MaxFeatures::Sqrt.resolve(343), 18);
        assert_eq!(MaxFeatures::Log2.resolve(343), 8);
        let e = p.set("max_features", "0").unwrap_err();
        assert!(e.to_string().contains("max_features = \"0\" is not valid"));
        let e = p.set("depth", "3").unwrap_err();
        assert!(matches!(e, LearnError::Param(_)));
        assert!(e.to_string().starts_with("learner tree has no parameter \"depth\"; its parameters are: criterion (default gini; gini | entropy), max_depth"));
        let e = TreeParams {
            max_features: MaxFeatures::Count(3),
            ..Default::default()
        }
        .fit(&Dataset::new(vec![0.0, 1.0], 1, vec![-1, 1]).unwrap())
        .unwrap_err();
        assert!(e.to_string().contains("at most the 1 features"));
    }
}
