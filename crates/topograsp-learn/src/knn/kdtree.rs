//! The exact k-d tree search of `knn`: median splits on the widest dimension, tight bounding
//! boxes, leaves of up to 16 rows; the same neighbours as the brute force.

use super::*;

/// Rows per k-d tree leaf.
const LEAF_SIZE: usize = 16;

/// A k-d tree over the training rows: nodes in a flat array, tight bounding boxes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct KdTree {
    /// Training row indices; each node covers a contiguous range.
    pub(super) perm: Vec<u32>,
    pub(super) nodes: Vec<KdNode>,
    /// Per node `2 * d` values: the box's lows then highs.
    pub(super) boxes: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct KdNode {
    pub(super) start: u32,
    pub(super) end: u32,
    /// Children (0 = leaf; the root is node 0 and never a child).
    pub(super) left: u32,
    pub(super) right: u32,
}

impl KdTree {
    pub(super) fn build(x: &[f64], d: usize) -> Self {
        let n = x.len() / d;
        let mut tree = KdTree {
            perm: (0..n as u32).collect(),
            nodes: Vec::new(),
            boxes: Vec::new(),
        };
        tree.build_node(x, d, 0, n);
        tree
    }

    fn build_node(&mut self, x: &[f64], d: usize, start: usize, end: usize) -> u32 {
        let id = self.nodes.len() as u32;
        self.nodes.push(KdNode {
            start: start as u32,
            end: end as u32,
            left: 0,
            right: 0,
        });
        let mut lo = vec![f64::INFINITY; d];
        let mut hi = vec![f64::NEG_INFINITY; d];
        for &i in &self.perm[start..end] {
            let row = &x[i as usize * d..(i as usize + 1) * d];
            for c in 0..d {
                lo[c] = lo[c].min(row[c]);
                hi[c] = hi[c].max(row[c]);
            }
        }
        let (dim, spread) = (0..d)
            .map(|c| (c, hi[c] - lo[c]))
            .fold((0, -1.0), |acc, v| if v.1 > acc.1 { v } else { acc });
        self.boxes.extend_from_slice(&lo);
        self.boxes.extend_from_slice(&hi);
        if end - start <= LEAF_SIZE || spread <= 0.0 {
            return id;
        }
        let mid = start + (end - start) / 2;
        self.perm[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            let va = x[a as usize * d + dim];
            let vb = x[b as usize * d + dim];
            va.total_cmp(&vb).then(a.cmp(&b))
        });
        let left = self.build_node(x, d, start, mid);
        let right = self.build_node(x, d, mid, end);
        self.nodes[id as usize].left = left;
        self.nodes[id as usize].right = right;
        id
    }

    /// Lower bound of the squared distance from `q` to node `n`'s box; summed in the same
    /// order as [`sq_dist`] with terms that are never larger, so never above any member's
    /// computed distance.
    #[inline]
    fn box_dist(&self, n: usize, q: &[f64]) -> f64 {
        let d = q.len();
        let b = &self.boxes[n * 2 * d..(n + 1) * 2 * d];
        let (lo, hi) = b.split_at(d);
        let mut s = 0.0;
        for c in 0..d {
            let t = if q[c] < lo[c] {
                lo[c] - q[c]
            } else if q[c] > hi[c] {
                q[c] - hi[c]
            } else {
                0.0
            };
            s += t * t;
        }
        s
    }

    pub(super) fn query(&self, x: &[f64], d: usize, q: &[f64], k: usize) -> Vec<(f64, u32)> {
        let mut best = Best::new(k);
        let mut stack: Vec<(f64, u32)> = vec![(0.0, 0)];
        while let Some((bound, n)) = stack.pop() {
            if bound > best.worst() {
                continue;
            }
            let node = self.nodes[n as usize];
            if node.left == 0 {
                for &i in &self.perm[node.start as usize..node.end as usize] {
                    let row = &x[i as usize * d..(i as usize + 1) * d];
                    best.offer(sq_dist(q, row), i);
                }
                continue;
            }
            let bl = self.box_dist(node.left as usize, q);
            let br = self.box_dist(node.right as usize, q);
            // Push the farther child first so the nearer one is searched first.
            if bl <= br {
                stack.push((br, node.right));
                stack.push((bl, node.left));
            } else {
                stack.push((bl, node.left));
                stack.push((br, node.right));
            }
        }
        best.items
    }
}

/// The leaves reached from the root of a k-d tree read from a file hold every training row
/// once: the root exists, no node is reached twice, `perm` is a permutation of the rows and
/// the leaves' ranges tile `0..n` (a query then finds its k neighbours; without this an empty
/// tree panicked, found by the model_payload fuzz target).
pub(super) fn check_kd_cover(kd: &KdTree, n: usize) -> std::result::Result<(), String> {
    if kd.nodes.is_empty() {
        return Err("k-d tree has no nodes".into());
    }
    let mut seen_row = vec![false; n];
    for &i in &kd.perm {
        if std::mem::replace(&mut seen_row[i as usize], true) {
            return Err(format!("k-d tree lists training row {i} twice"));
        }
    }
    let mut reached = vec![false; kd.nodes.len()];
    let mut leaves = Vec::new();
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        if std::mem::replace(&mut reached[i], true) {
            return Err(format!("k-d tree node {i} is reached twice"));
        }
        let node = kd.nodes[i];
        if node.left == 0 {
            leaves.push((node.start as usize, node.end as usize));
        } else {
            stack.push(node.left as usize);
            stack.push(node.right as usize);
        }
    }
    leaves.sort_unstable();
    let mut at = 0;
    for (start, end) in leaves {
        if start != at {
            return Err(format!(
                "k-d tree leaves do not cover the training rows (a leaf starts at {start}, expected {at})"
            ));
        }
        at = end;
    }
    if at != n {
        return Err(format!(
            "k-d tree leaves cover {at} of the {n} training rows"
        ));
    }
    Ok(())
}
