//! The planner's errors.

use std::path::PathBuf;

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
    /// A model file could not be read ([`crate::ModelSource`]).
    #[error("reading {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause (its kind tells a missing file from a refused one).
        source: std::io::Error,
    },
    /// A front end's option text or its model options do not fit together; the message names
    /// the options as that front end spells them ([`crate::parse_area_cm`],
    /// [`crate::ModelSource::from_options`]).
    #[error("{0}")]
    Options(String),
    /// A model (named by `what`) was read but cannot be used: its feature definitions, range
    /// file or classifier do not fit (the cause says how).
    #[error("{what}")]
    Load {
        /// Which model, e.g. `model path/to/file.tgm`.
        what: String,
        /// What went wrong.
        source: Box<PlannerError>,
    },
}

/// The planner's result type.
pub type Result<T, E = PlannerError> = std::result::Result<T, E>;
