//! Grasp search over a scene's point cloud with a trained model.
//!
//! [`Planner::plan`] takes the points of a scene (input frame, z up, e.g. the robot's) and
//! returns a ranked list of [`Grasp`]es: for every gripper roll (0, 15, ..., 165 degrees by
//! default) the cloud is binned into a height grid in the grasp frame (56 x 56 cells of 1 cm
//! for the default 18 x 30 cm search area), every 14 x 14 window whose neighbourhood holds
//! points is turned into features, scaled and scored by the model, the window answers are
//! combined by a weighted kernel over neighbouring windows (haf_grasping's by default), and the
//! best positions over all rolls become grasps (finger points, centre, approach, roll, opening,
//! score). No file I/O, no global state; a [`Planner`] is `Send + Sync` and can be shared by
//! threads. The search parallelises over rolls on rayon's pool. With
//! [`PlannerConfig::haf_grasping`] it is haf_grasping's own search, in its own arithmetic, and
//! gives haf_grasping's grasp (see docs/planner.md).
//!
//! ```
//! use topograsp_planner::{GraspModel, Planner, PlannerConfig};
//! // A 4 x 4 cm box, 5 cm high, at (0.03, -0.02) on a table at z = 0 (points every 5 mm).
//! let mut points = Vec::new();
//! for a in -40..=40 {
//!     for b in -40..=40 {
//!         let (x, y) = (a as f32 * 0.005, b as f32 * 0.005);
//!         let on_box = (x - 0.03).abs() < 0.02 && (y + 0.02).abs() < 0.02;
//!         points.push([x, y, if on_box { 0.05 } else { 0.0 }]);
//!     }
//! }
//! let planner = Planner::new(GraspModel::builtin().unwrap(), PlannerConfig::default()).unwrap();
//! let found = planner.plan(&points).unwrap();
//! let best = &found.grasps[0];
//! assert!((best.center[0] - 0.03).abs() <= 0.011 && (best.center[1] + 0.02).abs() <= 0.011);
//! // The fingers close around the 4 cm box: the opening is fitted to it (plus half a cell a side).
//! assert!(best.opening_m > 0.04 && best.opening_m < 0.1);
//! ```

mod choice;
mod compat;
mod config;
mod error;
mod fingers;
mod model;
mod near;
mod options;
pub mod picture;
mod planner;
mod refit;
mod search;
mod source;

pub use choice::{Grasp, GraspCell, GraspSearch};
pub use config::{
    default_centre_m, EvalKernel, Evaluation, PlannerConfig, HAF_GRASPVAL_TOP, HAF_ROLL_MAX_DEG,
    MIN_ROLL_STEP_RAD,
};
pub use error::{PlannerError, Result};
pub use model::{GraspModel, DEFAULT_MODEL_BYTES, HAF_SHAF_SVM_MODEL_BYTES};
pub use options::{parse_area_cm, short_number};
pub use planner::Planner;
pub use source::{ModelSource, OptionNames};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Planner>();
        check::<GraspModel>();
    }
}
