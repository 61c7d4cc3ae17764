//! Which model the nodes search with: the built-in one, a topograsp model file, or (for
//! haf_grasping's exact search) a libsvm model with its feature file and range file. The
//! options are `topograsp grasp`'s; the loading and its rules are the planner's
//! ([`ModelSource`]).

use std::path::PathBuf;

use anyhow::Result;
use topograsp_planner::{GraspModel, ModelSource, OptionNames};

/// The model options of a node.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ModelArgs {
    /// A topograsp model file (.tgm) or a libsvm model (with --features); default: the built-in
    /// model.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// For a libsvm --model: the feature definitions (e.g. haf_grasping's Features.txt).
    #[arg(long, value_name = "SPEC")]
    pub features: Option<String>,
    /// For a libsvm --model: its svm-scale range file.
    #[arg(long, value_name = "FILE")]
    pub range: Option<PathBuf>,
    /// haf_grasping's own search and decision rules (see docs/planner.md); needs --model.
    #[arg(long)]
    pub haf_grasping_compat: bool,
}

impl ModelArgs {
    /// Loads the model these options name (the planner's rules and messages,
    /// [`ModelSource::load_options`]).
    pub fn load(&self) -> Result<GraspModel> {
        Ok(ModelSource::load_options(
            self.model.as_deref(),
            self.features.as_deref(),
            self.range.as_deref(),
            self.haf_grasping_compat,
            &OptionNames::CLI,
        )?)
    }
}
