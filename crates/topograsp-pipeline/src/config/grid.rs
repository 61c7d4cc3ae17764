//! Parameter grids: a learner parameter given as a list in the experiment file
//! (`params = { C = [0.1, 1, 10], gamma = [0.01, 0.1] }`) expands to the grid of parameter
//! sets, and the optional `inner_cv = { folds = 3, metric = "f1" }` picks the best set per
//! (feature set, learner, outer fold) by an inner cross-validation on the outer training rows.
//!
//! The expansion lives here so that every consumer (the engine's runs, the shard engineer's
//! work units, the web's run count) sees the same sets in the same order; the selection is the
//! engine's (`engine/select.rs`).

use serde::Serialize;

/// One parameter set of a learner's grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamSet {
    /// `svm-rbf[C=1,gamma=0.1]`: the learner's label and the grid values of this set (just
    /// the label for a learner without lists).
    pub name: String,
    /// Every `name=value` parameter of this set: the scalars, then the grid values, in file
    /// order each.
    pub params: Vec<(String, String)>,
}

/// The metric the inner cross-validation maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GridMetric {
    /// (TP + TN) / n.
    Accuracy,
    /// The harmonic mean of precision and recall.
    F1,
    /// Area under the ROC curve (an inner fold of one class scores 0.5).
    Auroc,
    /// TP / (TP + FP).
    Precision,
    /// TP / (TP + FN).
    Recall,
}

impl GridMetric {
    /// Names as in the experiment file.
    pub const NAMES: [&'static str; 5] = ["accuracy", "f1", "auroc", "precision", "recall"];

    /// Parses one of [`GridMetric::NAMES`].
    pub fn parse(s: &str) -> Option<GridMetric> {
        Some(match s {
            "accuracy" => GridMetric::Accuracy,
            "f1" => GridMetric::F1,
            "auroc" => GridMetric::Auroc,
            "precision" => GridMetric::Precision,
            "recall" => GridMetric::Recall,
            _ => return None,
        })
    }

    /// The name as in the experiment file.
    pub fn name(self) -> &'static str {
        match self {
            GridMetric::Accuracy => "accuracy",
            GridMetric::F1 => "f1",
            GridMetric::Auroc => "auroc",
            GridMetric::Precision => "precision",
            GridMetric::Recall => "recall",
        }
    }
}

/// `inner_cv = { folds = 3, metric = "f1" }`: grouped, stratified k-fold on each outer fold's
/// training rows (a scene and its flips stay on one side), the experiment's seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InnerCv {
    /// Inner folds, 2..=20 (default 3).
    pub folds: usize,
    /// What the selection maximises (default `accuracy`); ties go to the first set in grid
    /// order.
    pub metric: GridMetric,
}

/// Most parameter sets one learner's grid may have (a typo such as a 10^6-long list would
/// otherwise queue millions of fits).
pub const MAX_GRID_SETS: usize = 1000;

/// The grid of `label`'s parameters: the `scalars` in every set, one set per combination of
/// the `axes`' values, the last axis varying fastest (as scikit-learn's `ParameterGrid` with
/// the keys in file order). Without axes: one set named `label`.
pub fn expand(
    label: &str,
    scalars: &[(String, String)],
    axes: &[(String, Vec<String>)],
) -> Vec<ParamSet> {
    if axes.is_empty() {
        return vec![ParamSet {
            name: label.to_string(),
            params: scalars.to_vec(),
        }];
    }
    let total: usize = axes.iter().map(|(_, v)| v.len()).product();
    let mut out = Vec::with_capacity(total);
    for mut i in 0..total {
        // mixed-radix digits, last axis least significant
        let mut picks = vec![0; axes.len()];
        for (a, (_, values)) in axes.iter().enumerate().rev() {
            picks[a] = i % values.len();
            i /= values.len();
        }
        let chosen: Vec<(String, String)> = axes
            .iter()
            .zip(&picks)
            .map(|((k, values), &p)| (k.clone(), values[p].clone()))
            .collect();
        let name = format!(
            "{label}[{}]",
            chosen
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(",")
        );
        let mut params = scalars.to_vec();
        params.extend(chosen);
        out.push(ParamSet { name, params });
    }
    out
}

/// One run of the experiment's matrix: a (feature set, learner) cell, or with a grid and no
/// `inner_cv` a (feature set, learner, parameter set) cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunCell {
    /// `HAF/svm-rbf` (`HAF/svm-rbf[C=1,gamma=0.1]` for one set of a grid without `inner_cv`).
    pub id: String,
    /// The learner's label, or for one set of a grid without `inner_cv` the set's name.
    pub label: String,
    /// For one set of a grid without `inner_cv`: the learner's label (the grid it belongs to).
    pub grid_of: Option<String>,
    /// Index into [`Experiment::feature_sets`](super::Experiment::feature_sets).
    pub set: usize,
    /// Index into [`Experiment::learners`](super::Experiment::learners).
    pub learner: usize,
    /// The parameter sets the run chooses from by the inner cross-validation (grid order), or
    /// the one set it runs.
    pub candidates: Vec<ParamSet>,
}

impl super::Experiment {
    /// The runs of the matrix in their stable order: feature sets, then learners, then (without
    /// `inner_cv`) each learner's parameter sets.
    pub fn runs(&self) -> Vec<RunCell> {
        let mut out = Vec::new();
        for (si, set) in self.feature_sets.iter().enumerate() {
            for (li, l) in self.learners.iter().enumerate() {
                let sets = l.param_sets();
                if self.inner_cv.is_some() || sets.len() == 1 {
                    out.push(RunCell {
                        id: format!("{}/{}", set.name, l.label),
                        label: l.label.clone(),
                        grid_of: None,
                        set: si,
                        learner: li,
                        candidates: sets,
                    });
                } else {
                    for p in sets {
                        out.push(RunCell {
                            id: format!("{}/{}", set.name, p.name),
                            label: p.name.clone(),
                            grid_of: Some(l.label.clone()),
                            set: si,
                            learner: li,
                            candidates: vec![p],
                        });
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(k: &str, v: &str) -> (String, String) {
        (k.to_string(), v.to_string())
    }

    #[test]
    fn the_last_axis_varies_fastest_and_names_show_the_grid_values_only() {
        let axes = vec![
            ("C".to_string(), vec!["0.1".to_string(), "1".to_string()]),
            (
                "gamma".to_string(),
                vec!["0.01".into(), "0.1".into(), "1".into()],
            ),
        ];
        let sets = expand("svm-rbf", &[s("probability", "false")], &axes);
        let names: Vec<&str> = sets.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "svm-rbf[C=0.1,gamma=0.01]",
                "svm-rbf[C=0.1,gamma=0.1]",
                "svm-rbf[C=0.1,gamma=1]",
                "svm-rbf[C=1,gamma=0.01]",
                "svm-rbf[C=1,gamma=0.1]",
                "svm-rbf[C=1,gamma=1]",
            ]
        );
        assert_eq!(
            sets[5].params,
            [s("probability", "false"), s("C", "1"), s("gamma", "1")]
        );
    }

    #[test]
    fn no_axes_is_one_set_named_by_the_label() {
        let sets = expand("fast-knn", &[s("k", "3")], &[]);
        assert_eq!(
            sets,
            [ParamSet {
                name: "fast-knn".into(),
                params: vec![s("k", "3")]
            }]
        );
    }

    #[test]
    fn metric_names_round_trip() {
        for n in GridMetric::NAMES {
            assert_eq!(GridMetric::parse(n).unwrap().name(), n);
        }
        assert_eq!(GridMetric::parse("F1"), None);
    }
}
