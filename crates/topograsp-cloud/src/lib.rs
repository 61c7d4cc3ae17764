//! Points and frames for topograsp.
//!
//! * [`Cloud`]: the x, y, z coordinates (metres) of a point cloud, finite values only.
//! * [`frames`]: rigid transforms: [`frames::table_from_camera`] (thesis eq. 4.1), haf_grasping's
//!   grasp frame ([`frames::GraspFrame`]), cropping to a box.
//! * [`read_cloud`]: a PCD ([`pcd`]) or PLY ([`ply`]) file's points, by extension;
//!   [`pcd::write_pcd`] writes one (ascii, binary or binary_compressed), [`ply::write_ply`] a PLY.
//! * [`lzf`]: the LZF codec of PCD's `binary_compressed`.
//!
//! ```
//! use topograsp_cloud::{Cloud, frames::RigidTransform};
//! let cloud = Cloud::from_points(vec![[0.0, 0.0, 1.0], [0.1, 0.0, 1.0]]);
//! let shift = RigidTransform::translation([0.0, 0.0, -1.0]);
//! let moved = cloud.transformed(&shift);
//! assert_eq!(moved.points[1], [0.1, 0.0, 0.0]);
//! ```

pub mod error;
pub mod frames;
pub mod lzf;
pub mod pcd;
pub mod ply;

pub use error::{CloudError, Place};
pub use frames::RigidTransform;

use std::path::Path;

/// A point cloud read from a file: its finite points, how many points were dropped because a
/// coordinate was NaN or infinite, and what looked odd but was accepted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadedCloud {
    /// The points with finite x, y and z, in file order.
    pub cloud: Cloud,
    /// Points dropped because x, y or z was NaN or infinite.
    pub dropped_non_finite: usize,
    /// Oddities accepted, each naming the file and the place (e.g. WIDTH x HEIGHT != POINTS).
    pub warnings: Vec<String>,
}

/// Reads a point cloud, choosing the format by the extension (`.pcd` or `.ply`, any case).
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("two.pcd");
/// let cloud = topograsp_cloud::Cloud::from_points(vec![[0.0, 0.5, 1.0], [2.0, 3.0, 4.0]]);
/// topograsp_cloud::pcd::write_pcd(&path, &cloud, topograsp_cloud::pcd::PcdEncoding::Ascii).unwrap();
/// let loaded = topograsp_cloud::read_cloud(&path).unwrap();
/// assert_eq!(loaded.cloud, cloud);
/// assert_eq!(loaded.dropped_non_finite, 0);
/// ```
pub fn read_cloud(path: &Path) -> Result<LoadedCloud, CloudError> {
    let file = path.display().to_string();
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if extension != "pcd" && extension != "ply" {
        return Err(CloudError::UnknownExtension { file, extension });
    }
    let bytes = std::fs::read(path).map_err(|source| CloudError::Io {
        file: file.clone(),
        action: "cannot read",
        source,
    })?;
    if extension == "pcd" {
        pcd::parse_pcd(&bytes, &file)
    } else {
        ply::parse_ply(&bytes, &file)
    }
}

/// A point cloud's coordinates in metres, in whatever frame the name of the variable says.
/// Points are `[x, y, z]` as `f32`, the precision of PCD files and depth cameras. Readers drop
/// points with a NaN or infinite coordinate before a `Cloud` is built.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cloud {
    /// The points, `[x, y, z]` in metres.
    pub points: Vec<[f32; 3]>,
}

impl Cloud {
    /// A cloud of the given points.
    pub fn from_points(points: Vec<[f32; 3]>) -> Self {
        Self { points }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the cloud holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The cloud with `transform` applied to every point.
    pub fn transformed(&self, transform: &RigidTransform) -> Cloud {
        Cloud {
            points: self
                .points
                .iter()
                .map(|&p| transform.apply_f32(p))
                .collect(),
        }
    }

    /// Axis-aligned bounds `(min, max)`, or `None` for an empty cloud.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = *self.points.first()?;
        let mut lo = first;
        let mut hi = first;
        for p in &self.points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }

    /// The points inside the axis-aligned box `min <= p < max` (half-open on every axis).
    pub fn cropped(&self, min: [f32; 3], max: [f32; 3]) -> Cloud {
        Cloud {
            points: self
                .points
                .iter()
                .copied()
                .filter(|p| (0..3).all(|k| p[k] >= min[k] && p[k] < max[k]))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_and_crop() {
        let c = Cloud::from_points(vec![[0.0, 1.0, 2.0], [-1.0, 3.0, 0.5], [0.5, 0.5, 0.5]]);
        assert_eq!(c.bounds(), Some(([-1.0, 0.5, 0.5], [0.5, 3.0, 2.0])));
        assert_eq!(Cloud::default().bounds(), None);
        let inside = c.cropped([-1.0, 0.0, 0.0], [0.5, 3.0, 3.0]);
        assert_eq!(inside.points, vec![[0.0, 1.0, 2.0]]);
    }
}
