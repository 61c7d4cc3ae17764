//! The depth camera: a pinhole (640 x 480, fx = fy = 525 px by default) ray-cast against the
//! exact primitives, with a Kinect-like error model.
//!
//! Camera frame: x right, y down, z along the optical axis (the usual optical frame). The
//! depth of a pixel is the camera-frame z of the surface it sees. Errors, in the order applied:
//! * **projector shadows**: a structured-light camera sees depth only where its projector
//!   (`PROJECTOR_BASELINE_M` to the side along camera x) lights the surface too;
//! * **grazing-angle dropouts**: the probability of losing a point rises linearly from 0 at
//!   `grazing_start_rad` to 1 at `grazing_full_rad` (angle between the ray and the normal);
//! * **random missing pixels** (`missing_rate`);
//! * **axial noise** `sigma(z) = noise_scale * (0.0012 + 0.0019 (z - 0.4)^2)` m (Nguyen et al.
//!   2012), Gaussian along the pixel's ray;
//! * **depth quantisation**: depth is stored as an integer disparity `k = round(1 / (q z))`,
//!   `z = 1 / (q k)`, so the step is `q z^2` (`q = quantisation_at_1m_m`).

use rand::Rng;
use topograsp_cloud::frames::{CameraPose, RigidTransform};

use crate::config::SensorConfig;
use crate::math;
use crate::scene::Scene;

/// Distance between the camera and the pattern projector along camera x, metres (Kinect: 7.5 cm).
pub const PROJECTOR_BASELINE_M: f64 = 0.075;

/// `table_from_camera` for a camera at `position_m` (table frame) looking at `target_m`, turned
/// by `roll_rad` about its optical axis (0: the image's x axis is horizontal).
///
/// The camera must not look straight down or up (its optical axis must not be vertical).
pub fn look_at(position_m: [f64; 3], target_m: [f64; 3], roll_rad: f64) -> RigidTransform {
    let f = normalise([
        target_m[0] - position_m[0],
        target_m[1] - position_m[1],
        target_m[2] - position_m[2],
    ]);
    let right0 = normalise(cross(f, [0.0, 0.0, 1.0]));
    let down0 = cross(f, right0);
    let (s, c) = math::sin_cos(roll_rad);
    let right = [
        c * right0[0] + s * down0[0],
        c * right0[1] + s * down0[1],
        c * right0[2] + s * down0[2],
    ];
    let down = cross(f, right);
    // columns: the camera axes in table coordinates
    RigidTransform {
        rotation: [
            [right[0], down[0], f[0]],
            [right[1], down[1], f[1]],
            [right[2], down[2], f[2]],
        ],
        translation: position_m,
    }
}

/// The thesis's pose parameters (eq. 4.1: `p_table = R (p_camera - d)`,
/// `R = Rz(yaw) Ry(pitch) Rx(roll)`) of a rigid `table_from_camera` transform.
pub fn pose_of(table_from_camera: &RigidTransform) -> CameraPose {
    let r = &table_from_camera.rotation;
    let pitch = math::asin((-r[2][0]).clamp(-1.0, 1.0));
    let roll = math::atan2(r[2][1], r[2][2]);
    let yaw = math::atan2(r[1][0], r[0][0]);
    // t = -R d  =>  d = -R^T t
    let t = table_from_camera.translation;
    let d = [
        -(r[0][0] * t[0] + r[1][0] * t[1] + r[2][0] * t[2]),
        -(r[0][1] * t[0] + r[1][1] * t[1] + r[2][1] * t[2]),
        -(r[0][2] * t[0] + r[1][2] * t[1] + r[2][2] * t[2]),
    ];
    CameraPose {
        translation_m: d,
        roll_rad: roll,
        pitch_rad: pitch,
        yaw_rad: yaw,
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalise(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The axial noise's standard deviation at depth `z_m` (Nguyen et al. 2012), metres.
pub fn axial_sigma_m(z_m: f64) -> f64 {
    0.0012 + 0.0019 * (z_m - 0.4) * (z_m - 0.4)
}

/// Half-open pixel rectangle `[u0, u1) x [v0, v1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PixelBox {
    u0: u32,
    u1: u32,
    v0: u32,
    v1: u32,
}

impl PixelBox {
    fn contains(&self, u: u32, v: u32) -> bool {
        u >= self.u0 && u < self.u1 && v >= self.v0 && v < self.v1
    }
}

/// The pixels that can see a point of the axis-aligned box `lo..hi` (table frame).
fn pixel_box(
    camera_from_table: &RigidTransform,
    s: &SensorConfig,
    lo: [f64; 3],
    hi: [f64; 3],
) -> PixelBox {
    let full = PixelBox {
        u0: 0,
        u1: s.width_px,
        v0: 0,
        v1: s.height_px,
    };
    let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for k in 0..8 {
        let p = [
            if k & 1 == 0 { lo[0] } else { hi[0] },
            if k & 2 == 0 { lo[1] } else { hi[1] },
            if k & 4 == 0 { lo[2] } else { hi[2] },
        ];
        let q = camera_from_table.apply(p);
        if q[2] <= 1e-6 {
            return full;
        }
        let u = s.fx_px * q[0] / q[2] + s.cx_px;
        let v = s.fy_px * q[1] / q[2] + s.cy_px;
        umin = umin.min(u);
        umax = umax.max(u);
        vmin = vmin.min(v);
        vmax = vmax.max(v);
    }
    // a pixel index u sees the ray through (u, v); keep every pixel within one of the box
    let clamp = |x: f64, n: u32| x.clamp(0.0, n as f64) as u32;
    PixelBox {
        u0: clamp(umin.floor() - 1.0, s.width_px),
        u1: clamp(umax.ceil() + 2.0, s.width_px),
        v0: clamp(vmin.floor() - 1.0, s.height_px),
        v1: clamp(vmax.ceil() + 2.0, s.height_px),
    }
}

/// What a rendering did, for statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Rays cast.
    pub rays: usize,
    /// Rays whose hit lay inside the kept region.
    pub hits_in_region: usize,
    /// Points lost to projector shadows.
    pub shadowed: usize,
    /// Points lost at grazing angles.
    pub grazing: usize,
    /// Points lost at random.
    pub missing: usize,
}

/// Renders `scene` seen by a camera with pose `table_from_camera`: the points (camera frame)
/// whose true surface point lies within `half_m` of the table origin along x and y
/// (the scene's half side plus the sensor's margin). With `noise_scale = 0`,
/// `quantisation_at_1m_m = 0`, `missing_rate = 0` and `grazing_full_rad` >= 90 degrees, every
/// point is exact (but projector shadows remain).
pub fn render<R: Rng>(
    scene: &Scene,
    table_from_camera: &RigidTransform,
    s: &SensorConfig,
    half_m: f64,
    rng: &mut R,
) -> (Vec<[f32; 3]>, RenderStats) {
    render_region(scene, table_from_camera, s, [half_m, half_m], rng)
}

/// [`render`] for the rectangle `|x| <= half_m[0]`, `|y| <= half_m[1]` around the table
/// origin (a whole table rather than a square scene); the same random draws per kept hit.
pub fn render_region<R: Rng>(
    scene: &Scene,
    table_from_camera: &RigidTransform,
    s: &SensorConfig,
    half_m: [f64; 2],
    rng: &mut R,
) -> (Vec<[f32; 3]>, RenderStats) {
    let camera_from_table = table_from_camera.inverse();
    let origin = table_from_camera.translation;
    let z_top = scene
        .objects
        .iter()
        .map(|o| o.shape.top_m())
        .fold(0.001, f64::max);
    let region = pixel_box(
        &camera_from_table,
        s,
        [-half_m[0], -half_m[1], 0.0],
        [half_m[0], half_m[1], z_top],
    );
    // per object: its pixel box and bounding sphere
    struct Candidate {
        index: usize,
        pixels: PixelBox,
        centre: [f64; 3],
        radius: f64,
    }
    let candidates: Vec<Candidate> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(index, o)| {
            let (cx, cy) = o.shape.footprint_centre();
            let r = o.shape.footprint_radius();
            let (z0, z1) = (o.shape.bottom_m(), o.shape.top_m());
            Candidate {
                index,
                pixels: pixel_box(
                    &camera_from_table,
                    s,
                    [cx - r, cy - r, z0],
                    [cx + r, cy + r, z1],
                ),
                centre: [cx, cy, 0.5 * (z0 + z1)],
                radius: math::hypot(r, 0.5 * (z1 - z0)),
            }
        })
        .collect();
    let rot = table_from_camera.rotation;
    let projector = table_from_camera.apply([-PROJECTOR_BASELINE_M, 0.0, 0.0]);
    let mut stats = RenderStats::default();
    let mut points = Vec::new();
    let (start, span) = (
        s.grazing_start_rad,
        s.grazing_full_rad - s.grazing_start_rad,
    );
    let mut active: Vec<usize> = Vec::with_capacity(candidates.len());
    for v in region.v0..region.v1 {
        let yn = (v as f64 - s.cy_px) / s.fy_px;
        for u in region.u0..region.u1 {
            stats.rays += 1;
            let xn = (u as f64 - s.cx_px) / s.fx_px;
            let d = [
                rot[0][0] * xn + rot[0][1] * yn + rot[0][2],
                rot[1][0] * xn + rot[1][1] * yn + rot[1][2],
                rot[2][0] * xn + rot[2][1] * yn + rot[2][2],
            ];
            // nearest hit: the table, then the objects whose pixel box holds (u, v)
            let mut best_t = if d[2] < 0.0 && origin[2] > 0.0 {
                -origin[2] / d[2]
            } else {
                f64::INFINITY
            };
            let mut best_n = [0.0, 0.0, 1.0];
            active.clear();
            for c in &candidates {
                if c.pixels.contains(u, v) {
                    active.push(c.index);
                }
            }
            for &k in &active {
                if let Some(h) = scene.objects[k].shape.intersect(origin, d) {
                    if h.t < best_t {
                        best_t = h.t;
                        best_n = h.normal;
                    }
                }
            }
            if !best_t.is_finite() {
                continue;
            }
            let p = [
                origin[0] + best_t * d[0],
                origin[1] + best_t * d[1],
                origin[2] + best_t * d[2],
            ];
            if p[0].abs() > half_m[0] || p[1].abs() > half_m[1] {
                continue;
            }
            stats.hits_in_region += 1;
            // projector shadow: is anything between the projector and p?
            let to_p = [
                p[0] - projector[0],
                p[1] - projector[1],
                p[2] - projector[2],
            ];
            let mut shadowed = false;
            for c in &candidates {
                // bounding sphere against the segment's line
                let oc = [
                    c.centre[0] - projector[0],
                    c.centre[1] - projector[1],
                    c.centre[2] - projector[2],
                ];
                let dd = to_p[0] * to_p[0] + to_p[1] * to_p[1] + to_p[2] * to_p[2];
                let along = (oc[0] * to_p[0] + oc[1] * to_p[1] + oc[2] * to_p[2]) / dd;
                let closest = [
                    oc[0] - along * to_p[0],
                    oc[1] - along * to_p[1],
                    oc[2] - along * to_p[2],
                ];
                let dist2 =
                    closest[0] * closest[0] + closest[1] * closest[1] + closest[2] * closest[2];
                if dist2 > c.radius * c.radius {
                    continue;
                }
                if let Some(h) = scene.objects[c.index].shape.intersect(projector, to_p) {
                    if h.t < 1.0 - 1e-7 {
                        shadowed = true;
                        break;
                    }
                }
            }
            // one draw per kept hit for each random effect, always in the same order
            let r_missing: f64 = rng.random();
            let r_grazing: f64 = rng.random();
            let r_noise = math::standard_normal(rng);
            if shadowed {
                stats.shadowed += 1;
                continue;
            }
            let dn = (d[0] * best_n[0] + d[1] * best_n[1] + d[2] * best_n[2]).abs();
            let dl = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let incidence = math::acos((dn / dl).clamp(0.0, 1.0));
            if incidence >= s.grazing_full_rad
                || (incidence > start && r_grazing < (incidence - start) / span)
            {
                stats.grazing += 1;
                continue;
            }
            if r_missing < s.missing_rate {
                stats.missing += 1;
                continue;
            }
            let mut z = best_t + s.noise_scale * axial_sigma_m(best_t) * r_noise;
            if s.quantisation_at_1m_m > 0.0 && z > 0.0 {
                let k = (1.0 / (s.quantisation_at_1m_m * z)).round().max(1.0);
                z = 1.0 / (s.quantisation_at_1m_m * k);
            }
            if z <= 0.0 {
                continue;
            }
            points.push([(xn * z) as f32, (yn * z) as f32, z as f32]);
        }
    }
    (points, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectKind, SceneObject, Shape};
    use rand::SeedableRng;

    fn exact_sensor() -> SensorConfig {
        SensorConfig {
            noise_scale: 0.0,
            quantisation_at_1m_m: 0.0,
            missing_rate: 0.0,
            grazing_start_rad: 89.9f64.to_radians(),
            grazing_full_rad: 90.1f64.to_radians(),
            ..SensorConfig::default()
        }
    }

    #[test]
    fn pose_matches_table_from_camera() {
        for (pos, roll) in [
            ([0.5, 0.1, 0.6], 0.0),
            ([-0.3, -0.4, 0.5], 0.05),
            ([0.01, 0.7, 0.35], -0.1),
        ] {
            let t = look_at(pos, [0.01, -0.02, 0.0], roll);
            let pose = pose_of(&t);
            let back = pose.table_from_camera();
            for p in [[0.0, 0.0, 0.0], [0.1, -0.2, 0.7], [-0.05, 0.3, 1.1]] {
                let a = t.apply(p);
                let b = back.apply(p);
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 1e-12, "{a:?} vs {b:?}");
                }
            }
            // the camera sits at `pos`; its optical axis points at the target
            let c = back.apply([0.0; 3]);
            assert!((c[0] - pos[0]).abs() < 1e-12 && (c[2] - pos[2]).abs() < 1e-12);
        }
    }

    #[test]
    fn box_depth_equals_the_analytic_value() {
        // camera 0.8 m above (0.3, 0, 0), tilted to look at the origin region
        let box_top = 0.1;
        let scene = Scene {
            objects: vec![SceneObject {
                kind: ObjectKind::Box,
                shape: Shape::Box {
                    centre_m: [0.0, 0.0, box_top / 2.0],
                    size_m: [0.06, 0.06, box_top],
                    yaw_rad: 0.3,
                },
                resting_on: None,
            }],
        };
        let pos = [0.4, 0.0, 0.6];
        let t = look_at(pos, [0.0, 0.0, 0.0], 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let (points, stats) = render(&scene, &t, &exact_sensor(), 0.09, &mut rng);
        assert!(stats.rays > 0 && points.len() > 1000, "{stats:?}");
        let mut on_top = 0;
        for p in &points {
            let q = t.apply([p[0] as f64, p[1] as f64, p[2] as f64]);
            // every point is on the table or on the box's surface
            let on_table = q[2].abs() < 1e-5;
            let inside_top = (q[2] - box_top).abs() < 1e-5;
            assert!(on_table || q[2] <= box_top + 1e-5, "{q:?}");
            if inside_top && q[0].abs() < 0.02 && q[1].abs() < 0.02 {
                on_top += 1;
                // analytic depth of the top face along the pixel ray: the camera-frame z of
                // the intersection of the ray with the plane z = box_top
                let dir = t.rotate([p[0] as f64 / p[2] as f64, p[1] as f64 / p[2] as f64, 1.0]);
                let z_expected = (box_top - pos[2]) / dir[2];
                assert!(
                    (p[2] as f64 - z_expected).abs() < 1e-6,
                    "{} vs {z_expected}",
                    p[2]
                );
            }
        }
        assert!(on_top > 100, "{on_top}");
    }

    #[test]
    fn pixel_of_the_box_corner_sees_the_expected_depth() {
        // camera straight above would be singular; look from the side at 45 degrees
        let scene = Scene {
            objects: vec![SceneObject {
                kind: ObjectKind::Box,
                shape: Shape::Box {
                    centre_m: [0.0, 0.0, 0.05],
                    size_m: [0.1, 0.1, 0.1],
                    yaw_rad: 0.0,
                },
                resting_on: None,
            }],
        };
        // camera at distance 0.7 from the top-face centre along the 45 degree line in x-z
        let top = [0.0, 0.0, 0.1];
        let a = std::f64::consts::FRAC_1_SQRT_2;
        let pos = [0.7 * a, 0.0, 0.1 + 0.7 * a];
        let t = look_at(pos, top, 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let s = SensorConfig {
            cx_px: 320.0,
            cy_px: 240.0,
            ..exact_sensor()
        };
        let (points, _) = render(&scene, &t, &s, 0.09, &mut rng);
        // the principal pixel's ray hits the top-face centre at depth 0.7
        let centre = points
            .iter()
            .find(|p| p[0].abs() < 1e-7 && p[1].abs() < 1e-7)
            .expect("principal point");
        assert!((centre[2] as f64 - 0.7).abs() < 1e-6, "{centre:?}");
    }

    #[test]
    fn noise_follows_sigma_of_z() {
        assert!((axial_sigma_m(0.4) - 0.0012).abs() < 1e-15);
        assert!((axial_sigma_m(1.4) - 0.0031).abs() < 1e-15);
        // a flat table seen at 0.9 m: depth residuals have about sigma(z)
        let s = SensorConfig {
            quantisation_at_1m_m: 0.0,
            missing_rate: 0.0,
            ..SensorConfig::default()
        };
        let pos = [0.0, -0.5, 0.75];
        let t = look_at(pos, [0.0, 0.0, 0.0], 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (points, _) = render(&Scene::default(), &t, &s, 0.07, &mut rng);
        let mut sum2 = 0.0;
        let mut sigma2 = 0.0;
        for p in &points {
            let dir = t.rotate([p[0] as f64 / p[2] as f64, p[1] as f64 / p[2] as f64, 1.0]);
            let z_true = -pos[2] / dir[2];
            sum2 += (p[2] as f64 - z_true).powi(2);
            sigma2 += axial_sigma_m(z_true).powi(2);
        }
        let ratio = (sum2 / sigma2).sqrt();
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "{ratio} over {} points",
            points.len()
        );
    }
}
