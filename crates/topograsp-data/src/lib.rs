//! The data every topograsp layer from features up shares: a labelled feature matrix
//! ([`Dataset`]: features, labels +1 / -1, group ids, feature names), a borrowed matrix view
//! ([`MatRef`]), their error type, and the one did-you-mean rule for names a user typed.
//!
//! It sits below `topograsp-features` (which builds datasets from grids and reads feature
//! files) and `topograsp-learn` (which fits models on them), so that neither depends on the
//! other for the type they exchange. No geometry and no learning live here.
//!
//! ```
//! use topograsp_data::{Dataset, MatRef};
//! let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![-1, 1]).unwrap();
//! assert_eq!(data.n_rows(), 2);
//! assert_eq!(data.row(1), &[2.0, 3.0]);
//! let m: MatRef = data.features();
//! assert_eq!(m.n_cols, 2);
//! ```

pub mod dataset;
pub mod error;
pub mod suggest;

pub use dataset::{Dataset, MatRef};
pub use error::{DataError, Result};
pub use suggest::did_you_mean;
