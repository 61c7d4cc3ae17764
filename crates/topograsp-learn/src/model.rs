//! The interface every fitted classifier implements.

use crate::{MatRef, Result};

/// A fitted binary classifier. Labels are +1 (the grasp succeeds) and -1 (it fails).
///
/// Fitted models are immutable and `Send + Sync`, so one model can score from several threads.
pub trait Model: Send + Sync {
    /// Number of features the model was fitted on.
    fn n_features(&self) -> usize;

    /// One real-valued score per row: larger means more likely a grasp; `> 0` predicts +1.
    /// Errors when `x` has another number of columns than the model was fitted on.
    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>>;

    /// One label per row: +1 where the decision function is `> 0`, else -1.
    fn predict(&self, x: MatRef<'_>) -> Result<Vec<i8>> {
        Ok(self
            .decision_function(x)?
            .into_iter()
            .map(|s| if s > 0.0 { 1 } else { -1 })
            .collect())
    }

    /// The probability of +1 per row, where the learner has one (`None` otherwise).
    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        let _ = x;
        Ok(None)
    }
}

/// A model whose answer is the probability of +1 (tree, forest, k-NN, soft or hard vote): its
/// [`Model`] is derived once here, `decision_function = probability - 0.5` (`> 0` predicts
/// +1, a tie at 0.5 predicts -1, as scikit-learn) and `predict_proba = probability`.
pub trait ProbabilityModel: Send + Sync {
    /// Number of features the model was fitted on.
    fn n_features_in(&self) -> usize;

    /// The probability of +1 per row; errors when `x` has another number of columns.
    fn probabilities(&self, x: MatRef<'_>) -> Result<Vec<f64>>;
}

impl<T: ProbabilityModel> Model for T {
    fn n_features(&self) -> usize {
        self.n_features_in()
    }

    fn decision_function(&self, x: MatRef<'_>) -> Result<Vec<f64>> {
        Ok(self
            .probabilities(x)?
            .into_iter()
            .map(|p| p - 0.5)
            .collect())
    }

    fn predict_proba(&self, x: MatRef<'_>) -> Result<Option<Vec<f64>>> {
        Ok(Some(self.probabilities(x)?))
    }
}
