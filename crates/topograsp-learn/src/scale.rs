//! Feature scaling, fitted on training data only and stored with the model.
//!
//! `MinMax` maps each feature's training range `[min, max]` linearly onto `[lower, upper]`
//! without clamping, exactly as libsvm's `svm-scale` does (a feature with `min == max` is left
//! unchanged by svm-scale; here it maps to `lower`... see [`Scaler::transform_value`]).

use serde::{Deserialize, Serialize};

/// A fitted per-feature scaling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Scaler {
    /// No scaling.
    None,
    /// Linear map of `[mins[k], maxs[k]]` onto `[lower, upper]`, no clamping.
    MinMax {
        /// Target lower bound (0 for the thesis, -1 for libsvm / haf_grasping).
        lower: f64,
        /// Target upper bound.
        upper: f64,
        /// Per-feature training minimum.
        mins: Vec<f64>,
        /// Per-feature training maximum.
        maxs: Vec<f64>,
    },
    /// `(x - mean) / std` (a feature with std 0 is only centred).
    Standard {
        /// Per-feature mean.
        means: Vec<f64>,
        /// Per-feature standard deviation.
        stds: Vec<f64>,
    },
}

impl Scaler {
    /// Number of features the scaler was fitted on (`None` for `Scaler::None`).
    pub fn n_features(&self) -> Option<usize> {
        match self {
            Scaler::None => None,
            Scaler::MinMax { mins, .. } => Some(mins.len()),
            Scaler::Standard { means, .. } => Some(means.len()),
        }
    }

    /// Scales value `v` of feature `k`.
    ///
    /// For `MinMax`, as svm-scale: `v == min` gives `lower`, `v == max` gives `upper`, otherwise
    /// `lower + (upper - lower) * (v - min) / (max - min)`; a feature with `min == max` keeps
    /// its value (svm-scale skips it).
    #[inline]
    pub fn transform_value(&self, k: usize, v: f64) -> f64 {
        match self {
            Scaler::None => v,
            Scaler::MinMax {
                lower,
                upper,
                mins,
                maxs,
            } => {
                let (lo, hi) = (mins[k], maxs[k]);
                if lo == hi {
                    v
                } else if v == lo {
                    *lower
                } else if v == hi {
                    *upper
                } else {
                    lower + (upper - lower) * (v - lo) / (hi - lo)
                }
            }
            Scaler::Standard { means, stds } => {
                let s = stds[k];
                if s > 0.0 {
                    (v - means[k]) / s
                } else {
                    v - means[k]
                }
            }
        }
    }

    /// Scales a row-major matrix with `n_cols` columns in place.
    pub fn transform_in_place(&self, data: &mut [f64], n_cols: usize) {
        if matches!(self, Scaler::None) || n_cols == 0 {
            return;
        }
        for row in data.chunks_exact_mut(n_cols) {
            for (k, v) in row.iter_mut().enumerate() {
                *v = self.transform_value(k, *v);
            }
        }
    }
}
