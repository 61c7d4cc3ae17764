//! Fast prediction for [`super`] (trees) and [`crate::forest`]: the trees' nodes packed into one
//! array of 16-byte nodes, walked for a block of rows at a time.
//!
//! Walking one row down one tree is a chain of dependent loads (each node's address comes from
//! the previous comparison), so a row-at-a-time loop waits on memory at every level. Here a
//! block of [`BLOCK`] rows moves down a tree together, one level per step: the rows' loads are
//! independent and overlap. Leaves point to themselves, so a row that has reached its leaf just
//! stays there (no branch per row); the block stops when every row sits on a leaf.
//!
//! The answers are bit-identical to the node-by-node walk of [`crate::tree::TreeModel`]:
//! * the comparison `x as f32 as f64 <= t` (scikit-learn's float32 features against an f64
//!   threshold) equals `x as f32 <= t32` with `t32` the largest `f32` not above `t`, because
//!   an `f32` value is at most `t` exactly when it is at most that `f32`;
//! * a forest's probabilities are summed per row in tree order, then divided by the tree count,
//!   as before.
//!
//! Written here rather than taken from a crate: the inference crates for tree ensembles (e.g.
//! for XGBoost / LightGBM models) have their own model formats and leaf rules, not
//! scikit-learn's float32 comparison that our trees were fitted with.

use std::sync::OnceLock;

use rayon::prelude::*;

use super::TreeModel;
use crate::MatRef;

/// Rows walked together.
const BLOCK: usize = 32;

/// Rows per parallel task (below this many rows everything runs on the calling thread).
const ROWS_PER_TASK: usize = 256;

/// One node: split feature, threshold, children (`[left, right]`, absolute indices). A leaf has
/// feature 0, threshold +inf and both children pointing at itself.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
struct FlatNode {
    feature: u32,
    threshold: f32,
    child: [u32; 2],
}

/// The nodes of several trees in one array.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FlatTrees {
    nodes: Vec<FlatNode>,
    /// Leaf probability per node (unused for inner nodes).
    proba: Vec<f64>,
    /// Per tree: root index and depth (levels to walk).
    roots: Vec<(u32, u32)>,
    n_features: usize,
}

/// The largest `f32` not above `t`.
fn f32_at_most(t: f64) -> f32 {
    let r = t as f32;
    if (r as f64) > t {
        r.next_down()
    } else {
        r
    }
}

impl FlatTrees {
    /// Packs `trees` (all with `n_features` features and at least one node, as checked).
    pub(crate) fn new(trees: &[TreeModel], n_features: usize) -> FlatTrees {
        let total: usize = trees.iter().map(|t| t.nodes().len()).sum();
        let mut nodes = Vec::with_capacity(total);
        let mut proba = Vec::with_capacity(total);
        let mut roots = Vec::with_capacity(trees.len());
        for t in trees {
            let base = nodes.len() as u32;
            roots.push((base, t.depth() as u32));
            for (i, n) in t.nodes().iter().enumerate() {
                let me = base + i as u32;
                nodes.push(if n.feature == u32::MAX {
                    FlatNode {
                        feature: 0,
                        threshold: f32::INFINITY,
                        child: [me, me],
                    }
                } else {
                    FlatNode {
                        feature: n.feature,
                        threshold: f32_at_most(n.threshold),
                        child: [base + n.left, base + n.right],
                    }
                });
                proba.push(n.proba);
            }
        }
        FlatTrees {
            nodes,
            proba,
            roots,
            n_features,
        }
    }

    /// The mean leaf probability of every row of `x` (width checked by the caller), or the
    /// error of [`MatRef::check_finite`] when a value is not finite. Each task checks its rows
    /// where it walks them (one pass over the data, on every core); a small batch stays on the
    /// calling thread.
    pub(crate) fn mean_probas(&self, x: MatRef<'_>) -> crate::Result<Vec<f64>> {
        let nf = x.n_cols;
        debug_assert_eq!(nf, self.n_features);
        let n_rows = x.data.len().checked_div(nf).unwrap_or(0);
        let mut out = vec![0.0; n_rows];
        let task = |o: &mut [f64], rows: &[f64]| -> bool {
            if !crate::simd::all_finite(rows) {
                return false;
            }
            for (ob, rb) in o.chunks_mut(BLOCK).zip(rows.chunks(BLOCK * nf)) {
                self.block(rb, nf, ob);
            }
            true
        };
        let finite = if n_rows <= ROWS_PER_TASK {
            task(&mut out, x.data)
        } else {
            out.par_chunks_mut(ROWS_PER_TASK)
                .zip(x.data.par_chunks((ROWS_PER_TASK * nf).max(1)))
                .map(|(o, rows)| task(o, rows))
                .reduce(|| true, |a, b| a & b)
        };
        if !finite {
            x.check_finite()?;
        }
        Ok(out)
    }

    /// One block of at most [`BLOCK`] rows. Each value is turned into float32 where a node
    /// reads it (a tree reads few of a wide row's values).
    fn block(&self, v: &[f64], nf: usize, out: &mut [f64]) {
        let m = out.len();
        let nodes = &self.nodes[..];
        let mut acc = [0f64; BLOCK];
        let mut at = [0u32; BLOCK];
        for &(root, depth) in &self.roots {
            let at = &mut at[..m];
            at.fill(root);
            let mut level = 0;
            while level < depth {
                // Four levels between checks: a check costs about as much as a level.
                for _ in 0..4 {
                    for (k, a) in at.iter_mut().enumerate() {
                        let n = nodes[*a as usize];
                        let x = v[k * nf + n.feature as usize] as f32;
                        // Right unless `x <= threshold` (as the node-by-node walk).
                        #[allow(clippy::neg_cmp_op_on_partial_ord)]
                        let right = !(x <= n.threshold);
                        *a = n.child[usize::from(right)];
                    }
                }
                level += 4;
                // Only a leaf is its own child.
                if at.iter().all(|&a| nodes[a as usize].child[0] == a) {
                    break;
                }
            }
            for (s, &a) in acc.iter_mut().zip(at.iter()) {
                *s += self.proba[a as usize];
            }
        }
        let nt = self.roots.len() as f64;
        for (o, s) in out.iter_mut().zip(&acc) {
            *o = s / nt;
        }
    }
}

/// A lazily built [`FlatTrees`] held next to the trees it packs. Not part of a model's value:
/// it compares equal to any other and is skipped by serde.
#[derive(Debug, Clone, Default)]
pub(crate) struct FlatCache(OnceLock<FlatTrees>);

impl FlatCache {
    /// The packed trees, built on first use.
    pub(crate) fn get(&self, trees: &[TreeModel], n_features: usize) -> &FlatTrees {
        self.0.get_or_init(|| FlatTrees::new(trees, n_features))
    }
}

impl PartialEq for FlatCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forest::ForestParams;
    use crate::tree::TreeParams;
    use crate::{Dataset, Learner, Model};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn data(n: usize, nf: usize, seed: u64) -> Dataset {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f64> = (0..n * nf).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y = (0..n)
            .map(|i| {
                let r = &x[i * nf..(i + 1) * nf];
                // A noisy rule: deep, unbalanced trees.
                if r[0] * r[1] + 0.2 * r[2] + 0.3 * (r[3] * 40.0).sin() > 0.0 {
                    1
                } else {
                    -1
                }
            })
            .collect();
        Dataset::new(x, nf, y).unwrap()
    }

    #[test]
    fn threshold_rounding_keeps_the_float32_comparison() {
        // 0.1 (f64) lies between two f32 values; the f32 nearest to it is above it.
        let t = 0.1f64;
        let t32 = f32_at_most(t);
        assert!((t32 as f64) <= t && (t32.next_up() as f64) > t);
        for x in [t32, t32.next_up(), t32.next_down(), 0.1f32] {
            assert_eq!(x as f64 <= t, x <= t32, "x = {x}");
        }
        assert_eq!(f32_at_most(0.5), 0.5);
        assert_eq!(f32_at_most(1e300), f32::MAX);
        assert_eq!(f32_at_most(-1e300), f32::NEG_INFINITY);
    }

    #[test]
    fn packed_walk_equals_the_node_by_node_walk() {
        // Deep unbalanced trees (no depth limit) and a shallow forest; row counts that are not
        // multiples of the block or task sizes.
        let train = data(600, 5, 1);
        let test = data(1000 + 7, 5, 2);
        let tree = TreeParams::default().fit(&train).unwrap();
        assert!(tree.depth() > 9, "depth {}", tree.depth());
        let got = tree.predict_proba(test.features()).unwrap().unwrap();
        for (i, g) in got.iter().enumerate() {
            assert_eq!(*g, tree.proba_row(test.row(i)), "row {i}");
        }
        let mut p = ForestParams {
            n_estimators: 7,
            ..ForestParams::default()
        };
        p.tree.max_depth = Some(4);
        let forest = p.fit(&train).unwrap();
        let got = forest.predict_proba(test.features()).unwrap().unwrap();
        for (i, g) in got.iter().enumerate() {
            let want = forest
                .trees()
                .iter()
                .map(|t| t.proba_row(test.row(i)))
                .sum::<f64>()
                / 7.0;
            assert_eq!(*g, want, "row {i}");
        }
        // A lone leaf (no feature varies): depth 0, every row gets its probability.
        let flat = Dataset::new(vec![2.0, 2.0, 2.0], 1, vec![1, -1, 1]).unwrap();
        let m = TreeParams::default().fit(&flat).unwrap();
        assert_eq!(m.depth(), 0);
        let x = [3.0, -1.0];
        let p = m
            .predict_proba(MatRef::new(&x, 1).unwrap())
            .unwrap()
            .unwrap();
        assert_eq!(p, vec![m.nodes()[0].proba; 2]);
        assert!((p[0] - 2.0 / 3.0).abs() < 1e-12);
    }
}
