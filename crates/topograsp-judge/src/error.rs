//! The judge's errors: a gripper parameter out of range, or a grasp the judge cannot model.

/// What can go wrong when judging a grasp.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum JudgeError {
    /// A gripper parameter is out of its range.
    #[error("invalid gripper parameter {name}: {message}")]
    Gripper {
        /// The parameter's field name.
        name: &'static str,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The grasp is not one the judge models (it judges grasps from straight above).
    #[error("cannot judge this grasp: {0}")]
    Grasp(String),
}

/// `Result` with [`JudgeError`].
pub type Result<T, E = JudgeError> = std::result::Result<T, E>;
