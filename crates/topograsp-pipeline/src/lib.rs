//! The staged, cached, resumable grasp-evaluation experiment and its reports.

pub mod adapters;
pub mod cache;
pub mod config;
pub mod engine;
pub mod error;
pub mod report;
pub mod results;
pub mod scenes;

pub use config::Experiment;
pub use error::{PipelineError, Result};
