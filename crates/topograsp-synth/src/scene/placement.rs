//! Placing a primitive: moving and turning it (scenes are built around the origin, then put
//! where they go), and checking what a manifest could get wrong about it.

use super::{yaw, Shape};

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

#[cfg(test)]
mod tests {
    use super::super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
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
}
