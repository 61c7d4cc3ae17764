//! Rigid transforms between the frames topograsp works in.
//!
//! * camera frame: what a depth camera writes;
//! * table frame: z up, the table at z = 0, the scene centre at the origin (thesis eq. 4.1);
//! * grasp frame: haf_grasping's frame for one gripper roll (see [`GraspFrame`]), and the same
//!   frame in haf_grasping's own `f32` arithmetic ([`HafGraspTransform`], for
//!   `--haf-grasping-compat`).
//!
//! Angles are radians and lengths metres; degrees exist only at the command line.

use serde::{Deserialize, Serialize};

/// A rigid transform `p' = R p + t` (rotation then translation), kept in `f64`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigidTransform {
    /// Row-major 3 x 3 rotation matrix.
    pub rotation: [[f64; 3]; 3],
    /// Translation added after the rotation, metres.
    pub translation: [f64; 3],
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::identity()
    }
}

impl RigidTransform {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.0; 3],
        }
    }

    /// A pure translation.
    pub fn translation(t: [f64; 3]) -> Self {
        Self {
            translation: t,
            ..Self::identity()
        }
    }

    /// A pure rotation.
    pub fn rotation(r: [[f64; 3]; 3]) -> Self {
        Self {
            rotation: r,
            translation: [0.0; 3],
        }
    }

    /// Rotation about the x axis by `angle_rad`: (y, z) -> (y cos - z sin, y sin + z cos).
    pub fn rot_x(angle_rad: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        Self::rotation([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    }

    /// Rotation about the y axis by `angle_rad`: (z, x) -> (z cos - x sin, z sin + x cos).
    pub fn rot_y(angle_rad: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        Self::rotation([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    }

    /// Rotation about the z axis by `angle_rad`: (x, y) -> (x cos - y sin, x sin + y cos).
    pub fn rot_z(angle_rad: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        Self::rotation([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    }

    /// `self` after `first`: the transform that applies `first`, then `self`.
    pub fn after(&self, first: &RigidTransform) -> RigidTransform {
        let a = &self.rotation;
        let b = &first.rotation;
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        let t = self.apply(first.translation);
        RigidTransform {
            rotation: r,
            translation: t,
        }
    }

    /// The inverse transform (`R^T (p - t)`).
    pub fn inverse(&self) -> RigidTransform {
        let r = &self.rotation;
        let rt = [
            [r[0][0], r[1][0], r[2][0]],
            [r[0][1], r[1][1], r[2][1]],
            [r[0][2], r[1][2], r[2][2]],
        ];
        let t = self.translation;
        let mut nt = [0.0; 3];
        for i in 0..3 {
            nt[i] = -(rt[i][0] * t[0] + rt[i][1] * t[1] + rt[i][2] * t[2]);
        }
        RigidTransform {
            rotation: rt,
            translation: nt,
        }
    }

    /// Applies the rotation only (for direction vectors).
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    /// Applies the transform to a point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let q = self.rotate(p);
        [
            q[0] + self.translation[0],
            q[1] + self.translation[1],
            q[2] + self.translation[2],
        ]
    }

    /// Applies the transform to an `f32` point, computing in `f64`.
    pub fn apply_f32(&self, p: [f32; 3]) -> [f32; 3] {
        let q = self.apply([p[0] as f64, p[1] as f64, p[2] as f64]);
        [q[0] as f32, q[1] as f32, q[2] as f32]
    }
}

/// A camera pose as the thesis gives it (eq. 4.1): the camera's position `d` in the table
/// frame and its roll, pitch and yaw; `p_table = R (p_camera - d)` with
/// `R = Rz(yaw) Ry(pitch) Rx(roll)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CameraPose {
    /// Translation `d` (dx, dy, dz), metres.
    pub translation_m: [f64; 3],
    /// Roll (about x), radians.
    pub roll_rad: f64,
    /// Pitch (about y), radians.
    pub pitch_rad: f64,
    /// Yaw (about z), radians.
    pub yaw_rad: f64,
}

impl CameraPose {
    /// The transform from camera to table coordinates, `p' = R (p - d)`.
    pub fn table_from_camera(&self) -> RigidTransform {
        table_from_camera(
            self.translation_m,
            self.roll_rad,
            self.pitch_rad,
            self.yaw_rad,
        )
    }
}

/// `p_table = R (p_camera - d)` with `R = Rz(yaw) Ry(pitch) Rx(roll)` (thesis eq. 4.1).
pub fn table_from_camera(
    d_m: [f64; 3],
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
) -> RigidTransform {
    let r = RigidTransform::rot_z(yaw_rad)
        .after(&RigidTransform::rot_y(pitch_rad))
        .after(&RigidTransform::rot_x(roll_rad));
    r.after(&RigidTransform::translation([-d_m[0], -d_m[1], -d_m[2]]))
}

/// haf_grasping's grasp frame for one roll angle, applied to each point in this order:
/// 1. `p - centre`;
/// 2. rotate about z by `b`, then about x by `a`, where for the approach vector (ax, ay, az):
///    if ax = ay = 0 then b = 0 and a = 0 (az >= 0) or pi (az < 0); otherwise
///    b = pi/2 - atan2(ay, ax) and a = pi/2 - atan2(az, sqrt(ax^2 + ay^2));
/// 3. z += `z_offset_m` (0.15 m in production);
/// 4. rotate about z by the roll angle.
///
/// (haf_grasping's step 5, scaling x by a gripper-opening factor, is 1 by default and not a rigid
/// transform; it is left to callers.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspFrame {
    /// The grasp-search centre in the input frame, metres.
    pub centre_m: [f64; 3],
    /// The approach vector in the input frame (need not be unit length). Straight down in
    /// haf_grasping's convention is `[0, 0, 1]`: the gripper approaches along -z of the
    /// grasp frame, which is the input frame unchanged.
    pub approach: [f64; 3],
    /// Lift added to z after the approach rotation, metres.
    pub z_offset_m: f64,
    /// Gripper roll about the grasp frame's z axis, radians.
    pub roll_rad: f64,
}

impl Default for GraspFrame {
    fn default() -> Self {
        Self {
            centre_m: [0.0; 3],
            approach: [0.0, 0.0, 1.0],
            z_offset_m: 0.0,
            roll_rad: 0.0,
        }
    }
}

impl GraspFrame {
    /// The angles (a about x, b about z) of step 2, radians.
    pub fn approach_angles_rad(&self) -> (f64, f64) {
        let [ax, ay, az] = self.approach;
        if ax == 0.0 && ay == 0.0 {
            let a = if az >= 0.0 { 0.0 } else { std::f64::consts::PI };
            (a, 0.0)
        } else {
            let b = std::f64::consts::FRAC_PI_2 - ay.atan2(ax);
            let a = std::f64::consts::FRAC_PI_2 - az.atan2((ax * ax + ay * ay).sqrt());
            (a, b)
        }
    }

    /// The transform from the input frame to this grasp frame.
    pub fn grasp_from_input(&self) -> RigidTransform {
        let (a, b) = self.approach_angles_rad();
        let c = self.centre_m;
        RigidTransform::rot_z(self.roll_rad)
            .after(&RigidTransform::translation([0.0, 0.0, self.z_offset_m]))
            .after(&RigidTransform::rot_x(a))
            .after(&RigidTransform::rot_z(b))
            .after(&RigidTransform::translation([-c[0], -c[1], -c[2]]))
    }

    /// The transform from this grasp frame back to the input frame.
    pub fn input_from_grasp(&self) -> RigidTransform {
        self.grasp_from_input().inverse()
    }
}

/// haf_grasping's value of pi (`#define PI 3.141592653` in its action server), 5.9e-10 below
/// pi: its roll angles are computed with it.
#[allow(clippy::approx_constant)]
pub const HAF_PI: f64 = 3.141592653;

/// haf_grasping's grasp transform for one roll, computed in `f32` exactly as its action server
/// does (`generate_grid`), for `--haf-grasping-compat`: the same frame as [`GraspFrame`], but
/// with its arithmetic, so that a point on a cell border lands in the cell haf_grasping puts
/// it in.
///
/// * The approach vector is normalised as its goal callback does (length in `f64`, rounded to
///   `f32`; components divided in `f64`, then rounded to `f32`); the angles are
///   `b = 90 PI/180 - atan2f(ay, ax)` and `a = 90 PI/180 - atan2f(az, sqrtf(ay^2 + ax^2))`
///   (0 and 0, or 0 and `PI`, for a vertical approach), rounded to `f32`, with
///   `PI` = [`HAF_PI`].
/// * The five `Eigen::Matrix4f`s (gripper-opening scale (1), roll, lift, rotation about x,
///   rotation about z, shift by minus the centre) hold `cosf`/`sinf` of those `f32` angles and
///   are multiplied left to right, `S * R_roll * T_lift * R_x * R_z * T_-centre`, each
///   coefficient summed `((a0 b0 + a1 b1) + a2 b2) + a3 b3` in `f32` (Eigen's packet product
///   on SSE, no fused multiply-add).
/// * A point is transformed as PCL's SSE `transformPointCloud` does:
///   `x' = m00 x + (m01 y + (m02 z + m03))` (likewise y', z'), in `f32`.
///
/// At roll 90 degrees, for example, the angle is `(6 * 15 * PI / 180) as f32` = 1.5707964 and
/// its `cosf` is -4.371139e-8, not 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HafGraspTransform {
    /// The row-major 4 x 4 matrix (`m[i][j]` = Eigen's `(i, j)`).
    pub matrix: [[f32; 4]; 4],
}

impl HafGraspTransform {
    /// The roll angle of roll number `roll_index` for a step of `roll_step_deg` whole degrees,
    /// as haf_grasping computes it: `float angle = roll * ROLL_STEPS_DEGREE * PI / 180` (an
    /// integer product, then `f64`, rounded to `f32`).
    pub fn roll_angle_rad(roll_index: usize, roll_step_deg: u32) -> f32 {
        let deg = roll_index as i64 * roll_step_deg as i64;
        (deg as f64 * HAF_PI / 180.0) as f32
    }

    /// The transform of the grasp frame for search centre `centre_m` (input frame, metres),
    /// approach vector `approach` (any non-zero length), lift `z_offset_m` (haf_grasping:
    /// 0.15) and roll `roll_rad` (from [`HafGraspTransform::roll_angle_rad`]).
    pub fn new(centre_m: [f64; 3], approach: [f64; 3], z_offset_m: f32, roll_rad: f32) -> Self {
        // The angles are run-time values in haf_grasping: `black_box` keeps the compiler from
        // folding cosf/sinf/atan2f at compile time, so they come from the C library as there.
        let (approach, roll_rad) = std::hint::black_box((approach, roll_rad));
        let [ax, ay, az] = approach;
        // The goal callback: `float vector_length = sqrt(x*x + y*y + z*z)` on the message's
        // doubles, then `x / vector_length` in double; generate_grid copies them into a float
        // point.
        let len = (ax * ax + ay * ay + az * az).sqrt() as f32;
        let av = approach.map(|v| (v / len as f64) as f32);
        let quarter = 90.0 * HAF_PI / 180.0;
        let (rot_z, rot_x): (f32, f32) = if av[1] == 0.0 && av[0] == 0.0 {
            (0.0, if av[2] >= 0.0 { 0.0 } else { HAF_PI as f32 })
        } else {
            let b = quarter - av[1].atan2(av[0]) as f64;
            let h = (av[1] * av[1] + av[0] * av[0]).sqrt();
            let a = quarter - av[2].atan2(h) as f64;
            (b as f32, a as f32)
        };
        let id = || {
            let mut m = [[0f32; 4]; 4];
            for (k, row) in m.iter_mut().enumerate() {
                row[k] = 1.0;
            }
            m
        };
        let (rs, rc) = (roll_rad.sin(), roll_rad.cos());
        let (zs, zc) = (rot_z.sin(), rot_z.cos());
        let (xs, xc) = (rot_x.sin(), rot_x.cos());
        let scale = id(); // gripper_opening_width = 1
        let mut roll = id();
        roll[0][0] = rc;
        roll[0][1] = -rs;
        roll[1][0] = rs;
        roll[1][1] = rc;
        let mut lift = id();
        lift[2][3] = 0.0 + z_offset_m;
        let mut about_x = id();
        about_x[1][1] = xc;
        about_x[1][2] = -xs;
        about_x[2][1] = xs;
        about_x[2][2] = xc;
        let mut about_z = id();
        about_z[0][0] = zc;
        about_z[0][1] = -zs;
        about_z[1][0] = zs;
        about_z[1][1] = zc;
        let mut shift = id();
        for k in 0..3 {
            shift[k][3] = (-centre_m[k]) as f32;
        }
        let m = [roll, lift, about_x, about_z, shift]
            .iter()
            .fold(scale, |acc, next| mul4_f32(&acc, next));
        HafGraspTransform { matrix: m }
    }

    /// A point in the grasp frame: PCL's SSE order, `x' = m00 x + (m01 y + (m02 z + m03))`.
    #[inline]
    pub fn apply(&self, p: [f32; 3]) -> [f32; 3] {
        let m = &self.matrix;
        let row = |i: usize| m[i][0] * p[0] + (m[i][1] * p[1] + (m[i][2] * p[2] + m[i][3]));
        [row(0), row(1), row(2)]
    }

    /// A grasp-frame point back in the input frame, rounded to `f32` as haf_grasping's
    /// `Eigen::Vector4f` result is. haf_grasping multiplies by Eigen's `f32` inverse of the
    /// matrix; here the inverse of the same `f32` matrix is taken in `f64`, so the result
    /// agrees to the `f32` rounding of the coordinates (well below a micrometre), not bit for
    /// bit.
    pub fn input_from_grasp(&self, p: [f32; 3]) -> [f32; 3] {
        let m = self.matrix.map(|r| r.map(|v| v as f64));
        // The matrix is affine: [A t; 0 1]; its inverse is [A^-1, -A^-1 t].
        let a = [
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ];
        let cof = |i: usize, j: usize| {
            let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
            let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
            a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]
        };
        let det = a[0][0] * cof(0, 0) + a[0][1] * cof(0, 1) + a[0][2] * cof(0, 2);
        let q = [
            p[0] as f64 - m[0][3],
            p[1] as f64 - m[1][3],
            p[2] as f64 - m[2][3],
        ];
        // (A^-1)[i][j] = cof(j, i) / det.
        let out = |i: usize| (cof(0, i) * q[0] + cof(1, i) * q[1] + cof(2, i) * q[2]) / det;
        [out(0) as f32, out(1) as f32, out(2) as f32]
    }
}

/// `a * b` for row-major 4 x 4 `f32` matrices, each coefficient summed over k = 0..3 in order,
/// a product and a sum per step (Eigen's packet product without fused multiply-add).
fn mul4_f32(a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    let mut out = [[0f32; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let mut s = a[i][0] * b[0][j];
            for k in 1..4 {
                s += a[i][k] * b[k][j];
            }
            out[i][j] = s;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
    }

    #[test]
    fn rotations_follow_the_documented_sign_convention() {
        assert!(close(
            RigidTransform::rot_z(FRAC_PI_2).apply([1.0, 0.0, 0.0]),
            [0.0, 1.0, 0.0]
        ));
        assert!(close(
            RigidTransform::rot_x(FRAC_PI_2).apply([0.0, 1.0, 0.0]),
            [0.0, 0.0, 1.0]
        ));
        assert!(close(
            RigidTransform::rot_y(FRAC_PI_2).apply([0.0, 0.0, 1.0]),
            [1.0, 0.0, 0.0]
        ));
    }

    #[test]
    fn table_from_camera_subtracts_then_rotates() {
        // yaw 90 degrees: p' = Rz(90) (p - d)
        let t = table_from_camera([1.0, 2.0, 3.0], 0.0, 0.0, FRAC_PI_2);
        assert!(close(t.apply([2.0, 2.0, 3.0]), [0.0, 1.0, 0.0]));
        // roll is applied first, yaw last: R = Rz Ry Rx
        let t = table_from_camera([0.0; 3], FRAC_PI_2, 0.0, FRAC_PI_2);
        // Rx(90) maps y to z; Rz(90) leaves z alone.
        assert!(close(t.apply([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
        let back = t.inverse();
        assert!(close(
            back.apply(t.apply([0.3, -0.2, 0.7])),
            [0.3, -0.2, 0.7]
        ));
    }

    #[test]
    fn grasp_frame_straight_down_is_shift_lift_roll() {
        let f = GraspFrame {
            centre_m: [0.5, 0.1, 0.0],
            approach: [0.0, 0.0, 1.0],
            z_offset_m: 0.15,
            roll_rad: FRAC_PI_2,
        };
        // p - c = (0.1, 0, 0.02); lift: z = 0.17; roll 90: (0, 0.1, 0.17)
        assert!(close(
            f.grasp_from_input().apply([0.6, 0.1, 0.02]),
            [0.0, 0.1, 0.17]
        ));
        assert!(close(
            f.input_from_grasp().apply([0.0, 0.1, 0.17]),
            [0.6, 0.1, 0.02]
        ));
        let down = GraspFrame {
            approach: [0.0, 0.0, -1.0],
            ..f
        };
        assert_eq!(down.approach_angles_rad(), (std::f64::consts::PI, 0.0));
    }

    #[test]
    fn grasp_frame_side_approach_angles() {
        // approach along +x: b = pi/2 - 0, a = pi/2 - atan2(0, 1) = pi/2
        let f = GraspFrame {
            approach: [1.0, 0.0, 0.0],
            ..GraspFrame::default()
        };
        let (a, b) = f.approach_angles_rad();
        assert!((a - FRAC_PI_2).abs() < 1e-12 && (b - FRAC_PI_2).abs() < 1e-12);
        // x is rotated about z by 90 (to y), then about x by 90 (to z).
        assert!(close(
            f.grasp_from_input().apply([1.0, 0.0, 0.0]),
            [0.0, 0.0, 1.0]
        ));
    }

    /// haf_grasping's steps written out with the README's formulas, independent of
    /// `RigidTransform`.
    fn haf_steps(p: [f64; 3], f: &GraspFrame) -> [f64; 3] {
        let [ax, ay, az] = f.approach;
        let (a, b) = if ax == 0.0 && ay == 0.0 {
            (if az >= 0.0 { 0.0 } else { std::f64::consts::PI }, 0.0)
        } else {
            (
                FRAC_PI_2 - az.atan2((ax * ax + ay * ay).sqrt()),
                FRAC_PI_2 - ay.atan2(ax),
            )
        };
        // 1. shift
        let (x, y, z) = (
            p[0] - f.centre_m[0],
            p[1] - f.centre_m[1],
            p[2] - f.centre_m[2],
        );
        // 2. about z by b, then about x by a
        let (x, y) = (x * b.cos() - y * b.sin(), x * b.sin() + y * b.cos());
        let (y, z) = (y * a.cos() - z * a.sin(), y * a.sin() + z * a.cos());
        // 3. lift
        let z = z + f.z_offset_m;
        // 4. roll about z
        let r = f.roll_rad;
        let (x, y) = (x * r.cos() - y * r.sin(), x * r.sin() + y * r.cos());
        [x, y, z]
    }

    #[test]
    fn grasp_frame_follows_haf_grasping_step_order() {
        let frames = [
            GraspFrame {
                centre_m: [0.4, -0.1, 0.05],
                approach: [0.3, -0.5, 0.8],
                z_offset_m: 0.15,
                roll_rad: 75f64.to_radians(),
            },
            GraspFrame {
                centre_m: [0.0, 0.2, 0.0],
                approach: [-1.0, 0.0, -0.2],
                z_offset_m: 0.15,
                roll_rad: 165f64.to_radians(),
            },
            GraspFrame {
                centre_m: [0.1, 0.1, 0.1],
                approach: [0.0, 0.0, -2.0],
                z_offset_m: -0.05,
                roll_rad: 15f64.to_radians(),
            },
        ];
        let points = [[0.0, 0.0, 0.0], [0.43, -0.12, 0.07], [-0.3, 0.9, 0.01]];
        for f in &frames {
            let t = f.grasp_from_input();
            let back = f.input_from_grasp();
            for p in points {
                let q = t.apply(p);
                assert!(close(q, haf_steps(p, f)), "{f:?} {p:?}");
                assert!(close(back.apply(q), p));
            }
            // The approach direction becomes the grasp frame's +z (before the roll, which
            // keeps z): the gripper comes down along -z.
            let n = f.approach.iter().map(|v| v * v).sum::<f64>().sqrt();
            let dir = t.rotate(f.approach.map(|v| v / n));
            assert!(close(dir, [0.0, 0.0, 1.0]), "{f:?} {dir:?}");
        }
    }

    #[test]
    fn table_from_camera_is_eq_4_1_for_general_angles() {
        let (roll, pitch, yaw) = (0.3f64, -0.7f64, 2.1f64);
        let d = [0.2, -0.4, 1.1];
        let t = table_from_camera(d, roll, pitch, yaw);
        // R = Rz(yaw) Ry(pitch) Rx(roll), multiplied out by hand (ZYX Tait-Bryan angles).
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let r = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        for p in [[1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [-0.5, 0.25, 0.75]] {
            let v = [p[0] - d[0], p[1] - d[1], p[2] - d[2]];
            let expected = [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2]);
            assert!(close(t.apply(p), expected), "{p:?}");
        }
        // The camera's own position maps to the table origin.
        assert!(close(t.apply(d), [0.0; 3]));
        let pose = CameraPose {
            translation_m: d,
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
        };
        assert_eq!(pose.table_from_camera(), t);
    }

    #[test]
    fn order_matters_roll_first_yaw_last() {
        // Rz(90) Rx(90) maps x -> y; the other order Rx(90) Rz(90) maps x -> z.
        let t = table_from_camera([0.0; 3], FRAC_PI_2, 0.0, FRAC_PI_2);
        assert!(close(t.apply([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        let other = RigidTransform::rot_x(FRAC_PI_2).after(&RigidTransform::rot_z(FRAC_PI_2));
        assert!(close(other.apply([1.0, 0.0, 0.0]), [0.0, 0.0, 1.0]));
    }

    #[test]
    fn cropping_is_half_open_and_follows_a_transform() {
        let cloud = crate::Cloud::from_points(vec![
            [0.0, 0.0, 0.0],
            [0.1, 0.1, 0.1],
            [0.1, 0.0, 0.0],
            [-0.1, 0.05, 0.0],
            [0.05, 0.05, -0.25],
        ]);
        let kept = cloud.cropped([-0.1, 0.0, -0.05], [0.1, 0.1, 0.1]);
        // min bounds are inside, max bounds outside.
        assert_eq!(kept.points, vec![[0.0, 0.0, 0.0], [-0.1, 0.05, 0.0]]);
        let shifted = cloud
            .transformed(&RigidTransform::translation([0.0, 0.0, 0.25]))
            .cropped([-1.0, -1.0, 0.0], [1.0, 1.0, 0.3]);
        assert_eq!(shifted.len(), 4);
        assert!(crate::Cloud::default()
            .cropped([0.0; 3], [1.0; 3])
            .is_empty());
    }
    #[test]
    fn haf_roll_angles_and_their_float_cosines() {
        // `float angle = roll * 15 * PI / 180` with PI = 3.141592653: roll 6 is 1.5707964f
        // (0x3fc90fdb), whose cosf is -4.371139e-8 (cos(pi/2 + d) = -d, d = 4.3711390e-8).
        let a = HafGraspTransform::roll_angle_rad(6, 15);
        assert_eq!(a.to_bits(), 0x3fc9_0fdb);
        assert_eq!(HafGraspTransform::roll_angle_rad(0, 15), 0.0);
        // Roll 9 (135 degrees) as haf_grasping reported it for pcd3 (../shared/haf/compat).
        assert_eq!(
            HafGraspTransform::roll_angle_rad(9, 15) as f64,
            2.356194496154785
        );
        let t = HafGraspTransform::new([0.0; 3], [0.0, 0.0, 1.0], 0.15, a);
        let cos_ref = (a as f64).cos() as f32; // an independent value of cos(1.5707964f)
        assert_eq!(cos_ref, -4.371139e-8);
        assert_eq!(t.matrix[0][0], cos_ref);
        assert_eq!(t.matrix[1][1], cos_ref);
        assert_eq!(t.matrix[0][1], -1.0);
        assert_eq!(t.matrix[1][0], 1.0);
        assert_eq!(t.matrix[2][3], 0.15);
        // (0.1, 0, 0): x' = c * 0.1 + (-1 * 0 + (0 * 0 + 0)) = -4.371139e-9, not 0.
        let q = t.apply([0.1, 0.0, 0.0]);
        assert_eq!(q, [cos_ref * 0.1, 0.1, 0.15]);
        // topograsp's f64 frame gives 6e-18 there.
        let f = GraspFrame {
            z_offset_m: 0.15,
            roll_rad: std::f64::consts::FRAC_PI_2,
            ..GraspFrame::default()
        };
        assert!(f.grasp_from_input().apply([0.1, 0.0, 0.0])[0].abs() < 1e-16);
    }

    #[test]
    fn haf_transform_shifts_in_float_and_follows_pcl_s_operation_order() {
        // Roll 0, vertical approach: x' = 1 x + (-0 y + (0 z + (-cx)f)), so x' = x - cx in
        // f32; the centre is rounded to f32 first (as haf_grasping's Matrix4f holds it).
        let t = HafGraspTransform::new([0.134, 0.18, 0.0], [0.0, 0.0, 2.0], 0.15, 0.0);
        let p = [0.1f32, 0.2, 0.05];
        let q = t.apply(p);
        assert_eq!(q[0], 0.1f32 + (-0.134f64) as f32);
        assert_eq!(q[1], 0.2f32 + (-0.18f64) as f32);
        assert_eq!(q[2], 0.05f32 + 0.15f32);
        // The inverse takes it back to within the f32 rounding of the coordinates.
        let back = t.input_from_grasp(q);
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-7, "{back:?}");
        }
    }

    #[test]
    fn haf_transform_of_a_side_approach_by_hand() {
        // Approach (1, 0, 0): b = 90 PI/180 - atan2f(0, 1) and a = 90 PI/180 - atan2f(0, 1),
        // both 1.5707964f: cosf c = -4.371139e-8, sinf = 1. R_x * R_z, row by row:
        // row 0 = (c, -1, 0), row 1 = (c, c*c, -1), row 2 = (1, c, c).
        let t = HafGraspTransform::new([0.0; 3], [1.0, 0.0, 0.0], 0.0, 0.0);
        let c = -4.371139e-8f32;
        let m = t.matrix;
        assert_eq!([m[0][0], m[0][1], m[0][2]], [c, -1.0, 0.0]);
        assert_eq!([m[1][0], m[1][1], m[1][2]], [c, c * c, -1.0]);
        assert_eq!([m[2][0], m[2][1], m[2][2]], [1.0, c, c]);
        // The approach direction becomes +z, as with the f64 frame.
        let q = t.apply([1.0, 0.0, 0.0]);
        assert_eq!(q, [c, c, 1.0]);
        // It agrees with GraspFrame to f32 precision for a general approach and roll.
        let f = GraspFrame {
            centre_m: [0.4, -0.1, 0.05],
            approach: [0.3, -0.5, 0.8],
            z_offset_m: 0.15,
            roll_rad: HafGraspTransform::roll_angle_rad(5, 15) as f64,
        };
        let t = HafGraspTransform::new(f.centre_m, f.approach, 0.15, f.roll_rad as f32);
        for p in [[0.43f32, -0.12, 0.07], [0.0, 0.0, 0.0], [-0.3, 0.9, 0.01]] {
            let a = t.apply(p);
            let b = f.grasp_from_input().apply_f32(p);
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-6, "{a:?} {b:?}");
            }
        }
    }
}
