//! ../shared/haf for the planner's tests and benches (included with `#[path]`): where it is,
//! and haf_grasping's libsvm model on Features.txt with its range file, loaded as every front
//! end loads it (`ModelSource::Libsvm`).

use std::path::{Path, PathBuf};

use topograsp_planner::{GraspModel, ModelSource};

/// `../shared/haf` beside the repository.
pub fn haf_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf")
}

/// haf_grasping's libsvm model, its features read as haf_grasping reads them (`compat`) or
/// as topograsp does.
pub fn haf_libsvm_model(compat: bool) -> GraspModel {
    let haf = haf_dir();
    ModelSource::Libsvm {
        model: haf.join("compat/model_lin.model"),
        features: haf.join("Features.txt").to_str().unwrap().to_string(),
        range: Some(haf.join("range21062012_allfeatures")),
    }
    .load(compat)
    .unwrap_or_else(|e| panic!("haf_grasping's model in {}: {e}", haf.display()))
}
