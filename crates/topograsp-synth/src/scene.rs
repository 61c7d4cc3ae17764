//! The scene model: primitives resting on a table, in the table frame (z up, the table is
//! z = 0, metres). The scene is the 14 x 14 cm square around the origin.

use serde::{Deserialize, Serialize};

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

/// Hits closer than this ray parameter are ignored (self-intersection guard).
const T_MIN: f64 = 1e-9;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Keeps the nearer of two hits.
fn nearer(best: &mut Option<Hit>, t: f64, normal: [f64; 3]) {
    if t > T_MIN && best.is_none_or(|b| t < b.t) {
        *best = Some(Hit { t, normal });
    }
}

/// Turns (x, y) by `-yaw` (into an object's own frame).
fn unyaw(x: f64, y: f64, yaw_rad: f64) -> (f64, f64) {
    let (s, c) = crate::math::sin_cos(yaw_rad);
    (c * x + s * y, -s * x + c * y)
}

/// Turns (x, y) by `+yaw` (out of an object's own frame).
fn yaw(x: f64, y: f64, yaw_rad: f64) -> (f64, f64) {
    let (s, c) = crate::math::sin_cos(yaw_rad);
    (c * x - s * y, s * x + c * y)
}

/// Roots of `a t^2 + 2 b t + c = 0` (half-b form), smaller first.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a.abs() < 1e-300 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    // numerically stable form
    let q = if b > 0.0 { -(b + s) } else { -(b - s) };
    let (t1, t2) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t1 <= t2 { (t1, t2) } else { (t2, t1) })
}

/// Hits of a ray with the side of a vertical cylinder of radius `r` around (cx, cy), for
/// `z0 <= z <= z1`.
fn vertical_tube(
    o: [f64; 3],
    d: [f64; 3],
    (cx, cy): (f64, f64),
    r: f64,
    (z0, z1): (f64, f64),
    best: &mut Option<Hit>,
) {
    let ox = o[0] - cx;
    let oy = o[1] - cy;
    let a = d[0] * d[0] + d[1] * d[1];
    let b = ox * d[0] + oy * d[1];
    let c = ox * ox + oy * oy - r * r;
    if let Some((t1, t2)) = quadratic(a, b, c) {
        for t in [t1, t2] {
            let z = o[2] + t * d[2];
            if (z0..=z1).contains(&z) {
                let nx = (ox + t * d[0]) / r;
                let ny = (oy + t * d[1]) / r;
                nearer(best, t, [nx, ny, 0.0]);
            }
        }
    }
}

/// Hit of a ray with the horizontal plane `z = h`, for points with `r_in <= rho <= r_out` from
/// (cx, cy).
fn horizontal_ring(
    o: [f64; 3],
    d: [f64; 3],
    (cx, cy): (f64, f64),
    (r_in, r_out): (f64, f64),
    h: f64,
    best: &mut Option<Hit>,
) {
    if d[2] == 0.0 {
        return;
    }
    let t = (h - o[2]) / d[2];
    let x = o[0] + t * d[0] - cx;
    let y = o[1] + t * d[1] - cy;
    let rho2 = x * x + y * y;
    if rho2 <= r_out * r_out && rho2 >= r_in * r_in {
        nearer(best, t, [0.0, 0.0, 1.0]);
    }
}

impl Shape {
    /// The nearest hit of the ray `origin + t * direction` (t > 0; `direction` need not be unit
    /// length) with the primitive's surface.
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<Hit> {
        let mut best = None;
        match *self {
            Shape::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                // slabs in the box's own frame
                let (lx, ly) = unyaw(o[0] - centre_m[0], o[1] - centre_m[1], yaw_rad);
                let (dx, dy) = unyaw(d[0], d[1], yaw_rad);
                let lo = [lx, ly, o[2] - centre_m[2]];
                let ld = [dx, dy, d[2]];
                let mut t_near = f64::NEG_INFINITY;
                let mut t_far = f64::INFINITY;
                let mut axis_near = 0;
                let mut sign_near = 1.0;
                let mut axis_far = 0;
                let mut sign_far = 1.0;
                for k in 0..3 {
                    let half = size_m[k] / 2.0;
                    if ld[k] == 0.0 {
                        if lo[k].abs() > half {
                            return None;
                        }
                        continue;
                    }
                    let mut t1 = (-half - lo[k]) / ld[k];
                    let mut t2 = (half - lo[k]) / ld[k];
                    let mut s1 = -1.0;
                    let mut s2 = 1.0;
                    if t1 > t2 {
                        std::mem::swap(&mut t1, &mut t2);
                        std::mem::swap(&mut s1, &mut s2);
                    }
                    if t1 > t_near {
                        t_near = t1;
                        axis_near = k;
                        sign_near = s1;
                    }
                    if t2 < t_far {
                        t_far = t2;
                        axis_far = k;
                        sign_far = s2;
                    }
                }
                if t_near > t_far {
                    return None;
                }
                let (t, axis, sign) = if t_near > T_MIN {
                    (t_near, axis_near, sign_near)
                } else {
                    (t_far, axis_far, sign_far)
                };
                let mut n = [0.0; 3];
                n[axis] = sign;
                let (nx, ny) = yaw(n[0], n[1], yaw_rad);
                nearer(&mut best, t, [nx, ny, n[2]]);
            }
            Shape::Cylinder {
                base_m,
                radius_m,
                height_m,
            } => {
                let c = (base_m[0], base_m[1]);
                let z0 = base_m[2];
                let z1 = z0 + height_m;
                vertical_tube(o, d, c, radius_m, (z0, z1), &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z1, &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z0, &mut best);
            }
            Shape::LyingCylinder {
                centre_m,
                radius_m,
                length_m,
                yaw_rad,
            } => {
                // own frame: u along the axis, v across, w up
                let (lu, lv) = unyaw(o[0] - centre_m[0], o[1] - centre_m[1], yaw_rad);
                let lw = o[2] - centre_m[2];
                let (du, dv) = unyaw(d[0], d[1], yaw_rad);
                let dw = d[2];
                let half = length_m / 2.0;
                let a = dv * dv + dw * dw;
                let b = lv * dv + lw * dw;
                let c = lv * lv + lw * lw - radius_m * radius_m;
                if let Some((t1, t2)) = quadratic(a, b, c) {
                    for t in [t1, t2] {
                        let u = lu + t * du;
                        if u.abs() <= half {
                            let nv = (lv + t * dv) / radius_m;
                            let nw = (lw + t * dw) / radius_m;
                            let (nx, ny) = yaw(0.0, nv, yaw_rad);
                            nearer(&mut best, t, [nx, ny, nw]);
                        }
                    }
                }
                if du != 0.0 {
                    for end in [-half, half] {
                        let t = (end - lu) / du;
                        let v = lv + t * dv;
                        let w = lw + t * dw;
                        if v * v + w * w <= radius_m * radius_m {
                            let (nx, ny) = yaw(end.signum(), 0.0, yaw_rad);
                            nearer(&mut best, t, [nx, ny, 0.0]);
                        }
                    }
                }
            }
            Shape::Sphere { centre_m, radius_m } => {
                let oc = [o[0] - centre_m[0], o[1] - centre_m[1], o[2] - centre_m[2]];
                let a = dot(d, d);
                let b = dot(oc, d);
                let c = dot(oc, oc) - radius_m * radius_m;
                if let Some((t1, t2)) = quadratic(a, b, c) {
                    for t in [t1, t2] {
                        let n = [
                            (oc[0] + t * d[0]) / radius_m,
                            (oc[1] + t * d[1]) / radius_m,
                            (oc[2] + t * d[2]) / radius_m,
                        ];
                        nearer(&mut best, t, n);
                    }
                }
            }
            Shape::Cup {
                base_m,
                radius_m,
                height_m,
                wall_m,
                bottom_m,
            } => {
                let c = (base_m[0], base_m[1]);
                let z0 = base_m[2];
                let z1 = z0 + height_m;
                let r_in = (radius_m - wall_m).max(0.0);
                let floor = z0 + bottom_m.min(height_m);
                vertical_tube(o, d, c, radius_m, (z0, z1), &mut best);
                vertical_tube(o, d, c, r_in, (floor, z1), &mut best);
                horizontal_ring(o, d, c, (r_in, radius_m), z1, &mut best);
                horizontal_ring(o, d, c, (0.0, r_in), floor, &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z0, &mut best);
            }
        }
        best
    }

    /// The highest point of the surface above table position (x, y), i.e. what a vertical ray
    /// from above would hit first, or `None` when the primitive does not cover (x, y).
    pub fn top_at(&self, x: f64, y: f64) -> Option<f64> {
        match *self {
            Shape::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                let (u, v) = unyaw(x - centre_m[0], y - centre_m[1], yaw_rad);
                (u.abs() <= size_m[0] / 2.0 && v.abs() <= size_m[1] / 2.0)
                    .then_some(centre_m[2] + size_m[2] / 2.0)
            }
            Shape::Cylinder {
                base_m,
                radius_m,
                height_m,
            } => {
                let (dx, dy) = (x - base_m[0], y - base_m[1]);
                (dx * dx + dy * dy <= radius_m * radius_m).then_some(base_m[2] + height_m)
            }
            Shape::LyingCylinder {
                centre_m,
                radius_m,
                length_m,
                yaw_rad,
            } => {
                let (u, v) = unyaw(x - centre_m[0], y - centre_m[1], yaw_rad);
                (u.abs() <= length_m / 2.0 && v.abs() <= radius_m)
                    .then(|| centre_m[2] + (radius_m * radius_m - v * v).sqrt())
            }
            Shape::Sphere { centre_m, radius_m } => {
                let (dx, dy) = (x - centre_m[0], y - centre_m[1]);
                let rho2 = dx * dx + dy * dy;
                (rho2 <= radius_m * radius_m)
                    .then(|| centre_m[2] + (radius_m * radius_m - rho2).sqrt())
            }
            Shape::Cup {
                base_m,
                radius_m,
                height_m,
                wall_m,
                bottom_m,
            } => {
                let (dx, dy) = (x - base_m[0], y - base_m[1]);
                let rho2 = dx * dx + dy * dy;
                let r_in = (radius_m - wall_m).max(0.0);
                if rho2 > radius_m * radius_m {
                    None
                } else if rho2 < r_in * r_in {
                    Some(base_m[2] + bottom_m.min(height_m))
                } else {
                    Some(base_m[2] + height_m)
                }
            }
        }
    }

    /// The highest point of the primitive, metres above the table.
    pub fn top_m(&self) -> f64 {
        match *self {
            Shape::Box {
                centre_m, size_m, ..
            } => centre_m[2] + size_m[2] / 2.0,
            Shape::Cylinder {
                base_m, height_m, ..
            }
            | Shape::Cup {
                base_m, height_m, ..
            } => base_m[2] + height_m,
            Shape::LyingCylinder {
                centre_m, radius_m, ..
            }
            | Shape::Sphere { centre_m, radius_m } => centre_m[2] + radius_m,
        }
    }

    /// The lowest point of the primitive, metres above the table.
    pub fn bottom_m(&self) -> f64 {
        match *self {
            Shape::Box {
                centre_m, size_m, ..
            } => centre_m[2] - size_m[2] / 2.0,
            Shape::Cylinder { base_m, .. } | Shape::Cup { base_m, .. } => base_m[2],
            Shape::LyingCylinder {
                centre_m, radius_m, ..
            }
            | Shape::Sphere { centre_m, radius_m } => centre_m[2] - radius_m,
        }
    }

    /// Centre of the footprint (the primitive's vertical projection) on the table.
    pub fn footprint_centre(&self) -> (f64, f64) {
        match *self {
            Shape::Box { centre_m, .. }
            | Shape::LyingCylinder { centre_m, .. }
            | Shape::Sphere { centre_m, .. } => (centre_m[0], centre_m[1]),
            Shape::Cylinder { base_m, .. } | Shape::Cup { base_m, .. } => (base_m[0], base_m[1]),
        }
    }

    /// Radius of a circle around [`Shape::footprint_centre`] that holds the footprint.
    pub fn footprint_radius(&self) -> f64 {
        match *self {
            Shape::Box { size_m, .. } => 0.5 * crate::math::hypot(size_m[0], size_m[1]),
            Shape::Cylinder { radius_m, .. }
            | Shape::Cup { radius_m, .. }
            | Shape::Sphere { radius_m, .. } => radius_m,
            Shape::LyingCylinder {
                radius_m, length_m, ..
            } => 0.5 * crate::math::hypot(length_m, 2.0 * radius_m),
        }
    }

    /// The range of table x covered by the footprint within the band `|y| <= half_band_m`
    /// (where a gripper closing along x touches it), or `None` when the footprint misses the
    /// band.
    pub fn x_extent_in_band(&self, half_band_m: f64) -> Option<(f64, f64)> {
        let b = half_band_m;
        let disc = |cx: f64, cy: f64, r: f64| {
            let dy = (cy.abs() - b).max(0.0);
            (dy <= r).then(|| {
                let h = (r * r - dy * dy).sqrt();
                (cx - h, cx + h)
            })
        };
        match *self {
            Shape::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => rect_x_extent_in_band(
                (centre_m[0], centre_m[1]),
                (size_m[0] / 2.0, size_m[1] / 2.0),
                yaw_rad,
                b,
            ),
            Shape::LyingCylinder {
                centre_m,
                radius_m,
                length_m,
                yaw_rad,
            } => rect_x_extent_in_band(
                (centre_m[0], centre_m[1]),
                (length_m / 2.0, radius_m),
                yaw_rad,
                b,
            ),
            Shape::Cylinder {
                base_m, radius_m, ..
            }
            | Shape::Cup {
                base_m, radius_m, ..
            } => disc(base_m[0], base_m[1], radius_m),
            Shape::Sphere { centre_m, radius_m } => disc(centre_m[0], centre_m[1], radius_m),
        }
    }
}

impl Shape {
    /// The shape moved by `d_m` (table frame, metres).
    pub fn moved(&self, d_m: [f64; 3]) -> Shape {
        let add = |p: [f64; 3]| [p[0] + d_m[0], p[1] + d_m[1], p[2] + d_m[2]];
        let mut out = *self;
        match &mut out {
            Shape::Box { centre_m, .. }
            | Shape::LyingCylinder { centre_m, .. }
            | Shape::Sphere { centre_m, .. } => *centre_m = add(*centre_m),
            Shape::Cylinder { base_m, .. } | Shape::Cup { base_m, .. } => *base_m = add(*base_m),
        }
        out
    }

    /// The shape turned by `angle_rad` about the vertical axis through the table origin
    /// (counter-clockwise seen from above): its reference point turns, its yaw grows.
    pub fn turned(&self, angle_rad: f64) -> Shape {
        let turn = |p: [f64; 3]| {
            let (x, y) = yaw(p[0], p[1], angle_rad);
            [x, y, p[2]]
        };
        let mut out = *self;
        match &mut out {
            Shape::Box {
                centre_m, yaw_rad, ..
            }
            | Shape::LyingCylinder {
                centre_m, yaw_rad, ..
            } => {
                *centre_m = turn(*centre_m);
                *yaw_rad += angle_rad;
            }
            Shape::Sphere { centre_m, .. } => *centre_m = turn(*centre_m),
            Shape::Cylinder { base_m, .. } | Shape::Cup { base_m, .. } => *base_m = turn(*base_m),
        }
        out
    }

    /// The centre of mass of the solid of uniform density, table frame. Every primitive is
    /// symmetric about its footprint centre, so x and y are [`Shape::footprint_centre`]'s; a
    /// cup's height accounts for its open cavity.
    pub fn centre_of_mass(&self) -> [f64; 3] {
        let (x, y) = self.footprint_centre();
        let z = match *self {
            Shape::Box { centre_m, .. }
            | Shape::LyingCylinder { centre_m, .. }
            | Shape::Sphere { centre_m, .. } => centre_m[2],
            Shape::Cylinder {
                base_m, height_m, ..
            } => base_m[2] + height_m / 2.0,
            Shape::Cup {
                base_m,
                radius_m,
                height_m,
                wall_m,
                bottom_m,
            } => {
                let r_in = (radius_m - wall_m).max(0.0);
                let floor = bottom_m.min(height_m);
                // solid outer cylinder minus the cavity above the floor (areas over pi)
                let outer = radius_m * radius_m * height_m;
                let cavity = r_in * r_in * (height_m - floor);
                let moment = outer * height_m / 2.0 - cavity * (floor + height_m) / 2.0;
                base_m[2] + moment / (outer - cavity)
            }
        };
        [x, y, z]
    }

    /// Checks what a manifest could get wrong: finite numbers, positive sizes, a cup's wall
    /// thinner than its radius and its bottom lower than its height, nothing below the table.
    pub fn check(&self) -> std::result::Result<(), String> {
        let finite = |name: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(format!("{name} {v:?}: expected finite numbers"))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} {v}: expected a positive size in metres"))
            }
        };
        match *self {
            Shape::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                finite("centre_m", &centre_m)?;
                finite("yaw_rad", &[yaw_rad])?;
                for (k, v) in size_m.iter().enumerate() {
                    positive(&format!("size_m[{k}]"), *v)?;
                }
            }
            Shape::Cylinder {
                base_m,
                radius_m,
                height_m,
            } => {
                finite("base_m", &base_m)?;
                positive("radius_m", radius_m)?;
                positive("height_m", height_m)?;
            }
            Shape::LyingCylinder {
                centre_m,
                radius_m,
                length_m,
                yaw_rad,
            } => {
                finite("centre_m", &centre_m)?;
                finite("yaw_rad", &[yaw_rad])?;
                positive("radius_m", radius_m)?;
                positive("length_m", length_m)?;
            }
            Shape::Sphere { centre_m, radius_m } => {
                finite("centre_m", &centre_m)?;
                positive("radius_m", radius_m)?;
            }
            Shape::Cup {
                base_m,
                radius_m,
                height_m,
                wall_m,
                bottom_m,
            } => {
                finite("base_m", &base_m)?;
                positive("radius_m", radius_m)?;
                positive("height_m", height_m)?;
                positive("wall_m", wall_m)?;
                positive("bottom_m", bottom_m)?;
                if wall_m >= radius_m || bottom_m >= height_m {
                    return Err(format!(
                        "wall_m {wall_m} must be below radius_m {radius_m} and bottom_m \
                         {bottom_m} below height_m {height_m}"
                    ));
                }
            }
        }
        if self.bottom_m() < -1e-9 {
            return Err(format!(
                "its bottom is at z = {} m, below the table (z = 0)",
                self.bottom_m()
            ));
        }
        Ok(())
    }
}

/// The x range of a yawed rectangle clipped to the band `|y| <= b` (Sutherland-Hodgman
/// against the two lines `y = b` and `y = -b`).
fn rect_x_extent_in_band(
    (cx, cy): (f64, f64),
    (hu, hv): (f64, f64),
    yaw_rad: f64,
    b: f64,
) -> Option<(f64, f64)> {
    let mut poly: Vec<(f64, f64)> = [(-hu, -hv), (hu, -hv), (hu, hv), (-hu, hv)]
        .iter()
        .map(|&(u, v)| {
            let (x, y) = yaw(u, v, yaw_rad);
            (cx + x, cy + y)
        })
        .collect();
    for sign in [1.0, -1.0] {
        // keep sign * y <= b
        let inside = |p: (f64, f64)| sign * p.1 <= b;
        let mut out = Vec::with_capacity(poly.len() + 2);
        for k in 0..poly.len() {
            let p = poly[k];
            let q = poly[(k + 1) % poly.len()];
            let (pin, qin) = (inside(p), inside(q));
            if pin {
                out.push(p);
            }
            if pin != qin {
                let s = (sign * b - p.1) / (q.1 - p.1);
                out.push((p.0 + s * (q.0 - p.0), sign * b));
            }
        }
        poly = out;
        if poly.is_empty() {
            return None;
        }
    }
    let lo = poly.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = poly.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    Some((lo, hi))
}

impl Scene {
    /// The exact height of the surface (the table or the highest object) at table position
    /// (x, y), and the index of the object there (`None` for the table).
    pub fn height_at(&self, x: f64, y: f64) -> (f64, Option<usize>) {
        let mut best = (0.0, None);
        for (k, o) in self.objects.iter().enumerate() {
            if let Some(z) = o.shape.top_at(x, y) {
                if z > best.0 {
                    best = (z, Some(k));
                }
            }
        }
        best
    }

    /// The nearest hit of a ray with the table plane `z = 0` or an object, and the object's
    /// index (`None` for the table).
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<(Hit, Option<usize>)> {
        let mut best: Option<(Hit, Option<usize>)> = None;
        if d[2] < 0.0 && o[2] > 0.0 {
            best = Some((
                Hit {
                    t: -o[2] / d[2],
                    normal: [0.0, 0.0, 1.0],
                },
                None,
            ));
        }
        for (k, obj) in self.objects.iter().enumerate() {
            if let Some(h) = obj.shape.intersect(o, d) {
                if best.is_none_or(|b| h.t < b.0.t) {
                    best = Some((h, Some(k)));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn box_hit_from_above_and_from_the_side() {
        let b = Shape::Box {
            centre_m: [0.0, 0.0, 0.05],
            size_m: [0.06, 0.04, 0.1],
            yaw_rad: 0.0,
        };
        let h = b.intersect([0.01, 0.0, 1.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(close(h.t, 0.9));
        assert_eq!(h.normal, [0.0, 0.0, 1.0]);
        let h = b.intersect([1.0, 0.0, 0.05], [-2.0, 0.0, 0.0]).unwrap();
        assert!(close(h.t, (1.0 - 0.03) / 2.0));
        assert_eq!(h.normal, [1.0, 0.0, 0.0]);
        assert!(b.intersect([0.2, 0.0, 1.0], [0.0, 0.0, -1.0]).is_none());
        // turned by 90 degrees, its 6 cm side lies along y
        let t = Shape::Box {
            centre_m: [0.0, 0.0, 0.05],
            size_m: [0.06, 0.04, 0.1],
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        let h = t.intersect([0.0, 1.0, 0.05], [0.0, -1.0, 0.0]).unwrap();
        assert!(close(h.t, 0.97), "{}", h.t);
        assert!((h.normal[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cup_shows_rim_wall_and_floor() {
        let c = Shape::Cup {
            base_m: [0.0, 0.0, 0.0],
            radius_m: 0.04,
            height_m: 0.1,
            wall_m: 0.005,
            bottom_m: 0.01,
        };
        let down = [0.0, 0.0, -1.0];
        assert!(close(c.intersect([0.0, 0.0, 1.0], down).unwrap().t, 0.99));
        assert!(close(c.intersect([0.038, 0.0, 1.0], down).unwrap().t, 0.9));
        assert_eq!(c.top_at(0.0, 0.0), Some(0.01));
        assert_eq!(c.top_at(0.038, 0.0), Some(0.1));
        assert_eq!(c.top_at(0.041, 0.0), None);
        // a slanted ray into the opening hits the inner wall
        let h = c
            .intersect([0.0, 0.0, 0.1], [1.0, 0.0, -1.0])
            .expect("inner wall");
        assert!(close(h.t, 0.035), "{}", h.t);
    }

    #[test]
    fn lying_cylinder_and_sphere_tops() {
        let l = Shape::LyingCylinder {
            centre_m: [0.0, 0.0, 0.03],
            radius_m: 0.03,
            length_m: 0.2,
            yaw_rad: 0.0,
        };
        assert!(close(l.top_at(0.09, 0.0).unwrap(), 0.06));
        assert!(close(l.top_at(0.0, 0.03).unwrap(), 0.03));
        assert!(l.top_at(0.11, 0.0).is_none());
        let h = l.intersect([0.05, 0.0, 1.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(close(h.t, 0.94));
        let h = l.intersect([1.0, 0.0, 0.03], [-1.0, 0.0, 0.0]).unwrap();
        assert!(close(h.t, 0.9));
        let s = Shape::Sphere {
            centre_m: [0.0, 0.0, 0.05],
            radius_m: 0.05,
        };
        assert!(close(s.top_at(0.03, 0.0).unwrap(), 0.09));
        let h = s.intersect([0.0, 0.0, 1.0], [0.0, 0.0, -0.5]).unwrap();
        assert!(close(h.t, 1.8));
    }

    #[test]
    fn moved_and_turned_shapes_keep_their_geometry() {
        let b = Shape::Box {
            centre_m: [0.1, 0.0, 0.05],
            size_m: [0.06, 0.04, 0.1],
            yaw_rad: 0.0,
        };
        let t = b
            .turned(std::f64::consts::FRAC_PI_2)
            .moved([0.0, 0.0, 0.01]);
        match t {
            Shape::Box {
                centre_m, yaw_rad, ..
            } => {
                assert!(close(centre_m[0], 0.0) && close(centre_m[1], 0.1));
                assert!(close(centre_m[2], 0.06));
                assert!(close(yaw_rad, std::f64::consts::FRAC_PI_2));
            }
            other => panic!("{other:?}"),
        }
        // a point of the box's top turns with it
        assert!(close(t.top_at(0.0 + 0.019, 0.1 + 0.029).unwrap(), 0.11));
        assert!(t.top_at(0.029, 0.1).is_none());
        assert_eq!(b.check(), Ok(()));
    }

    #[test]
    fn centre_of_mass_of_a_cup_is_below_half_its_height() {
        // outer r 4 cm, h 10 cm, wall 1 cm, bottom 1 cm: outer volume 16 * 10 = 160 (x pi
        // cm^3) at 5 cm, cavity 9 * 9 = 81 at 5.5 cm: (800 - 445.5) / 79 cm
        let c = Shape::Cup {
            base_m: [0.01, 0.02, 0.0],
            radius_m: 0.04,
            height_m: 0.1,
            wall_m: 0.01,
            bottom_m: 0.01,
        };
        let com = c.centre_of_mass();
        assert!(close(com[0], 0.01) && close(com[1], 0.02));
        assert!(
            (com[2] - (800.0 - 445.5) / 79.0 / 100.0).abs() < 1e-12,
            "{com:?}"
        );
        let s = Shape::Sphere {
            centre_m: [0.0, 0.0, 0.03],
            radius_m: 0.03,
        };
        assert_eq!(s.centre_of_mass(), [0.0, 0.0, 0.03]);
    }

    #[test]
    fn check_names_the_bad_value() {
        let bad = Shape::Sphere {
            centre_m: [0.0, f64::NAN, 0.03],
            radius_m: 0.03,
        };
        assert!(bad
            .check()
            .unwrap_err()
            .starts_with("centre_m [0.0, NaN, 0.03]"));
        let bad = Shape::Cylinder {
            base_m: [0.0; 3],
            radius_m: -0.01,
            height_m: 0.1,
        };
        assert_eq!(
            bad.check().unwrap_err(),
            "radius_m -0.01: expected a positive size in metres"
        );
        let cup = Shape::Cup {
            base_m: [0.0; 3],
            radius_m: 0.03,
            height_m: 0.1,
            wall_m: 0.03,
            bottom_m: 0.01,
        };
        assert!(cup
            .check()
            .unwrap_err()
            .contains("wall_m 0.03 must be below radius_m"));
        let sunk = Shape::Sphere {
            centre_m: [0.0, 0.0, 0.01],
            radius_m: 0.03,
        };
        assert!(sunk.check().unwrap_err().contains("below the table"));
    }

    #[test]
    fn band_extent_of_rotated_box_and_disc() {
        let b = Shape::Box {
            centre_m: [0.0, 0.0, 0.05],
            size_m: [0.08, 0.02, 0.1],
            yaw_rad: std::f64::consts::FRAC_PI_4,
        };
        // the diagonal strip crosses |y| <= 0.01: x from -(0.01 + 0.01*sqrt2)... by symmetry
        let (lo, hi) = b.x_extent_in_band(0.01).unwrap();
        assert!(close(lo, -hi));
        // the long edge v = -0.01 reaches y = 0.01 at x = 0.01 + 0.01 * sqrt(2)
        assert!(close(hi, 0.01 + 0.01 * 2f64.sqrt()), "{hi}");
        let c = Shape::Cylinder {
            base_m: [0.01, 0.05, 0.0],
            radius_m: 0.05,
            height_m: 0.1,
        };
        let (lo, hi) = c.x_extent_in_band(0.01).unwrap();
        assert!(close(hi - 0.01, (0.05f64.powi(2) - 0.04f64.powi(2)).sqrt()));
        assert!(close(lo - 0.01, -(hi - 0.01)));
        assert!(c.x_extent_in_band(0.0).is_some());
        let far = Shape::Sphere {
            centre_m: [0.0, 0.2, 0.05],
            radius_m: 0.05,
        };
        assert!(far.x_extent_in_band(0.01).is_none());
    }
}
