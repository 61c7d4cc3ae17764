//! Simulated depth-camera scenes of objects on a table, labelled by the thesis's grasp rule.
//!
//! * [`scene`]: primitives (boxes, upright and lying cylinders, spheres, cups and bowls, thin
//!   flat objects) resting on a table or on each other, in the table frame (z = 0 is the table).
//! * [`label`]: the thesis's rule (an object under the centre, at most 10 cm wide along the
//!   closing axis, fingers at least 4 cm deep), evaluated on the exact geometry.
//! * [`manifest`]: the `manifest.json` of a dataset split folder.
//! * [`config`]: every parameter, with defaults, and the `thesis` and `small` presets.

pub mod config;
pub mod dataset;
pub mod error;
pub mod generate;
pub mod label;
pub mod manifest;
pub mod scene;
pub mod sensor;

pub use config::{GraspRule, Preset, SensorConfig, SynthConfig};
pub use dataset::{generate, SplitSummary, Summary};
pub use error::{Result, SynthError};
pub use label::Cause;
pub use manifest::{Manifest, SceneRecord};
