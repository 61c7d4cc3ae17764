//! `knn`: exact k-nearest-neighbour classification with Euclidean distance.
//!
//! | parameter   | default | range                       | meaning |
//! |-------------|---------|-----------------------------|---------|
//! | `k`         | 3       | 1..=rows of the training set | neighbours that vote |
//! | `weights`   | uniform | uniform \| distance          | each neighbour's vote: 1, or 1/distance |
//! | `algorithm` | auto    | auto \| brute \| kd_tree     | search method; `auto` = k-d tree up to 16 features, else brute force |
//!
//! **Exactness and ties.** Whatever the algorithm, the neighbours of a query are the `k` training
//! rows with the smallest exact squared Euclidean distance, computed in `f64` from direct
//! differences, ties broken by the lower training row index (scikit-learn's order). So `brute` and
//! `kd_tree` return identical neighbours, and permuting the training rows changes nothing except
//! among rows at exactly equal distance.
//!
//! **Brute force** is a blocked `f32` matrix product (`||q||² + ||t||² - 2 q·t`, on data centred on
//! the training mean, by the `gemm` crate's SIMD kernels: AVX-512 where the CPU has it), parallel
//! over blocks of query rows. The product only *selects candidates*: with a rigorous rounding-error bound `e_j` for
//! each approximate distance, every training row whose lower bound `d̃_j - e_j` is not above the
//! k-th smallest upper bound is rechecked exactly in `f64`. No cancellation error can therefore
//! change an answer. Values beyond 1e30 do not survive the f32 product: when the training rows
//! or the query rows hold one, the search is a plain exact scan. What the product needs from the
//! training rows (that test, the f32 copy and its norms) is computed once per model, on first
//! use, not on every call.
//!
//! **k-d tree** (median splits on the widest dimension, tight bounding boxes, leaves of up to 16
//! rows) for low dimension, where it is much faster than brute force.
//!
//! `predict_proba` is the (weighted) fraction of +1 neighbours; `decision_function` is
//! `proba - 0.5`, so an exact tie (possible for even `k`) predicts -1 as scikit-learn does.
//! With `weights = distance`, neighbours at distance 0 (if any) get weight 1 and all others 0.

mod brute;
mod kdtree;

use crate::params::{bad_value, choice, count, learner_params, Choice, Params};
use crate::{Dataset, LearnError, Learner, MatRef, ProbabilityModel, Result};
use kdtree::KdTree;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How a neighbour's vote is weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum KnnWeights {
    /// Every neighbour counts 1.
    #[default]
    Uniform,
    /// A neighbour counts 1 / distance.
    Distance,
}

/// How neighbours are searched (all give identical answers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum KnnAlgorithm {
    /// k-d tree up to [`KD_TREE_MAX_DIM`] features, brute force above.
    #[default]
    Auto,
    /// Blocked matrix product with exact recheck.
    Brute,
    /// k-d tree.
    KdTree,
}

/// `algorithm = auto` uses the k-d tree up to this many features.
pub const KD_TREE_MAX_DIM: usize = 16;

/// Parameters of `knn` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnnParams {
    /// Neighbours that vote (default 3).
    pub k: usize,
    /// Vote weighting (default uniform).
    pub weights: KnnWeights,
    /// Search method (default auto).
    pub algorithm: KnnAlgorithm,
}

impl Default for KnnParams {
    fn default() -> Self {
        Self {
            k: 3,
            weights: KnnWeights::Uniform,
            algorithm: KnnAlgorithm::Auto,
        }
    }
}

learner_params! {
    KnnParams, "knn";
    "k" => k = count("a whole number >= 1", |v| v >= 1), "1..=training rows",
        "number of nearest neighbours that vote";
    "weights" => weights = choice(), "uniform | distance",
        "a neighbour's vote: 1, or 1/distance";
    "algorithm" => algorithm = choice(), "auto | brute | kd_tree",
        "search method (same answers); auto = k-d tree up to 16 features";
}

impl Choice for KnnWeights {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("uniform", KnnWeights::Uniform),
        ("distance", KnnWeights::Distance),
    ];
}

impl Choice for KnnAlgorithm {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("auto", KnnAlgorithm::Auto),
        ("brute", KnnAlgorithm::Brute),
        ("kd_tree", KnnAlgorithm::KdTree),
    ];
}

impl Learner for KnnParams {
    type Fitted = KnnModel;

    fn fit(&self, data: &Dataset) -> Result<KnnModel> {
        data.check_trainable()?;
        if self.k == 0 {
            return Err(bad_value(Self::LEARNER, "k", "0", "a whole number >= 1"));
        }
        if self.k > data.n_rows() {
            return Err(LearnError::Param(format!(
                "learner knn: k = {} is more than the {} training rows",
                self.k,
                data.n_rows()
            )));
        }
        let d = data.n_features();
        let use_kd = match self.algorithm {
            KnnAlgorithm::Auto => d <= KD_TREE_MAX_DIM,
            KnnAlgorithm::Brute => false,
            KnnAlgorithm::KdTree => true,
        };
        let x = data.features().data.to_vec();
        let kd = use_kd.then(|| KdTree::build(&x, d));
        Ok(KnnModel {
            n_features: d,
            k: self.k,
            weights: self.weights,
            x,
            y: data.labels().to_vec(),
            kd,
            train_big: Lazy::default(),
            prepared: Lazy::default(),
        })
    }
}

/// A fitted `knn`: the training rows (and a k-d tree when chosen).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnnModel {
    n_features: usize,
    k: usize,
    weights: KnnWeights,
    x: Vec<f64>,
    y: Vec<i8>,
    kd: Option<KdTree>,
    /// Whether a training value is beyond [`F32_SAFE`] (the brute-force search then scans
    /// exactly), found on first use instead of on every `predict` (derived from `x`, never
    /// saved).
    #[serde(skip)]
    train_big: Lazy<bool>,
    /// The brute-force search's f32 copy of the training rows, built on first use (derived
    /// from `x`, never saved).
    #[serde(skip)]
    prepared: Lazy<Prepared>,
}

/// Magnitudes above this do not survive the f32 product of the brute-force search: after
/// centring a value is at most 2e15, its square 4e30, and a squared norm or dot product of up
/// to 2^20 features stays below 5e36, far from f32's 3.4e38. (It was 1e30, whose square
/// overflows f32: a training value of 6e23 made every approximate distance NaN, no candidate
/// survived and the k-th one was indexed out of bounds; found by the model_payload fuzz target.)
const F32_SAFE: f64 = 1e15;

/// What the brute-force product needs from the training rows; it depends on them only, so it
/// is built once per model instead of once per `predict` call (the strided transpose of
/// 11,476 x 343 values cost as much as a few blocks of the product).
#[derive(Debug, Clone)]
struct Prepared {
    /// Training mean (the centre of the f32 copy).
    mean: Vec<f64>,
    /// Centred training rows in f32, transposed (d x n_t, row-major).
    bt: Vec<f32>,
    /// ||t||^2 of the centred f32 rows, in f32.
    t_norm2_f32: Vec<f32>,
    /// Largest ||t|| of the centred f32 rows.
    max_t_norm: f64,
}

/// A value derived from the training rows, built on first use; equal to every other cache so
/// that model equality means equal fitted data only.
#[derive(Debug, Clone)]
struct Lazy<T>(std::sync::OnceLock<T>);

impl<T> Default for Lazy<T> {
    fn default() -> Self {
        Self(std::sync::OnceLock::new())
    }
}

impl<T> PartialEq for Lazy<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Exact squared Euclidean distance by direct differences (the reference every path agrees on).
#[inline]
fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        let t = x - y;
        s += t * t;
    }
    s
}

/// The `k` best `(squared distance, index)` pairs seen so far, sorted ascending.
struct Best {
    k: usize,
    items: Vec<(f64, u32)>,
}

impl Best {
    fn new(k: usize) -> Self {
        Self {
            k,
            items: Vec::with_capacity(k + 1),
        }
    }

    /// The current k-th distance (infinity while fewer than k are held).
    #[inline]
    fn worst(&self) -> f64 {
        if self.items.len() < self.k {
            f64::INFINITY
        } else {
            self.items[self.k - 1].0
        }
    }

    #[inline]
    fn offer(&mut self, d: f64, i: u32) {
        let key = (d, i);
        if self.items.len() == self.k {
            let last = self.items[self.k - 1];
            if (key.0, key.1) >= (last.0, last.1) {
                return;
            }
            self.items.pop();
        }
        let pos = self
            .items
            .partition_point(|&(dd, ii)| (dd, ii) < (key.0, key.1));
        self.items.insert(pos, key);
    }
}

impl KnnModel {
    /// Number of neighbours that vote.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Checks the stored data (for models read from files): shapes, `k`, the k-d tree.
    pub fn check(&self) -> std::result::Result<(), String> {
        let n = self.y.len();
        if self.n_features == 0 || self.x.len() != n * self.n_features {
            return Err("training rows and labels do not match".into());
        }
        if self.k == 0 || self.k > n {
            return Err(format!("k = {} for {n} training rows", self.k));
        }
        if let Some(i) = self.y.iter().position(|&l| l != 1 && l != -1) {
            return Err(format!(
                "label of training row {i} is {} (expected +1 or -1)",
                self.y[i]
            ));
        }
        if let Some(i) = self.x.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "feature {} of training row {} is {} (every value must be finite)",
                i % self.n_features,
                i / self.n_features,
                self.x[i]
            ));
        }
        if let Some(kd) = &self.kd {
            let nodes = kd.nodes.len();
            if kd.perm.len() != n
                || kd.perm.iter().any(|&i| i as usize >= n)
                || kd.boxes.len() != nodes * 2 * self.n_features
            {
                return Err("k-d tree does not match the training rows".into());
            }
            for (i, node) in kd.nodes.iter().enumerate() {
                let bad_range = node.start > node.end || node.end as usize > n;
                let bad_child = node.left != 0
                    && (node.left as usize <= i
                        || node.right as usize <= i
                        || node.left as usize >= nodes
                        || node.right as usize >= nodes);
                if bad_range || bad_child {
                    return Err(format!("k-d tree node {i} is invalid"));
                }
            }
            kdtree::check_kd_cover(kd, n)?;
        }
        Ok(())
    }

    /// Whether the model searches with a k-d tree (else brute force).
    pub fn uses_kd_tree(&self) -> bool {
        self.kd.is_some()
    }

    /// The `k` nearest training rows of every query row: `(training row index, squared
    /// distance)`, nearest first, ties by lower index.
    pub fn kneighbors(&self, x: MatRef<'_>) -> Result<Vec<Vec<(usize, f64)>>> {
        x.check_cols(self.n_features)?;
        x.check_finite()?;
        let n_q = x.n_rows();
        let lists: Vec<Vec<(f64, u32)>> = match &self.kd {
            Some(tree) => (0..n_q)
                .into_par_iter()
                .with_min_len(16)
                .map(|q| tree.query(&self.x, self.n_features, x.row(q), self.k))
                .collect(),
            None => self.brute(x),
        };
        Ok(lists
            .into_iter()
            .map(|l| l.into_iter().map(|(d, i)| (i as usize, d)).collect())
            .collect())
    }

    fn proba_of(&self, neighbours: &[(f64, u32)]) -> f64 {
        match self.weights {
            KnnWeights::Uniform => {
                let pos = neighbours
                    .iter()
                    .filter(|&&(_, i)| self.y[i as usize] > 0)
                    .count();
                pos as f64 / neighbours.len() as f64
            }
            KnnWeights::Distance => {
                let zero: Vec<_> = neighbours.iter().filter(|n| n.0 == 0.0).collect();
                if !zero.is_empty() {
                    let pos = zero.iter().filter(|n| self.y[n.1 as usize] > 0).count();
                    return pos as f64 / zero.len() as f64;
                }
                let (mut pos, mut all) = (0.0, 0.0);
                for &(d2, i) in neighbours {
                    let w = 1.0 / d2.sqrt();
                    all += w;
                    if self.y[i as usize] > 0 {
                        pos += w;
                    }
                }
                if all == 0.0 {
                    // Every squared distance overflowed to infinity (features near 1e300):
                    // equally far, they vote equally instead of giving 0 / 0 = NaN.
                    let pos = neighbours
                        .iter()
                        .filter(|&&(_, i)| self.y[i as usize] > 0)
                        .count();
                    return pos as f64 / neighbours.len() as f64;
                }
                pos / all
            }
        }
    }

    fn probas(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        x.check_finite()?;
        let lists: Vec<Vec<(f64, u32)>> = match &self.kd {
            Some(tree) => (0..x.n_rows())
                .into_par_iter()
                .with_min_len(16)
                .map(|q| tree.query(&self.x, self.n_features, x.row(q), self.k))
                .collect(),
            None => self.brute(x),
        };
        Ok(lists.iter().map(|l| self.proba_of(l)).collect())
    }
}

impl ProbabilityModel for KnnModel {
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
    use crate::DataError;
    use crate::Model;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(n: usize, d: usize, seed: u64) -> Dataset {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f64> = (0..n * d).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y: Vec<i8> = (0..n)
            .map(|i| {
                if x[i * d] + 0.3 * x[i * d + 1] > 0.0 {
                    1
                } else {
                    -1
                }
            })
            .collect();
        Dataset::new(x, d, y).unwrap()
    }

    /// Neighbours by a plain exact scan (the definition).
    fn naive(train: &Dataset, q: &[f64], k: usize) -> Vec<(usize, f64)> {
        let mut all: Vec<(f64, usize)> = (0..train.n_rows())
            .map(|j| (sq_dist(q, train.row(j)), j))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.into_iter().take(k).map(|(d, j)| (j, d)).collect()
    }

    #[test]
    fn brute_and_kd_tree_equal_an_exact_scan() {
        for &d in &[2usize, 7, 40, 343] {
            let train = random(600, d, d as u64);
            let test = random(150, d, 100 + d as u64);
            for alg in [KnnAlgorithm::Brute, KnnAlgorithm::KdTree] {
                let p = KnnParams {
                    k: 5,
                    algorithm: alg,
                    ..Default::default()
                };
                let m = p.fit(&train).unwrap();
                let got = m.kneighbors(test.features()).unwrap();
                for q in 0..test.n_rows() {
                    assert_eq!(got[q], naive(&train, test.row(q), 5), "d={d} {alg:?} q={q}");
                }
            }
        }
    }

    #[test]
    fn brute_blocks_of_queries_and_training_rows_equal_an_exact_scan() {
        // More queries than one full block (512) and training rows over several blocks (256),
        // with exact duplicates on both sides of a block boundary: the neighbours, their order
        // and the ties (lower index first) are the exact scan's, however the blocks fall.
        let d = 24;
        let mut train = random(700, d, 77);
        for j in 0..40 {
            let row = train.row(200 + j).to_vec();
            train.features_mut()[(260 + j) * d..(261 + j) * d].copy_from_slice(&row);
        }
        let test = random(1_100, d, 78);
        let m = KnnParams {
            k: 4,
            algorithm: KnnAlgorithm::Brute,
            ..Default::default()
        }
        .fit(&train)
        .unwrap();
        let got = m.kneighbors(test.features()).unwrap();
        for q in 0..test.n_rows() {
            assert_eq!(got[q], naive(&train, test.row(q), 4), "q={q}");
        }
        // A duplicated training row as the query: both copies at distance 0, lower index first.
        let got = m
            .kneighbors(MatRef::new(train.row(210), d).unwrap())
            .unwrap();
        assert_eq!(&got[0][..2], &[(210, 0.0), (270, 0.0)]);
    }

    #[test]
    fn ties_go_to_the_lower_training_index() {
        // Four training points at distance 1 from the origin query.
        let train = Dataset::new(
            vec![1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0, 5.0, 5.0],
            2,
            vec![1, -1, -1, 1, 1],
        )
        .unwrap();
        for alg in [KnnAlgorithm::Brute, KnnAlgorithm::KdTree] {
            let m = KnnParams {
                k: 3,
                algorithm: alg,
                ..Default::default()
            }
            .fit(&train)
            .unwrap();
            let nb = m.kneighbors(MatRef::new(&[0.0, 0.0], 2).unwrap()).unwrap();
            assert_eq!(nb[0], vec![(0, 1.0), (1, 1.0), (2, 1.0)]);
            // Votes +1, -1, -1.
            let p = m
                .predict_proba(MatRef::new(&[0.0, 0.0], 2).unwrap())
                .unwrap()
                .unwrap();
            assert!((p[0] - 1.0 / 3.0).abs() < 1e-15);
        }
    }

    #[test]
    fn distance_weights_and_exact_hits() {
        let train = Dataset::new(vec![0.0, 1.0, 3.0], 1, vec![1, -1, -1]).unwrap();
        let m = KnnParams {
            k: 2,
            weights: KnnWeights::Distance,
            ..Default::default()
        }
        .fit(&train)
        .unwrap();
        // Query 0.25: neighbours 0 (d .25, +1) and 1 (d .75, -1): p = 4 / (4 + 4/3) = 0.75.
        let p = m
            .predict_proba(MatRef::new(&[0.25, 1.0], 1).unwrap())
            .unwrap()
            .unwrap();
        assert!((p[0] - 0.75).abs() < 1e-12);
        // Query exactly on row 1: only the zero-distance neighbour counts.
        assert_eq!(p[1], 0.0);
    }

    #[test]
    fn even_k_tie_predicts_minus_one() {
        let train = Dataset::new(vec![0.0, 1.0], 1, vec![1, -1]).unwrap();
        let m = KnnParams {
            k: 2,
            ..Default::default()
        }
        .fit(&train)
        .unwrap();
        assert_eq!(
            m.predict(MatRef::new(&[0.4], 1).unwrap()).unwrap(),
            vec![-1]
        );
    }

    #[test]
    fn errors() {
        let train = random(10, 3, 1);
        let m = KnnParams::default().fit(&train).unwrap();
        assert!(matches!(
            m.predict(MatRef::new(&[0.0; 4], 2).unwrap()),
            Err(LearnError::Data(DataError::FeatureCount {
                expected: 3,
                got: 2
            }))
        ));
        assert!(matches!(
            m.predict(MatRef::new(&[0.0, f64::NAN, 0.0], 3).unwrap()),
            Err(LearnError::Data(DataError::NonFinite { .. }))
        ));
        let e = KnnParams {
            k: 11,
            ..Default::default()
        }
        .fit(&train)
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "learner knn: k = 11 is more than the 10 training rows"
        );
    }

    /// Brute-force neighbours of `test` under a model fitted on `train`.
    fn brute_neighbours(train: &Dataset, test: &[f64]) -> (KnnModel, Vec<Vec<(usize, f64)>>) {
        let m = KnnParams {
            k: 4,
            algorithm: KnnAlgorithm::Brute,
            ..Default::default()
        }
        .fit(train)
        .unwrap();
        let d = train.n_features();
        let got = m.kneighbors(MatRef::new(test, d).unwrap()).unwrap();
        (m, got)
    }

    #[test]
    fn huge_training_values_are_found_once_and_scanned_exactly() {
        let d = 5;
        let mut train = random(200, d, 21);
        train.features_mut()[7] = 3e30;
        train.features_mut()[d * 150] = -1e31;
        let test = random(40, d, 22);
        let (m, first) = brute_neighbours(&train, test.features().data);
        assert_eq!(m.train_big.0.get(), Some(&true));
        // The f32 copy is never built for such a model.
        assert!(m.prepared.0.get().is_none());
        for q in 0..test.n_rows() {
            assert_eq!(first[q], naive(&train, test.row(q), 4), "q={q}");
        }
        // A second call, a clone and a model read back from its bytes answer the same.
        let again = m.kneighbors(test.features()).unwrap();
        assert_eq!(again, first);
        let back: KnnModel = postcard::from_bytes(&postcard::to_stdvec(&m).unwrap()).unwrap();
        assert!(back.train_big.0.get().is_none());
        assert_eq!(back, m);
        assert_eq!(back.kneighbors(test.features()).unwrap(), first);
        assert_eq!(m.clone().kneighbors(test.features()).unwrap(), first);
    }

    #[test]
    fn a_huge_query_does_not_change_later_answers() {
        let d = 6;
        let train = random(300, d, 31);
        let test = random(30, d, 32);
        let mut big = test.features().data.to_vec();
        big[d + 2] = 5e30;
        let (m, got) = brute_neighbours(&train, &big);
        assert_eq!(m.train_big.0.get(), Some(&false));
        for q in 0..test.n_rows() {
            assert_eq!(got[q], naive(&train, &big[q * d..(q + 1) * d], 4), "q={q}");
        }
        // The next, ordinary query takes the product path, built once and reused.
        assert!(m.prepared.0.get().is_none());
        let plain = m.kneighbors(test.features()).unwrap();
        assert!(m.prepared.0.get().is_some());
        for q in 0..test.n_rows() {
            assert_eq!(plain[q], naive(&train, test.row(q), 4), "q={q}");
        }
        assert_eq!(m.kneighbors(test.features()).unwrap(), plain);
    }

    #[test]
    fn brute_is_exact_on_clustered_data_with_large_offsets() {
        // Points far from the origin and close to each other: the naive GEMM trick would
        // cancel catastrophically; the recheck keeps the answer exact.
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let d = 30;
        let x: Vec<f64> = (0..300 * d)
            .map(|_| 1e4 + rng.random_range(0.0..1e-3))
            .collect();
        let y = (0..300).map(|i| if i % 2 == 0 { 1 } else { -1 }).collect();
        let train = Dataset::new(x, d, y).unwrap();
        let m = KnnParams {
            algorithm: KnnAlgorithm::Brute,
            ..Default::default()
        }
        .fit(&train)
        .unwrap();
        let q: Vec<f64> = (0..d).map(|_| 1e4 + rng.random_range(0.0..1e-3)).collect();
        let got = m.kneighbors(MatRef::new(&q, d).unwrap()).unwrap();
        assert_eq!(got[0], naive(&train, &q, 3));
    }
}
