//! Classification metrics for the positive class +1, "the grasp succeeds".
//!
//! Conventions (stated because they decide the numbers):
//!
//! * the confusion matrix is `[[TN, FP], [FN, TP]]`: rows are the truth, columns the
//!   prediction, negatives (-1) first, the thesis's and scikit-learn's layout;
//! * precision `TP / (TP + FP)`, recall `TP / (TP + FN)`, F1 `2 TP / (2 TP + FP + FN)`,
//!   accuracy `(TP + TN) / n`;
//! * **zero division** as scikit-learn's default (`zero_division="warn"`): a ratio whose
//!   denominator is 0 is 0, and its name is listed in [`Metrics::zero_division`] (the warning
//!   flag): precision when nothing is predicted positive, recall when nothing is truly
//!   positive, F1 when neither exists (no TP, FP or FN);
//! * the ROC curve has one point per distinct score (ties form one step), from `[0, 0]` to
//!   `[1, 1]`, as `[false positive rate, true positive rate]`; AUROC is the exact area under it,
//!   equal to the Mann-Whitney pair count in which a tied positive/negative pair counts 1/2,
//!   computed with integers and one final division. Both are undefined (empty / `None`) when
//!   the truth holds one class only, where scikit-learn raises an error;
//! * across cross-validation folds, [`Summary`] gives the mean and the **population**
//!   standard deviation (divisor k, NumPy's default `np.std`, which is what users of
//!   scikit-learn's `cross_val_score` report); [`crate::protocol::FoldSummary`] applies it to
//!   every metric.
//!
//! ```
//! use topograsp_learn::metrics::Metrics;
//! let truth = [1, 1, -1, -1, 1];
//! let predicted = [1, -1, -1, 1, 1];
//! let scores = [0.9, -0.2, -0.5, 0.3, 0.8];
//! let m = Metrics::compute(&truth, &predicted, &scores).unwrap();
//! assert_eq!(m.confusion_matrix, [[1, 1], [1, 2]]);
//! assert_eq!(m.precision, 2.0 / 3.0);
//! assert_eq!(m.auroc, Some(5.0 / 6.0));
//! ```

use serde::{Deserialize, Serialize};

use crate::{DataError, LearnError, Result};

/// Counts of a binary confusion matrix.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Confusion {
    /// True negatives: truth -1, predicted -1.
    pub tn: u64,
    /// False positives: truth -1, predicted +1.
    pub fp: u64,
    /// False negatives: truth +1, predicted -1.
    pub fn_: u64,
    /// True positives: truth +1, predicted +1.
    pub tp: u64,
}

impl Confusion {
    /// Counts `truth` against `predicted` (labels +1 / -1; errors on other labels or lengths).
    pub fn from_labels(truth: &[i8], predicted: &[i8]) -> Result<Confusion> {
        check_len(truth.len(), predicted.len(), "predictions")?;
        let mut c = Confusion::default();
        for (row, (&t, &p)) in truth.iter().zip(predicted).enumerate() {
            let (t, p) = (is_pos(t, row)?, is_pos(p, row)?);
            match (t, p) {
                (false, false) => c.tn += 1,
                (false, true) => c.fp += 1,
                (true, false) => c.fn_ += 1,
                (true, true) => c.tp += 1,
            }
        }
        Ok(c)
    }

    /// `[[TN, FP], [FN, TP]]`.
    pub fn matrix(&self) -> [[u64; 2]; 2] {
        [[self.tn, self.fp], [self.fn_, self.tp]]
    }

    /// The element-wise sum of two matrices (pooling folds).
    pub fn add(&self, o: &Confusion) -> Confusion {
        Confusion {
            tn: self.tn + o.tn,
            fp: self.fp + o.fp,
            fn_: self.fn_ + o.fn_,
            tp: self.tp + o.tp,
        }
    }

    /// Total number of instances.
    pub fn total(&self) -> u64 {
        self.tn + self.fp + self.fn_ + self.tp
    }
}

fn is_pos(label: i8, row: usize) -> Result<bool> {
    match label {
        1 => Ok(true),
        -1 => Ok(false),
        l => Err(LearnError::Data(DataError::BadLabel {
            row,
            label: l as i64,
        })),
    }
}

fn check_len(n: usize, m: usize, what: &str) -> Result<()> {
    if n != m {
        return Err(LearnError::Shape(format!("{m} {what} for {n} true labels")));
    }
    Ok(())
}

/// `num / den`, or 0 with `flag` pushed to `warnings` when `den == 0`.
fn ratio(num: u64, den: u64, flag: &'static str, warnings: &mut Vec<String>) -> f64 {
    if den == 0 {
        warnings.push(flag.to_string());
        0.0
    } else {
        num as f64 / den as f64
    }
}

/// Every metric of one test: see the [module docs](self) for the conventions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `TP / (TP + FP)`.
    pub precision: f64,
    /// `TP / (TP + FN)`.
    pub recall: f64,
    /// `2 TP / (2 TP + FP + FN)`.
    pub f1: f64,
    /// `(TP + TN) / n`.
    pub accuracy: f64,
    /// Area under the ROC curve; `None` when the truth holds one class only.
    pub auroc: Option<f64>,
    /// `[[TN, FP], [FN, TP]]`.
    pub confusion_matrix: [[u64; 2]; 2],
    /// ROC points `[fpr, tpr]`, one per distinct score, from `[0, 0]` to `[1, 1]`.
    pub roc: Vec<[f64; 2]>,
    /// Number of instances.
    pub n_instances: usize,
    /// Names of the metrics that hit a zero division (set to 0) or are undefined
    /// (`auroc`): the warning flags.
    pub zero_division: Vec<String>,
}

impl Metrics {
    /// Computes every metric from the true labels, the predicted labels and the scores
    /// (larger = more likely +1; used for the ROC curve and AUROC only).
    ///
    /// Errors when the lengths differ, on labels other than +1 / -1, on non-finite scores, or
    /// when there are no instances.
    pub fn compute(truth: &[i8], predicted: &[i8], scores: &[f64]) -> Result<Metrics> {
        if truth.is_empty() {
            return Err(LearnError::Data(DataError::Empty));
        }
        let c = Confusion::from_labels(truth, predicted)?;
        let (roc, auroc) = roc_curve(truth, scores)?;
        let mut warnings = Vec::new();
        let precision = ratio(c.tp, c.tp + c.fp, "precision", &mut warnings);
        let recall = ratio(c.tp, c.tp + c.fn_, "recall", &mut warnings);
        let f1 = ratio(2 * c.tp, 2 * c.tp + c.fp + c.fn_, "f1", &mut warnings);
        if auroc.is_none() {
            warnings.push("auroc".into());
        }
        Ok(Metrics {
            precision,
            recall,
            f1,
            accuracy: (c.tp + c.tn) as f64 / c.total() as f64,
            auroc,
            confusion_matrix: c.matrix(),
            roc,
            n_instances: truth.len(),
            zero_division: warnings,
        })
    }

    /// The confusion counts.
    pub fn confusion(&self) -> Confusion {
        let [[tn, fp], [fn_, tp]] = self.confusion_matrix;
        Confusion { tn, fp, fn_, tp }
    }
}

/// The ROC curve and AUROC of `scores` against `truth` (see the [module docs](self)).
///
/// Returns an empty curve and `None` when the truth holds one class only. Errors on length
/// mismatch, bad labels or non-finite scores.
pub fn roc_curve(truth: &[i8], scores: &[f64]) -> Result<(Vec<[f64; 2]>, Option<f64>)> {
    check_len(truth.len(), scores.len(), "scores")?;
    let mut order: Vec<usize> = (0..truth.len()).collect();
    for (row, (&t, &s)) in truth.iter().zip(scores).enumerate() {
        is_pos(t, row)?;
        if !s.is_finite() {
            return Err(LearnError::Invalid(format!(
                "score of row {row} is {s} (scores must be finite)"
            )));
        }
    }
    let n_pos = truth.iter().filter(|&&t| t == 1).count() as u64;
    let n_neg = truth.len() as u64 - n_pos;
    if n_pos == 0 || n_neg == 0 {
        return Ok((Vec::new(), None));
    }
    order.sort_unstable_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    let mut roc = vec![[0.0, 0.0]];
    let (mut tp, mut fp) = (0u64, 0u64);
    // Twice the pair count: each negative scores 2 per positive above it, 1 per tied positive.
    let mut pairs2: u128 = 0;
    let mut i = 0;
    while i < order.len() {
        let s = scores[order[i]];
        let (mut tp_g, mut fp_g) = (0u64, 0u64);
        while i < order.len() && scores[order[i]] == s {
            if truth[order[i]] == 1 {
                tp_g += 1;
            } else {
                fp_g += 1;
            }
            i += 1;
        }
        pairs2 += fp_g as u128 * (2 * tp as u128 + tp_g as u128);
        tp += tp_g;
        fp += fp_g;
        roc.push([fp as f64 / n_neg as f64, tp as f64 / n_pos as f64]);
    }
    let auroc = pairs2 as f64 / (2.0 * n_pos as f64 * n_neg as f64);
    Ok((roc, Some(auroc)))
}

/// Mean and population standard deviation of a metric over folds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Mean over folds.
    pub mean: f64,
    /// Population standard deviation (divisor k) over folds.
    pub std: f64,
}

impl Summary {
    /// The summary of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Summary> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
        Some(Summary {
            mean,
            std: var.sqrt(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_computed_confusion() {
        // truth:     + + + + - - - - - -
        // predicted: + + + - + - - - - +
        let truth = [1, 1, 1, 1, -1, -1, -1, -1, -1, -1];
        let pred = [1, 1, 1, -1, 1, -1, -1, -1, -1, 1];
        let scores = [0.9, 0.8, 0.7, 0.1, 0.6, 0.2, 0.1, -0.3, -0.4, 0.7];
        let m = Metrics::compute(&truth, &pred, &scores).unwrap();
        assert_eq!(m.confusion_matrix, [[4, 2], [1, 3]]);
        assert_eq!(m.precision, 3.0 / 5.0);
        assert_eq!(m.recall, 3.0 / 4.0);
        assert_eq!(m.f1, 6.0 / 9.0);
        assert_eq!(m.accuracy, 0.7);
        assert!(m.zero_division.is_empty());
        // Pairs (pos above neg): 0.9, 0.8 beat all 6: 12; 0.7 beats 5, ties one (0.7): 5.5;
        // 0.1 beats -0.3, -0.4 and ties 0.1: 2.5; total 20 of 24.
        assert_eq!(m.auroc, Some(20.0 / 24.0));
        assert_eq!(
            m.roc,
            vec![
                [0.0, 0.0],
                [0.0, 0.25],
                [0.0, 0.5],
                [1.0 / 6.0, 0.75],
                [2.0 / 6.0, 0.75],
                [3.0 / 6.0, 0.75],
                [4.0 / 6.0, 1.0],
                [5.0 / 6.0, 1.0],
                [1.0, 1.0]
            ]
        );
    }

    #[test]
    fn all_one_class_predictions_follow_sklearn_zero_division() {
        let truth = [1, -1, -1, 1, -1];
        let scores = [0.0; 5];
        // Everything predicted negative: precision 0/0 -> 0 with a warning.
        let m = Metrics::compute(&truth, &[-1; 5], &scores).unwrap();
        assert_eq!(m.confusion_matrix, [[3, 0], [2, 0]]);
        assert_eq!((m.precision, m.recall, m.f1), (0.0, 0.0, 0.0));
        assert_eq!(m.accuracy, 0.6);
        assert_eq!(m.zero_division, vec!["precision"]);
        assert_eq!(m.auroc, Some(0.5)); // one tie group: every pair counts 1/2
        assert_eq!(m.roc, vec![[0.0, 0.0], [1.0, 1.0]]);
        // Everything predicted positive: precision 2/5, recall 1.
        let m = Metrics::compute(&truth, &[1; 5], &scores).unwrap();
        assert_eq!(m.confusion_matrix, [[0, 3], [0, 2]]);
        assert_eq!((m.precision, m.recall), (0.4, 1.0));
        assert_eq!(m.f1, 4.0 / 7.0);
        assert!(m.zero_division.is_empty());
        // Truth all negative, predicted all negative: precision, recall, f1 all 0/0.
        let m = Metrics::compute(&[-1, -1], &[-1, -1], &[0.1, 0.2]).unwrap();
        assert_eq!(m.confusion_matrix, [[2, 0], [0, 0]]);
        assert_eq!(m.accuracy, 1.0);
        assert_eq!(m.zero_division, vec!["precision", "recall", "f1", "auroc"]);
        assert_eq!(m.auroc, None);
        assert!(m.roc.is_empty());
        // Truth all positive, predicted all negative: recall 0 (defined), precision 0/0.
        let m = Metrics::compute(&[1, 1], &[-1, -1], &[0.1, 0.2]).unwrap();
        assert_eq!(m.confusion_matrix, [[0, 0], [2, 0]]);
        assert_eq!(m.zero_division, vec!["precision", "auroc"]);
    }

    /// Expected values: scikit-learn 1.9.1 (`precision_score`, `recall_score`, `f1_score`,
    /// `accuracy_score`, `roc_auc_score`, `confusion_matrix`) on the same vectors, computed by
    /// `bench/compare_sklearn.py --metrics-reference`.
    #[test]
    fn matches_sklearn_on_a_fixed_vector() {
        let (truth, pred, scores) = reference_vectors();
        let m = Metrics::compute(&truth, &pred, &scores).unwrap();
        assert_eq!(m.confusion_matrix, SK_CONFUSION);
        assert_eq!(m.precision, SK_PRECISION);
        assert_eq!(m.recall, SK_RECALL);
        assert_eq!(m.f1, SK_F1);
        assert_eq!(m.accuracy, SK_ACCURACY);
        assert!((m.auroc.unwrap() - SK_AUROC).abs() < 1e-15, "{:?}", m.auroc);
    }

    /// 40 instances from a fixed linear congruential sequence (reproduced in bench/), scores
    /// rounded to 0.1 so that there are ties.
    pub(crate) fn reference_vectors() -> (Vec<i8>, Vec<i8>, Vec<f64>) {
        let mut state: u64 = 12345;
        let mut next = || {
            state = (state * 1103515245 + 12345) % 2147483648;
            state
        };
        let (mut t, mut p, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..40 {
            let truth: i8 = if (next() >> 16) % 2 == 0 { 1 } else { -1 };
            let noise = ((next() >> 16) % 21) as f64 / 10.0 - 1.0; // -1.0 ..= 1.0 in steps of 0.1
            let score = ((0.5 * truth as f64 + noise) * 10.0).round() / 10.0;
            t.push(truth);
            p.push(if score > 0.0 { 1 } else { -1 });
            s.push(score);
        }
        (t, p, s)
    }

    const SK_CONFUSION: [[u64; 2]; 2] = [[17, 6], [4, 13]];
    const SK_PRECISION: f64 = 0.6842105263157895;
    const SK_RECALL: f64 = 0.7647058823529411;
    const SK_F1: f64 = 0.7222222222222222;
    const SK_ACCURACY: f64 = 0.75;
    const SK_AUROC: f64 = 0.9028132992327366;

    #[test]
    fn errors_name_the_problem() {
        assert_eq!(
            Metrics::compute(&[1, -1], &[1], &[0.0, 0.0])
                .unwrap_err()
                .to_string(),
            "1 predictions for 2 true labels"
        );
        assert_eq!(
            Metrics::compute(&[1, 0], &[1, 1], &[0.0, 0.0])
                .unwrap_err()
                .to_string(),
            "label of row 1 is 0 (expected +1 or -1)"
        );
        assert_eq!(
            Metrics::compute(&[1, -1], &[1, 1], &[0.0, f64::NAN])
                .unwrap_err()
                .to_string(),
            "score of row 1 is NaN (scores must be finite)"
        );
        assert!(matches!(
            Metrics::compute(&[], &[], &[]),
            Err(LearnError::Data(DataError::Empty))
        ));
    }

    fn brute_force_auc(truth: &[i8], scores: &[f64]) -> Option<f64> {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..truth.len() {
            for j in 0..truth.len() {
                if truth[i] == 1 && truth[j] == -1 {
                    den += 1.0;
                    if scores[i] > scores[j] {
                        num += 1.0;
                    } else if scores[i] == scores[j] {
                        num += 0.5;
                    }
                }
            }
        }
        (den > 0.0).then(|| num / den)
    }

    fn trapezoid(roc: &[[f64; 2]]) -> f64 {
        roc.windows(2)
            .map(|w| (w[1][0] - w[0][0]) * (w[1][1] + w[0][1]) / 2.0)
            .sum()
    }

    proptest! {
        #[test]
        fn auroc_equals_the_pair_count(rows in proptest::collection::vec((any::<bool>(), 0u8..8), 1..60)) {
            let truth: Vec<i8> = rows.iter().map(|r| if r.0 { 1 } else { -1 }).collect();
            let scores: Vec<f64> = rows.iter().map(|r| r.1 as f64 * 0.25 - 1.0).collect();
            let (roc, auc) = roc_curve(&truth, &scores).unwrap();
            let expected = brute_force_auc(&truth, &scores);
            match (auc, expected) {
                (Some(a), Some(e)) => {
                    prop_assert!((a - e).abs() < 1e-12, "{} vs {}", a, e);
                    prop_assert!((trapezoid(&roc) - e).abs() < 1e-12);
                    prop_assert_eq!(roc[0], [0.0, 0.0]);
                    prop_assert_eq!(*roc.last().unwrap(), [1.0, 1.0]);
                }
                (None, None) => prop_assert!(roc.is_empty()),
                other => prop_assert!(false, "{:?}", other),
            }
        }
    }
}
