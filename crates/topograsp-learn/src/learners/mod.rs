//! The learner registry: every learner by its CLI name, its parameters from `name=value` text,
//! and one enum of fitted models that saves to a model file.
//!
//! ```
//! use topograsp_learn::learners::LearnerSpec;
//! use topograsp_learn::{Dataset, Model};
//! let pairs = vec![("k".to_string(), "1".to_string())];
//! let spec = LearnerSpec::parse("knn", &pairs).unwrap();
//! assert_eq!(spec.name(), "knn");
//! let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![-1, -1, 1, 1]).unwrap();
//! let model = spec.fit(&data).unwrap();
//! assert_eq!(model.predict(data.features()).unwrap(), vec![-1, -1, 1, 1]);
//! assert!(LearnerSpec::parse("knm", &[]).unwrap_err().to_string().contains("did you mean knn?"));
//! ```

pub mod ensemble;

use crate::forest::{ForestModel, ForestParams};
use crate::knn::{KnnModel, KnnParams};
use crate::logistic::{LogisticModel, LogisticParams};
use crate::params::{ParamInfo, Params};
use crate::sgd::{SgdModel, SgdParams};
use crate::svm_linear::{SvmLinearModel, SvmLinearParams};
use crate::svm_rbf::{SvmRbfModel, SvmRbfParams};
use crate::tree::{TreeModel, TreeParams};
use crate::{Dataset, LearnError, Learner, MatRef, Model, Result};
use ensemble::{StackModel, StackParams, VoteModel, VoteParams};
use serde::{Deserialize, Serialize};

/// One learner as `topograsp learners` lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LearnerInfo {
    /// CLI name.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its parameters.
    pub params: Vec<ParamInfo>,
}

macro_rules! registry {
    ($( $variant:ident($params:ty, $model:ty) = $summary:expr; )*) => {
        /// Unfitted parameters of any learner.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub enum LearnerSpec {
            $(
                #[doc = $summary]
                $variant($params),
            )*
        }

        /// A fitted model of any learner (what a model file holds).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub enum AnyModel {
            $(
                #[doc = $summary]
                $variant($model),
            )*
        }

        /// Every learner with its parameters, in a fixed order.
        pub fn list_learners() -> Vec<LearnerInfo> {
            vec![$(
                LearnerInfo {
                    name: <$params as Params>::LEARNER,
                    summary: $summary,
                    params: <$params as Params>::describe(),
                },
            )*]
        }

        impl LearnerSpec {
            /// The learner `name` with `pairs` applied to its defaults. An unknown learner is an
            /// error listing the learners (with a did-you-mean); an unknown parameter or a bad
            /// value is an error listing that learner's parameters.
            pub fn parse(name: &str, pairs: &[(String, String)]) -> Result<LearnerSpec> {
                $(
                    if name == <$params as Params>::LEARNER {
                        return Ok(LearnerSpec::$variant(<$params as Params>::from_pairs(pairs)?));
                    }
                )*
                Err(unknown_learner(name))
            }

            /// The learner's CLI name.
            pub fn name(&self) -> &'static str {
                match self {
                    $( LearnerSpec::$variant(_) => <$params as Params>::LEARNER, )*
                }
            }

            /// Every parameter's effective value as text (parseable back by [`LearnerSpec::parse`]).
            pub fn values(&self) -> Vec<(String, String)> {
                match self {
                    $( LearnerSpec::$variant(p) => p.values(), )*
                }
            }

            /// Validates the parameters and the data, and fits.
            pub fn fit(&self, data: &Dataset) -> Result<AnyModel> {
                match self {
                    $( LearnerSpec::$variant(p) => Ok(AnyModel::$variant(p.fit(data)?)), )*
                }
            }
        }

        impl AnyModel {
            /// The CLI name of the learner that fitted this model.
            pub fn learner(&self) -> &'static str {
                match self {
                    $( AnyModel::$variant(_) => <$params as Params>::LEARNER, )*
                }
            }

            /// Checks the structure of a model read from a file (children in range, shapes
            /// consistent, numbers finite, parameters in range), so that a crafted file
            /// cannot make prediction panic or answer silently wrong; the message says what
            /// is wrong. Every learner's fitted model has a `check` method.
            pub fn check(&self) -> std::result::Result<(), String> {
                match self {
                    $( AnyModel::$variant(m) => m.check(), )*
                }
            }

            fn inner(&self) -> &dyn Model {
                match self {
                    $( AnyModel::$variant(m) => m, )*
                }
            }
        }
    };
}

registry! {
    SvmLinear(SvmLinearParams, SvmLinearModel) = "C-SVM with a linear kernel, by dual coordinate descent (liblinear's method) or solver=smo (libsvm's: SVC's answers)";
    SvmRbf(SvmRbfParams, SvmRbfModel) = "C-SVM with an RBF kernel, trained by SMO (libsvm's method)";
    Sgd(SgdParams, SgdModel) = "linear model trained by stochastic gradient descent (scikit-learn's SGDClassifier)";
    Knn(KnnParams, KnnModel) = "exact k-nearest neighbours, Euclidean (brute force or k-d tree)";
    Tree(TreeParams, TreeModel) = "CART decision tree with scikit-learn's split rules";
    Forest(ForestParams, ForestModel) = "random forest of CART trees on bootstrap samples";
    Logistic(LogisticParams, LogisticModel) = "L2-regularised logistic regression";
    Vote(VoteParams, VoteModel) = "hard or soft vote of several learners";
    Stack(StackParams, StackModel) = "stacking: a final learner on the members' out-of-fold decision values";
}

impl LearnerSpec {
    /// A learner written as one text, `NAME` or `NAME:k=v,k=v` (the form of `compare
    /// --learner` and of ensemble members).
    pub fn parse_text(text: &str) -> Result<LearnerSpec> {
        let text = text.trim();
        let (name, rest) = match text.split_once(':') {
            Some((n, r)) => (n.trim(), r.trim()),
            None => (text, ""),
        };
        if name.is_empty() {
            return Err(LearnError::Param(format!(
                "learner {text:?} has no name (expected NAME or NAME:k=v,k=v)"
            )));
        }
        let pairs = rest
            .split(',')
            .map(str::trim)
            .filter(|p| !p.is_empty())
            .map(crate::params::split_pair)
            .collect::<Result<Vec<_>>>()?;
        LearnerSpec::parse(name, &pairs)
    }

    /// [`LearnerSpec::parse`], with `seed` as the learner's `seed` parameter when the learner
    /// takes one and `pairs` sets none: how `topograsp cv --seed` and an experiment file's
    /// `seed` reach the learners, one rule for both.
    pub fn parse_seeded(name: &str, pairs: &[(String, String)], seed: u64) -> Result<LearnerSpec> {
        let takes_seed = list_learners()
            .iter()
            .any(|l| l.name == name && l.params.iter().any(|p| p.name == "seed"));
        if takes_seed && !pairs.iter().any(|(k, _)| k == "seed") {
            let mut with_seed = pairs.to_vec();
            with_seed.push(("seed".into(), seed.to_string()));
            return LearnerSpec::parse(name, &with_seed);
        }
        LearnerSpec::parse(name, pairs)
    }

    /// Whether the models this spec fits answer `predict_proba`, known before fitting (so a
    /// front end can offer the method only where it works, as scikit-learn's estimators do):
    /// tree, forest, k-NN, vote and logistic always; the SVMs with `probability=true`; sgd
    /// with `loss=log` or `modified_huber`; stack when its final learner has them.
    pub fn has_proba(&self) -> bool {
        match self {
            LearnerSpec::SvmLinear(p) => p.probability,
            LearnerSpec::SvmRbf(p) => p.probability,
            LearnerSpec::Sgd(p) => matches!(
                p.loss,
                crate::sgd::SgdLoss::Log | crate::sgd::SgdLoss::ModifiedHuber
            ),
            LearnerSpec::Stack(p) => p.final_learner.has_proba(),
            LearnerSpec::Knn(_)
            | LearnerSpec::Tree(_)
            | LearnerSpec::Forest(_)
            | LearnerSpec::Logistic(_)
            | LearnerSpec::Vote(_) => true,
        }
    }
}

impl Model for AnyModel {
    fn n_features(&self) -> usize {
        self.inner().n_features()
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        self.inner().decision_function(x)
    }

    fn predict(&self, x: MatRef<'_>) -> Result<Vec<i8>> {
        self.inner().predict(x)
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        self.inner().predict_proba(x)
    }
}

/// The parameter tables of the learners `names` (every learner, in the registry's order, when
/// `names` is empty), in the order given: what `topograsp learners` prints (`--format json` is
/// this list serialised) and what a web page or Python binding shows. An unknown name is the
/// same error as [`LearnerSpec::parse`]'s (the learners, with a did-you-mean).
///
/// ```
/// use topograsp_learn::learners::learner_table;
/// let t = learner_table(&["knn"]).unwrap();
/// assert_eq!(t[0].params[0].name, "k");
/// assert_eq!(t[0].params[0].default, "3");
/// assert!(learner_table(&["knm"]).unwrap_err().to_string().contains("did you mean knn?"));
/// ```
pub fn learner_table<S: AsRef<str>>(names: &[S]) -> Result<Vec<LearnerInfo>> {
    let all = list_learners();
    if names.is_empty() {
        return Ok(all);
    }
    names
        .iter()
        .map(|n| {
            let n = n.as_ref();
            all.iter()
                .find(|l| l.name == n)
                .cloned()
                .ok_or_else(|| unknown_learner(n))
        })
        .collect()
}

/// Names of every learner.
pub fn learner_names() -> Vec<&'static str> {
    list_learners().into_iter().map(|l| l.name).collect()
}

fn unknown_learner(name: &str) -> LearnError {
    let names = learner_names();
    LearnError::Param(format!(
        "unknown learner {name:?}{} (learners: {})",
        crate::suggestion(name, &names),
        names.join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(p: &[(&str, &str)]) -> Vec<(String, String)> {
        p.iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn unknown_learner_lists_learners_with_a_hint() {
        let e = LearnerSpec::parse("forrest", &[]).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "unknown learner \"forrest\"; did you mean forest? (learners: {})",
                learner_names().join(", ")
            )
        );
        let e = LearnerSpec::parse("svm_rbf", &[]).unwrap_err().to_string();
        assert!(e.contains("did you mean svm-rbf?"), "{e}");
        let e = LearnerSpec::parse("perceptron", &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("unknown learner \"perceptron\" (learners: "),
            "{e}"
        );
    }

    #[test]
    fn parameter_errors_list_the_learners_parameters() {
        let e = LearnerSpec::parse("knn", &pairs(&[("n_neighbors", "3")]))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "learner knn has no parameter \"n_neighbors\"; its parameters are: k (default 3; \
             1..=training rows), weights (default uniform; uniform | distance), algorithm \
             (default auto; auto | brute | kd_tree)"
        );
        let e = LearnerSpec::parse("tree", &pairs(&[("criterion", "mse")]))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "learner tree: parameter criterion = \"mse\" is not valid (expected gini | entropy)"
        );
    }

    #[test]
    fn parse_seeded_gives_the_seed_to_learners_that_take_one() {
        let forest = LearnerSpec::parse_seeded("forest", &[], 9).unwrap();
        assert!(forest.values().contains(&("seed".into(), "9".into())));
        let own = LearnerSpec::parse_seeded("forest", &pairs(&[("seed", "2")]), 9).unwrap();
        assert!(own.values().contains(&("seed".into(), "2".into())));
        let knn = LearnerSpec::parse_seeded("knn", &[], 9).unwrap();
        assert_eq!(knn, LearnerSpec::parse("knn", &[]).unwrap());
    }

    #[test]
    fn has_proba_says_before_fitting_what_the_fitted_model_answers() {
        let x: Vec<f64> = (0..24)
            .map(|i| f64::from(i % 12) + f64::from(i / 12) * 0.5)
            .collect();
        let y: Vec<i8> = (0..12).map(|i| if i < 6 { -1 } else { 1 }).collect();
        let data = Dataset::new(x, 2, y).unwrap();
        let cases: &[(&str, &[(&str, &str)], bool)] = &[
            ("svm-linear", &[], false),
            ("svm-linear", &[("probability", "true")], true),
            ("svm-rbf", &[], false),
            ("svm-rbf", &[("probability", "true")], true),
            ("sgd", &[("loss", "hinge")], false),
            ("sgd", &[("loss", "log")], true),
            ("sgd", &[("loss", "modified_huber")], true),
            ("knn", &[], true),
            ("tree", &[], true),
            ("forest", &[("n_estimators", "3")], true),
            ("logistic", &[], true),
            ("vote", &[], true),
            ("stack", &[("folds", "2")], true),
            ("stack", &[("folds", "2"), ("final", "svm-linear")], false),
        ];
        for (name, p, want) in cases {
            let spec = LearnerSpec::parse(name, &pairs(p)).unwrap();
            assert_eq!(spec.has_proba(), *want, "{name} {p:?}");
            let model = spec.fit(&data).unwrap();
            let proba = model.predict_proba(data.features()).unwrap();
            assert_eq!(proba.is_some(), *want, "{name} {p:?} fitted");
        }
    }

    #[test]
    fn values_parse_back_to_the_same_spec() {
        for info in list_learners() {
            let spec = LearnerSpec::parse(info.name, &[]).unwrap();
            assert_eq!(spec.name(), info.name);
            let back = LearnerSpec::parse(info.name, &spec.values()).unwrap();
            assert_eq!(back, spec, "{}", info.name);
            let names: Vec<_> = info.params.iter().map(|p| p.name.to_string()).collect();
            let keys: Vec<_> = spec.values().into_iter().map(|(k, _)| k).collect();
            assert_eq!(names, keys, "{}", info.name);
        }
        let spec = LearnerSpec::parse("forest", &pairs(&[("n_estimators", "3")])).unwrap();
        assert_eq!(spec.values()[0], ("n_estimators".into(), "3".into()));
    }
}
