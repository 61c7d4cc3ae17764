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

mod build;
pub(crate) mod flat;

use crate::params::{
    bad_value, parse_choice, parse_u64, parse_usize, unknown_param, ParamInfo, Params,
};
use crate::{Dataset, Learner, MatRef, ProbabilityModel, Result};
pub(crate) use build::{build, build_sampled, Presorted};
use flat::FlatCache;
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
        self.flat
            .get(std::slice::from_ref(self), self.n_features)
            .mean_probas(x)
    }
}

impl ProbabilityModel for TreeModel {
    fn n_features_in(&self) -> usize {
        self.n_features
    }

    fn probabilities(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        self.probas(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LearnError;
    use crate::Model;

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
