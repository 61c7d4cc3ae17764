//! Evaluation protocols as index lists: hold-out, k-fold, grouped k-fold, leave-one-chunk-out.
//!
//! Every split is seeded (ChaCha8) and returns row indices, sorted ascending on each side, so
//! the same inputs and seed give the same split on every machine. The thesis's protocols:
//!
//! * a separate test set: no split at all (train on one file, evaluate on another);
//! * [`holdout`]: a stratified hold-out with test portion `p` (the thesis's default 0.5);
//! * [`kfold`]: stratified k-fold, with `k = floor(1 / p)` ([`folds_for_portion`]) when given a
//!   test portion, as the thesis does;
//! * [`grouped_kfold`] / [`grouped_holdout`]: rows sharing a group id (an original scene and its
//!   flipped copies) always fall on the same side;
//! * [`leave_one_chunk_out`]: one fold per chunk (the thesis's 5 disjoint chunks), tested on
//!   that chunk and trained on the others.
//!
//! Front ends pick among these through [`crate::protocol::Protocol`].
//!
//! ```
//! use topograsp_learn::split;
//! let labels = [1, 1, -1, -1, 1, -1, 1, -1];
//! let folds = split::kfold(&labels, 2, 7).unwrap();
//! assert_eq!(folds.len(), 2);
//! let mut tested: Vec<usize> = folds.iter().flat_map(|f| f.test.clone()).collect();
//! tested.sort();
//! assert_eq!(tested, (0..8).collect::<Vec<_>>());
//! assert_eq!(split::folds_for_portion(0.3).unwrap(), 3);
//! ```

use std::collections::BTreeMap;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{LearnError, Result};

/// One split: the rows to train on and the rows to test on (each sorted ascending, disjoint).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Split {
    /// Training rows.
    pub train: Vec<usize>,
    /// Test rows.
    pub test: Vec<usize>,
}

impl Split {
    /// The split whose test side is `test` (any order) and whose train side is every other row
    /// of `0..n`.
    fn from_test(n: usize, mut test: Vec<usize>) -> Split {
        test.sort_unstable();
        let mut is_test = vec![false; n];
        for &i in &test {
            is_test[i] = true;
        }
        let train = (0..n).filter(|&i| !is_test[i]).collect();
        Split { train, test }
    }
}

pub(crate) fn check_portion(p: f64) -> Result<()> {
    if !(p > 0.0 && p < 1.0) {
        return Err(LearnError::Invalid(format!(
            "the test portion must lie strictly between 0 and 1, got {p}"
        )));
    }
    Ok(())
}

/// The thesis's fold count for a test portion `p`: `floor(1 / p)`; errors unless it is >= 2
/// (that is, unless `0 < p <= 0.5`).
pub fn folds_for_portion(p: f64) -> Result<usize> {
    check_portion(p)?;
    let k = (1.0 / p).floor() as usize;
    if k < 2 {
        return Err(LearnError::Invalid(format!(
            "a test portion of {p} gives k = floor(1/p) = {k} fold; k-fold cross-validation needs a portion of at most 0.5"
        )));
    }
    Ok(k)
}

/// Row indices per class, negatives first, each shuffled by `rng`.
fn shuffled_by_class(labels: &[i8], rng: &mut ChaCha8Rng) -> [Vec<usize>; 2] {
    let mut neg: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] <= 0).collect();
    let mut pos: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] > 0).collect();
    neg.shuffle(rng);
    pos.shuffle(rng);
    [neg, pos]
}

/// A stratified hold-out: from each class, `round(p * n_class)` randomly chosen rows form the
/// test side, the rest the training side. Errors when `p` is not in (0, 1) or either side
/// would be empty.
pub fn holdout(labels: &[i8], test_portion: f64, seed: u64) -> Result<Split> {
    check_portion(test_portion)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut test = Vec::new();
    for class in shuffled_by_class(labels, &mut rng) {
        let n_test = (test_portion * class.len() as f64).round() as usize;
        test.extend_from_slice(&class[..n_test]);
    }
    let split = Split::from_test(labels.len(), test);
    check_sides(&split, labels.len(), test_portion)?;
    Ok(split)
}

fn check_sides(split: &Split, n: usize, p: f64) -> Result<()> {
    if split.test.is_empty() || split.train.is_empty() {
        return Err(LearnError::Invalid(format!(
            "a hold-out of test portion {p} on {n} rows leaves {} training and {} test rows; both need at least one",
            split.train.len(),
            split.test.len()
        )));
    }
    Ok(())
}

/// Stratified k-fold: each class is shuffled and dealt to the folds in turn (continuing the
/// turn from one class to the next), so fold sizes differ by at most one overall and per class.
/// Fold `f` tests on its rows and trains on all others. Errors when `k < 2` or `k` exceeds the
/// number of rows.
pub fn kfold(labels: &[i8], k: usize, seed: u64) -> Result<Vec<Split>> {
    check_k(k, labels.len(), "rows")?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tests = vec![Vec::new(); k];
    let mut turn = 0;
    for class in shuffled_by_class(labels, &mut rng) {
        for i in class {
            tests[turn % k].push(i);
            turn += 1;
        }
    }
    Ok(tests
        .into_iter()
        .map(|t| Split::from_test(labels.len(), t))
        .collect())
}

pub(crate) fn check_k(k: usize, n: usize, what: &str) -> Result<()> {
    if k < 2 {
        return Err(LearnError::Invalid(format!(
            "k-fold cross-validation needs at least 2 folds, got {k}"
        )));
    }
    if k > n {
        return Err(LearnError::Invalid(format!(
            "{k} folds need at least {k} {what}, but there are {n}"
        )));
    }
    Ok(())
}

/// A group: its rows and how many of them are positive.
struct Group {
    rows: Vec<usize>,
    positives: usize,
}

/// Groups in a seeded random order, then stably sorted by size, largest first.
fn ordered_groups(labels: &[i8], groups: &[u64], seed: u64) -> Result<Vec<Group>> {
    if groups.len() != labels.len() {
        return Err(LearnError::Shape(format!(
            "{} group ids for {} labels",
            groups.len(),
            labels.len()
        )));
    }
    let mut by_id: BTreeMap<u64, Group> = BTreeMap::new();
    for (i, (&g, &l)) in groups.iter().zip(labels).enumerate() {
        let e = by_id.entry(g).or_insert(Group {
            rows: Vec::new(),
            positives: 0,
        });
        e.rows.push(i);
        e.positives += usize::from(l > 0);
    }
    let mut list: Vec<Group> = by_id.into_values().collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    list.shuffle(&mut rng);
    list.sort_by_key(|g| std::cmp::Reverse(g.rows.len()));
    Ok(list)
}

/// Grouped k-fold: rows sharing a group id are never on both sides of a fold. Groups are taken
/// largest first (equal sizes in a seeded random order) and each goes to the fold with the
/// fewest rows of the group's majority class so far, ties broken by the fewest rows, then by
/// the lowest fold number: folds are stratified and, for groups of equal size (an original and
/// its flips), balanced in size to within one group per class. Every row is
/// tested exactly once. Errors when `k < 2` or there are fewer groups than folds.
pub fn grouped_kfold(labels: &[i8], groups: &[u64], k: usize, seed: u64) -> Result<Vec<Split>> {
    let list = ordered_groups(labels, groups, seed)?;
    check_k(k, list.len(), "groups")?;
    let mut tests = vec![Vec::new(); k];
    let mut pos = vec![0usize; k];
    for g in list {
        let majority_pos = 2 * g.positives >= g.rows.len();
        let class_count = |f: usize| {
            if majority_pos {
                pos[f]
            } else {
                tests[f].len() - pos[f]
            }
        };
        let f = (0..k)
            .min_by_key(|&f| (class_count(f), tests[f].len(), f))
            .unwrap_or(0);
        pos[f] += g.positives;
        tests[f].extend_from_slice(&g.rows);
    }
    Ok(tests
        .into_iter()
        .map(|t| Split::from_test(labels.len(), t))
        .collect())
}

/// A grouped hold-out: whole groups go to the test side until it holds at least
/// `round(p * n)` rows; groups are taken in a seeded random order, alternating between groups
/// whose majority is positive and negative in proportion to keep the classes stratified.
/// Errors when `p` is not in (0, 1) or a side would be empty.
pub fn grouped_holdout(
    labels: &[i8],
    groups: &[u64],
    test_portion: f64,
    seed: u64,
) -> Result<Split> {
    check_portion(test_portion)?;
    let list = ordered_groups(labels, groups, seed)?;
    let n = labels.len();
    let (mut pos_groups, mut neg_groups): (Vec<Group>, Vec<Group>) = list
        .into_iter()
        .partition(|g| 2 * g.positives >= g.rows.len());
    // Take from each kind until it reaches its share of the test side.
    let mut test = Vec::new();
    for kind in [&mut neg_groups, &mut pos_groups] {
        let rows: usize = kind.iter().map(|g| g.rows.len()).sum();
        let want = (test_portion * rows as f64).round() as usize;
        let mut taken = 0;
        for g in kind.iter() {
            if taken >= want {
                break;
            }
            taken += g.rows.len();
            test.extend_from_slice(&g.rows);
        }
    }
    let split = Split::from_test(n, test);
    check_sides(&split, n, test_portion)?;
    Ok(split)
}

/// Leave-one-chunk-out: one fold per distinct chunk id (ascending), testing on the rows of that
/// chunk and training on all other rows. `chunks` holds one id per row (the thesis's chunks
/// 1..=5). Errors when fewer than two chunks occur.
pub fn leave_one_chunk_out(chunks: &[u8]) -> Result<Vec<Split>> {
    let mut ids: Vec<u8> = chunks.to_vec();
    ids.sort_unstable();
    ids.dedup();
    if ids.len() < 2 {
        return Err(LearnError::Invalid(format!(
            "leave-one-chunk-out needs rows from at least 2 chunks, found {} ({:?})",
            ids.len(),
            ids
        )));
    }
    Ok(ids
        .into_iter()
        .map(|c| {
            let test = (0..chunks.len()).filter(|&i| chunks[i] == c).collect();
            Split::from_test(chunks.len(), test)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn tested_once(folds: &[Split], n: usize) {
        let mut count = vec![0; n];
        for f in folds {
            assert_eq!(f.train.len() + f.test.len(), n);
            for &i in &f.test {
                count[i] += 1;
            }
        }
        assert!(count.iter().all(|&c| c == 1), "{count:?}");
    }

    #[test]
    fn holdout_is_stratified_and_seeded() {
        let labels: Vec<i8> = (0..10).map(|i| if i < 6 { 1 } else { -1 }).collect();
        let s = holdout(&labels, 0.5, 3).unwrap();
        assert_eq!(s.test.len(), 5); // 3 of 6 positives + 2 of 4 negatives
        assert_eq!(s.test.iter().filter(|&&i| labels[i] == 1).count(), 3);
        assert_eq!(s, holdout(&labels, 0.5, 3).unwrap());
        assert_ne!(s, holdout(&labels, 0.5, 4).unwrap());
        assert!(s.test.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(
            holdout(&labels, 1.0, 0).unwrap_err().to_string(),
            "the test portion must lie strictly between 0 and 1, got 1"
        );
        assert!(holdout(&[1, -1], 0.1, 0).is_err()); // empty test side
    }

    #[test]
    fn fold_count_from_portion() {
        assert_eq!(folds_for_portion(0.5).unwrap(), 2);
        assert_eq!(folds_for_portion(0.2).unwrap(), 5);
        assert_eq!(folds_for_portion(0.1).unwrap(), 10);
        assert!(folds_for_portion(0.6).is_err());
    }

    #[test]
    fn kfold_balances_classes() {
        let labels: Vec<i8> = (0..20).map(|i| if i % 4 == 0 { 1 } else { -1 }).collect();
        let folds = kfold(&labels, 5, 1).unwrap();
        tested_once(&folds, 20);
        for f in &folds {
            assert_eq!(f.test.len(), 4);
            assert_eq!(f.test.iter().filter(|&&i| labels[i] == 1).count(), 1);
        }
        assert_eq!(
            kfold(&labels, 1, 0).unwrap_err().to_string(),
            "k-fold cross-validation needs at least 2 folds, got 1"
        );
        assert!(kfold(&labels, 21, 0).is_err());
    }

    #[test]
    fn chunks_fold_by_id() {
        let chunks = [1, 2, 3, 1, 5, 2];
        let folds = leave_one_chunk_out(&chunks).unwrap();
        assert_eq!(folds.len(), 4);
        assert_eq!(folds[0].test, vec![0, 3]);
        assert_eq!(folds[0].train, vec![1, 2, 4, 5]);
        assert_eq!(folds[3].test, vec![4]);
        tested_once(&folds, 6);
        assert!(leave_one_chunk_out(&[3, 3]).is_err());
    }

    #[test]
    fn grouped_folds_are_balanced_for_equal_groups() {
        // 12 groups of 4 (an original and 3 flips), 6 positive and 6 negative.
        let groups: Vec<u64> = (0..48).map(|i| i / 4).collect();
        let labels: Vec<i8> = groups
            .iter()
            .map(|g| if g % 2 == 0 { 1 } else { -1 })
            .collect();
        let folds = grouped_kfold(&labels, &groups, 3, 9).unwrap();
        for f in &folds {
            assert_eq!(f.test.len(), 16);
            assert_eq!(f.test.iter().filter(|&&i| labels[i] == 1).count(), 8);
        }
        let e = grouped_kfold(&labels, &groups, 13, 0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "13 folds need at least 13 groups, but there are 12"
        );
        let h = grouped_holdout(&labels, &groups, 0.5, 2).unwrap();
        assert_eq!(h.test.len(), 24);
        assert_eq!(h.test.iter().filter(|&&i| labels[i] == 1).count(), 12);
    }

    fn leaks(split: &Split, groups: &[u64]) -> bool {
        let train: std::collections::HashSet<u64> =
            split.train.iter().map(|&i| groups[i]).collect();
        split.test.iter().any(|&i| train.contains(&groups[i]))
    }

    proptest! {
        #[test]
        fn grouped_splits_never_leak_a_group(
            rows in proptest::collection::vec((0u64..15, any::<bool>()), 4..80),
            k in 2usize..6,
            seed in any::<u64>(),
        ) {
            let groups: Vec<u64> = rows.iter().map(|r| r.0).collect();
            let labels: Vec<i8> = rows.iter().map(|r| if r.1 { 1 } else { -1 }).collect();
            let n_groups = groups.iter().collect::<std::collections::BTreeSet<_>>().len();
            match grouped_kfold(&labels, &groups, k, seed) {
                Ok(folds) => {
                    prop_assert!(k <= n_groups);
                    prop_assert_eq!(folds.len(), k);
                    let mut count = vec![0; labels.len()];
                    for f in &folds {
                        prop_assert!(!leaks(f, &groups));
                        prop_assert!(!f.test.is_empty());
                        for &i in &f.test { count[i] += 1; }
                    }
                    prop_assert!(count.iter().all(|&c| c == 1));
                }
                Err(_) => prop_assert!(k > n_groups),
            }
            if let Ok(h) = grouped_holdout(&labels, &groups, 0.5, seed) {
                prop_assert!(!leaks(&h, &groups));
                prop_assert_eq!(h.train.len() + h.test.len(), labels.len());
            }
        }

        #[test]
        fn kfold_tests_every_row_once(n in 2usize..60, k in 2usize..8, seed in any::<u64>()) {
            let labels: Vec<i8> = (0..n).map(|i| if (i * 7) % 3 == 0 { 1 } else { -1 }).collect();
            if let Ok(folds) = kfold(&labels, k, seed) {
                let mut count = vec![0; n];
                for f in &folds {
                    for &i in &f.test { count[i] += 1; }
                    let max = folds.iter().map(|f| f.test.len()).max().unwrap();
                    prop_assert!(max - f.test.len() <= 1);
                }
                prop_assert!(count.iter().all(|&c| c == 1));
            } else {
                prop_assert!(k > n);
            }
        }
    }
}
