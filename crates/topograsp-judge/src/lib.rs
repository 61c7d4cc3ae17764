//! Does a two-finger grasp hold? A judge that decides from the exact geometry of a synthetic
//! scene (never from its point cloud), for the grasp-success benchmark.
//!
//! * [`gripper`]: the parallel gripper (finger size, palm, stroke, depth, friction), with
//!   documented defaults;
//! * [`judge`]: the rules (approach collision, closing, stability) and the verdict with its
//!   first failed rule;
//! * [`oracle`]: whether a table holds any grasp the judge accepts.
//!
//! ```
//! use topograsp_judge::{judge, Gripper, Outcome, ParallelGrasp};
//! use topograsp_synth::scene::{ObjectKind, Scene, SceneObject, Shape};
//! // A 6 x 4 cm box, 10 cm high, at the origin.
//! let scene = Scene {
//!     objects: vec![SceneObject {
//!         kind: ObjectKind::Box,
//!         shape: Shape::Box { centre_m: [0.0, 0.0, 0.05], size_m: [0.06, 0.04, 0.1], yaw_rad: 0.0 },
//!         resting_on: None,
//!     }],
//! };
//! // Closing along x with 8 cm between the fingers, fingertips 6 cm above the table (4 cm
//! // below the top; the palm, 5 cm above the fingertips, clears it).
//! let grasp = ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.08, 0.06);
//! let v = judge(&scene, &Gripper::default(), &grasp).unwrap();
//! assert_eq!(v.outcome, Outcome::Success);
//! assert!((v.width_m.unwrap() - 0.06).abs() < 1e-9);
//! // Fingertips 3 cm up: the palm comes down on the box.
//! let low = ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.08, 0.03);
//! assert_eq!(judge(&scene, &Gripper::default(), &low).unwrap().outcome, Outcome::ApproachCollision);
//! // Fingertips 9 cm up leave only 1 cm of overlap with the box.
//! let high = ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.08, 0.09);
//! assert_eq!(judge(&scene, &Gripper::default(), &high).unwrap().outcome, Outcome::Shallow);
//! ```

pub mod error;
pub mod gripper;
pub mod judge;
pub mod oracle;

pub use error::{JudgeError, Result};
pub use gripper::Gripper;
pub use judge::{judge, Contact, Outcome, ParallelGrasp, Part, Verdict};
