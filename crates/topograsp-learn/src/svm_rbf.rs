//! `svm-rbf`: C-SVM with the RBF kernel `K(x, z) = exp(-gamma |x - z|^2)`, solved by SMO as
//! libsvm (scikit-learn's `SVC`) does: second-order working-set selection, shrinking, an LRU
//! cache of kernel rows (see [`crate::svm::smo`]); optional Platt probabilities by internal
//! 5-fold cross-validation.
//!
//! When the whole kernel matrix fits in `cache_mb` (`4 n^2` bytes: 527 MB for the thesis's
//! 11,476 rows, hence the default of 1024 MB), it is computed at once by blocked matrix
//! products on all cores, which is far faster than row by row (each row streams the whole
//! training set through memory); otherwise rows are computed on demand into an LRU cache.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `C` | 1 | > 0 | penalty of margin violations |
//! | `gamma` | `auto` | `auto` (1/n_features), `scale` (1/(n_features var(X))), or > 0 | kernel width |
//! | `tol` | 0.001 | > 0 | stopping tolerance on the maximal KKT violation (libsvm `-e`) |
//! | `shrinking` | true | bool | shrink bounded variables (libsvm `-h`) |
//! | `cache_mb` | 1024 | > 0 | kernel cache size in MB (libsvm `-m`; scikit-learn's default is 200) |
//! | `max_iter` | 0 | >= 0 | SMO iteration limit; 0 = libsvm's `max(10^7, 100 n)` |
//! | `probability` | false | bool | fit Platt scaling for `predict_proba` (5-fold CV) |
//! | `seed` | 0 | >= 0 | shuffle of the probability cross-validation |
//!
//! ```
//! use topograsp_learn::{Dataset, Learner, Model};
//! use topograsp_learn::svm_rbf::SvmRbfParams;
//! // XOR: no line separates it, the RBF kernel does.
//! let x = vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
//! let data = Dataset::new(x.clone(), 2, vec![-1, -1, 1, 1]).unwrap();
//! let params = SvmRbfParams { c: 10.0, ..Default::default() };
//! let model = params.fit(&data).unwrap();
//! assert_eq!(model.predict(data.features()).unwrap(), vec![-1, -1, 1, 1]);
//! ```

use crate::check;
use crate::params;
use crate::svm::{platt, rbf_decision, row_norms, smo};
use crate::{Dataset, LearnError, MatRef, Model, Result};
use serde::{Deserialize, Serialize};

const LEARNER: &str = "svm-rbf";

/// How gamma is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Gamma {
    /// `1 / n_features` (libsvm's default, scikit-learn `gamma='auto'`).
    Auto,
    /// `1 / (n_features * var(X))` over all values of X (scikit-learn `gamma='scale'`).
    Scale,
    /// A fixed value.
    Value(f64),
}

impl Gamma {
    /// The value for training data `x` with `d` columns.
    pub fn resolve(&self, x: &[f64], d: usize) -> f64 {
        match *self {
            Gamma::Auto => 1.0 / d as f64,
            Gamma::Value(g) => g,
            Gamma::Scale => {
                let n = x.len() as f64;
                let mean = x.iter().sum::<f64>() / n;
                let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
                if var > 0.0 {
                    1.0 / (d as f64 * var)
                } else {
                    1.0
                }
            }
        }
    }

    /// `auto`, `scale` or a number > 0, for parameter `name` of `learner`.
    fn parse(learner: &str, name: &str, value: &str) -> Result<Gamma> {
        Ok(match value {
            "auto" => Gamma::Auto,
            "scale" => Gamma::Scale,
            _ => Gamma::Value(params::parse_f64(
                learner,
                name,
                value,
                "auto | scale | a number > 0",
                |v| v > 0.0,
            )?),
        })
    }
}

impl params::ParamText for Gamma {
    fn param_text(&self) -> String {
        match self {
            Gamma::Auto => "auto".into(),
            Gamma::Scale => "scale".into(),
            Gamma::Value(g) => g.to_string(),
        }
    }
}

/// Parameters of `svm-rbf` (see the module table for defaults and ranges).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmRbfParams {
    /// Penalty `C` (> 0).
    pub c: f64,
    /// Kernel width.
    pub gamma: Gamma,
    /// Stopping tolerance (> 0).
    pub tol: f64,
    /// Shrinking heuristic.
    pub shrinking: bool,
    /// Kernel cache in MB (> 0).
    pub cache_mb: f64,
    /// SMO iteration limit (0 = libsvm's default).
    pub max_iter: usize,
    /// Fit Platt scaling for probabilities.
    pub probability: bool,
    /// Seed of the probability cross-validation.
    pub seed: u64,
}

impl Default for SvmRbfParams {
    fn default() -> Self {
        Self {
            c: 1.0,
            gamma: Gamma::Auto,
            tol: 1e-3,
            shrinking: true,
            cache_mb: 1024.0,
            max_iter: 0,
            probability: false,
            seed: 0,
        }
    }
}

params::learner_params! {
    SvmRbfParams, LEARNER;
    "C" | "c" => c = params::number("> 0", |v| v > 0.0), "> 0",
        "penalty of margin violations";
    "gamma" => gamma = Gamma::parse, "auto (1/n_features) | scale (1/(n_features var X)) | > 0",
        "RBF kernel width: K = exp(-gamma |x - z|^2)";
    "tol" => tol = params::number("> 0", |v| v > 0.0), "> 0",
        "stopping tolerance on the KKT violation (libsvm -e)";
    "shrinking" => shrinking = params::flag(), "true | false",
        "shrink bounded variables during SMO (libsvm -h)";
    "cache_mb" => cache_mb = params::number("> 0", |v| v > 0.0), "> 0",
        "kernel row cache size in MB (libsvm -m)";
    "max_iter" => max_iter = params::count(">= 0", |_| true), ">= 0 (0 = max(10^7, 100 n))",
        "limit on SMO iterations";
    "probability" => probability = params::flag(), "true | false",
        "fit Platt scaling by internal 5-fold CV for probabilities";
    "seed" => seed = params::seed(), ">= 0",
        "seed of the probability cross-validation shuffle";
}

impl SvmRbfParams {
    fn validate(&self) -> Result<()> {
        let bad = |name: &str, v: f64| {
            Err(params::bad_value(
                LEARNER,
                name,
                &v.to_string(),
                "a finite number > 0",
            ))
        };
        if !(self.c.is_finite() && self.c > 0.0) {
            return bad("C", self.c);
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return bad("tol", self.tol);
        }
        if !(self.cache_mb.is_finite() && self.cache_mb > 0.0) {
            return bad("cache_mb", self.cache_mb);
        }
        if let Gamma::Value(g) = self.gamma {
            if !(g.is_finite() && g > 0.0) {
                return bad("gamma", g);
            }
        }
        Ok(())
    }

    fn fit_plain(&self, data: &Dataset, gamma: f64) -> SvmRbfModel {
        let x = data.features();
        let d = x.n_cols;
        let sol = smo::solve(
            x.data,
            d,
            data.labels(),
            smo::Kernel::Rbf { gamma },
            self.c,
            self.tol,
            self.shrinking,
            (self.cache_mb * 1024.0 * 1024.0) as usize,
            self.max_iter,
        );
        let (mut sv, mut coef, mut support) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &a) in sol.alpha.iter().enumerate() {
            if a > 0.0 {
                support.push(i);
                coef.push(a * f64::from(data.labels()[i]));
                sv.extend_from_slice(x.row(i));
            }
        }
        let sv_norms = row_norms(&sv, d);
        SvmRbfModel {
            n_features: d,
            gamma,
            rho: sol.rho,
            sv,
            sv_norms,
            coef,
            support,
            prob_ab: None,
            iterations: sol.iterations,
            converged: sol.converged,
        }
    }
}

impl crate::Learner for SvmRbfParams {
    type Fitted = SvmRbfModel;

    fn fit(&self, data: &Dataset) -> Result<SvmRbfModel> {
        self.validate()?;
        data.check_trainable()?;
        let d = data.n_features();
        let gamma = self.gamma.resolve(data.features().data, d);
        let mut model = self.fit_plain(data, gamma);
        if self.probability {
            let dec = platt::cv_decision_values(data.labels(), 5, self.seed, |train, test| {
                let m = self.fit_plain(&data.subset(train), gamma);
                let t = data.subset(test);
                m.decision_function(t.features())
            })?;
            model.prob_ab = Some(platt::sigmoid_train(&dec, data.labels()));
        }
        Ok(model)
    }
}

/// A fitted `svm-rbf` model: support vectors, their coefficients `y_i alpha_i`, the offset
/// `rho` (decision = `sum coef_k K(sv_k, x) - rho`), gamma, and the Platt sigmoid if fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmRbfModel {
    /// Features of the training data.
    pub n_features: usize,
    /// Kernel width used.
    pub gamma: f64,
    /// Offset: decision = `sum coef K - rho`.
    pub rho: f64,
    /// Support vectors, row-major (`coef.len() x n_features`).
    pub sv: Vec<f64>,
    /// Squared norms of the support vectors.
    pub sv_norms: Vec<f64>,
    /// `y_i alpha_i` per support vector (positive for +1).
    pub coef: Vec<f64>,
    /// Training-row index of each support vector (empty for a model read from libsvm).
    pub support: Vec<usize>,
    /// Platt sigmoid `(A, B)`: `P(+1) = 1 / (1 + exp(A f + B))`.
    pub prob_ab: Option<(f64, f64)>,
    /// SMO iterations done.
    pub iterations: usize,
    /// Whether SMO reached the tolerance.
    pub converged: bool,
}

impl SvmRbfModel {
    /// Number of support vectors.
    pub fn n_support(&self) -> usize {
        self.coef.len()
    }

    /// Checks the stored data (for models read from files): a kernel gamma > 0, one row of
    /// `n_features` values, one squared norm (matching the row) and at most one training-row
    /// index per coefficient, every number finite, the Platt sigmoid finite.
    pub fn check(&self) -> std::result::Result<(), String> {
        let (d, n) = (self.n_features, self.coef.len());
        if d == 0 {
            return Err("it has 0 features (expected at least 1)".into());
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return Err(format!(
                "the kernel gamma is {} (expected a finite number > 0)",
                self.gamma
            ));
        }
        check::finite("rho", self.rho)?;
        match n.checked_mul(d) {
            Some(want) if want == self.sv.len() => {}
            _ => {
                return Err(format!(
                    "{} support-vector values for {n} coefficients of {d} features (expected \
                     {n} x {d})",
                    self.sv.len()
                ))
            }
        }
        if self.sv_norms.len() != n {
            return Err(format!(
                "{} support-vector norms for {n} coefficients (expected one per support vector)",
                self.sv_norms.len()
            ));
        }
        if !self.support.is_empty() && self.support.len() != n {
            return Err(format!(
                "{} training-row indices for {n} support vectors (expected {n}, or none)",
                self.support.len()
            ));
        }
        check::all_finite("coefficient coef", &self.coef)?;
        for (k, row) in self.sv.chunks_exact(d).enumerate() {
            if let Some(c) = row.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "feature {c} of support vector {k} is {} (every value must be finite)",
                    row[c]
                ));
            }
            let (stored, actual) = (self.sv_norms[k], crate::svm::dot(row, row));
            // Written so that a NaN norm is refused too.
            let close = (stored - actual).abs() <= 1e-9 * (1.0 + actual);
            if !close {
                return Err(format!(
                    "the stored squared norm of support vector {k} is {stored} but its values \
                     give {actual}"
                ));
            }
        }
        check::platt(self.prob_ab)
    }
}

impl Model for SvmRbfModel {
    fn n_features(&self) -> usize {
        self.n_features
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        x.check_cols(self.n_features)?;
        x.check_finite()?;
        if self.sv.len() != self.coef.len() * self.n_features
            || self.sv_norms.len() != self.coef.len()
        {
            return Err(LearnError::Shape(format!(
                "svm-rbf model: {} support-vector values, {} norms and {} coefficients do not fit {} features",
                self.sv.len(),
                self.sv_norms.len(),
                self.coef.len(),
                self.n_features
            )));
        }
        Ok(rbf_decision(
            x.data,
            self.n_features,
            &self.sv,
            &self.sv_norms,
            &self.coef,
            self.gamma,
            self.rho,
        ))
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        platt::probabilities(self.prob_ab, || self.decision_function(x))
    }
}
