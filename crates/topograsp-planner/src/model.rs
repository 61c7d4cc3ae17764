//! A scoring model for the planner: a feature set, a scaler and a fitted classifier.

use topograsp_features::{parse_spec, FeatureSet, SpecOptions};
use topograsp_learn::learners::AnyModel;
use topograsp_learn::libsvm_model::LibsvmModel;
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::{Model, Scaler};

use crate::{PlannerError, Result};

/// The default model's file, built into the crate (see docs/planner.md for how it was made
/// and how to rebuild it).
pub const DEFAULT_MODEL_BYTES: &[u8] = include_bytes!("../models/default.tgm");

/// The demo's linear SVM on HAF+SHAF (libsvm's SMO, the thesis's classifier), built into the
/// crate for the benchmark's haf_grasping baseline (see docs/planner.md).
pub const HAF_SHAF_SVM_MODEL_BYTES: &[u8] = include_bytes!("../models/svm-linear-haf-shaf.tgm");

/// What scores a window: features, then scaling, then the classifier's decision function.
#[derive(Debug, Clone)]
pub struct GraspModel {
    features: FeatureSet,
    scaler: Scaler,
    model: AnyModel,
    description: String,
}

impl GraspModel {
    /// Puts the parts together; errors when their feature counts disagree.
    pub fn new(
        features: FeatureSet,
        scaler: Scaler,
        model: AnyModel,
        description: impl Into<String>,
    ) -> Result<Self> {
        let nf = features.len();
        if model.n_features() != nf {
            return Err(PlannerError::Model(format!(
                "the model scores {} features but the feature set {:?} has {nf}",
                model.n_features(),
                features.spec()
            )));
        }
        if let Some(n) = scaler.n_features() {
            if n != nf {
                return Err(PlannerError::Model(format!(
                    "the scaler covers {n} features but the feature set {:?} has {nf}",
                    features.spec()
                )));
            }
        }
        Ok(GraspModel {
            features,
            scaler,
            model,
            description: description.into(),
        })
    }

    /// The model of a topograsp model file: its feature spec is parsed again (built-in names
    /// need no files; a spec naming files reads them), and the names must match the file's.
    pub fn from_model_file(file: ModelFile, haf_grasping_compat: bool) -> Result<Self> {
        let opts = SpecOptions {
            haf_grasping_compat,
            ..SpecOptions::default()
        };
        let features = parse_spec(&file.feature_spec, &opts)?;
        if !file.feature_names.is_empty() && features.names() != file.feature_names.as_slice() {
            return Err(PlannerError::Model(format!(
                "the model file's feature names differ from those of its spec {:?} (first \
                 file name {:?}, first spec name {:?})",
                file.feature_spec,
                file.feature_names.first(),
                features.names().first()
            )));
        }
        let description = format!(
            "{} on {} ({} features, scaling {})",
            file.learner,
            file.feature_spec,
            features.len(),
            file.scaler.describe()
        );
        GraspModel::new(features, file.scaler, file.model, description)
    }

    /// The model built into the crate.
    pub fn builtin() -> Result<Self> {
        let file = ModelFile::from_bytes(
            DEFAULT_MODEL_BYTES,
            std::path::Path::new("<built-in default model>"),
        )?;
        let mut m = GraspModel::from_model_file(file, false)?;
        m.description = format!("built-in default: {}", m.description);
        Ok(m)
    }

    /// The demo's linear SVM on HAF+SHAF ([`HAF_SHAF_SVM_MODEL_BYTES`]).
    pub fn builtin_haf_shaf_svm() -> Result<Self> {
        let file = ModelFile::from_bytes(
            HAF_SHAF_SVM_MODEL_BYTES,
            std::path::Path::new("<built-in HAF+SHAF linear SVM>"),
        )?;
        let mut m = GraspModel::from_model_file(file, false)?;
        m.description = format!("built-in HAF+SHAF linear SVM: {}", m.description);
        Ok(m)
    }

    /// A libsvm model (as haf_grasping's `svm-predict` uses) with its range file's scaler.
    pub fn from_libsvm(
        features: FeatureSet,
        scaler: Scaler,
        model: LibsvmModel,
        description: impl Into<String>,
    ) -> Result<Self> {
        let any = match model {
            LibsvmModel::Linear(m) => AnyModel::SvmLinear(m),
            LibsvmModel::Rbf(m) => AnyModel::SvmRbf(m),
        };
        GraspModel::new(features, scaler, any, description)
    }

    /// The feature set.
    pub fn features(&self) -> &FeatureSet {
        &self.features
    }

    /// The scaler.
    pub fn scaler(&self) -> &Scaler {
        &self.scaler
    }

    /// The classifier.
    pub fn model(&self) -> &AnyModel {
        &self.model
    }

    /// One line saying what the model is.
    pub fn description(&self) -> &str {
        &self.description
    }
}
