//! Topographic features of height grids: HAF, SHAF, CF, DICF and BCF.
//!
//! A [`FeatureSet`] maps a 14 x 14 window of a height grid to a vector of named attributes.
//! Sets are made from a spec ([`parse_spec`]): a comma list of built-in names (`haf`, `shaf`,
//! `cf`, `dicf`, `bcf`, `all`) and definition files (Fischinger's `Features.txt` format or the
//! project's TOML format) or folders of them. Extraction is compiled into a flat program of
//! rectangle sums and ring reads ([`extract`]); [`files`] reads and writes feature files
//! (svmlight, CSV, `.npy`) and [`generate`] builds HAF definitions by F-score selection;
//! [`haf_float`] evaluates HAF and SHAF in haf_grasping's own `f32` arithmetic (the planner's
//! `--haf-grasping-compat`).
//!
//! ```
//! use topograsp_features::{parse_spec, SpecOptions};
//! use topograsp_grid::HeightGrid;
//!
//! let set = parse_spec("cf,dicf", &SpecOptions::default()).unwrap();
//! assert_eq!(set.len(), 13);
//! assert_eq!(set.names()[0], "cf_r0");
//!
//! // A 0.05 m box over the 4 centre cells of a 14 x 14 grid.
//! let mut grid = HeightGrid::zeros(14, 14, 0.01);
//! for (i, j) in [(6, 6), (6, 7), (7, 6), (7, 7)] {
//!     grid.set(i, j, 0.05);
//! }
//! let mut out = vec![0.0; set.len()];
//! set.extract_grid_window(&grid, 0, 0, &mut out).unwrap();
//! assert!((out[0] - 0.05).abs() < 1e-9); // cf_r0: mean of the 4 centre cells
//! assert!((out[1] - (0.0 - 0.05)).abs() < 1e-9); // cf_r1: ring 1 (0) minus inside (0.05)
//! assert!((out[7] - 0.0).abs() < 1e-9); // dicf_r1: the 4 centre cells are all equal
//! assert!((out[8] - 0.05).abs() < 1e-9); // dicf_r2: max 0.05 - min 0
//! ```

pub mod circles;
pub mod defs;
pub mod error;
pub mod extract;
pub mod files;
mod files_text;
pub mod fischinger;
pub mod generate;
pub mod haf_float;
pub mod set;
pub mod tomldefs;

pub use defs::{Family, FeatureDef, NamedFeature, Region};
pub use error::{FeatureError, Result};
pub use set::{
    builtin, parse_spec, read_definitions, FeatureSet, MaskedWindowFeatures, SpecOptions,
    WindowFeatures,
};

/// Side of the window every feature is defined on (cells).
pub const WINDOW: usize = 14;
