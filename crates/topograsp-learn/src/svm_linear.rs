//! `svm-linear`: C-SVM with a linear kernel, solved by dual coordinate descent (liblinear's
//! method: Hsieh, Chang, Lin, Keerthi and Sundararajan 2008, "A dual coordinate descent method
//! for large-scale linear SVM"), with shrinking and a seeded random order of the coordinates;
//! or, with `solver = smo`, by libsvm's SMO (see below).
//!
//! The bias is learned as the weight of an extra constant feature of value `bias` (liblinear
//! `-B 1`, scikit-learn `LinearSVC(intercept_scaling=1)`); the intercept is `w_b * bias`.
//!
//! **Which setting approximates `SVC(kernel='linear')`**: SVC minimises the hinge loss with an
//! *unregularised* bias. The default here is therefore `loss = hinge` (the same loss) with
//! `bias = 1`; the only difference left is the `0.5 w_b^2` term on the bias, which is small
//! against `C * sum(loss)` when the features are scaled (the thesis scales to [-1, 1]) and
//! the data has thousands of rows. A larger `bias` shrinks that penalty further (at the price
//! of slower convergence). `loss = squared_hinge` is LinearSVC's default loss (LinearSVC
//! solves it in the primal by a Newton method when rows outnumber features; here it is the
//! same dual coordinate descent, which on the thesis-sized data needs more passes than hinge).
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `C` | 1 | > 0 | penalty of margin violations |
//! | `solver` | `dcd` | `dcd` \| `smo` | liblinear's dual coordinate descent, or libsvm's SMO (SVC's exact answers) |
//! | `loss` | `hinge` | `hinge` \| `squared_hinge` | L1 (as SVC) or L2 loss of the margin violation (`dcd` only) |
//! | `tol` | 0.1 | > 0 | stop when the projected-gradient spread is below this (see below; `dcd` only) |
//! | `max_iter` | 1000 | >= 1 | passes over the data (`dcd` only) |
//! | `bias` | 1 | >= 0 | value of the constant feature (0 = no intercept; `dcd` only) |
//! | `shrinking` | true | bool | skip bounded coordinates during a pass (`smo`: libsvm `-h`) |
//! | `smo_tol` | 0.001 | > 0 | stopping tolerance on the maximal KKT violation (libsvm `-e`; `smo` only) |
//! | `cache_mb` | 1024 | > 0 | kernel cache in MB (libsvm `-m`; `smo` only) |
//! | `probability` | false | bool | fit Platt scaling by internal 5-fold CV |
//! | `seed` | 0 | >= 0 | order of the coordinates and of the probability CV |
//!
//! **`solver = smo`** solves libsvm's C-SVC dual with the linear kernel
//! ([`crate::svm::smo`], the solver of `svm-rbf`): hinge loss and an *unregularised*
//! intercept, the problem of libsvm `svm-train -t 0` and scikit-learn `SVC(kernel='linear')`,
//! whose answers it reproduces (decision values within 1e-6 of libsvm 3.x's on the test
//! data). The model is the same linear one, `w = sum_i alpha_i y_i x_i` and intercept `-rho`,
//! so prediction, model files and the planner do not see which solver fitted it (`passes`
//! then counts SMO iterations, at most libsvm's `max(10^7, 100 n)`). The stopping tolerance is
//! its own parameter, `smo_tol`, with libsvm's default 0.001, because `tol` measures something
//! else (and its default 0.1 would stop SMO far from the optimum). When the `4 n^2`-byte
//! kernel matrix fits in `cache_mb` (527 MB for the thesis's 11,476 rows, hence the default
//! of 1024, as `svm-rbf`) it is computed at once by blocked matrix products; otherwise rows
//! go through an LRU cache of that size. The parameters of the other solver must keep their
//! defaults: `solver=smo` with `loss=squared_hinge`, or a `tol`, `max_iter` or `bias` other
//! than the default, is an error (as is `smo_tol` or `cache_mb` with `dcd`), rather than a
//! setting silently ignored.
//!
//! **Stopping rule** (liblinear's, for its dual solvers): during a pass the projected gradients
//! of the visited coordinates give `PGmax` and `PGmin`; a coordinate at a bound whose gradient
//! points outside beyond last pass's `PGmax` / `PGmin` is shrunk (skipped). When
//! `PGmax - PGmin <= tol`, the shrunk coordinates are brought back and one more full pass must
//! also satisfy it before the solver stops. `tol` is on the same scale as liblinear's `-e`,
//! whose default for the dual solvers is 0.1, the default here. (scikit-learn's LinearSVC hands
//! its `tol = 1e-4` to liblinear as this same `-e` and then usually stops at `max_iter`
//! instead.) On the 11,476 x 343 benchmark data, tol = 0.1 stops after 426 passes with the
//! accuracy and AUROC of SVC(kernel='linear') (0.7839 / 0.8494 against 0.7835 / 0.8494);
//! tol = 0.001 runs into `max_iter` (1000 passes) for the same answers at 1.7x the CPU time.
//!
//! ```
//! use topograsp_learn::{Dataset, Learner, Model};
//! use topograsp_learn::svm_linear::SvmLinearParams;
//! let x = vec![0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 4.0, 0.0];
//! let data = Dataset::new(x, 2, vec![-1, -1, 1, 1]).unwrap();
//! let model = SvmLinearParams::default().fit(&data).unwrap();
//! assert_eq!(model.predict(data.features()).unwrap(), vec![-1, -1, 1, 1]);
//! ```
//!
//! `solver = smo` on the same rows finds SVC's maximal margin, between x = 1 and x = 3:
//!
//! ```
//! use topograsp_learn::{Dataset, Learner, Params};
//! use topograsp_learn::svm_linear::SvmLinearParams;
//! let x = vec![0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 4.0, 0.0];
//! let data = Dataset::new(x, 2, vec![-1, -1, 1, 1]).unwrap();
//! let pairs = [("solver".to_string(), "smo".to_string()), ("C".to_string(), "100".to_string())];
//! let model = SvmLinearParams::from_pairs(&pairs).unwrap().fit(&data).unwrap();
//! assert!((model.w[0] - 1.0).abs() < 1e-6 && model.w[1] == 0.0);
//! assert!((model.intercept + 2.0).abs() < 1e-6);
//! ```

use crate::check;
use crate::linear::linear_scores;
use crate::params::{self, Params};
use crate::simd;
use crate::svm::{platt, smo};
use crate::{Dataset, MatRef, Model, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

const LEARNER: &str = "svm-linear";

/// The loss of a margin violation `xi = max(0, 1 - y f(x))`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinearLoss {
    /// `xi` (L1-loss SVM, the loss of SVC).
    Hinge,
    /// `xi^2` (L2-loss SVM, LinearSVC's default).
    SquaredHinge,
}

impl params::Choice for LinearLoss {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("hinge", LinearLoss::Hinge),
        ("squared_hinge", LinearLoss::SquaredHinge),
    ];
}

/// How the C-SVM problem is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinearSolver {
    /// Dual coordinate descent on liblinear's problem (the intercept is the weight of a
    /// constant feature, so it is regularised).
    Dcd,
    /// libsvm's SMO on the C-SVC dual with the linear kernel (an unregularised intercept):
    /// the answers of libsvm `svm-train -t 0` and scikit-learn `SVC(kernel='linear')`.
    Smo,
}

impl params::Choice for LinearSolver {
    const CHOICES: &'static [(&'static str, Self)] =
        &[("dcd", LinearSolver::Dcd), ("smo", LinearSolver::Smo)];
}

/// Parameters of `svm-linear` (see the module table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmLinearParams {
    /// Penalty `C` (> 0).
    pub c: f64,
    /// Solver.
    pub solver: LinearSolver,
    /// Loss (`dcd` only; `smo` solves the hinge loss).
    pub loss: LinearLoss,
    /// Stopping tolerance of `dcd` (> 0).
    pub tol: f64,
    /// Passes over the data of `dcd` (>= 1).
    pub max_iter: usize,
    /// Value of the constant bias feature of `dcd` (>= 0; 0 = no intercept).
    pub bias: f64,
    /// Shrinking of bounded coordinates (both solvers).
    pub shrinking: bool,
    /// Stopping tolerance of `smo` on the maximal KKT violation (> 0; libsvm `-e`).
    pub smo_tol: f64,
    /// Kernel cache of `smo` in MB (> 0; libsvm `-m`).
    pub cache_mb: f64,
    /// Fit Platt scaling.
    pub probability: bool,
    /// Seed.
    pub seed: u64,
}

impl Default for SvmLinearParams {
    fn default() -> Self {
        Self {
            c: 1.0,
            solver: LinearSolver::Dcd,
            loss: LinearLoss::Hinge,
            tol: 0.1,
            max_iter: 1000,
            bias: 1.0,
            shrinking: true,
            smo_tol: 1e-3,
            cache_mb: 1024.0,
            probability: false,
            seed: 0,
        }
    }
}

params::learner_params! {
    SvmLinearParams, LEARNER;
    "C" | "c" => c = params::number("> 0", |v| v > 0.0), "> 0",
        "penalty of margin violations";
    "solver" => solver = params::choice(), "dcd | smo",
        "dcd: liblinear's dual coordinate descent; smo: libsvm's SMO, as SVC(kernel='linear')";
    "loss" => loss = params::choice(), "hinge | squared_hinge",
        "L1 loss (as SVC) or L2 loss (as LinearSVC's default)";
    "tol" => tol = params::number("> 0", |v| v > 0.0), "> 0",
        "stop when a full pass has max - min projected gradient <= this (liblinear -e)";
    "max_iter" => max_iter = params::count(">= 1", |v| v >= 1), ">= 1",
        "passes of coordinate descent over the data";
    "bias" => bias = params::number(">= 0", |v| v >= 0.0), ">= 0 (0 = no intercept)",
        "value of the constant feature that carries the intercept";
    "shrinking" => shrinking = params::flag(), "true | false",
        "skip coordinates at a bound during a pass";
    "smo_tol" => smo_tol = params::number("> 0", |v| v > 0.0), "> 0",
        "solver=smo: stopping tolerance on the KKT violation (libsvm -e)";
    "cache_mb" => cache_mb = params::number("> 0", |v| v > 0.0), "> 0",
        "solver=smo: kernel cache size in MB (libsvm -m)";
    "probability" => probability = params::flag(), "true | false",
        "fit Platt scaling by internal 5-fold CV for probabilities";
    "seed" => seed = params::seed(), ">= 0",
        "order of the coordinates and of the probability CV";
}

impl SvmLinearParams {
    fn validate(&self) -> Result<()> {
        let ok = self.c.is_finite()
            && self.c > 0.0
            && self.tol.is_finite()
            && self.tol > 0.0
            && self.bias.is_finite()
            && self.bias >= 0.0
            && self.max_iter >= 1;
        if !ok {
            return Err(crate::LearnError::Param(format!(
                "learner {LEARNER}: C and tol must be finite and > 0, bias finite and >= 0, max_iter >= 1 (got {:?})",
                self.values()
            )));
        }
        for (name, v) in [("smo_tol", self.smo_tol), ("cache_mb", self.cache_mb)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(params::bad_value(
                    LEARNER,
                    name,
                    &v.to_string(),
                    "a finite number > 0",
                ));
            }
        }
        self.check_solver_params()
    }

    /// A parameter of the other solver must keep its default, so that a setting that would
    /// have no effect is an error rather than silently ignored.
    fn check_solver_params(&self) -> Result<()> {
        let (solver, why, others): (&str, &str, &[&str]) = match self.solver {
            LinearSolver::Smo => (
                "smo",
                "it applies only to solver=dcd; smo solves SVC's problem: hinge loss, an \
                 unregularised intercept, stopping by smo_tol",
                &["loss", "tol", "max_iter", "bias"],
            ),
            LinearSolver::Dcd => (
                "dcd",
                "it applies only to solver=smo",
                &["smo_tol", "cache_mb"],
            ),
        };
        let defaults = Self::default().values();
        for ((name, value), (_, default)) in self.values().iter().zip(&defaults) {
            if others.contains(&name.as_str()) && value != default {
                return Err(crate::LearnError::Param(format!(
                    "learner {LEARNER}: parameter {name} = {value:?} cannot be used with \
                     solver={solver} ({why}; leave {name} at its default {default})"
                )));
            }
        }
        Ok(())
    }

    /// libsvm's SMO on the C-SVC dual with the linear kernel; returns `(w, intercept,
    /// iterations, converged)` with `w = sum_i alpha_i y_i x_i` and intercept `-rho`.
    fn solve_smo(&self, data: &Dataset) -> (Vec<f64>, f64, usize, bool) {
        let x = data.features();
        let d = x.n_cols;
        let sol = smo::solve(
            x.data,
            d,
            data.labels(),
            smo::Kernel::Linear,
            self.c,
            self.smo_tol,
            self.shrinking,
            (self.cache_mb * 1024.0 * 1024.0) as usize,
            0,
        );
        let mut w = vec![0.0; d];
        for (i, &a) in sol.alpha.iter().enumerate() {
            if a > 0.0 {
                let coef = a * f64::from(data.labels()[i]);
                for (wj, &xj) in w.iter_mut().zip(x.row(i)) {
                    *wj += coef * xj;
                }
            }
        }
        (w, -sol.rho, sol.iterations, sol.converged)
    }

    /// Dual coordinate descent; returns `(w, intercept, passes, converged)`.
    fn solve(&self, data: &Dataset) -> (Vec<f64>, f64, usize, bool) {
        let x = data.features();
        let (l, d) = (x.n_rows(), x.n_cols);
        let y: Vec<f64> = data.labels().iter().map(|&v| f64::from(v)).collect();
        let (diag, upper) = match self.loss {
            LinearLoss::Hinge => (0.0, self.c),
            LinearLoss::SquaredHinge => (0.5 / self.c, f64::INFINITY),
        };
        let b2 = self.bias * self.bias;
        // The passes stream the rows again and again, so they read an f32 copy: half the
        // memory traffic; the weights and all sums stay f64 (rounding the features to f32
        // changes them by < 6e-8 relative, far below any feature's noise).
        let xf: Vec<f32> = x.data.iter().map(|&v| v as f32).collect();
        let row = |i: usize| &xf[i * d..(i + 1) * d];
        let qd: Vec<f64> = (0..l)
            .map(|i| dot_f32(row(i), row(i)) + b2 + diag)
            .collect();
        let mut w = vec![0.0; d];
        let mut wb = 0.0;
        let mut alpha = vec![0.0; l];
        let mut index: Vec<usize> = (0..l).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut active = l;
        let (mut pg_max_old, mut pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut passes = 0;
        let mut converged = false;
        while passes < self.max_iter {
            passes += 1;
            let (mut pg_max_new, mut pg_min_new) = (f64::NEG_INFINITY, f64::INFINITY);
            index[..active].shuffle(&mut rng);
            let mut s = 0;
            while s < active {
                let i = index[s];
                if s + 1 < active {
                    simd::prefetch(row(index[s + 1]));
                }
                let xi = row(i);
                let yi = y[i];
                let g = yi * (simd::dot_mixed(&w, xi) + wb * self.bias) - 1.0 + diag * alpha[i];
                let mut pg = 0.0;
                if alpha[i] == 0.0 {
                    if g > pg_max_old && self.shrinking {
                        active -= 1;
                        index.swap(s, active);
                        continue;
                    } else if g < 0.0 {
                        pg = g;
                    }
                } else if alpha[i] == upper {
                    if g < pg_min_old && self.shrinking {
                        active -= 1;
                        index.swap(s, active);
                        continue;
                    } else if g > 0.0 {
                        pg = g;
                    }
                } else {
                    pg = g;
                }
                pg_max_new = pg_max_new.max(pg);
                pg_min_new = pg_min_new.min(pg);
                if pg.abs() > 1e-12 {
                    let old = alpha[i];
                    alpha[i] = (old - g / qd[i]).clamp(0.0, upper);
                    let step = (alpha[i] - old) * yi;
                    simd::axpy_mixed(&mut w, step, xi);
                    wb += step * self.bias;
                }
                s += 1;
            }
            if pg_max_new - pg_min_new <= self.tol {
                if active == l {
                    converged = true;
                    break;
                }
                active = l;
                pg_max_old = f64::INFINITY;
                pg_min_old = f64::NEG_INFINITY;
                continue;
            }
            pg_max_old = if pg_max_new <= 0.0 {
                f64::INFINITY
            } else {
                pg_max_new
            };
            pg_min_old = if pg_min_new >= 0.0 {
                f64::NEG_INFINITY
            } else {
                pg_min_new
            };
        }
        (w, wb * self.bias, passes, converged)
    }
}

impl crate::Learner for SvmLinearParams {
    type Fitted = SvmLinearModel;

    fn fit(&self, data: &Dataset) -> Result<SvmLinearModel> {
        self.validate()?;
        data.check_trainable()?;
        let (w, intercept, passes, converged) = match self.solver {
            LinearSolver::Dcd => self.solve(data),
            LinearSolver::Smo => self.solve_smo(data),
        };
        let mut model = SvmLinearModel {
            w,
            intercept,
            prob_ab: None,
            passes,
            converged,
        };
        if self.probability {
            let plain = Self {
                probability: false,
                ..self.clone()
            };
            let dec = platt::cv_decision_values(data.labels(), 5, self.seed, |train, test| {
                let m = plain.fit(&data.subset(train))?;
                m.decision_function(data.subset(test).features())
            })?;
            model.prob_ab = Some(platt::sigmoid_train(&dec, data.labels()));
        }
        Ok(model)
    }
}

fn dot_f32(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&u, &v)| f64::from(u) * f64::from(v))
        .sum()
}

/// A fitted `svm-linear` model: decision = `w . x + intercept`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmLinearModel {
    /// One weight per feature.
    pub w: Vec<f64>,
    /// The intercept.
    pub intercept: f64,
    /// Platt sigmoid `(A, B)`: `P(+1) = 1 / (1 + exp(A f + B))`.
    pub prob_ab: Option<(f64, f64)>,
    /// Passes of coordinate descent done (`solver=dcd`), or SMO iterations (`solver=smo`).
    pub passes: usize,
    /// Whether the tolerance was reached before the iteration limit.
    pub converged: bool,
}

impl SvmLinearModel {
    /// Checks the stored numbers (for models read from files): at least one weight, every
    /// weight, the intercept and the Platt sigmoid finite.
    pub fn check(&self) -> std::result::Result<(), String> {
        check::linear(&self.w, self.intercept)?;
        check::platt(self.prob_ab)
    }
}

impl Model for SvmLinearModel {
    fn n_features(&self) -> usize {
        self.w.len()
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        linear_scores(&self.w, self.intercept, x)
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        platt::probabilities(self.prob_ab, || self.decision_function(x))
    }
}
