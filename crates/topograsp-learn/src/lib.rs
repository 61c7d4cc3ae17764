//! Learning for topograsp: datasets, scaling, classifiers, splits, metrics and significance tests.
//!
//! No geometry lives here. The [`Dataset`] learners fit on (a dense row-major matrix of features
//! with binary labels, +1 = the grasp succeeds, -1 = it fails, and a group id per row: an
//! original scene and its flipped copies share one, so that splits keep them together) is
//! `topograsp-data`'s, re-exported here.
//!
//! ```
//! use topograsp_learn::{Dataset, MatRef};
//! let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![-1, 1]).unwrap();
//! assert_eq!(data.n_rows(), 2);
//! assert_eq!(data.row(1), &[2.0, 3.0]);
//! let m: MatRef = data.features();
//! assert_eq!(m.n_cols, 2);
//! ```

mod check;
pub mod error;
pub mod forest;
pub mod knn;
pub mod learners;
pub use learners::ensemble;
pub mod libsvm_model;
pub(crate) mod linear;
pub mod logistic;
pub mod metrics;
pub mod model;
pub mod model_file;
pub mod params;
pub mod protocol;
pub mod scale;
pub mod sgd;
pub(crate) mod simd;
pub mod split;
pub mod stats;
pub mod svm;
pub mod svm_linear;
pub mod svm_rbf;
pub mod tree;

pub use error::{LearnError, Result};
pub use model::{Model, ProbabilityModel};
pub use params::{Learner, ParamInfo, Params};
pub use scale::Scaler;
pub use topograsp_data::{did_you_mean, DataError, Dataset, MatRef};

/// `"; did you mean NAME?"` when `word` is near one of `candidates` ([`did_you_mean`]), else
/// `""`: the hint learn's error messages end a name with.
pub(crate) fn suggestion(word: &str, candidates: &[&str]) -> String {
    did_you_mean(word, candidates)
        .map(|c| format!("; did you mean {c}?"))
        .unwrap_or_default()
}
