//! `sgd`: a linear classifier trained by plain stochastic gradient descent, as scikit-learn's
//! `SGDClassifier` (`_plain_sgd` for dense data, no averaging): weights kept as `wscale * v` so
//! that the L2 shrink is O(1) per step, the "optimal" learning rate
//! `eta_t = 1 / (alpha (t0 + t - 1))` with Bottou's heuristic for `t0`, truncated-gradient
//! (cumulative) L1 penalty for `l1` / `elasticnet`, intercept updated with decay 1 (dense
//! data), stopping after `n_iter_no_change` epochs in which the mean objective (loss plus
//! penalty, summed along the epoch as scikit-learn >= 1.6 does) did not drop by `tol`.
//!
//! With `shuffle = false` the result equals scikit-learn's to rounding (tested); with
//! shuffling the order comes from a seeded ChaCha8 generator, not NumPy's, so models differ
//! from scikit-learn's like two seeds do.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `loss` | `modified_huber` | `modified_huber` \| `hinge` \| `log` \| `huber` | loss of `y f(x)` |
//! | `penalty` | `l2` | `l2` \| `l1` \| `elasticnet` \| `none` | regulariser |
//! | `alpha` | 0.0001 | > 0 | regularisation strength (also sets the learning rate) |
//! | `l1_ratio` | 0.15 | 0..=1 | share of L1 in `elasticnet` |
//! | `epsilon` | 0.1 | >= 0 | width of the quadratic zone of the `huber` loss |
//! | `max_iter` | 1000 | >= 1 | epochs |
//! | `tol` | 0.001 | >= 0 or `none` | improvement of the mean objective that counts (none = run max_iter) |
//! | `n_iter_no_change` | 5 | >= 1 | epochs without improvement before stopping |
//! | `shuffle` | true | bool | shuffle the rows every epoch |
//! | `fit_intercept` | true | bool | learn an intercept |
//! | `seed` | 0 | >= 0 | shuffle seed |
//!
//! ```
//! use topograsp_learn::{Dataset, Learner, Model};
//! use topograsp_learn::sgd::SgdParams;
//! let x = vec![-2.0, -1.5, -1.0, 1.0, 1.5, 2.0];
//! let data = Dataset::new(x, 1, vec![-1, -1, -1, 1, 1, 1]).unwrap();
//! let model = SgdParams::default().fit(&data).unwrap();
//! assert_eq!(model.predict(data.features()).unwrap(), vec![-1, -1, -1, 1, 1, 1]);
//! let p = model.predict_proba(data.features()).unwrap().unwrap();
//! assert!(p[0] < 0.5 && p[5] > 0.5);
//! ```

use crate::check;
use crate::linear::linear_scores;
use crate::params::{self, Params};
use crate::simd;
use crate::svm::dot;
use crate::{Dataset, LearnError, MatRef, Model, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

const LEARNER: &str = "sgd";
const MAX_DLOSS: f64 = 1e12;

/// Loss of the margin `z = y f(x)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SgdLoss {
    /// Quadratically smoothed hinge: `max(0, 1 - z)^2` for `z >= -1`, else `-4 z`.
    ModifiedHuber,
    /// `max(0, 1 - z)`.
    Hinge,
    /// `log(1 + exp(-z))` (logistic regression).
    Log,
    /// Huber loss of the residual `f(x) - y` with quadratic zone `epsilon`.
    Huber,
}

/// Regulariser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Penalty {
    /// None.
    None,
    /// `0.5 |w|^2`.
    L2,
    /// `|w|_1`.
    L1,
    /// `(1 - l1_ratio) 0.5 |w|^2 + l1_ratio |w|_1`.
    ElasticNet,
}

/// `log_loss` is scikit-learn's newer name of `log`.
impl params::Choice for SgdLoss {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("modified_huber", SgdLoss::ModifiedHuber),
        ("hinge", SgdLoss::Hinge),
        ("log", SgdLoss::Log),
        ("log_loss", SgdLoss::Log),
        ("huber", SgdLoss::Huber),
    ];
}

impl SgdLoss {
    fn loss(&self, p: f64, y: f64, eps: f64) -> f64 {
        let z = p * y;
        match self {
            SgdLoss::ModifiedHuber => {
                if z >= 1.0 {
                    0.0
                } else if z >= -1.0 {
                    (1.0 - z) * (1.0 - z)
                } else {
                    -4.0 * z
                }
            }
            SgdLoss::Hinge => (1.0 - z).max(0.0),
            SgdLoss::Log => {
                // As scikit-learn's half binomial loss with y in {0, 1}.
                let y01 = (y + 1.0) / 2.0;
                log1pexp(p) - y01 * p
            }
            SgdLoss::Huber => {
                let r = (p - y).abs();
                if r <= eps {
                    0.5 * r * r
                } else {
                    eps * r - 0.5 * eps * eps
                }
            }
        }
    }

    /// Derivative of the loss with respect to `p`.
    fn dloss(&self, p: f64, y: f64, eps: f64) -> f64 {
        let z = p * y;
        match self {
            SgdLoss::ModifiedHuber => {
                if z >= 1.0 {
                    0.0
                } else if z >= -1.0 {
                    2.0 * (1.0 - z) * -y
                } else {
                    -4.0 * y
                }
            }
            SgdLoss::Hinge => {
                if z <= 1.0 {
                    -y
                } else {
                    0.0
                }
            }
            SgdLoss::Log => {
                // expit(p) - y01, in scikit-learn's branch order.
                let y01 = (y + 1.0) / 2.0;
                if p > -37.0 {
                    let e = (-p).exp();
                    ((1.0 - y01) - y01 * e) / (1.0 + e)
                } else {
                    p.exp() - y01
                }
            }
            SgdLoss::Huber => {
                let r = p - y;
                if r.abs() <= eps {
                    r
                } else if r > 0.0 {
                    eps
                } else {
                    -eps
                }
            }
        }
    }
}

/// `log(1 + exp(x))` with scikit-learn's cut-offs.
fn log1pexp(x: f64) -> f64 {
    if x <= -37.0 {
        x.exp()
    } else if x <= -2.0 {
        x.exp().ln_1p()
    } else if x <= 18.0 {
        (1.0 + x.exp()).ln()
    } else if x <= 33.3 {
        x + (-x).exp()
    } else {
        x
    }
}

impl params::Choice for Penalty {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("l2", Penalty::L2),
        ("l1", Penalty::L1),
        ("elasticnet", Penalty::ElasticNet),
        ("none", Penalty::None),
    ];
}

/// Parameters of `sgd` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SgdParams {
    /// Loss.
    pub loss: SgdLoss,
    /// Penalty.
    pub penalty: Penalty,
    /// Regularisation strength (> 0).
    pub alpha: f64,
    /// L1 share of the elastic net (0..=1).
    pub l1_ratio: f64,
    /// Huber quadratic zone (>= 0).
    pub epsilon: f64,
    /// Epochs (>= 1).
    pub max_iter: usize,
    /// Improvement tolerance; `None` runs all `max_iter` epochs.
    pub tol: Option<f64>,
    /// Epochs without improvement before stopping (>= 1).
    pub n_iter_no_change: usize,
    /// Shuffle every epoch.
    pub shuffle: bool,
    /// Learn an intercept.
    pub fit_intercept: bool,
    /// Shuffle seed.
    pub seed: u64,
}

impl Default for SgdParams {
    fn default() -> Self {
        Self {
            loss: SgdLoss::ModifiedHuber,
            penalty: Penalty::L2,
            alpha: 1e-4,
            l1_ratio: 0.15,
            epsilon: 0.1,
            max_iter: 1000,
            tol: Some(1e-3),
            n_iter_no_change: 5,
            shuffle: true,
            fit_intercept: true,
            seed: 0,
        }
    }
}

/// `none` or a number >= 0.
fn parse_tol(learner: &str, name: &str, value: &str) -> Result<Option<f64>> {
    if value == "none" {
        return Ok(None);
    }
    params::parse_f64(learner, name, value, ">= 0 | none", |v| v >= 0.0).map(Some)
}

params::learner_params! {
    SgdParams, LEARNER;
    "loss" => loss = params::choice(), "modified_huber | hinge | log | huber",
        "loss of the margin y f(x)";
    "penalty" => penalty = params::choice(), "l2 | l1 | elasticnet | none",
        "regulariser of the weights";
    "alpha" => alpha = params::number("> 0", |v| v > 0.0), "> 0",
        "regularisation strength; also sets the optimal learning rate";
    "l1_ratio" => l1_ratio = params::number("0..=1", |v| (0.0..=1.0).contains(&v)), "0..=1",
        "share of L1 in the elasticnet penalty";
    "epsilon" => epsilon = params::number(">= 0", |v| v >= 0.0), ">= 0",
        "quadratic zone of the huber loss (unused by the other losses)";
    "max_iter" => max_iter = params::count(">= 1", |v| v >= 1), ">= 1",
        "epochs over the data";
    "tol" => tol = parse_tol, ">= 0 | none",
        "an epoch improves when the mean objective drops by more than tol";
    "n_iter_no_change" => n_iter_no_change = params::count(">= 1", |v| v >= 1), ">= 1",
        "epochs without improvement before stopping";
    "shuffle" => shuffle = params::flag(), "true | false",
        "shuffle the rows every epoch";
    "fit_intercept" => fit_intercept = params::flag(), "true | false",
        "learn an intercept";
    "seed" => seed = params::seed(), ">= 0",
        "shuffle seed";
}

impl SgdParams {
    fn validate(&self) -> Result<()> {
        let ok = self.alpha.is_finite()
            && self.alpha > 0.0
            && (0.0..=1.0).contains(&self.l1_ratio)
            && self.epsilon.is_finite()
            && self.epsilon >= 0.0
            && self.max_iter >= 1
            && self.n_iter_no_change >= 1
            && self.tol.is_none_or(|t| t.is_finite() && t >= 0.0);
        if ok {
            Ok(())
        } else {
            Err(LearnError::Param(format!(
                "learner {LEARNER}: a parameter is out of range (alpha > 0, l1_ratio 0..=1, epsilon >= 0, max_iter >= 1, n_iter_no_change >= 1, tol >= 0); got {:?}",
                self.values()
            )))
        }
    }
}

impl crate::Learner for SgdParams {
    type Fitted = SgdModel;

    fn fit(&self, data: &Dataset) -> Result<SgdModel> {
        self.validate()?;
        data.check_trainable()?;
        let x = data.features();
        let (n, d) = (x.n_rows(), x.n_cols);
        let y: Vec<f64> = data.labels().iter().map(|&v| f64::from(v)).collect();
        let (alpha, eps) = (self.alpha, self.epsilon);
        let l1_ratio = match self.penalty {
            Penalty::L2 => 0.0,
            Penalty::L1 => 1.0,
            _ => self.l1_ratio,
        };
        let shrink_l2 = matches!(self.penalty, Penalty::L2 | Penalty::ElasticNet);
        let use_l1 = matches!(self.penalty, Penalty::L1 | Penalty::ElasticNet);
        // Bottou's heuristic for the initial learning rate (sklearn's `optimal`).
        let typw = (1.0 / alpha.sqrt()).sqrt();
        let eta0 = typw / self.loss.dloss(-typw, 1.0, eps).max(1.0);
        let optimal_init = 1.0 / (eta0 * alpha);

        let mut v = vec![0.0; d];
        let mut wscale = 1.0f64;
        let mut intercept = 0.0;
        let mut q = if use_l1 { vec![0.0; d] } else { Vec::new() };
        let mut u = 0.0;
        let mut t = 1.0f64;
        let mut order: Vec<usize> = (0..n).collect();
        let x_sq: Vec<f64> = x.rows().map(|r| dot(r, r)).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut best_objective = f64::INFINITY;
        let mut no_improvement = 0;
        let mut epochs = 0;
        // |w|^2 and |w|_1 as sklearn's WeightVector tracks them: recomputed by every weight
        // update, scaled by every shrink, left stale by the L1 truncation.
        let (mut sq_norm, mut l1_norm) = (0.0f64, 0.0f64);
        let has_penalty = self.penalty != Penalty::None;
        for _ in 0..self.max_iter {
            epochs += 1;
            if self.shuffle {
                order.shuffle(&mut rng);
            }
            let mut objective_sum = 0.0;
            for (pos, &i) in order.iter().enumerate() {
                if let Some(&next) = order.get(pos + 2) {
                    simd::prefetch(x.row(next));
                }
                let xi = x.row(i);
                let yi = y[i];
                let vx = simd::dot_f64(&v, xi);
                let p = vx * wscale + intercept;
                let eta = 1.0 / (alpha * (optimal_init + t - 1.0));
                objective_sum += self.loss.loss(p, yi, eps);
                if has_penalty {
                    objective_sum +=
                        alpha * ((1.0 - l1_ratio) * 0.5 * sq_norm + l1_ratio * l1_norm);
                }
                let dl = self.loss.dloss(p, yi, eps).clamp(-MAX_DLOSS, MAX_DLOSS);
                let update = -eta * dl;
                let mut was_reset = false;
                if shrink_l2 {
                    let c = (1.0 - (1.0 - l1_ratio) * eta * alpha).max(0.0);
                    wscale *= c;
                    sq_norm *= c * c;
                    l1_norm *= c;
                    if wscale < 1e-9 {
                        for vk in v.iter_mut() {
                            *vk *= wscale;
                        }
                        wscale = 1.0;
                        was_reset = true;
                    }
                }
                if update != 0.0 {
                    let c = update / wscale;
                    if l1_ratio > 0.0 {
                        // The L1 norm enters the objective: recompute both norms.
                        let (mut s2, mut s1) = (0.0, 0.0);
                        for (vk, &xk) in v.iter_mut().zip(xi) {
                            *vk += xk * c;
                            s2 += *vk * *vk;
                            s1 += vk.abs();
                        }
                        sq_norm = s2 * wscale * wscale;
                        l1_norm = s1 * wscale;
                    } else {
                        // Only |w|^2 is needed: |v + c x|^2 = |v|^2 + 2c v.x + c^2 |x|^2,
                        // so the update is a plain (vectorised) axpy. When wscale was
                        // just reset, v.x is stale, so recompute the norm then.
                        simd::axpy_f64(&mut v, c, xi);
                        let s2 = if was_reset {
                            dot(&v, &v)
                        } else {
                            (sq_norm / (wscale * wscale) + 2.0 * c * vx + c * c * x_sq[i]).max(0.0)
                        };
                        sq_norm = s2 * wscale * wscale;
                    }
                    if self.fit_intercept {
                        intercept += update;
                    }
                }
                if use_l1 {
                    u += l1_ratio * eta * alpha;
                    for k in 0..d {
                        let z = v[k];
                        if wscale * z > 0.0 {
                            v[k] = (v[k] - (u + q[k]) / wscale).max(0.0);
                        } else if wscale * z < 0.0 {
                            v[k] = (v[k] + (u - q[k]) / wscale).min(0.0);
                        }
                        q[k] += wscale * (v[k] - z);
                    }
                }
                t += 1.0;
            }
            if let Some(tol) = self.tol {
                let objective = objective_sum / n as f64;
                if objective > best_objective - tol {
                    no_improvement += 1;
                } else {
                    no_improvement = 0;
                }
                if objective < best_objective {
                    best_objective = objective;
                }
                if no_improvement >= self.n_iter_no_change {
                    break;
                }
            }
        }
        let w: Vec<f64> = v.iter().map(|vk| vk * wscale).collect();
        if w.iter().any(|v| !v.is_finite()) || !intercept.is_finite() {
            return Err(LearnError::Invalid(format!(
                "sgd diverged (non-finite weights after {epochs} epochs); scale the features or raise alpha"
            )));
        }
        // Finite weights whose scores of the training rows overflow (features near 1e300)
        // are no model either.
        if let Err(LearnError::ScoreOverflow { row, value }) = linear_scores(&w, intercept, x) {
            return Err(LearnError::Invalid(format!(
                "sgd diverged (the score of training row {row} is {value} after {epochs} \
                 epochs); scale the features or raise alpha"
            )));
        }
        Ok(SgdModel {
            w,
            intercept,
            loss: self.loss,
            epochs,
        })
    }
}

/// A fitted `sgd` model: decision = `w . x + intercept`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SgdModel {
    /// One weight per feature.
    pub w: Vec<f64>,
    /// The intercept.
    pub intercept: f64,
    /// The loss it was trained with (decides `predict_proba`).
    pub loss: SgdLoss,
    /// Epochs run.
    pub epochs: usize,
}

impl SgdModel {
    /// Checks the stored numbers (for models read from files): at least one weight, every
    /// weight and the intercept finite.
    pub fn check(&self) -> std::result::Result<(), String> {
        check::linear(&self.w, self.intercept)
    }
}

impl Model for SgdModel {
    fn n_features(&self) -> usize {
        self.w.len()
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        linear_scores(&self.w, self.intercept, x)
    }

    /// `modified_huber`: `(clip(f, -1, 1) + 1) / 2`; `log`: `1 / (1 + exp(-f))`, as
    /// scikit-learn; other losses have none.
    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        let map: fn(f64) -> f64 = match self.loss {
            SgdLoss::ModifiedHuber => |f| (f.clamp(-1.0, 1.0) + 1.0) / 2.0,
            SgdLoss::Log => |f| 1.0 / (1.0 + (-f).exp()),
            _ => return Ok(None),
        };
        Ok(Some(
            self.decision_function(x)?.into_iter().map(map).collect(),
        ))
    }
}
