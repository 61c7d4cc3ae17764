//! Growing a CART tree: the presorted row lists, impurities, the best split of a node and the
//! two builders (all features, or features sampled per split as the forest does).

use super::*;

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
