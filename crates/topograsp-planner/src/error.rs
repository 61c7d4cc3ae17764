//! The planner's errors.

use thiserror::Error;

/// What can go wrong when planning grasps.
#[derive(Debug, Error)]
pub enum PlannerError {
    /// The cloud has no points at all.
    #[error("the point cloud is empty: there is nothing to grasp")]
    EmptyCloud,
    /// Every point has a NaN or infinite coordinate.
    #[error("none of the cloud's {n} points has three finite coordinates")]
    NoFinitePoints {
        /// Number of points in the cloud.
        n: usize,
    },
    /// A parameter of [`crate::PlannerConfig`] is out of range.
    #[error("bad planner configuration: {0}")]
    Config(String),
    /// The model and its feature set or scaler do not fit together.
    #[error("bad grasp model: {0}")]
    Model(String),
    /// Feature extraction failed.
    #[error(transparent)]
    Features(#[from] topograsp_features::FeatureError),
    /// The model failed to score.
    #[error(transparent)]
    Learn(#[from] topograsp_learn::LearnError),
    /// A feature matrix had the wrong shape.
    #[error(transparent)]
    Data(#[from] topograsp_data::DataError),
    /// A front end's option text does not parse; the message names the option as that front
    /// end spells it ([`crate::parse_area_cm`]).
    #[error("{0}")]
    Options(String),
}

/// The planner's result type.
pub type Result<T, E = PlannerError> = std::result::Result<T, E>;
