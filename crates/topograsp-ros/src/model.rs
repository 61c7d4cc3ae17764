//! Which model the nodes search with: the built-in one, a topograsp model file, or (for
//! haf_grasping's exact search) a libsvm model with its feature file and range file, with the
//! same rules and messages as `topograsp grasp --model`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use topograsp_features::{parse_spec, SpecOptions};
use topograsp_learn::libsvm_model::read_libsvm_model;
use topograsp_learn::model_file::{ModelFile, MAGIC};
use topograsp_learn::scale::read_range_file;
use topograsp_learn::Scaler;
use topograsp_planner::GraspModel;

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
    /// Loads the model these options name.
    pub fn load(&self) -> Result<GraspModel> {
        let Some(path) = &self.model else {
            if self.haf_grasping_compat || self.range.is_some() || self.features.is_some() {
                bail!(
                    "--haf-grasping-compat, --range and --features need --model (a libsvm model file)"
                );
            }
            return GraspModel::builtin().context("the built-in default model");
        };
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        if bytes.starts_with(MAGIC) {
            if self.range.is_some() || self.features.is_some() {
                bail!(
                    "{} is a topograsp model file, which carries its own scaling and features: \
                     drop --range and --features",
                    path.display()
                );
            }
            let file = ModelFile::from_bytes(&bytes, path)?;
            return GraspModel::from_model_file(file, self.haf_grasping_compat)
                .with_context(|| format!("model {}", path.display()));
        }
        let Some(spec) = &self.features else {
            bail!(
                "{} is not a topograsp model file; as a libsvm model it needs --features (e.g. \
                 Features.txt) and usually --range",
                path.display()
            );
        };
        libsvm(path, spec, self.range.as_deref(), self.haf_grasping_compat)
    }
}

fn libsvm(path: &Path, spec: &str, range: Option<&Path>, compat: bool) -> Result<GraspModel> {
    let opts = SpecOptions {
        haf_grasping_compat: compat,
        ..SpecOptions::default()
    };
    let features = parse_spec(spec, &opts).with_context(|| format!("--features {spec}"))?;
    let scaler = match range {
        Some(r) => read_range_file(r)?
            .padded_to(features.len())
            .with_context(|| format!("range file {} does not fit --features", r.display()))?,
        None => Scaler::None,
    };
    let model = read_libsvm_model(path, Some(features.len()))?;
    let desc = format!("libsvm model {} on {spec}", path.display());
    Ok(GraspModel::from_libsvm(features, scaler, model, desc)?)
}
