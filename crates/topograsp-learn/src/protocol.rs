//! Evaluation protocols: which one, how many folds it gives, its splits, training and scoring on
//! one split, and the summary over folds. `topograsp cv` and `topograsp run` both go through
//! here, so the same data, protocol and seed give the same folds and the same numbers in both.
//!
//! * [`Protocol`]: every protocol the front ends offer, with its name in experiment files
//!   ([`Protocol::NAMES`]), the one text both print ([`Protocol::describe`]), the fold count
//!   ([`Protocol::n_folds`], e.g. `k = floor(1/p)`) and its splits ([`Protocol::splits`],
//!   built by [`crate::split`]);
//! * [`fit_scaled`] / [`score_scaled`] / [`evaluate_split`]: scaling fitted on the training
//!   rows only, the learner fitted on the scaled rows, the test rows scored with the same
//!   scaling;
//! * [`FoldSummary`]: mean and **population** standard deviation (divisor k, NumPy's default
//!   `np.std`, [`STD_CONVENTION`]) of each metric over folds, and the pooled confusion matrix.
//!
//! ```
//! use topograsp_learn::protocol::{Protocol, SplitRows};
//! let p = Protocol::from_name("kfold", Some(0.2)).unwrap();
//! assert_eq!(p, Protocol::Kfold { k: 5 });
//! assert_eq!(p.describe(), "kfold k=5");
//! assert_eq!(p.n_folds(100, 0).unwrap(), 5);
//! let labels = [1, -1, 1, -1, 1, -1, 1, -1, 1, -1];
//! let groups: Vec<u64> = (0..10).collect();
//! let rows = SplitRows { labels: &labels, groups: &groups, chunks: None };
//! assert_eq!(p.splits(&rows, 7).unwrap().len(), 5);
//! ```

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::learners::{AnyModel, LearnerSpec};
use crate::metrics::{Confusion, Metrics, Summary};
use crate::scale::{ScaleMethod, Scaler};
use crate::split::{self, Split};
use crate::{Dataset, LearnError, Model, Result};

/// How results are measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Protocol {
    /// Train on one dataset, test on a separate test set (no split).
    Separate,
    /// Stratified hold-out with test portion `p`.
    Holdout {
        /// Test portion in (0, 1).
        p: f64,
    },
    /// Hold-out in which a scene and its flipped copies (a group) stay on one side.
    GroupedHoldout {
        /// Test portion in (0, 1).
        p: f64,
    },
    /// Stratified k-fold (`k = floor(1 / p)` when given a test portion, as the thesis).
    Kfold {
        /// Number of folds.
        k: usize,
    },
    /// k-fold in which a group (a scene and its flipped copies) stays on one side.
    GroupedKfold {
        /// Number of folds.
        k: usize,
    },
    /// One fold per chunk of the data (the thesis's 5 disjoint chunks): each chunk is the test
    /// set once and the model trains on the others.
    LeaveOneChunkOut,
}

/// What [`Protocol::splits`] needs of the rows: labels, group ids and, for
/// leave-one-chunk-out, chunk ids.
#[derive(Debug, Clone, Copy)]
pub struct SplitRows<'a> {
    /// +1 / -1 per row.
    pub labels: &'a [i8],
    /// Group id per row (a scene and its flips share one).
    pub groups: &'a [u64],
    /// Chunk id per row, when the data has chunks.
    pub chunks: Option<&'a [u8]>,
}

impl<'a> SplitRows<'a> {
    /// The rows of a dataset.
    pub fn of(data: &'a Dataset) -> SplitRows<'a> {
        SplitRows {
            labels: data.labels(),
            groups: &data.groups,
            chunks: data.chunks.as_deref(),
        }
    }
}

/// The population standard deviation every fold summary reports, as JSON files state it.
pub const STD_CONVENTION: &str = "population (divisor k, as numpy.std)";

impl Protocol {
    /// The protocols' names, as experiment files write them.
    pub const NAMES: &'static [&'static str] = &[
        "separate",
        "holdout",
        "grouped-holdout",
        "kfold",
        "grouped-kfold",
        "leave-one-chunk-out",
    ];

    /// The protocol called `name` ([`Protocol::NAMES`]); hold-outs take `test_portion` as their
    /// test share and k-folds `k = floor(1 / test_portion)` folds (0.5 when `None`). `separate`
    /// and `leave-one-chunk-out` take no portion. Errors name what is wrong and what is
    /// accepted.
    pub fn from_name(name: &str, test_portion: Option<f64>) -> Result<Protocol> {
        let no_portion = |p: Protocol| match test_portion {
            Some(_) => Err(LearnError::Invalid(format!(
                "protocol {name:?} takes no test portion ({})",
                match p {
                    Protocol::Separate => "it tests on a separate test set",
                    _ => "it has one fold per chunk of the data",
                }
            ))),
            None => Ok(p),
        };
        let p = test_portion.unwrap_or(0.5);
        match name {
            "separate" => no_portion(Protocol::Separate),
            "leave-one-chunk-out" => no_portion(Protocol::LeaveOneChunkOut),
            "holdout" | "grouped-holdout" => {
                split::check_portion(p)?;
                Ok(if name == "holdout" {
                    Protocol::Holdout { p }
                } else {
                    Protocol::GroupedHoldout { p }
                })
            }
            "kfold" | "grouped-kfold" => {
                let k = split::folds_for_portion(p)?;
                Ok(if name == "kfold" {
                    Protocol::Kfold { k }
                } else {
                    Protocol::GroupedKfold { k }
                })
            }
            other => Err(LearnError::Invalid(format!(
                "unknown protocol {other:?}{} (protocols: {})",
                crate::suggestion(other, Protocol::NAMES),
                Protocol::NAMES.join(", ")
            ))),
        }
    }

    /// The name of the protocol's kind ([`Protocol::NAMES`]).
    pub fn name(&self) -> &'static str {
        match self {
            Protocol::Separate => "separate",
            Protocol::Holdout { .. } => "holdout",
            Protocol::GroupedHoldout { .. } => "grouped-holdout",
            Protocol::Kfold { .. } => "kfold",
            Protocol::GroupedKfold { .. } => "grouped-kfold",
            Protocol::LeaveOneChunkOut => "leave-one-chunk-out",
        }
    }

    /// The text every front end prints for the protocol: `separate`, `holdout p=0.5`,
    /// `grouped-holdout p=0.2`, `kfold k=5`, `grouped-kfold k=5`, `leave-one-chunk-out`.
    pub fn describe(&self) -> String {
        match self {
            Protocol::Holdout { p } | Protocol::GroupedHoldout { p } => {
                format!("{} p={p}", self.name())
            }
            Protocol::Kfold { k } | Protocol::GroupedKfold { k } => {
                format!("{} k={k}", self.name())
            }
            _ => self.name().to_string(),
        }
    }

    /// Whether rows sharing a group id always fall on one side.
    pub fn is_grouped(&self) -> bool {
        matches!(
            self,
            Protocol::GroupedHoldout { .. }
                | Protocol::GroupedKfold { .. }
                | Protocol::LeaveOneChunkOut
        )
    }

    /// How many folds (models per learner) the protocol gives on data of `n_rows` rows with
    /// `n_chunks` distinct chunk ids: 1 for `separate` and the hold-outs, `k` for the k-folds,
    /// one per chunk for leave-one-chunk-out. Errors when the data is too small for it (fewer
    /// rows than folds, fewer than 2 chunks, fewer than 2 rows for a hold-out).
    ///
    /// ```
    /// use topograsp_learn::protocol::Protocol;
    /// let p = Protocol::from_name("grouped-kfold", Some(0.3)).unwrap();
    /// assert_eq!(p.n_folds(50, 0).unwrap(), 3); // k = floor(1 / 0.3)
    /// assert_eq!(Protocol::LeaveOneChunkOut.n_folds(50, 5).unwrap(), 5);
    /// assert!(Protocol::Kfold { k: 10 }.n_folds(4, 0).is_err());
    /// ```
    pub fn n_folds(&self, n_rows: usize, n_chunks: usize) -> Result<usize> {
        match *self {
            Protocol::Separate => Ok(1),
            Protocol::Holdout { .. } | Protocol::GroupedHoldout { .. } => {
                if n_rows < 2 {
                    return Err(LearnError::Invalid(format!(
                        "a hold-out needs at least 2 rows, got {n_rows}"
                    )));
                }
                Ok(1)
            }
            Protocol::Kfold { k } | Protocol::GroupedKfold { k } => {
                split::check_k(k, n_rows, "rows")?;
                Ok(k)
            }
            Protocol::LeaveOneChunkOut => {
                if n_chunks < 2 {
                    return Err(LearnError::Invalid(format!(
                        "leave-one-chunk-out needs rows from at least 2 chunks, found {n_chunks}"
                    )));
                }
                Ok(n_chunks)
            }
        }
    }

    /// The protocol's splits of `rows` (seeded; sorted row indices on each side). `separate`
    /// has none (it is an error to ask); leave-one-chunk-out needs `rows.chunks`.
    pub fn splits(&self, rows: &SplitRows<'_>, seed: u64) -> Result<Vec<Split>> {
        let labels = rows.labels;
        match *self {
            Protocol::Separate => Err(LearnError::Invalid(
                "protocol \"separate\" tests on a separate test set: it has no split".into(),
            )),
            Protocol::Holdout { p } => Ok(vec![split::holdout(labels, p, seed)?]),
            Protocol::GroupedHoldout { p } => {
                Ok(vec![split::grouped_holdout(labels, rows.groups, p, seed)?])
            }
            Protocol::Kfold { k } => split::kfold(labels, k, seed),
            Protocol::GroupedKfold { k } => split::grouped_kfold(labels, rows.groups, k, seed),
            Protocol::LeaveOneChunkOut => match rows.chunks {
                Some(c) => split::leave_one_chunk_out(c),
                None => Err(LearnError::Invalid(
                    "leave-one-chunk-out needs each row's chunk, and the data records none".into(),
                )),
            },
        }
    }
}

/// Where the scaling of a model comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Scaling {
    /// Fitted on each model's training rows.
    Fit(ScaleMethod),
    /// Given (a libsvm range file), the same for every model.
    Fixed(Scaler),
}

impl Scaling {
    /// The scaler for training rows `train`.
    pub fn scaler_for(&self, train: &Dataset) -> Result<Scaler> {
        match self {
            Scaling::Fit(m) => m.fit(train),
            Scaling::Fixed(s) => {
                s.check_features(train.n_features())?;
                Ok(s.clone())
            }
        }
    }

    /// `minmax`, `standard`, ... or `range file`.
    pub fn name(&self) -> &'static str {
        match self {
            Scaling::Fit(m) => m.name(),
            Scaling::Fixed(_) => "range file",
        }
    }
}

/// A model fitted on scaled training rows, with its scaler.
#[derive(Debug, Clone)]
pub struct Trained {
    /// The fitted model (on scaled rows).
    pub model: AnyModel,
    /// The scaling fitted on (or given for) the training rows.
    pub scaler: Scaler,
    /// Wall-clock seconds of the learner's fit (scaling excluded).
    pub build_seconds: f64,
}

/// Fits the scaling on `train` (or takes the given one), scales a copy of `train` and fits
/// `spec` on it.
pub fn fit_scaled(spec: &LearnerSpec, scaling: &Scaling, train: &Dataset) -> Result<Trained> {
    let scaler = scaling.scaler_for(train)?;
    let mut scaled = train.clone();
    scaler.transform_dataset(&mut scaled)?;
    let t = Instant::now();
    let model = spec.fit(&scaled)?;
    Ok(Trained {
        model,
        scaler,
        build_seconds: t.elapsed().as_secs_f64(),
    })
}

/// The decision values of `model` on a copy of `test` scaled by `scaler`, with the seconds
/// the scoring took (scaling excluded).
pub fn score_scaled(model: &dyn Model, scaler: &Scaler, test: &Dataset) -> Result<(Vec<f64>, f64)> {
    let mut scaled = test.clone();
    scaler.transform_dataset(&mut scaled)?;
    let t = Instant::now();
    let scores = model.decision_function(scaled.features())?;
    Ok((scores, t.elapsed().as_secs_f64()))
}

/// `+1` where the score is `> 0`, else `-1` (the [`Model`] contract).
pub fn labels_of(scores: &[f64]) -> Vec<i8> {
    scores
        .iter()
        .map(|&s| if s > 0.0 { 1 } else { -1 })
        .collect()
}

/// One fold's results: sizes, timings and every metric on its test rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldResult {
    /// 1-based fold number.
    pub fold: usize,
    /// Training rows.
    pub n_train: usize,
    /// Test rows.
    pub n_test: usize,
    /// Seconds the learner's fit took.
    pub build_seconds: f64,
    /// Seconds the scoring of the test rows took.
    pub predict_seconds: f64,
    /// Every metric on the test rows.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// Trains `spec` on `split.train` of `data` (scaling fitted there) and tests on `split.test`;
/// `fold` is the 1-based fold number. Returns the fold's result and the scores of its test
/// rows (in `split.test` order).
pub fn evaluate_split(
    spec: &LearnerSpec,
    scaling: &Scaling,
    data: &Dataset,
    split: &Split,
    fold: usize,
) -> Result<(FoldResult, Vec<f64>)> {
    let train = data.subset(&split.train);
    let test = data.subset(&split.test);
    let t = fit_scaled(spec, scaling, &train)?;
    let (scores, predict_seconds) = score_scaled(&t.model, &t.scaler, &test)?;
    let metrics = Metrics::compute(test.labels(), &labels_of(&scores), &scores)?;
    Ok((
        FoldResult {
            fold,
            n_train: split.train.len(),
            n_test: split.test.len(),
            build_seconds: t.build_seconds,
            predict_seconds,
            metrics,
        },
        scores,
    ))
}

/// Every fold of `protocol` on `data` (splits seeded by `seed`): `spec` trained and tested on
/// each split with `scaling` ([`evaluate_split`]), `on_fold` called after each fold (a progress
/// bar; an error from it stops the run), then the [`FoldSummary`]. What `topograsp cv` prints
/// and what the Python package's `cross_validate` returns; `topograsp run` computes the same
/// folds through its cache.
pub fn cross_validate(
    spec: &LearnerSpec,
    scaling: &Scaling,
    data: &Dataset,
    protocol: &Protocol,
    seed: u64,
    mut on_fold: impl FnMut(&FoldResult) -> Result<()>,
) -> Result<(Vec<FoldResult>, FoldSummary)> {
    let splits = protocol.splits(&SplitRows::of(data), seed)?;
    let mut folds = Vec::with_capacity(splits.len());
    for (i, s) in splits.iter().enumerate() {
        let (fold, _) = evaluate_split(spec, scaling, data, s, i + 1)?;
        on_fold(&fold)?;
        folds.push(fold);
    }
    let summary = FoldSummary::of(folds.iter().map(|f| &f.metrics))?;
    Ok((folds, summary))
}

/// Dietterich's 5x2cv paired t-test of learners `a` and `b` on `data` ([`crate::stats`]): the
/// error rate of each on the ten 2-fold splits (grouped when `grouped`, seeds `seed..seed +
/// 5`), scaling fitted on each training half; `on_split` is called after each split. Returns
/// the test and the differences (A minus B), as `topograsp compare --learner A --learner B`.
pub fn five_by_two_cv(
    a: &LearnerSpec,
    b: &LearnerSpec,
    scaling: &Scaling,
    data: &Dataset,
    grouped: bool,
    seed: u64,
    mut on_split: impl FnMut(),
) -> Result<(crate::stats::TTest, [[f64; 2]; 5])> {
    let groups = grouped.then_some(data.groups.as_slice());
    crate::stats::five_by_two_cv(data.labels(), groups, seed, |s| {
        let err = |spec: &LearnerSpec| -> Result<f64> {
            let (fold, _) = evaluate_split(spec, scaling, data, s, 1)?;
            Ok(1.0 - fold.metrics.accuracy)
        };
        let r = (err(a)?, err(b)?);
        on_split();
        Ok(r)
    })
}

/// Mean and population standard deviation ([`STD_CONVENTION`]) of each metric over folds, and
/// the folds' pooled confusion matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldSummary {
    /// Number of folds.
    pub folds: usize,
    /// Precision over folds.
    pub precision: Summary,
    /// Recall over folds.
    pub recall: Summary,
    /// F1 over folds.
    pub f1: Summary,
    /// Accuracy over folds.
    pub accuracy: Summary,
    /// AUROC over the folds where it is defined (`None` if in none).
    pub auroc: Option<Summary>,
    /// The sum of the folds' confusion matrices, `[[TN, FP], [FN, TP]]`.
    pub confusion_matrix: [[u64; 2]; 2],
    /// Which standard deviation `std` is: [`STD_CONVENTION`].
    pub std_convention: String,
}

impl FoldSummary {
    /// Summarises per-fold metrics; errors when `folds` is empty.
    pub fn of<'m>(folds: impl IntoIterator<Item = &'m Metrics>) -> Result<FoldSummary> {
        let folds: Vec<&Metrics> = folds.into_iter().collect();
        let get = |f: fn(&Metrics) -> f64| {
            Summary::of(&folds.iter().map(|m| f(m)).collect::<Vec<_>>())
                .ok_or_else(|| LearnError::Invalid("no folds to summarise".into()))
        };
        let aurocs: Vec<f64> = folds.iter().filter_map(|m| m.auroc).collect();
        let pooled = folds
            .iter()
            .fold(Confusion::default(), |acc, m| acc.add(&m.confusion()));
        Ok(FoldSummary {
            folds: folds.len(),
            precision: get(|m| m.precision)?,
            recall: get(|m| m.recall)?,
            f1: get(|m| m.f1)?,
            accuracy: get(|m| m.accuracy)?,
            auroc: Summary::of(&aurocs),
            confusion_matrix: pooled.matrix(),
            std_convention: STD_CONVENTION.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_to_protocols_and_print_back() {
        let cases = [
            ("separate", None, Protocol::Separate, "separate", 1),
            (
                "holdout",
                None,
                Protocol::Holdout { p: 0.5 },
                "holdout p=0.5",
                1,
            ),
            (
                "grouped-holdout",
                Some(0.2),
                Protocol::GroupedHoldout { p: 0.2 },
                "grouped-holdout p=0.2",
                1,
            ),
            ("kfold", Some(0.3), Protocol::Kfold { k: 3 }, "kfold k=3", 3),
            (
                "grouped-kfold",
                Some(0.2),
                Protocol::GroupedKfold { k: 5 },
                "grouped-kfold k=5",
                5,
            ),
            (
                "leave-one-chunk-out",
                None,
                Protocol::LeaveOneChunkOut,
                "leave-one-chunk-out",
                4,
            ),
        ];
        for (name, p, want, text, k) in cases {
            let got = Protocol::from_name(name, p).unwrap();
            assert_eq!(got, want, "{name}");
            assert_eq!(got.describe(), text);
            assert_eq!(got.name(), name);
            assert_eq!(got.n_folds(40, 4).unwrap(), k, "{name}");
        }
        assert_eq!(
            Protocol::from_name("kfodl", None).unwrap_err().to_string(),
            "unknown protocol \"kfodl\"; did you mean kfold? (protocols: separate, holdout, \
             grouped-holdout, kfold, grouped-kfold, leave-one-chunk-out)"
        );
        assert_eq!(
            Protocol::from_name("kfold", Some(0.7))
                .unwrap_err()
                .to_string(),
            "a test portion of 0.7 gives k = floor(1/p) = 1 fold; k-fold cross-validation needs \
             a portion of at most 0.5"
        );
        assert_eq!(
            Protocol::from_name("holdout", Some(1.5))
                .unwrap_err()
                .to_string(),
            "the test portion must lie strictly between 0 and 1, got 1.5"
        );
        assert_eq!(
            Protocol::from_name("leave-one-chunk-out", Some(0.2))
                .unwrap_err()
                .to_string(),
            "protocol \"leave-one-chunk-out\" takes no test portion (it has one fold per chunk \
             of the data)"
        );
        assert!(Protocol::LeaveOneChunkOut.n_folds(40, 1).is_err());
        assert_eq!(
            Protocol::Kfold { k: 5 }
                .n_folds(3, 0)
                .unwrap_err()
                .to_string(),
            "5 folds need at least 5 rows, but there are 3"
        );
    }

    #[test]
    fn splits_follow_the_protocol() {
        let labels: Vec<i8> = (0..12).map(|i| if i % 3 == 0 { 1 } else { -1 }).collect();
        let groups: Vec<u64> = (0..12).map(|i| i / 2).collect();
        let chunks: Vec<u8> = (0..12).map(|i| (i % 3 + 1) as u8).collect();
        let rows = SplitRows {
            labels: &labels,
            groups: &groups,
            chunks: Some(&chunks),
        };
        assert_eq!(
            Protocol::Kfold { k: 3 }.splits(&rows, 4).unwrap(),
            split::kfold(&labels, 3, 4).unwrap()
        );
        assert_eq!(
            Protocol::GroupedKfold { k: 3 }.splits(&rows, 4).unwrap(),
            split::grouped_kfold(&labels, &groups, 3, 4).unwrap()
        );
        assert_eq!(
            Protocol::GroupedHoldout { p: 0.5 }
                .splits(&rows, 4)
                .unwrap(),
            vec![split::grouped_holdout(&labels, &groups, 0.5, 4).unwrap()]
        );
        let loco = Protocol::LeaveOneChunkOut.splits(&rows, 0).unwrap();
        assert_eq!(loco.len(), 3);
        assert_eq!(loco[0].test, vec![0, 3, 6, 9]);
        let none = SplitRows {
            chunks: None,
            ..rows
        };
        assert!(Protocol::LeaveOneChunkOut.splits(&none, 0).is_err());
        assert!(Protocol::Separate.splits(&rows, 0).is_err());
    }

    #[test]
    fn fold_summary_uses_population_std() {
        let a = Metrics::compute(&[1, -1], &[1, -1], &[1.0, 0.0]).unwrap();
        let b = Metrics::compute(&[1, -1], &[1, 1], &[1.0, 0.0]).unwrap();
        let s = FoldSummary::of([&a, &b]).unwrap();
        let ms = |mean, std| Summary { mean, std };
        assert_eq!(s.accuracy, ms(0.75, 0.25));
        assert_eq!(s.precision, ms(0.75, 0.25));
        assert_eq!(s.auroc, Some(ms(1.0, 0.0)));
        assert_eq!(s.confusion_matrix, [[1, 1], [0, 2]]);
        assert_eq!(s.std_convention, "population (divisor k, as numpy.std)");
        // 0.5, 0.7, 0.9: mean 0.7, population std sqrt(0.08 / 3)
        let m = |acc: f64| Metrics {
            accuracy: acc,
            ..a.clone()
        };
        let s = FoldSummary::of([&m(0.5), &m(0.7), &m(0.9)]).unwrap();
        assert!((s.accuracy.mean - 0.7).abs() < 1e-15);
        assert!((s.accuracy.std - (0.08f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!(FoldSummary::of(&[]).is_err());
    }

    #[test]
    fn evaluate_split_scales_on_the_training_rows() {
        // x = 0, 1, 2, 3 -> -1, -1, +1, +1; train on rows 0 and 3, test on 1 and 2
        let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![-1, -1, 1, 1]).unwrap();
        let spec = LearnerSpec::parse("knn", &[("k".into(), "1".into())]).unwrap();
        let split = Split {
            train: vec![0, 3],
            test: vec![1, 2],
        };
        let (r, scores) =
            evaluate_split(&spec, &Scaling::Fit(ScaleMethod::MinMax), &data, &split, 1).unwrap();
        assert_eq!((r.fold, r.n_train, r.n_test), (1, 2, 2));
        assert_eq!(labels_of(&scores), vec![-1, 1]);
        assert_eq!(r.metrics.accuracy, 1.0);
    }
}
