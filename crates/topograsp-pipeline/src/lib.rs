//! The staged, cached, resumable grasp-evaluation experiment and its reports.

#[cfg(feature = "wip")]
pub mod adapters;
pub mod cache;
pub mod config;
#[cfg(feature = "wip")]
pub mod engine;
pub mod error;
pub mod report;
pub mod results;

pub use config::Experiment;
pub use error::{PipelineError, Result};
