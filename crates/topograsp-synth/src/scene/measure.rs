//! What the labelling rule and the judge measure on the exact geometry: the top surface above
//! a table position, heights, footprints, the extent across a closing band, centres of mass.

use super::{unyaw, yaw, Scene, Shape};

impl Shape {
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
}

#[cfg(test)]
mod tests {
    use super::super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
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
