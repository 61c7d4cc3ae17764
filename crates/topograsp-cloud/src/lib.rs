//! Points and frames for topograsp.
//!
//! * [`Cloud`]: the x, y, z coordinates (metres) of a point cloud, finite values only.
//! * [`frames`]: rigid transforms: [`frames::table_from_camera`] (thesis eq. 4.1), haf_grasping's
//!   grasp frame ([`frames::GraspFrame`]), cropping to a box.
//!
//! ```
//! use topograsp_cloud::{Cloud, frames::RigidTransform};
//! let cloud = Cloud::from_points(vec![[0.0, 0.0, 1.0], [0.1, 0.0, 1.0]]);
//! let shift = RigidTransform::translation([0.0, 0.0, -1.0]);
//! let moved = cloud.transformed(&shift);
//! assert_eq!(moved.points[1], [0.1, 0.0, 0.0]);
//! ```

pub mod frames;

pub use frames::RigidTransform;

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
