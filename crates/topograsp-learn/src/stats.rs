//! Significance tests between classifiers: McNemar's exact test and Dietterich's 5x2cv paired
//! t-test, with the special functions they need (log-gamma, the regularised incomplete beta
//! function, Student's t distribution).
//!
//! * [`mcnemar_exact`]: two models on one test set. Only the discordant instances count:
//!   `b` = model A right and B wrong, `c` = A wrong and B right. Under the null hypothesis
//!   (equal error rates) `b ~ Binomial(b + c, 1/2)`; the two-sided p-value is
//!   `min(1, 2 * P(X <= min(b, c)))`, and 1 when there are no discordant instances.
//! * [`paired_t_5x2cv`]: two learners on one dataset (Dietterich 1998): five replications of
//!   2-fold cross-validation; with `p_i^(j)` the difference of the two learners' error rates
//!   (or any score) on fold `j` of replication `i`, `s_i^2 = (p_i^(1) - mean_i)^2 +
//!   (p_i^(2) - mean_i)^2` and `t = p_1^(1) / sqrt(sum_i s_i^2 / 5)`, which follows Student's t
//!   with 5 degrees of freedom; the p-value is two-sided. [`five_by_two_cv`] runs the protocol.
//!
//! ```
//! use topograsp_learn::stats;
//! // Fagerland et al. (2013): 1 vs 7 discordant pairs, exact p = 0.0703.
//! let m = stats::mcnemar_from_counts(1, 7);
//! assert!((m.p_value - 0.0703125).abs() < 1e-12);
//! // Student's t with 5 df: the two-sided 5 % critical value is 2.5706.
//! assert!((stats::student_t_two_sided_p(2.570_581_835_636_314_6, 5.0) - 0.05).abs() < 1e-10);
//! ```

use serde::Serialize;

use crate::split::{grouped_kfold, kfold, Split};
use crate::{LearnError, Result};

/// The result of McNemar's exact test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct McNemar {
    /// Instances model A classified right and model B wrong.
    pub a_right_b_wrong: u64,
    /// Instances model A classified wrong and model B right.
    pub a_wrong_b_right: u64,
    /// Two-sided exact p-value.
    pub p_value: f64,
}

/// McNemar's exact test from the discordant counts `b` (A right, B wrong) and `c` (A wrong,
/// B right).
pub fn mcnemar_from_counts(b: u64, c: u64) -> McNemar {
    let n = b + c;
    let k = b.min(c);
    let p_value = if n == 0 {
        1.0
    } else {
        // P(X <= k) for X ~ Bin(n, 1/2), summed in log space (2^-n underflows for large n).
        let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
        let mut ln_c = 0.0; // ln C(n, 0)
        let mut terms = Vec::with_capacity(k as usize + 1);
        for i in 0..=k {
            if i > 0 {
                ln_c += ((n - i + 1) as f64).ln() - (i as f64).ln();
            }
            terms.push(ln_c + ln_half_n);
        }
        let max = terms.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = terms.iter().map(|t| (t - max).exp()).sum();
        (2.0 * (max + sum.ln()).exp()).min(1.0)
    };
    McNemar {
        a_right_b_wrong: b,
        a_wrong_b_right: c,
        p_value,
    }
}

/// McNemar's exact test between the predictions of models A and B on one test set.
pub fn mcnemar_exact(truth: &[i8], pred_a: &[i8], pred_b: &[i8]) -> Result<McNemar> {
    if pred_a.len() != truth.len() || pred_b.len() != truth.len() {
        return Err(LearnError::Shape(format!(
            "{} and {} predictions for {} true labels",
            pred_a.len(),
            pred_b.len(),
            truth.len()
        )));
    }
    let (mut b, mut c) = (0, 0);
    for ((&t, &a), &bb) in truth.iter().zip(pred_a).zip(pred_b) {
        match (a == t, bb == t) {
            (true, false) => b += 1,
            (false, true) => c += 1,
            _ => {}
        }
    }
    Ok(mcnemar_from_counts(b, c))
}

/// The result of a t-test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TTest {
    /// The t statistic; in JSON a number, or `"+inf"` / `"-inf"` when it is infinite (JSON
    /// has no infinity, and `null` would hide which way the difference goes).
    #[serde(serialize_with = "number_or_infinity")]
    pub t: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p_value: f64,
}

/// A finite `x` as a number; an infinite one as `"+inf"` or `"-inf"` (NaN, which no test here
/// gives, as `"nan"`).
fn number_or_infinity<S: serde::Serializer>(x: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("nan")
    } else if *x > 0.0 {
        s.serialize_str("+inf")
    } else {
        s.serialize_str("-inf")
    }
}

/// Dietterich's 5x2cv paired t-test from the ten differences `diffs[i][j]` (replication `i`,
/// fold `j`) of a score of learner A minus learner B.
///
/// When every `s_i^2` is 0 the statistic is undefined: `t = 0, p = 1` if also
/// `p_1^(1) = 0` (no difference at all), else `t = ±inf, p = 0`.
pub fn paired_t_5x2cv(diffs: &[[f64; 2]; 5]) -> Result<TTest> {
    if diffs.iter().flatten().any(|d| !d.is_finite()) {
        return Err(LearnError::Invalid(
            "5x2cv: every difference must be finite".into(),
        ));
    }
    let var: f64 = diffs
        .iter()
        .map(|[a, b]| {
            let m = (a + b) / 2.0;
            (a - m) * (a - m) + (b - m) * (b - m)
        })
        .sum::<f64>()
        / 5.0;
    let num = diffs[0][0];
    let (t, p_value) = if var == 0.0 {
        if num == 0.0 {
            (0.0, 1.0)
        } else {
            (num.signum() * f64::INFINITY, 0.0)
        }
    } else {
        let t = num / var.sqrt();
        (t, student_t_two_sided_p(t, 5.0))
    };
    Ok(TTest {
        t,
        df: 5.0,
        p_value,
    })
}

/// Runs the 5x2cv protocol: five replications (seeds `seed..seed + 5`) of stratified 2-fold
/// cross-validation (grouped when `groups` is given), calling `score(split)` for each of the
/// ten splits; it returns the scores of learner A and learner B trained on `split.train` and
/// tested on `split.test` (error rates, or accuracies: the sign of `t` follows A minus B).
pub fn five_by_two_cv<F>(
    labels: &[i8],
    groups: Option<&[u64]>,
    seed: u64,
    mut score: F,
) -> Result<(TTest, [[f64; 2]; 5])>
where
    F: FnMut(&Split) -> Result<(f64, f64)>,
{
    let mut diffs = [[0.0; 2]; 5];
    for (i, row) in diffs.iter_mut().enumerate() {
        let s = seed.wrapping_add(i as u64);
        let folds = match groups {
            Some(g) => grouped_kfold(labels, g, 2, s)?,
            None => kfold(labels, 2, s)?,
        };
        for (j, split) in folds.iter().enumerate() {
            let (a, b) = score(split)?;
            row[j] = a - b;
        }
    }
    Ok((paired_t_5x2cv(&diffs)?, diffs))
}

/// `ln Γ(x)` for `x > 0` (Lanczos approximation, g = 7, 9 terms; relative error ~1e-15).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 - x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).abs().ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function `I_x(a, b)` for `a, b > 0`, `0 <= x <= 1`, by the
/// continued fraction (modified Lentz), using the symmetry `I_x(a, b) = 1 - I_{1-x}(b, a)` where
/// the fraction converges faster.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

/// The continued fraction of the incomplete beta function.
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-16;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        // Even step.
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        // Odd step.
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The CDF of Student's t distribution with `df > 0` degrees of freedom at `t`.
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t));
    if t > 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The two-sided p-value `P(|T| >= |t|)` of Student's t with `df` degrees of freedom.
pub fn student_t_two_sided_p(t: f64, df: f64) -> f64 {
    if t.is_infinite() {
        return 0.0;
    }
    incomplete_beta(df / 2.0, 0.5, df / (df + t * t)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol * b.abs().max(1e-300), "{a} vs {b}");
    }

    #[test]
    fn mcnemar_textbook_examples() {
        // Fagerland, Lydersen & Laake (2013), BMC Med Res Methodol 13:91, Table 1
        // (airway hyper-responsiveness before/after stem cell transplantation): b = 1, c = 7,
        // exact conditional p-value 0.070 = 2 * (1 + 8) / 2^8.
        let m = mcnemar_from_counts(1, 7);
        assert_eq!(m.p_value, 18.0 / 256.0);
        // Symmetric in b and c; equal counts give 1; no discordant pairs give 1.
        assert_eq!(mcnemar_from_counts(7, 1).p_value, 18.0 / 256.0);
        assert_eq!(mcnemar_from_counts(5, 5).p_value, 1.0);
        assert_eq!(mcnemar_from_counts(0, 0).p_value, 1.0);
        // scipy.stats.binomtest(min(b, c), b + c, 0.5).pvalue (scipy 1.17.1) for larger counts.
        close(
            mcnemar_from_counts(25, 15).p_value,
            0.1538599441628321,
            1e-12,
        );
        assert!(mcnemar_from_counts(3, 2000).p_value < 1e-300);
        close(
            mcnemar_from_counts(480, 560).p_value,
            0.014259079095385853,
            1e-10,
        );
        // From predictions.
        let truth = [1, 1, -1, -1, 1, -1];
        let a = [1, 1, -1, 1, -1, -1]; // wrong on 3, 4
        let b = [1, -1, 1, -1, -1, -1]; // wrong on 1, 2, 4
        let m = mcnemar_exact(&truth, &a, &b).unwrap();
        assert_eq!((m.a_right_b_wrong, m.a_wrong_b_right), (2, 1));
        assert_eq!(m.p_value, 1.0);
        assert!(mcnemar_exact(&truth, &a, &b[..2]).is_err());
    }

    #[test]
    fn special_functions_match_known_values() {
        assert!(ln_gamma(1.0).abs() < 1e-15);
        close(ln_gamma(0.5), 0.5 * std::f64::consts::PI.ln(), 1e-14);
        close(ln_gamma(10.0), 362_880f64.ln(), 1e-14);
        close(ln_gamma(2.5), 0.2846828704729192, 1e-13);
        // I_x(a, b) with closed forms: I_x(1, 1) = x; I_x(a, 1) = x^a; I_x(1, b) = 1 - (1-x)^b.
        close(incomplete_beta(1.0, 1.0, 0.3), 0.3, 1e-14);
        close(incomplete_beta(3.0, 1.0, 0.4), 0.064, 1e-13);
        close(incomplete_beta(1.0, 4.0, 0.2), 1.0 - 0.8f64.powi(4), 1e-13);
        // scipy.special.betainc(2.5, 0.5, 0.7)
        close(incomplete_beta(2.5, 0.5, 0.7), 0.2031106637200549, 1e-12);
        // Student's t, 5 df (scipy.stats.t.cdf / 2 * t.sf):
        close(student_t_cdf(0.0, 5.0), 0.5, 1e-15);
        close(student_t_cdf(1.0, 5.0), 0.8183912661754386, 1e-12);
        close(student_t_cdf(-2.0, 5.0), 0.050969739414929174, 1e-12);
        close(
            student_t_two_sided_p(2.570_581_835_636_314_6, 5.0),
            0.05,
            1e-10,
        );
        close(
            student_t_two_sided_p(4.032_142_983_555_228, 5.0),
            0.01,
            1e-10,
        );
        close(student_t_two_sided_p(0.5, 5.0), 0.6382988716409291, 1e-12);
        close(
            student_t_two_sided_p(12.0, 5.0),
            7.089_492_517_161_522e-5,
            1e-9,
        );
        // 1 df is the Cauchy distribution: F(t) = 1/2 + atan(t)/π.
        close(
            student_t_cdf(3.0, 1.0),
            0.5 + 3f64.atan() / std::f64::consts::PI,
            1e-13,
        );
    }

    #[test]
    fn five_by_two_statistic() {
        // Hand computation: s_i^2 = 2 * (d/2)^2 for diffs (x + d/2, x - d/2).
        let diffs = [
            [0.05, 0.01],
            [0.02, 0.04],
            [0.03, 0.03],
            [0.00, 0.02],
            [0.04, 0.02],
        ];
        // s^2: 0.0008, 0.0002, 0, 0.0002, 0.0002 -> mean 0.00028
        let r = paired_t_5x2cv(&diffs).unwrap();
        close(r.t, 0.05 / 0.00028f64.sqrt(), 1e-12);
        close(r.p_value, student_t_two_sided_p(r.t, 5.0), 1e-15);
        assert_eq!(r.df, 5.0);
        let zero = paired_t_5x2cv(&[[0.0; 2]; 5]).unwrap();
        assert_eq!((zero.t, zero.p_value), (0.0, 1.0));
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            format!("{{\"t\":{},\"df\":5.0,\"p_value\":{}}}", r.t, r.p_value)
        );
        // The driver passes ten disjoint 2-fold splits.
        let labels: Vec<i8> = (0..20).map(|i| if i % 2 == 0 { 1 } else { -1 }).collect();
        let mut calls = 0;
        let (_, d) = five_by_two_cv(&labels, None, 3, |s| {
            calls += 1;
            assert_eq!(s.train.len() + s.test.len(), 20);
            Ok((s.test.len() as f64 / 20.0, 0.5))
        })
        .unwrap();
        assert_eq!(calls, 10);
        assert_eq!(d, [[0.0; 2]; 5]);
    }

    /// Issue 16: when every s_i^2 is 0 but the first difference is not, t is infinite; JSON
    /// wrote it as `null`. It says which way now.
    #[test]
    fn issue16_an_infinite_t_is_written_with_its_sign() {
        let worse = paired_t_5x2cv(&[[0.5; 2]; 5]).unwrap();
        assert_eq!((worse.t, worse.p_value), (f64::INFINITY, 0.0));
        assert_eq!(
            serde_json::to_string(&worse).unwrap(),
            r#"{"t":"+inf","df":5.0,"p_value":0.0}"#
        );
        let better = paired_t_5x2cv(&[[-0.25, -0.25]; 5]).unwrap();
        assert_eq!(
            serde_json::to_string(&better).unwrap(),
            r#"{"t":"-inf","df":5.0,"p_value":0.0}"#
        );
    }
}
