//! Simulated depth-camera scenes of objects on a table, labelled by the thesis's grasp rule.
//!
//! * [`scene`]: primitives (boxes, upright and lying cylinders, spheres, cups and bowls, thin
//!   flat objects) resting on a table or on each other, in the table frame (z = 0 is the table).
//! * [`label`]: the thesis's rule (an object under the centre, at most 10 cm wide along the
//!   closing axis, fingers at least 4 cm deep), evaluated on the exact geometry.
//! * [`manifest`]: the `manifest.json` of a dataset split folder.
//! * [`config`]: every parameter, with defaults, and the `thesis` and `small` presets.
//! * [`sensor`]: the simulated Kinect (ray casting, shadows, noise, quantisation, dropouts).
//! * [`generate`]: scenes drawn for a target verdict; [`dataset`]: the split folders on disk.
//! * [`files`]: what patch splits and table folders share on disk (manifest kinds, folders,
//!   scene-file writes).
//! * [`tables`]: whole 60 x 40 cm tables with 1-10 objects for the grasp-success benchmark
//!   (the `bench` preset), unlabelled; [`table_set`]: their folder and manifest on disk.
//!
//! ```
//! use topograsp_synth::{generate, Manifest, SynthConfig};
//! let dir = tempfile::tempdir().unwrap();
//! let config = SynthConfig {
//!     seed: 7,
//!     train_scenes: 5,
//!     test_scenes: 2,
//!     ..SynthConfig::default() // the thesis preset's parameters
//! };
//! let summary = generate(&config, dir.path(), &|| {}).unwrap();
//! assert_eq!(summary.splits[0].positives, 2); // round(5 * 0.36)
//! let train = Manifest::read(&dir.path().join("train")).unwrap();
//! let scene = &train.scenes[0];
//! // the points are in the camera frame; this maps them to the table frame (thesis eq. 4.1)
//! let table_from_camera = scene.camera.table_from_camera();
//! let cloud = topograsp_cloud::read_cloud(&dir.path().join("train").join(&scene.file)).unwrap();
//! let p = table_from_camera.apply_f32(cloud.cloud.points[0]);
//! assert!(p[0].abs() <= 0.09 + 0.01 && p[1].abs() <= 0.09 + 0.01);
//! ```

pub mod config;
pub mod dataset;
pub mod error;
pub mod files;
pub mod generate;
pub mod label;
pub mod manifest;
pub mod math;
pub mod scene;
pub mod sensor;
pub mod table_set;
pub mod tables;

pub use config::{GraspRule, Preset, SensorConfig, SynthConfig};
pub use dataset::{generate, SplitSummary, Summary};
pub use error::{Result, SynthError};
pub use label::Cause;
pub use manifest::{Manifest, SceneRecord};
pub use table_set::{generate_tables, TableManifest, TableRecord, TableSummary};
pub use tables::{Layout, TableConfig};
