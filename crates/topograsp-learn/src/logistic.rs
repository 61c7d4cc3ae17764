//! `logistic`: L2-regularised logistic regression, the objective of scikit-learn's
//! `LogisticRegression(C=1)` (intercept not penalised):
//!
//! `min_w,b  sum_i log(1 + exp(-y_i (w . x_i + b))) + |w|^2 / (2 C)`,
//!
//! solved by a truncated Newton method: conjugate-gradient steps on Hessian-vector products
//! (two passes over the data each, in parallel), then a backtracking Armijo line search. The
//! objective is strictly convex, so the optimum is unique and every solver meets it; it stops
//! when the largest gradient component of the objective divided by `n` is below `tol`.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `C` | 1 | > 0 | inverse regularisation strength |
//! | `tol` | 0.0001 | > 0 | stop when max abs gradient / n is below this |
//! | `max_iter` | 100 | >= 1 | Newton iterations |
//! | `fit_intercept` | true | bool | learn an (unpenalised) intercept |
//!
//! ```
//! use topograsp_learn::{Dataset, Learner, Model};
//! use topograsp_learn::logistic::LogisticParams;
//! let x = vec![-2.0, -1.0, -0.5, 0.5, 1.0, 2.0];
//! let data = Dataset::new(x, 1, vec![-1, -1, 1, -1, 1, 1]).unwrap();
//! let model = LogisticParams::default().fit(&data).unwrap();
//! let p = model.predict_proba(data.features()).unwrap().unwrap();
//! assert!(p[0] < 0.5 && p[5] > 0.5);
//! ```

use crate::check;
use crate::linear::{linear_decision, linear_scores};
use crate::params;
use crate::svm::dot;
use crate::svm::platt::sigmoid;
use crate::{Dataset, LearnError, MatRef, Model, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

const LEARNER: &str = "logistic";

/// Parameters of `logistic` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogisticParams {
    /// Inverse regularisation strength (> 0).
    pub c: f64,
    /// Gradient tolerance (> 0).
    pub tol: f64,
    /// Newton iterations (>= 1).
    pub max_iter: usize,
    /// Learn an intercept.
    pub fit_intercept: bool,
}

impl Default for LogisticParams {
    fn default() -> Self {
        Self {
            c: 1.0,
            tol: 1e-4,
            max_iter: 100,
            fit_intercept: true,
        }
    }
}

params::learner_params! {
    LogisticParams, LEARNER;
    "C" | "c" => c = params::number("> 0", |v| v > 0.0), "> 0",
        "inverse regularisation strength (penalty |w|^2 / (2 C))";
    "tol" => tol = params::number("> 0", |v| v > 0.0), "> 0",
        "stop when the largest gradient component / n is below this";
    "max_iter" => max_iter = params::count(">= 1", |v| v >= 1), ">= 1",
        "Newton iterations";
    "fit_intercept" => fit_intercept = params::flag(), "true | false",
        "learn an unpenalised intercept";
}

/// The objective and its derivatives on one dataset; parameters are `[w..., b]`.
struct Problem<'a> {
    x: MatRef<'a>,
    y: Vec<f64>,
    inv_c: f64,
    intercept: bool,
}

const PAR_ROWS: usize = 256;

impl Problem<'_> {
    fn margins(&self, theta: &[f64]) -> Vec<f64> {
        let d = self.x.n_cols;
        let b = if self.intercept { theta[d] } else { 0.0 };
        linear_decision(&theta[..d], b, self.x)
    }

    /// `sum_i u_i x_i` (and `sum u_i` for the intercept), in parallel over row blocks.
    fn xt(&self, u: &[f64]) -> Vec<f64> {
        let d = self.x.n_cols;
        let width = d + 1;
        let mut out = self
            .x
            .data
            .par_chunks(PAR_ROWS * d)
            .zip(u.par_chunks(PAR_ROWS))
            .fold(
                || vec![0.0; width],
                |mut acc, (rows, us)| {
                    for (r, &ui) in rows.chunks_exact(d).zip(us) {
                        for (a, &v) in acc[..d].iter_mut().zip(r) {
                            *a += ui * v;
                        }
                        acc[d] += ui;
                    }
                    acc
                },
            )
            .reduce(
                || vec![0.0; width],
                |mut a, b| {
                    for (x, y) in a.iter_mut().zip(&b) {
                        *x += y;
                    }
                    a
                },
            );
        if !self.intercept {
            out.truncate(d);
        }
        out
    }

    fn value(&self, theta: &[f64], z: &[f64]) -> f64 {
        let d = self.x.n_cols;
        let loss: f64 = z
            .iter()
            .zip(&self.y)
            .map(|(zi, yi)| log1pexp(-yi * zi))
            .sum();
        loss + 0.5 * self.inv_c * dot(&theta[..d], &theta[..d])
    }
}

/// `log(1 + exp(t))` without overflow.
fn log1pexp(t: f64) -> f64 {
    if t > 0.0 {
        t + (-t).exp().ln_1p()
    } else {
        t.exp().ln_1p()
    }
}

impl crate::Learner for LogisticParams {
    type Fitted = LogisticModel;

    fn fit(&self, data: &Dataset) -> Result<LogisticModel> {
        if !(self.c.is_finite() && self.c > 0.0 && self.tol.is_finite() && self.tol > 0.0) {
            return Err(LearnError::Param(format!(
                "learner {LEARNER}: C and tol must be finite and > 0 (got C = {}, tol = {})",
                self.c, self.tol
            )));
        }
        data.check_trainable()?;
        let x = data.features();
        let (n, d) = (x.n_rows(), x.n_cols);
        let pb = Problem {
            x,
            y: data.labels().iter().map(|&v| f64::from(v)).collect(),
            inv_c: 1.0 / self.c,
            intercept: self.fit_intercept,
        };
        let m = d + usize::from(self.fit_intercept);
        let mut theta = vec![0.0; m];
        let mut z = pb.margins(&theta);
        let mut f = pb.value(&theta, &z);
        let mut iterations = 0;
        let mut converged = false;
        while iterations < self.max_iter {
            // Gradient: X' s + w / C with s_i = -y_i sigma(-y_i z_i).
            let s: Vec<f64> = z
                .iter()
                .zip(&pb.y)
                .map(|(zi, yi)| -yi * sigmoid(-yi * zi))
                .collect();
            let mut g = pb.xt(&s);
            for k in 0..d {
                g[k] += pb.inv_c * theta[k];
            }
            let gmax = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if gmax / n as f64 <= self.tol {
                converged = true;
                break;
            }
            iterations += 1;
            // Hessian: X' D X + I / C (not on the intercept), D_i = sigma (1 - sigma).
            let dw: Vec<f64> = z
                .iter()
                .map(|zi| {
                    let p = sigmoid(*zi);
                    (p * (1.0 - p)).max(1e-12)
                })
                .collect();
            let hv = |v: &[f64]| -> Vec<f64> {
                let xv = pb.margins(v);
                let u: Vec<f64> = xv.iter().zip(&dw).map(|(a, b)| a * b).collect();
                let mut out = pb.xt(&u);
                for k in 0..d {
                    out[k] += pb.inv_c * v[k];
                }
                out
            };
            let step = conjugate_gradient(&hv, &g, 0.1, 2 * m + 10);
            // Backtracking line search (Armijo).
            let slope = dot(&g, &step);
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                let cand: Vec<f64> = theta.iter().zip(&step).map(|(a, b)| a + t * b).collect();
                let zc = pb.margins(&cand);
                let fc = pb.value(&cand, &zc);
                if fc <= f + 1e-4 * t * slope {
                    theta = cand;
                    z = zc;
                    f = fc;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                // No decrease possible in floating point: at the optimum to rounding.
                converged = true;
                break;
            }
        }
        let intercept = if self.fit_intercept { theta[d] } else { 0.0 };
        theta.truncate(d);
        Ok(LogisticModel {
            w: theta,
            intercept,
            iterations,
            converged,
        })
    }
}

/// Solves `H p = -g` approximately: stops when the residual is below `rel * |g|`.
fn conjugate_gradient(
    hv: &dyn Fn(&[f64]) -> Vec<f64>,
    g: &[f64],
    rel: f64,
    max: usize,
) -> Vec<f64> {
    let m = g.len();
    let mut p = vec![0.0; m];
    let mut r: Vec<f64> = g.iter().map(|v| -v).collect();
    let mut dir = r.clone();
    let mut rr = dot(&r, &r);
    let stop = rel * rel * rr;
    for _ in 0..max {
        if rr <= stop {
            break;
        }
        let hd = hv(&dir);
        let dhd = dot(&dir, &hd);
        if dhd <= 0.0 {
            break;
        }
        let a = rr / dhd;
        for k in 0..m {
            p[k] += a * dir[k];
            r[k] -= a * hd[k];
        }
        let rr_new = dot(&r, &r);
        let beta = rr_new / rr;
        rr = rr_new;
        for k in 0..m {
            dir[k] = r[k] + beta * dir[k];
        }
    }
    p
}

/// A fitted `logistic` model: decision = `w . x + intercept`, `P(+1) = sigmoid(decision)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogisticModel {
    /// One weight per feature.
    pub w: Vec<f64>,
    /// The intercept.
    pub intercept: f64,
    /// Newton iterations done.
    pub iterations: usize,
    /// Whether the gradient tolerance was reached.
    pub converged: bool,
}

impl LogisticModel {
    /// Checks the stored numbers (for models read from files): at least one weight, every
    /// weight and the intercept finite.
    pub fn check(&self) -> std::result::Result<(), String> {
        check::linear(&self.w, self.intercept)
    }
}

impl Model for LogisticModel {
    fn n_features(&self) -> usize {
        self.w.len()
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        linear_scores(&self.w, self.intercept, x)
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        Ok(Some(
            self.decision_function(x)?
                .into_iter()
                .map(sigmoid)
                .collect(),
        ))
    }
}
