//! The scene model: primitives resting on a table, in the table frame (z up, the table is
//! z = 0, metres). The scene is the 14 x 14 cm square around the origin.
//!
//! The types live here; what is done with them is split by topic: [`ray`] (ray casting, for
//! the sensor), [`measure`] (heights, footprints, extents and centres of mass, for the labels
//! and the judge) and [`placement`] (moving, turning and checking a primitive).

use serde::{Deserialize, Serialize};

mod measure;
mod placement;
mod ray;

/// The exact geometry of one primitive in the table frame.
///
/// Every primitive rests with a horizontal bottom (boxes, upright cylinders, cups) or touches its
/// support at one line or point (lying cylinders, spheres); `z` values are heights above the
/// table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum Shape {
    /// A box. `size_m` is (length along its own x, width along its own y, height); its own x
    /// axis is the table's x axis turned by `yaw_rad` about z.
    Box {
        /// Centre of the box (its bottom is at `centre_m[2] - size_m[2] / 2`).
        centre_m: [f64; 3],
        /// Edge lengths (x, y, z) before the yaw.
        size_m: [f64; 3],
        /// Turn about the vertical axis, radians.
        yaw_rad: f64,
    },
    /// An upright solid cylinder (a can, a plate when it is thin).
    Cylinder {
        /// Centre of the bottom disc.
        base_m: [f64; 3],
        /// Radius.
        radius_m: f64,
        /// Height.
        height_m: f64,
    },
    /// A solid cylinder lying on its side; its axis is horizontal, along
    /// `(cos yaw, sin yaw, 0)` through `centre_m`.
    LyingCylinder {
        /// Centre of the axis (its height above the table is the radius when it lies on the table).
        centre_m: [f64; 3],
        /// Radius.
        radius_m: f64,
        /// Length along the axis.
        length_m: f64,
        /// Direction of the axis, radians from the table's x axis.
        yaw_rad: f64,
    },
    /// A sphere.
    Sphere {
        /// Centre.
        centre_m: [f64; 3],
        /// Radius.
        radius_m: f64,
    },
    /// An open cup or bowl: an upright hollow cylinder with a bottom and no lid.
    Cup {
        /// Centre of the bottom disc (outside).
        base_m: [f64; 3],
        /// Outer radius.
        radius_m: f64,
        /// Outer height (rim above the base).
        height_m: f64,
        /// Wall thickness (inner radius = `radius_m - wall_m`).
        wall_m: f64,
        /// Bottom thickness (inside floor at `base_m[2] + bottom_m`).
        bottom_m: f64,
    },
}

/// What a primitive stands for (for the reader of a manifest and for statistics; the geometry is
/// in [`Shape`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    /// A box standing on the table.
    Box,
    /// A thin box (a book, a CD case).
    Book,
    /// A thin upright cylinder (a plate, a coaster).
    Plate,
    /// An upright cylinder (a can, a bottle, a glass).
    Can,
    /// A cylinder lying on its side (a bottle, a roll).
    Roll,
    /// A sphere (a ball, a fruit).
    Ball,
    /// An open cup (taller than wide).
    Cup,
    /// An open bowl (wider than tall).
    Bowl,
}

/// One object of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// What it stands for.
    pub kind: ObjectKind,
    /// Its exact geometry in the table frame.
    pub shape: Shape,
    /// Index (in the scene's object list) of the object it rests on, or `None` on the table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resting_on: Option<usize>,
}

/// A scene: objects on the table. The first object is not special; the labelling rule
/// finds the object under the centre itself.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The objects.
    pub objects: Vec<SceneObject>,
}

/// A ray-surface hit: the ray parameter and the outward surface normal (unit length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// `origin + t * direction` is the hit point.
    pub t: f64,
    /// Unit normal of the surface at the hit, facing the side the ray came from or not: only
    /// its angle to the ray is used.
    pub normal: [f64; 3],
}

fn unyaw(x: f64, y: f64, yaw_rad: f64) -> (f64, f64) {
    let (s, c) = crate::math::sin_cos(yaw_rad);
    (c * x + s * y, -s * x + c * y)
}

/// Turns (x, y) by `+yaw` (out of an object's own frame).
fn yaw(x: f64, y: f64, yaw_rad: f64) -> (f64, f64) {
    let (s, c) = crate::math::sin_cos(yaw_rad);
    (c * x - s * y, s * x + c * y)
}
