//! Rectangle-labelled grasp datasets as topograsp grid datasets: the Cornell grasping dataset
//! ([`cornell`]) and any "point cloud + grasp rectangles in image pixels" source ([`generic`],
//! with Cornell's or Jacquard's rectangle format).
//!
//! For every rectangle: its centre's 3D point (the median of the valid points in its central
//! part), the table plane of its cloud ([`table`]: seeded RANSAC + least squares), the closing
//! direction on the table, and the 14 x 14 grid in that grasp's frame built exactly as
//! `topograsp grid` builds one ([`geometry`], `topograsp_grid::build_grid_transformed`). The
//! result is the standard grid dataset (`grids.npy`, `index.csv`, `meta.json`) with group =
//! the image and chunk = a fold of objects, plus `rectangles.csv` with each rectangle's
//! geometry. Bad files and rectangles are counted and reported per file ([`report`]), never a
//! panic.
//!
//! Rooms, lowest first: `error`, `files` (bounded reads), `pixels` (clouds whose points know
//! their pixel), `rect` (rectangles and their files), `table`, `geometry`, `picture` (one
//! rectangle, its patch and its grid drawn side by side), `report`, `batch`
//! (the import of any list of images), then the two sources `cornell` and `generic`.
//!
//! ```
//! use topograsp_import::rect::{Corners, Rectangle};
//! // a Cornell rectangle: p0 -> p1 is the opening (40 px along x), p1 -> p2 a jaw
//! let r = Rectangle { corners_px: [[100.0, 50.0], [140.0, 50.0], [140.0, 60.0], [100.0, 60.0]] };
//! let s = r.shape(Corners::OpeningFirst);
//! assert_eq!((s.centre_px, s.closing_px), ([120.0, 55.0], [40.0, 0.0]));
//! assert_eq!(r.shape(Corners::PlateFirst).closing_px, [0.0, 10.0]);
//! ```

pub mod batch;
pub mod cornell;
mod error;
pub mod files;
pub mod generic;
pub mod geometry;
pub mod picture;
pub mod pixels;
pub mod rect;
pub mod report;
pub mod synthetic;
pub mod table;

pub use batch::{import_images, object_folds, ImageJob, ImportOptions, Imported, RectFile};
pub use cornell::{import_cornell, Objects};
pub use error::{ImportError, Result};
pub use generic::import_pairs;
pub use pixels::{ImageSize, Intrinsics, PixelMapping};
pub use rect::{Corners, Negatives, RectFormat};
