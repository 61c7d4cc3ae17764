//! Platt scaling: probabilities from decision values by a fitted sigmoid
//! `P(+1 | f) = 1 / (1 + exp(A f + B))`, with the targets and the Newton method with
//! backtracking of Lin, Lin and Weng (2007), "A note on Platt's probabilistic outputs for
//! support vector machines"; decision values come from an internal 5-fold cross-validation as
//! in libsvm's `svm_binary_svc_probability`, with a seeded shuffle.

use crate::Result;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The logistic function `1 / (1 + exp(-t))`, computed without overflow.
pub fn sigmoid(t: f64) -> f64 {
    if t >= 0.0 {
        1.0 / (1.0 + (-t).exp())
    } else {
        let e = t.exp();
        e / (1.0 + e)
    }
}

/// `P(+1)` for decision value `f` under the sigmoid `(a, b)`, computed without overflow.
pub fn sigmoid_predict(f: f64, a: f64, b: f64) -> f64 {
    sigmoid(-(f * a + b))
}

/// `P(+1)` of every decision value that `scores` computes, under the sigmoid `prob_ab`; `None`
/// (and `scores` not run) for a model fitted without one.
pub fn probabilities(
    prob_ab: Option<(f64, f64)>,
    scores: impl FnOnce() -> Result<Vec<f64>>,
) -> Result<Option<Vec<f64>>> {
    let Some((a, b)) = prob_ab else {
        return Ok(None);
    };
    Ok(Some(
        scores()?
            .into_iter()
            .map(|f| sigmoid_predict(f, a, b))
            .collect(),
    ))
}

/// Fits `(A, B)` to decision values `dec` (larger = +1) and labels `y` (+1/-1).
pub fn sigmoid_train(dec: &[f64], y: &[i8]) -> (f64, f64) {
    let prior1 = y.iter().filter(|&&v| v > 0).count() as f64;
    let prior0 = y.len() as f64 - prior1;
    let (max_iter, min_step, sigma, eps) = (100, 1e-10, 1e-12, 1e-5);
    let hi = (prior1 + 1.0) / (prior1 + 2.0);
    let lo = 1.0 / (prior0 + 2.0);
    let t: Vec<f64> = y.iter().map(|&v| if v > 0 { hi } else { lo }).collect();
    let objective = |a: f64, b: f64| -> f64 {
        let mut f = 0.0;
        for (d, ti) in dec.iter().zip(&t) {
            let fapb = d * a + b;
            f += if fapb >= 0.0 {
                ti * fapb + (1.0 + (-fapb).exp()).ln()
            } else {
                (ti - 1.0) * fapb + (1.0 + fapb.exp()).ln()
            };
        }
        f
    };
    let mut a = 0.0;
    let mut b = ((prior0 + 1.0) / (prior1 + 1.0)).ln();
    let mut fval = objective(a, b);
    for _ in 0..max_iter {
        let (mut h11, mut h22, mut h21, mut g1, mut g2) = (sigma, sigma, 0.0, 0.0, 0.0);
        for (d, ti) in dec.iter().zip(&t) {
            let fapb = d * a + b;
            let (p, q) = if fapb >= 0.0 {
                let e = (-fapb).exp();
                (e / (1.0 + e), 1.0 / (1.0 + e))
            } else {
                let e = fapb.exp();
                (1.0 / (1.0 + e), e / (1.0 + e))
            };
            let d2 = p * q;
            h11 += d * d * d2;
            h22 += d2;
            h21 += d * d2;
            let d1 = ti - p;
            g1 += d * d1;
            g2 += d1;
        }
        if g1.abs() < eps && g2.abs() < eps {
            break;
        }
        let det = h11 * h22 - h21 * h21;
        let da = -(h22 * g1 - h21 * g2) / det;
        let db = -(-h21 * g1 + h11 * g2) / det;
        let gd = g1 * da + g2 * db;
        let mut step = 1.0;
        while step >= min_step {
            let (na, nb) = (a + step * da, b + step * db);
            let nf = objective(na, nb);
            if nf < fval + 0.0001 * step * gd {
                a = na;
                b = nb;
                fval = nf;
                break;
            }
            step /= 2.0;
        }
        if step < min_step {
            break;
        }
    }
    (a, b)
}

/// Cross-validated decision values: rows shuffled with `seed`, cut into `folds` folds; each
/// fold is scored by a model that `fit_score(train_rows, test_rows)` fits on the other folds.
/// A training part of one class only scores its fold `+1` or `-1`, as libsvm does.
pub fn cv_decision_values(
    y: &[i8],
    folds: usize,
    seed: u64,
    fit_score: impl Fn(&[usize], &[usize]) -> Result<Vec<f64>>,
) -> Result<Vec<f64>> {
    let l = y.len();
    let mut perm: Vec<usize> = (0..l).collect();
    perm.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let mut dec = vec![0.0; l];
    for f in 0..folds {
        let begin = f * l / folds;
        let end = (f + 1) * l / folds;
        let test: Vec<usize> = perm[begin..end].to_vec();
        let train: Vec<usize> = perm[..begin].iter().chain(&perm[end..]).copied().collect();
        let pos = train.iter().filter(|&&i| y[i] > 0).count();
        let scores = if train.is_empty() {
            vec![0.0; test.len()]
        } else if pos == train.len() {
            vec![1.0; test.len()]
        } else if pos == 0 {
            vec![-1.0; test.len()]
        } else {
            fit_score(&train, &test)?
        };
        for (&i, s) in test.iter().zip(scores) {
            dec[i] = s;
        }
    }
    Ok(dec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_is_monotone_in_the_decision_value_and_fits_separated_scores() {
        let dec = [-2.0, -1.5, -1.0, -0.2, 0.3, 1.0, 1.2, 2.5];
        let y = [-1, -1, -1, 1, -1, 1, 1, 1];
        let (a, b) = sigmoid_train(&dec, &y);
        assert!(
            a < 0.0,
            "A = {a}: larger decision values must mean higher P(+1)"
        );
        let p: Vec<f64> = dec.iter().map(|&f| sigmoid_predict(f, a, b)).collect();
        assert!(p.windows(2).all(|w| w[0] < w[1]));
        assert!(p[0] < 0.2 && p[7] > 0.8, "{p:?}");
        // The fitted sigmoid is a stationary point: the gradient vanishes.
        let (hi, lo) = (5.0 / 6.0, 1.0 / 6.0);
        let g2: f64 = y
            .iter()
            .zip(&p)
            .map(|(&v, pi)| if v > 0 { hi } else { lo } - pi)
            .sum();
        assert!(g2.abs() < 1e-4, "{g2}");
        // Overflow-safe far in the tails.
        assert_eq!(sigmoid_predict(1e6, -1.0, 0.0), 1.0);
        assert_eq!(sigmoid_predict(-1e6, -1.0, 0.0), 0.0);
    }
}
