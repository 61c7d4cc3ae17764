//! Feature scaling, fitted on training data only and stored with the model.
//!
//! Three methods ([`ScaleMethod`]):
//!
//! * **min-max** maps each feature's training range `[min, max]` linearly onto `[lower, upper]`,
//!   `[0, 1]` as in the thesis or `[-1, 1]` as libsvm's `svm-scale` and haf_grasping. It is
//!   applied exactly as `svm-scale` applies a range file (see [`Scaler::transform_value`]): no
//!   clamping, `v == min` gives `lower` and `v == max` gives `upper` exactly, and a feature with
//!   `min == max` (a constant feature, or one missing from a range file) is *skipped*, which in
//!   libsvm's sparse format means it is absent, i.e. 0;
//! * **standard** subtracts the training mean and divides by the population standard deviation
//!   (as scikit-learn's `StandardScaler`; a feature with deviation 0 is only centred);
//! * **none**.
//!
//! libsvm range files (`svm-scale -s FILE` / `-r FILE`) are read by [`read_range_file`] /
//! [`parse_range`] and written by [`write_range_file`]; the `y` section of such a file (target
//! scaling, for regression) is parsed and ignored.
//!
//! ```
//! use topograsp_learn::{scale, Dataset};
//! let train = Dataset::new(vec![0.0, 5.0, 2.0, 5.0, 4.0, 5.0], 2, vec![1, -1, 1]).unwrap();
//! let s = scale::fit_minmax(&train, 0.0, 1.0).unwrap();
//! assert_eq!(s.transform_value(0, 1.0), 0.25);
//! assert_eq!(s.transform_value(0, 8.0), 2.0); // no clamping
//! assert_eq!(s.transform_value(1, 5.0), 0.0); // constant feature: skipped, as svm-scale
//! let text = scale::format_range(&scale::fit_minmax(&train, -1.0, 1.0).unwrap()).unwrap();
//! assert_eq!(text, "x\n-1 1\n1 0 4\n");
//! ```

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{DataError, Dataset, LearnError, Result};
use topograsp_io::limits::MAX_FEATURES;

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

/// How to fit a scaler: the one list of scalings, for the CLI's `--scale` (whose clap value
/// type is derived from [`ScaleMethod::ALL`]) and experiment files' `scale` alike. Serialises as
/// its name (`minmax`, `minmax-sym`, `standard`, `none`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScaleMethod {
    /// Min-max onto `[0, 1]` (the thesis; the default).
    #[default]
    #[serde(rename = "minmax")]
    MinMax,
    /// Min-max onto `[-1, 1]` (libsvm's `svm-scale` default, haf_grasping).
    #[serde(rename = "minmax-sym")]
    MinMaxSym,
    /// Standardisation to mean 0, population standard deviation 1.
    #[serde(rename = "standard")]
    Standard,
    /// No scaling.
    #[serde(rename = "none")]
    None,
}

impl ScaleMethod {
    /// Every method with its CLI name.
    pub const ALL: [(ScaleMethod, &'static str); 4] = [
        (ScaleMethod::MinMax, "minmax"),
        (ScaleMethod::MinMaxSym, "minmax-sym"),
        (ScaleMethod::Standard, "standard"),
        (ScaleMethod::None, "none"),
    ];

    /// The names of [`ScaleMethod::ALL`], in order.
    pub const NAMES: [&'static str; 4] = ["minmax", "minmax-sym", "standard", "none"];

    /// One line on what the method does (for `--help` and docs).
    pub fn help(self) -> &'static str {
        match self {
            ScaleMethod::MinMax => "min-max to [0, 1], fitted on the training rows (the thesis)",
            ScaleMethod::MinMaxSym => {
                "min-max to [-1, 1], fitted on the training rows (libsvm's svm-scale, haf_grasping)"
            }
            ScaleMethod::Standard => {
                "mean 0, population standard deviation 1, fitted on the training rows"
            }
            ScaleMethod::None => "no scaling",
        }
    }

    /// Parses a CLI name (`minmax`, `minmax-sym`, `standard`, `none`).
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(m, _)| *m)
            .ok_or_else(|| {
                LearnError::Invalid(format!(
                    "unknown scaling {name:?}{}; expected one of {}",
                    crate::suggestion(name, &Self::NAMES),
                    Self::NAMES.join(", ")
                ))
            })
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(m, _)| *m == self)
            .map(|(_, n)| *n)
            .unwrap_or("none")
    }

    /// Fits this method on the training data.
    pub fn fit(self, train: &Dataset) -> Result<Scaler> {
        match self {
            ScaleMethod::MinMax => fit_minmax(train, 0.0, 1.0),
            ScaleMethod::MinMaxSym => fit_minmax(train, -1.0, 1.0),
            ScaleMethod::Standard => fit_standard(train),
            ScaleMethod::None => Ok(Scaler::None),
        }
    }
}

fn check_fit_input(train: &Dataset) -> Result<()> {
    if train.n_rows() == 0 {
        return Err(LearnError::Data(DataError::Empty));
    }
    Ok(train.features().check_finite()?)
}

/// Fits min-max scaling onto `[lower, upper]` on the training data (per-feature min and max).
///
/// Errors on zero rows, non-finite values, or `lower >= upper`.
pub fn fit_minmax(train: &Dataset, lower: f64, upper: f64) -> Result<Scaler> {
    if !(lower.is_finite() && upper.is_finite() && lower < upper) {
        return Err(LearnError::Invalid(format!(
            "min-max scaling needs finite lower < upper, got [{lower}, {upper}]"
        )));
    }
    check_fit_input(train)?;
    let d = train.n_features();
    let mut mins = vec![f64::INFINITY; d];
    let mut maxs = vec![f64::NEG_INFINITY; d];
    for row in train.features().rows() {
        // Plain comparisons (the values are finite) so that the loop vectorises.
        for ((lo, hi), &v) in mins.iter_mut().zip(maxs.iter_mut()).zip(row) {
            if v < *lo {
                *lo = v;
            }
            if v > *hi {
                *hi = v;
            }
        }
    }
    // svm-scale's arithmetic, (upper - lower) * (v - min), must stay within f64 for the
    // training values, else they would scale to infinity or NaN.
    if let Some(k) = (0..d).find(|&k| !((upper - lower) * (maxs[k] - mins[k])).is_finite()) {
        return Err(LearnError::Invalid(format!(
            "feature {k} spans [{:e}, {:e}], too wide for min-max scaling onto [{lower}, \
             {upper}] in f64 (rescale the feature)",
            mins[k], maxs[k]
        )));
    }
    Ok(Scaler::MinMax {
        lower,
        upper,
        mins,
        maxs,
    })
}

/// Fits standardisation on the training data: per-feature mean and population standard
/// deviation (divisor n, as scikit-learn's `StandardScaler`). Errors on zero rows or
/// non-finite values.
pub fn fit_standard(train: &Dataset) -> Result<Scaler> {
    check_fit_input(train)?;
    let d = train.n_features();
    let n = train.n_rows() as f64;
    let mut means = vec![0.0; d];
    for row in train.features().rows() {
        for k in 0..d {
            means[k] += row[k];
        }
    }
    means.iter_mut().for_each(|m| *m /= n);
    // Two-pass variance: numerically stable for features with a large offset.
    let mut vars = vec![0.0; d];
    for row in train.features().rows() {
        for k in 0..d {
            let e = row[k] - means[k];
            vars[k] += e * e;
        }
    }
    let stds: Vec<f64> = vars.into_iter().map(|v| (v / n).sqrt()).collect();
    // Sums of values near 1e308 overflow: a clear error instead of NaN after scaling.
    if let Some(k) = (0..d).find(|&k| !(means[k].is_finite() && stds[k].is_finite())) {
        return Err(LearnError::Invalid(format!(
            "feature {k} has mean {} and standard deviation {}, not finite: standard scaling \
             cannot use it (rescale the feature)",
            means[k], stds[k]
        )));
    }
    Ok(Scaler::Standard { means, stds })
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

    /// A short description, e.g. `minmax [0, 1]`, `standard`, `none`.
    pub fn describe(&self) -> String {
        match self {
            Scaler::None => "none".into(),
            Scaler::MinMax { lower, upper, .. } => format!("minmax [{lower}, {upper}]"),
            Scaler::Standard { .. } => "standard".into(),
        }
    }

    /// Scales value `v` of feature `k` (0-based).
    ///
    /// For `MinMax`, exactly as svm-scale's `output()`: a feature with `min == max` is skipped
    /// (svm-scale does not write it, so libsvm reads it as 0: here it becomes 0, and so does a
    /// feature `k` beyond the fitted ones, as svm-scale treats features missing from a range
    /// file); otherwise `v == min` gives `lower`, `v == max` gives `upper`, and anything else
    /// `lower + (upper - lower) * (v - min) / (max - min)`, not clamped. For `Standard`,
    /// `(v - mean) / std`, or `v - mean` when `std == 0`; a feature beyond the fitted ones is
    /// left as it is.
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
                let (Some(&lo), Some(&hi)) = (mins.get(k), maxs.get(k)) else {
                    return 0.0;
                };
                if lo == hi {
                    0.0
                } else if v == lo {
                    *lower
                } else if v == hi {
                    *upper
                } else {
                    lower + (upper - lower) * (v - lo) / (hi - lo)
                }
            }
            Scaler::Standard { means, stds } => {
                let (Some(&m), Some(&s)) = (means.get(k), stds.get(k)) else {
                    return v;
                };
                if s > 0.0 {
                    (v - m) / s
                } else {
                    v - m
                }
            }
        }
    }

    /// Scales a row-major matrix with `n_cols` columns in place.
    pub fn transform_in_place(&self, data: &mut [f64], n_cols: usize) {
        if n_cols == 0 {
            return;
        }
        match self {
            Scaler::None => {}
            // Same arithmetic as `transform_value`, with the match hoisted out of the loop.
            Scaler::MinMax {
                lower,
                upper,
                mins,
                maxs,
            } if mins.len() >= n_cols && maxs.len() >= n_cols => {
                let (lower, upper) = (*lower, *upper);
                let (mins, maxs) = (&mins[..n_cols], &maxs[..n_cols]);
                for row in data.chunks_exact_mut(n_cols) {
                    for ((v, &lo), &hi) in row.iter_mut().zip(mins).zip(maxs) {
                        // Every case computed, then chosen: selects vectorise, branches do
                        // not (a constant feature divides by zero here; that value is dropped).
                        let x = *v;
                        let r = lower + (upper - lower) * (x - lo) / (hi - lo);
                        let r = if x == hi { upper } else { r };
                        let r = if x == lo { lower } else { r };
                        *v = if lo == hi { 0.0 } else { r };
                    }
                }
            }
            _ => {
                for row in data.chunks_exact_mut(n_cols) {
                    for (k, v) in row.iter_mut().enumerate() {
                        *v = self.transform_value(k, *v);
                    }
                }
            }
        }
    }

    /// Checks that the scaler fits data of `n_features` features.
    pub fn check_features(&self, n_features: usize) -> Result<()> {
        match self.n_features() {
            Some(n) if n != n_features => Err(LearnError::Data(DataError::FeatureCount {
                expected: n,
                got: n_features,
            })),
            _ => Ok(()),
        }
    }

    /// Scales every row of `data` in place, after checking the feature count.
    pub fn transform_dataset(&self, data: &mut Dataset) -> Result<()> {
        self.check_features(data.n_features())?;
        let n = data.n_features();
        self.transform_in_place(data.features_mut(), n);
        Ok(())
    }

    /// This scaler for data of `n_features` features: a min-max scaler read from a range file
    /// that lists fewer features (svm-scale leaves out constant ones) is padded with skipped
    /// features (`min == max == 0`, scaled to 0 as svm-scale does); more features than the
    /// data has is an error. Other scalers must match exactly.
    pub fn padded_to(self, n_features: usize) -> Result<Scaler> {
        match self {
            Scaler::MinMax {
                lower,
                upper,
                mut mins,
                mut maxs,
            } if mins.len() < n_features => {
                mins.resize(n_features, 0.0);
                maxs.resize(n_features, 0.0);
                Ok(Scaler::MinMax {
                    lower,
                    upper,
                    mins,
                    maxs,
                })
            }
            other => {
                other.check_features(n_features)?;
                Ok(other)
            }
        }
    }
}

/// Formats a number as C's `printf("%.16g")`, which svm-scale uses for range files: 16
/// significant digits, trailing zeros dropped, exponent form (`1.5e-07`) below 1e-4 and from
/// 1e16 on.
fn fmt_num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let sci = format!("{v:.15e}"); // d.ddddddddddddddde[-]x, correctly rounded
    let (mant, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |t: &str| -> String {
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t.to_string()
        }
    };
    if (-4..16).contains(&exp) {
        let decimals = (15 - exp).max(0) as usize;
        trim(&format!("{v:.decimals$}"))
    } else {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mant), exp.abs())
    }
}

/// The text of a libsvm range file for a min-max scaler: `x`, `lower upper`, then
/// `index min max` (1-based) for every feature with `min != max` (svm-scale leaves constant
/// features out). Numbers are written as svm-scale writes them (`%.16g`), so a range file
/// read and written again is byte-identical. Errors for other scalers.
pub fn format_range(scaler: &Scaler) -> Result<String> {
    let Scaler::MinMax {
        lower,
        upper,
        mins,
        maxs,
    } = scaler
    else {
        return Err(LearnError::Invalid(format!(
            "only min-max scaling can be written as a libsvm range file, not {}",
            scaler.describe()
        )));
    };
    let mut s = String::new();
    let _ = writeln!(s, "x\n{} {}", fmt_num(*lower), fmt_num(*upper));
    for (k, (&lo, &hi)) in mins.iter().zip(maxs).enumerate() {
        if lo != hi {
            let _ = writeln!(s, "{} {} {}", k + 1, fmt_num(lo), fmt_num(hi));
        }
    }
    Ok(s)
}

/// Writes a min-max scaler as a libsvm range file (atomically; see [`format_range`]).
pub fn write_range_file(path: &Path, scaler: &Scaler) -> Result<()> {
    let text = format_range(scaler)?;
    topograsp_io::write_bytes_atomic(path, text.as_bytes()).map_err(|source| LearnError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a libsvm range file (see [`parse_range`]).
pub fn read_range_file(path: &Path) -> Result<Scaler> {
    let bytes = std::fs::read(path).map_err(|source| LearnError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| LearnError::File {
        path: path.to_path_buf(),
        reason: format!(
            "not UTF-8 text at byte {} (expected a libsvm range file)",
            e.utf8_error().valid_up_to()
        ),
    })?;
    parse_range(&text, path)
}

/// Parses the text of a libsvm range file into a min-max scaler with one feature per index up
/// to the largest listed; unlisted indices get `min == max == 0` (skipped, as svm-scale does).
///
/// Layout: an optional `y` section (`y`, `y_lower y_upper`, `y_min y_max`; ignored), then `x`,
/// `lower upper`, and lines `index min max` with strictly increasing 1-based indices, at most
/// [`MAX_FEATURES`] (checked before the lists grow to it). Errors name `path` and the line.
pub fn parse_range(text: &str, path: &Path) -> Result<Scaler> {
    let err = |line: usize, reason: String| LearnError::File {
        path: path.to_path_buf(),
        reason: format!("line {line}: {reason}"),
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let nums = |n: usize, l: &str, what: &str| -> std::result::Result<Vec<f64>, String> {
        let parts: Vec<&str> = l.split_whitespace().collect();
        if parts.len() != n {
            return Err(format!("expected {what}, got {l:?}"));
        }
        parts
            .iter()
            .map(|p| match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("{p:?} is not a finite number (expected {what})")),
            })
            .collect()
    };
    let mut next = || lines.next();
    let (mut ln, mut l) = next().ok_or_else(|| err(1, "empty file (expected `x`)".into()))?;
    if l == "y" {
        for what in ["`y_lower y_upper`", "`y_min y_max`"] {
            let (n, t) = next().ok_or_else(|| err(ln + 1, format!("ends; expected {what}")))?;
            nums(2, t, what).map_err(|r| err(n, r))?;
            ln = n;
        }
        (ln, l) = next().ok_or_else(|| err(ln + 1, "ends; expected `x`".into()))?;
    }
    if l != "x" {
        return Err(err(ln, format!("expected `x` (or `y`), got {l:?}")));
    }
    let (n, t) = next().ok_or_else(|| err(ln + 1, "ends; expected `lower upper`".into()))?;
    let b = nums(2, t, "`lower upper`").map_err(|r| err(n, r))?;
    let (lower, upper) = (b[0], b[1]);
    if lower >= upper {
        return Err(err(n, format!("lower {lower} is not below upper {upper}")));
    }
    let mut mins = Vec::new();
    let mut maxs = Vec::new();
    for (n, t) in lines {
        let parts: Vec<&str> = t.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(err(n, format!("expected `index min max`, got {t:?}")));
        }
        let idx: usize = parts[0]
            .parse()
            .ok()
            .filter(|&i| i >= 1)
            .ok_or_else(|| err(n, format!("index {:?} is not an integer >= 1", parts[0])))?;
        if idx > MAX_FEATURES {
            return Err(err(
                n,
                format!("index {idx} is above the limit of {MAX_FEATURES} features"),
            ));
        }
        if idx <= mins.len() {
            return Err(err(
                n,
                format!(
                    "index {idx} is not above the previous index {} (indices must increase)",
                    mins.len()
                ),
            ));
        }
        let v =
            nums(2, &parts[1..].join(" "), "`min max` after the index").map_err(|r| err(n, r))?;
        if v[0] > v[1] {
            return Err(err(
                n,
                format!("min {} is above max {} (expected min <= max)", v[0], v[1]),
            ));
        }
        mins.resize(idx - 1, 0.0);
        maxs.resize(idx - 1, 0.0);
        mins.push(v[0]);
        maxs.push(v[1]);
    }
    Ok(Scaler::MinMax {
        lower,
        upper,
        mins,
        maxs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared() -> std::path::PathBuf {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
        assert!(
            p.is_dir(),
            "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
            p.display()
        );
        p
    }

    #[test]
    fn minmax_follows_svm_scale_output() {
        let s = Scaler::MinMax {
            lower: -1.0,
            upper: 1.0,
            mins: vec![0.0, 2.0, -3.0],
            maxs: vec![4.0, 2.0, 1.0],
        };
        assert_eq!(s.transform_value(0, 0.0), -1.0);
        assert_eq!(s.transform_value(0, 4.0), 1.0);
        assert_eq!(s.transform_value(0, 1.0), -0.5);
        assert_eq!(s.transform_value(0, 6.0), 2.0); // not clamped
        assert_eq!(s.transform_value(0, -4.0), -3.0);
        assert_eq!(s.transform_value(1, 2.0), 0.0); // min == max: skipped
        assert_eq!(s.transform_value(1, 7.0), 0.0);
        assert_eq!(s.transform_value(2, 0.0), 0.5);
        assert_eq!(s.transform_value(3, 9.0), 0.0); // beyond the range file
        let mut m = vec![1.0, 2.0, 0.0, 4.0, 5.0, -3.0];
        s.transform_in_place(&mut m, 3);
        assert_eq!(m, vec![-0.5, 0.0, 0.5, 1.0, 0.0, -1.0]);
    }

    #[test]
    fn batch_scaling_equals_value_by_value() {
        // Values on and between the bounds, beyond them, and a constant feature.
        let mins = vec![0.1, -2.0, 3.0, 0.0];
        let maxs = vec![0.7, 5.0, 3.0, 1e-300];
        let s = Scaler::MinMax {
            lower: -1.0,
            upper: 1.0,
            mins: mins.clone(),
            maxs: maxs.clone(),
        };
        let mut m = Vec::new();
        let mut state = 7u64;
        for r in 0..50 {
            for k in 0..4 {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                m.push(match r % 4 {
                    0 => mins[k],
                    1 => maxs[k],
                    _ => mins[k] - 1.0 + u * (maxs[k] - mins[k] + 2.0),
                });
            }
        }
        let mut batch = m.clone();
        s.transform_in_place(&mut batch, 4);
        for (i, (b, v)) in batch.iter().zip(&m).enumerate() {
            assert_eq!(
                b.to_bits(),
                s.transform_value(i % 4, *v).to_bits(),
                "value {i}"
            );
        }
    }

    #[test]
    fn fits_on_training_data() {
        let d = Dataset::new(vec![1.0, 10.0, 3.0, 10.0, 5.0, 10.0], 2, vec![1, -1, 1]).unwrap();
        let s = fit_minmax(&d, 0.0, 1.0).unwrap();
        assert_eq!(
            s,
            Scaler::MinMax {
                lower: 0.0,
                upper: 1.0,
                mins: vec![1.0, 10.0],
                maxs: vec![5.0, 10.0]
            }
        );
        let Scaler::Standard { means, stds } = fit_standard(&d).unwrap() else {
            panic!("not standard")
        };
        assert_eq!(means, vec![3.0, 10.0]);
        // population std of 1, 3, 5: sqrt(8/3)
        assert!((stds[0] - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(stds[1], 0.0);
        let st = fit_standard(&d).unwrap();
        assert!((st.transform_value(0, 5.0) - 2.0 / (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(st.transform_value(1, 12.0), 2.0); // std 0: only centred
        assert!(fit_minmax(&d, 1.0, 1.0).is_err());
        let empty = Dataset::new(vec![], 2, vec![]).unwrap();
        assert!(matches!(
            fit_standard(&empty),
            Err(LearnError::Data(DataError::Empty))
        ));
        for (m, name) in ScaleMethod::ALL {
            assert_eq!(ScaleMethod::parse(name).unwrap(), m);
            assert_eq!(m.name(), name);
        }
        assert_eq!(
            ScaleMethod::parse("max").unwrap_err().to_string(),
            "unknown scaling \"max\"; expected one of minmax, minmax-sym, standard, none"
        );
        assert_eq!(
            ScaleMethod::MinMaxSym.fit(&d).unwrap().describe(),
            "minmax [-1, 1]"
        );
    }

    #[test]
    fn range_file_errors_name_the_line() {
        let p = Path::new("r.txt");
        let e = |t: &str| parse_range(t, p).unwrap_err().to_string();
        assert_eq!(e(""), "r.txt: line 1: empty file (expected `x`)");
        assert_eq!(e("q\n"), "r.txt: line 1: expected `x` (or `y`), got \"q\"");
        assert_eq!(
            e("x\n-1 1\n1 0 a\n"),
            "r.txt: line 3: \"a\" is not a finite number (expected `min max` after the index)"
        );
        assert_eq!(
            e("x\n-1 1\n2 0 1\n2 0 1\n"),
            "r.txt: line 4: index 2 is not above the previous index 2 (indices must increase)"
        );
        assert_eq!(
            e("x\n1 -1\n"),
            "r.txt: line 2: lower 1 is not below upper -1"
        );
        assert_eq!(
            e("x\n0 1\n0 1 2\n"),
            "r.txt: line 3: index \"0\" is not an integer >= 1"
        );
        // A y section is read and ignored; gaps become skipped features.
        let s = parse_range("y\n0 1\n3 9\nx\n0 1\n2 1 3\n4 0 0.5\n", p).unwrap();
        assert_eq!(
            s,
            Scaler::MinMax {
                lower: 0.0,
                upper: 1.0,
                mins: vec![0.0, 1.0, 0.0, 0.0],
                maxs: vec![0.0, 3.0, 0.0, 0.5]
            }
        );
        assert_eq!(format_range(&s).unwrap(), "x\n0 1\n2 1 3\n4 0 0.5\n");
        let padded = s.clone().padded_to(6).unwrap();
        assert_eq!(padded.n_features(), Some(6));
        assert!(s.padded_to(3).is_err());
        // C's printf("%.16g", v) for each:
        for (v, c) in [
            (1.5e-7, "1.5e-07"),
            (-2.38319, "-2.38319"),
            (8.31159, "8.311590000000001"), // as in the shared range file
            (0.1 + 0.2, "0.3"),
            (1e16, "1e+16"),
            (123456789012345.6, "123456789012345.6"),
            (0.0001, "0.0001"),
            (-1.0, "-1"),
            (2.0f64.powi(-30), "9.313225746154785e-10"),
        ] {
            assert_eq!(fmt_num(v), c);
        }
        assert!(format_range(&Scaler::None).is_err());
    }

    #[test]
    fn shared_range_file_round_trips_byte_for_byte() {
        let sh = shared();
        let path = sh.join("haf/range21062012_allfeatures");
        let text = std::fs::read_to_string(&path).unwrap();
        let s = read_range_file(&path).unwrap();
        assert_eq!(s.n_features(), Some(323));
        assert_eq!(format_range(&s).unwrap(), text);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("range");
        write_range_file(&out, &s).unwrap();
        assert_eq!(read_range_file(&out).unwrap(), s);
        // A fitted scaler survives the 16 digits to within one part in 1e15.
        let d = Dataset::new(vec![0.1, 1.0 / 3.0, 0.7, 2.0 / 3.0], 2, vec![1, -1]).unwrap();
        let fitted = fit_minmax(&d, 0.0, 1.0).unwrap();
        write_range_file(&out, &fitted).unwrap();
        let (Scaler::MinMax { mins: a, .. }, Scaler::MinMax { mins: b, .. }) =
            (&fitted, read_range_file(&out).unwrap())
        else {
            panic!("not min-max")
        };
        assert!(a.iter().zip(&b).all(|(x, y)| ((x - y) / x).abs() < 1e-15));
    }

    /// Expected values: `svm-scale -r range21062012_allfeatures` (libsvm 3.24) on the vectors
    /// below, cross-checked by an independent Python implementation of svm-scale's formula; the
    /// values are those of the formula in double precision (svm-scale prints them with `%g`, i.e.
    /// to 6 significant digits, so each is also checked against that printout).
    #[test]
    fn matches_svm_scale_on_the_shared_range_file() {
        let sh = shared();
        let s = read_range_file(&sh.join("haf/range21062012_allfeatures")).unwrap();
        for &(k, v, expected, printed) in SVM_SCALE_CASES {
            let got = s.transform_value(k - 1, v);
            assert_eq!(got, expected, "feature {k}, value {v}");
            let rel = if printed == 0.0 {
                got.abs()
            } else {
                ((got - printed) / printed).abs()
            };
            assert!(rel < 5e-6, "feature {k}: {got} vs svm-scale's {printed}");
            let mut row = vec![0.0; 323];
            row[k - 1] = v;
            s.transform_in_place(&mut row, 323);
            assert_eq!(row[k - 1], expected, "in place: feature {k}");
        }
    }

    /// (1-based feature, raw value, expected scaled value, svm-scale's printed value).
    const SVM_SCALE_CASES: &[(usize, f64, f64, f64)] = &[
        (1, -2.38319, -1.0, -1.0),
        (1, 2.38931, 1.0, 1.0),
        (1, 0.0, -0.0012823467784180975, -0.00128235),
        (1, 5.0, 2.0940555264536407, 2.09406),
        (1, -7.25, -3.039522262964903, -3.03952),
        (4, 0.5, -0.26480596616634955, -0.264806),
        (4, -0.714971, -1.0, -1.0),
        (17, 1.0, 0.8234004766440268, 0.8234),
        (18, -1.95538, -1.0, -1.0),
        (100, 0.123456789, -0.10489259881300672, -0.104893),
        (200, -0.3, 0.03180770511799502, 0.0318077),
        (323, 0.0, -1.0, -1.0),
        (323, 1.92922, 1.0, 1.0),
        (323, 10.0, 9.366884025668405, 9.36688),
        (50, 1e-09, 0.04601381672608795, 0.0460138),
    ];
}
