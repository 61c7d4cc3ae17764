//! The benchmark's statistics: success rates with Wilson score intervals, and quantiles of
//! times.

use serde::{Deserialize, Serialize};

/// z of a two-sided 95 % normal interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// A success rate: `successes` of `trials`, with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Successes.
    pub successes: usize,
    /// Trials.
    pub trials: usize,
    /// `successes / trials` (0 when there are no trials).
    pub rate: f64,
    /// Lower end of the 95 % Wilson interval.
    pub low: f64,
    /// Upper end of the 95 % Wilson interval.
    pub high: f64,
}

impl Rate {
    /// The rate of `successes` in `trials` with its Wilson interval (0, 0..1 for no trials).
    pub fn new(successes: usize, trials: usize) -> Self {
        let (low, high) = wilson(successes, trials, Z_95);
        Rate {
            successes,
            trials,
            rate: if trials == 0 {
                0.0
            } else {
                successes as f64 / trials as f64
            },
            low,
            high,
        }
    }
}

impl std::fmt::Display for Rate {
    /// `87.5 % (77.2-93.5) of 56`, or `- of 0`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.trials == 0 {
            return write!(f, "- of 0");
        }
        write!(
            f,
            "{:.1} % ({:.1}-{:.1}) of {}",
            100.0 * self.rate,
            100.0 * self.low,
            100.0 * self.high,
            self.trials
        )
    }
}

/// The Wilson score interval of `k` successes in `n` trials at normal quantile `z`:
/// `(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`; (0, 1) when `n` is 0.
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n_f);
    let spread = z * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt();
    let d = 1.0 + z2 / n_f;
    (
        ((centre - spread) / d).max(0.0),
        ((centre + spread) / d).min(1.0),
    )
}

/// The `q` quantile (0..=1) of `values` by linear interpolation between order statistics
/// (numpy's default), or `None` for no values.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    Some(v[lo] + (v[hi] - v[lo]) * (pos - lo as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_computed_values() {
        // k = 8, n = 10: p = 0.8, z^2 = 3.8415; centre = 0.8 + 0.19207 = 0.99207;
        // spread = 1.96 sqrt(0.016 + 0.0096037) = 0.31362; d = 1.38415
        let (lo, hi) = wilson(8, 10, Z_95);
        assert!((lo - 0.490_162).abs() < 1e-5, "{lo}");
        assert!((hi - 0.943_317).abs() < 1e-5, "{hi}");
        // all successes: the upper end is 1, the lower n / (n + z^2)
        let (lo, hi) = wilson(20, 20, Z_95);
        assert_eq!(hi, 1.0);
        assert!((lo - 20.0 / (20.0 + Z_95 * Z_95)).abs() < 1e-12);
        assert_eq!(wilson(0, 0, Z_95), (0.0, 1.0));
        let r = Rate::new(7, 8);
        assert_eq!(r.to_string(), "87.5 % (52.9-97.8) of 8");
        assert_eq!(Rate::new(0, 0).to_string(), "- of 0");
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(3.0));
        // numpy.quantile([1, 2, 3, 4, 5], 0.9) = 4.6
        assert!((quantile(&v, 0.9).unwrap() - 4.6).abs() < 1e-12);
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[2.0, 4.0], 0.5), Some(3.0));
    }
}
