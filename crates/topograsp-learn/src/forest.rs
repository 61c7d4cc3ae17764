//! `forest`: a random forest of [`crate::tree`] trees, as scikit-learn's
//! `RandomForestClassifier`: each tree grows on a bootstrap sample (rows drawn with replacement,
//! used as weights = how often drawn) and draws `max_features` features afresh at every split.
//!
//! | parameter           | default | range                                   | meaning |
//! |---------------------|---------|-----------------------------------------|---------|
//! | `n_estimators`      | 10      | >= 1                                    | trees |
//! | `criterion`         | gini    | gini \| entropy                          | impurity a split minimises |
//! | `max_depth`         | none    | none \| >= 1                             | deepest level of a tree |
//! | `min_samples_split` | 2       | >= 2                                    | rows a node needs to be split |
//! | `min_samples_leaf`  | 1       | >= 1                                    | rows each child must keep |
//! | `max_features`      | sqrt    | none \| sqrt \| log2 \| n >= 1 \| 0 < f <= 1 | features drawn per split |
//! | `bootstrap`         | true    | true \| false                            | grow each tree on a bootstrap sample |
//! | `seed`              | 0       | >= 0                                    | seed of bootstraps and feature draws |
//!
//! Trees grow in parallel; tree `t` uses its own generator seeded from `(seed, t)`, so the
//! forest is identical whatever the thread count. The probability of +1 is the mean of the
//! trees' leaf probabilities; `decision_function` is that mean minus 0.5.

use crate::params::{bad_value, parse_bool, parse_usize, unknown_param, ParamInfo, Params};
use crate::tree::flat::FlatCache;
use crate::tree::{self, describe_tree_params, MaxFeatures, Presorted, TreeModel, TreeParams};
use crate::{Dataset, Learner, MatRef, Model, ProbabilityModel, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Parameters of `forest` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForestParams {
    /// Number of trees (default 10).
    pub n_estimators: usize,
    /// The parameters of each tree (`max_features` default sqrt; `seed` seeds the forest).
    pub tree: TreeParams,
    /// Bootstrap sample per tree (default true).
    pub bootstrap: bool,
}

impl Default for ForestParams {
    fn default() -> Self {
        Self {
            n_estimators: 10,
            tree: TreeParams {
                max_features: MaxFeatures::Sqrt,
                ..TreeParams::default()
            },
            bootstrap: true,
        }
    }
}

impl Params for ForestParams {
    const LEARNER: &'static str = "forest";

    fn describe() -> Vec<ParamInfo> {
        let mut v = vec![ParamInfo {
            name: "n_estimators",
            default: "10".into(),
            range: ">= 1",
            meaning: "number of trees",
        }];
        let mut t = describe_tree_params("sqrt");
        let seed = t.pop().expect("seed is last");
        v.extend(t);
        v.push(ParamInfo {
            name: "bootstrap",
            default: "true".into(),
            range: "true | false",
            meaning: "grow each tree on rows drawn with replacement",
        });
        v.push(seed);
        v
    }

    fn set(&mut self, name: &str, value: &str) -> Result<()> {
        match name {
            "n_estimators" => {
                self.n_estimators =
                    parse_usize(Self::LEARNER, name, value, "a whole number >= 1", |v| {
                        v >= 1
                    })?
            }
            "bootstrap" => self.bootstrap = parse_bool(Self::LEARNER, name, value)?,
            _ => {
                if !self.tree.set_shared(Self::LEARNER, name, value)? {
                    return Err(unknown_param::<Self>(name));
                }
            }
        }
        Ok(())
    }

    fn values(&self) -> Vec<(String, String)> {
        let mut v = vec![("n_estimators".to_string(), self.n_estimators.to_string())];
        let mut t = self.tree.shared_values();
        let seed = t.pop().expect("seed is last");
        v.extend(t);
        v.push(("bootstrap".into(), self.bootstrap.to_string()));
        v.push(seed);
        v
    }
}

/// Seed of tree `t` of a forest seeded `seed` (SplitMix64-style mixing).
fn tree_seed(seed: u64, t: usize) -> u64 {
    let mut z = seed ^ (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Learner for ForestParams {
    type Fitted = ForestModel;

    fn fit(&self, data: &Dataset) -> Result<ForestModel> {
        data.check_trainable()?;
        if self.n_estimators == 0 {
            return Err(bad_value(
                Self::LEARNER,
                "n_estimators",
                "0",
                "a whole number >= 1",
            ));
        }
        self.tree.validate(Self::LEARNER, data.n_features())?;
        let pre = Presorted::new(data);
        let n = data.n_rows();
        let trees: Vec<TreeModel> = (0..self.n_estimators)
            .into_par_iter()
            .map(|t| {
                let mut rng = ChaCha8Rng::seed_from_u64(tree_seed(self.tree.seed, t));
                let mut w = vec![0.0f64; n];
                if self.bootstrap {
                    for _ in 0..n {
                        w[rng.random_range(0..n)] += 1.0;
                    }
                } else {
                    w.fill(1.0);
                }
                // Few features per split: sort per node (cheaper than partitioning all).
                if self.tree.max_features.resolve(data.n_features()) * 8 < data.n_features() {
                    tree::build_sampled(&pre, &w, &self.tree, &mut rng)
                } else {
                    tree::build(&pre, &w, &self.tree, &mut rng, false)
                }
            })
            .collect();
        Ok(ForestModel {
            n_features: data.n_features(),
            trees,
            flat: FlatCache::default(),
        })
    }
}

/// A fitted random forest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForestModel {
    n_features: usize,
    trees: Vec<TreeModel>,
    /// The trees packed for prediction, built on first use.
    #[serde(skip)]
    flat: FlatCache,
}

impl ForestModel {
    /// The trees.
    pub fn trees(&self) -> &[TreeModel] {
        &self.trees
    }

    /// Checks every tree (for models read from files).
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.trees.is_empty() {
            return Err("a forest without trees".into());
        }
        for (t, tree) in self.trees.iter().enumerate() {
            if tree.n_features() != self.n_features {
                return Err(format!("tree {t} has another feature count"));
            }
            tree.check().map_err(|e| format!("tree {t}: {e}"))?;
        }
        Ok(())
    }

    fn probas(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        self.flat.get(&self.trees, self.n_features).mean_probas(x)
    }
}

impl ProbabilityModel for ForestModel {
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

    fn xor(n: usize) -> Dataset {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for _ in 0..n {
            let (a, b): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            x.extend([a, b]);
            y.push(if (a > 0.0) == (b > 0.0) { 1 } else { -1 });
        }
        Dataset::new(x, 2, y).unwrap()
    }

    #[test]
    fn learns_xor_and_is_deterministic() {
        let train = xor(400);
        let test = xor(200);
        let p = ForestParams::default();
        let m = p.fit(&train).unwrap();
        let pred = m.predict(test.features()).unwrap();
        let acc = pred
            .iter()
            .zip(test.labels())
            .filter(|(a, b)| a == b)
            .count() as f64
            / 200.0;
        assert!(acc > 0.9, "accuracy {acc}");
        assert_eq!(m.trees().len(), 10);
        // Same seed, same forest (whatever the scheduling); another seed, another forest.
        assert_eq!(p.fit(&train).unwrap(), m);
        let mut q = p.clone();
        q.set("seed", "1").unwrap();
        assert_ne!(q.fit(&train).unwrap(), m);
    }

    #[test]
    fn parameters_in_order() {
        let names: Vec<_> = ForestParams::describe().iter().map(|p| p.name).collect();
        let values: Vec<_> = ForestParams::default()
            .values()
            .into_iter()
            .map(|(k, _)| k)
            .collect();
        assert_eq!(names, values);
        assert_eq!(names[0], "n_estimators");
        assert_eq!(*names.last().unwrap(), "seed");
        let mut p = ForestParams::default();
        let e = p.set("trees", "3").unwrap_err().to_string();
        assert!(e.starts_with("learner forest has no parameter \"trees\"; its parameters are: n_estimators (default 10; >= 1)"), "{e}");
    }
}
