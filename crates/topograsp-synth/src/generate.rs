//! Random scenes aimed at a verdict: a centre object (perhaps on a heap), clutter around it,
//! a camera; the label always comes from [`crate::label::judge`] on the exact geometry.
//!
//! Each scene is drawn for a *target* verdict (so the dataset's shares of labels and failure
//! causes follow the parameters); a draw whose verdict misses the target is thrown away and
//! drawn again from the same per-scene random stream, up to [`MAX_ATTEMPTS`] times.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use topograsp_cloud::frames::{CameraPose, RigidTransform};

use crate::config::SynthConfig;
use crate::label::{judge, Cause, Verdict};
use crate::math;
use crate::scene::{ObjectKind, Scene, SceneObject, Shape};
use crate::sensor::{look_at, pose_of, render, RenderStats};

/// Draws per scene before the generator accepts a verdict other than the target.
pub const MAX_ATTEMPTS: usize = 400;

/// One generated scene.
#[derive(Debug, Clone)]
pub struct GeneratedScene {
    /// The objects.
    pub scene: Scene,
    /// The labelling rule's verdict.
    pub verdict: Verdict,
    /// The verdict the scene was drawn for.
    pub target: Cause,
    /// `table_from_camera` of the camera.
    pub table_from_camera: RigidTransform,
    /// The same as thesis pose parameters.
    pub camera: CameraPose,
    /// The points, camera frame.
    pub points_in_camera: Vec<[f32; 3]>,
    /// What the renderer did.
    pub render: RenderStats,
}

pub(crate) fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

fn sign(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random::<bool>() {
        1.0
    } else {
        -1.0
    }
}

/// A centre-object recipe: the kind, extent along x and height it should have.
struct Want {
    width_m: f64,
    height_m: f64,
}

/// Builds an object of `kind` whose footprint is centred at (x, y), resting at height `z0`,
/// about `want.width_m` wide along table x and `want.height_m` tall.
fn object_for(
    rng: &mut ChaCha8Rng,
    kind: ObjectKind,
    (x, y): (f64, f64),
    z0: f64,
    want: &Want,
) -> Option<SceneObject> {
    let w = want.width_m;
    let h = want.height_m;
    let shape = match kind {
        ObjectKind::Box | ObjectKind::Book => {
            // extent along x of a turned rectangle ~ a |cos| + b |sin|
            let yaw = if rng.random::<f64>() < 0.5 {
                uniform(rng, -0.2, 0.2)
            } else {
                uniform(rng, -FRAC_PI_2, FRAC_PI_2)
            };
            let b = if kind == ObjectKind::Book {
                uniform(rng, 0.08, 0.25)
            } else {
                uniform(rng, 0.02, 0.2)
            };
            let (s, c) = math::sin_cos(yaw);
            if c.abs() < 0.2 {
                return None;
            }
            let a = (w - b * s.abs()) / c.abs();
            if !(0.01..=0.25).contains(&a) {
                return None;
            }
            Shape::Box {
                centre_m: [x, y, z0 + h / 2.0],
                size_m: [a, b, h],
                yaw_rad: yaw,
            }
        }
        ObjectKind::Can | ObjectKind::Plate => Shape::Cylinder {
            base_m: [x, y, z0],
            radius_m: w / 2.0,
            height_m: h,
        },
        ObjectKind::Cup | ObjectKind::Bowl => {
            let wall = uniform(rng, 0.002, 0.008).min(w / 4.0);
            Shape::Cup {
                base_m: [x, y, z0],
                radius_m: w / 2.0,
                height_m: h,
                wall_m: wall,
                bottom_m: uniform(rng, 0.003, 0.01).min(h / 2.0),
            }
        }
        ObjectKind::Roll => {
            // lying across the closing axis, its diameter is the width, or along it, its length
            let r = h / 2.0;
            if rng.random::<f64>() < 0.7 {
                if 2.0 * r > w + 1e-12 {
                    return None;
                }
                Shape::LyingCylinder {
                    centre_m: [x, y, z0 + r],
                    radius_m: r,
                    length_m: uniform(rng, 0.06, 0.25),
                    yaw_rad: FRAC_PI_2 + uniform(rng, -0.2, 0.2),
                }
            } else {
                if w < 2.0 * r {
                    return None;
                }
                Shape::LyingCylinder {
                    centre_m: [x, y, z0 + r],
                    radius_m: r,
                    length_m: w,
                    yaw_rad: uniform(rng, -0.15, 0.15),
                }
            }
        }
        ObjectKind::Ball => {
            let r = w / 2.0;
            Shape::Sphere {
                centre_m: [x, y, z0 + r],
                radius_m: r,
            }
        }
    };
    Some(SceneObject {
        kind,
        shape,
        resting_on: None,
    })
}

/// The height an object of `kind` and width `w` may have (a ball's is its width).
fn fits_height(kind: ObjectKind, w: f64, h: f64) -> bool {
    match kind {
        ObjectKind::Ball => (h - w).abs() < 1e-12,
        ObjectKind::Cup => h >= w * 0.8,
        ObjectKind::Bowl => h <= w * 0.8,
        ObjectKind::Book | ObjectKind::Plate => h <= 0.04,
        ObjectKind::Roll => h <= 0.12,
        ObjectKind::Box | ObjectKind::Can => true,
    }
}

pub(crate) fn pick<T: Copy>(rng: &mut ChaCha8Rng, items: &[T]) -> T {
    items[rng.random_range(0..items.len())]
}

/// A flat support for a heap, centred near the origin.
fn heap_base(rng: &mut ChaCha8Rng) -> SceneObject {
    let h = uniform(rng, 0.01, 0.07);
    let (x, y) = (uniform(rng, -0.03, 0.03), uniform(rng, -0.03, 0.03));
    if rng.random::<f64>() < 0.7 {
        SceneObject {
            kind: if h < 0.04 {
                ObjectKind::Book
            } else {
                ObjectKind::Box
            },
            shape: Shape::Box {
                centre_m: [x, y, h / 2.0],
                size_m: [uniform(rng, 0.14, 0.3), uniform(rng, 0.14, 0.3), h],
                yaw_rad: uniform(rng, -PI, PI),
            },
            resting_on: None,
        }
    } else {
        SceneObject {
            kind: ObjectKind::Plate,
            shape: Shape::Cylinder {
                base_m: [x, y, 0.0],
                radius_m: uniform(rng, 0.08, 0.15),
                height_m: h.min(0.03),
            },
            resting_on: None,
        }
    }
}

/// True when the footprint circle of `top` lies on the flat top of `base`.
pub(crate) fn rests_on(top: &Shape, base: &Shape) -> bool {
    let (x, y) = top.footprint_centre();
    let r = top.footprint_radius();
    match *base {
        Shape::Box {
            centre_m,
            size_m,
            yaw_rad,
        } => {
            let (s, c) = math::sin_cos(yaw_rad);
            let (dx, dy) = (x - centre_m[0], y - centre_m[1]);
            let u = c * dx + s * dy;
            let v = -s * dx + c * dy;
            u.abs() + r <= size_m[0] / 2.0 && v.abs() + r <= size_m[1] / 2.0
        }
        Shape::Cylinder {
            base_m, radius_m, ..
        } => math::hypot(x - base_m[0], y - base_m[1]) + r <= radius_m,
        _ => false,
    }
}

/// True when the footprints of two objects overlap: bounding circles first, then a 2 mm
/// lattice over the smaller one.
pub(crate) fn touches(a: &Shape, b: &Shape) -> bool {
    let (ax, ay) = a.footprint_centre();
    let (bx, by) = b.footprint_centre();
    let (ra, rb) = (a.footprint_radius(), b.footprint_radius());
    if math::hypot(ax - bx, ay - by) >= ra + rb + 0.002 {
        return false;
    }
    let (s, t, cx, cy, r) = if ra <= rb {
        (a, b, ax, ay, ra)
    } else {
        (b, a, bx, by, rb)
    };
    let n = ((2.0 * r / 0.002).ceil() as i64).max(1);
    for i in 0..=n {
        for j in 0..=n {
            let x = cx - r + 2.0 * r * i as f64 / n as f64;
            let y = cy - r + 2.0 * r * j as f64 / n as f64;
            if s.top_at(x, y).is_some() && t.top_at(x, y).is_some() {
                return true;
            }
        }
    }
    false
}

/// A random clutter object anywhere around the scene, standing on the table.
fn clutter_object(rng: &mut ChaCha8Rng) -> Option<SceneObject> {
    let kind = pick(
        rng,
        &[
            ObjectKind::Box,
            ObjectKind::Box,
            ObjectKind::Book,
            ObjectKind::Can,
            ObjectKind::Can,
            ObjectKind::Roll,
            ObjectKind::Ball,
            ObjectKind::Cup,
            ObjectKind::Bowl,
            ObjectKind::Plate,
        ],
    );
    let w = if rng.random::<f64>() < 0.85 {
        uniform(rng, 0.02, 0.12)
    } else {
        uniform(rng, 0.12, 0.25)
    };
    let h = match kind {
        ObjectKind::Ball => w,
        ObjectKind::Book | ObjectKind::Plate => uniform(rng, 0.01, 0.04),
        ObjectKind::Cup => uniform(rng, w, (w * 2.0).max(0.05)).min(0.25),
        ObjectKind::Bowl => uniform(rng, 0.02, (w * 0.7).max(0.025)),
        ObjectKind::Roll => uniform(rng, 0.02, 0.1),
        _ => uniform(rng, 0.01, 0.25),
    };
    let pos = (uniform(rng, -0.11, 0.11), uniform(rng, -0.11, 0.11));
    object_for(
        rng,
        kind,
        pos,
        0.0,
        &Want {
            width_m: w,
            height_m: h,
        },
    )
}

/// The kinds a centre object may be, with the width and height to aim for, per target.
fn centre_want(
    rng: &mut ChaCha8Rng,
    target: Cause,
    hard: bool,
    cfg: &SynthConfig,
) -> (ObjectKind, Want) {
    let r = &cfg.rule;
    let (w_max, d_min) = (r.max_width_m, r.min_depth_m);
    let standing = [
        ObjectKind::Box,
        ObjectKind::Box,
        ObjectKind::Can,
        ObjectKind::Can,
        ObjectKind::Cup,
        ObjectKind::Roll,
        ObjectKind::Ball,
    ];
    let tall = |rng: &mut ChaCha8Rng| {
        if hard {
            uniform(rng, d_min, d_min + 0.012)
        } else {
            uniform(rng, d_min + 0.005, 0.22)
        }
    };
    match target {
        Cause::TooWide => {
            let kind = pick(
                rng,
                &[
                    ObjectKind::Box,
                    ObjectKind::Box,
                    ObjectKind::Book,
                    ObjectKind::Can,
                    ObjectKind::Bowl,
                    ObjectKind::Plate,
                    ObjectKind::Roll,
                ],
            );
            let w = if hard {
                uniform(rng, w_max + 0.001, w_max + 0.02)
            } else {
                uniform(rng, w_max + 0.005, 0.25)
            };
            let h = match kind {
                ObjectKind::Book | ObjectKind::Plate => uniform(rng, 0.01, 0.04),
                ObjectKind::Bowl => uniform(rng, 0.03, 0.1),
                ObjectKind::Roll => uniform(rng, 0.03, 0.12),
                _ => uniform(rng, 0.02, 0.22),
            };
            (
                kind,
                Want {
                    width_m: w,
                    height_m: h,
                },
            )
        }
        Cause::TooFlat => {
            let kind = pick(
                rng,
                &[
                    ObjectKind::Book,
                    ObjectKind::Book,
                    ObjectKind::Plate,
                    ObjectKind::Box,
                    ObjectKind::Bowl,
                    ObjectKind::Ball,
                    ObjectKind::Roll,
                ],
            );
            let h = if hard {
                uniform(rng, d_min - 0.01, d_min - 0.0005)
            } else {
                uniform(rng, 0.005, d_min - 0.0005)
            };
            let w = match kind {
                ObjectKind::Ball => h,
                ObjectKind::Bowl => uniform(rng, (h * 1.3).max(0.03), w_max),
                _ => uniform(rng, 0.03, w_max),
            };
            (
                kind,
                Want {
                    width_m: w,
                    height_m: h,
                },
            )
        }
        Cause::FingerOutsideScene => {
            let kind = pick(rng, &standing);
            let w = uniform(rng, 0.07, w_max);
            let h = if kind == ObjectKind::Ball {
                w
            } else {
                tall(rng)
            };
            (
                kind,
                Want {
                    width_m: w,
                    height_m: h,
                },
            )
        }
        _ => {
            // graspable-looking: narrow enough and tall enough
            let kind = pick(rng, &standing);
            let w = if hard {
                uniform(rng, w_max - 0.015, w_max)
            } else {
                uniform(rng, 0.025, w_max - 0.005)
            };
            let h = if kind == ObjectKind::Ball {
                w
            } else {
                tall(rng)
            };
            (
                kind,
                Want {
                    width_m: w,
                    height_m: h,
                },
            )
        }
    }
}

/// Where to put the centre object's footprint centre so the centre lands as `target` needs.
fn centre_offset(
    rng: &mut ChaCha8Rng,
    target: Cause,
    want: &Want,
    cfg: &SynthConfig,
) -> (f64, f64) {
    let r = &cfg.rule;
    let half = want.width_m / 2.0;
    let y = uniform(rng, -0.012, 0.012);
    let x = match target {
        Cause::CentreOnEdge => sign(rng) * (half - uniform(rng, 0.0005, r.edge_margin_m)),
        Cause::FingerOutsideScene => {
            sign(rng) * (r.scene_half_m - half - r.finger_clearance_m + uniform(rng, 0.001, 0.02))
        }
        _ => {
            let room = (half - r.edge_margin_m).max(0.0);
            uniform(rng, -0.6, 0.6) * room
        }
    };
    (x, y)
}

/// A neighbour standing where a finger of the centre object must go, tall enough to block it
/// (`block`) or just low enough not to.
fn finger_neighbour(
    rng: &mut ChaCha8Rng,
    scene: &Scene,
    verdict: &Verdict,
    block: bool,
    hard: bool,
    z0: f64,
    cfg: &SynthConfig,
) -> Option<SceneObject> {
    let k = verdict.centre_object?;
    let r = &cfg.rule;
    let centre = &scene.objects[k].shape;
    let (x_lo, x_hi) = centre.x_extent_in_band(r.finger_half_width_m)?;
    let top = centre.top_m();
    let side = sign(rng);
    let gap = uniform(rng, 0.0, 0.012);
    let h = if block {
        let lo = (top - r.min_depth_m).max(0.005);
        if hard {
            lo + uniform(rng, 0.001, 0.012)
        } else {
            lo + uniform(rng, 0.005, 0.15)
        }
    } else {
        let hi = top - r.min_depth_m;
        if hi < 0.006 {
            return None;
        }
        if hard {
            hi - uniform(rng, 0.001, 0.01).min(hi - 0.005)
        } else {
            uniform(rng, 0.005, hi)
        }
    };
    let kind = pick(
        rng,
        &[
            ObjectKind::Box,
            ObjectKind::Can,
            ObjectKind::Cup,
            ObjectKind::Book,
        ],
    );
    let w = uniform(rng, 0.02, 0.1);
    // `h` is the neighbour's top above the table; it stands on the surface at z0
    let h = h - z0;
    if h < 0.005 {
        return None;
    }
    let h = if kind == ObjectKind::Book {
        h.min(0.04)
    } else {
        h
    };
    let edge = if side > 0.0 { x_hi } else { x_lo };
    let x = edge + side * (gap + w / 2.0);
    let y = uniform(rng, -0.03, 0.03);
    object_for(
        rng,
        kind,
        (x, y),
        z0,
        &Want {
            width_m: w,
            height_m: h,
        },
    )
}

/// Draws the objects of one scene aimed at `target`; returns them and their verdict.
pub fn draw_scene(rng: &mut ChaCha8Rng, target: Cause, cfg: &SynthConfig) -> (Scene, Verdict) {
    let mut last = None;
    for _ in 0..MAX_ATTEMPTS {
        let (scene, verdict) = draw_once(rng, target, cfg);
        if verdict.cause == target {
            return (scene, verdict);
        }
        last = Some((scene, verdict));
    }
    last.expect("MAX_ATTEMPTS > 0")
}

fn draw_once(rng: &mut ChaCha8Rng, target: Cause, cfg: &SynthConfig) -> (Scene, Verdict) {
    let hard = rng.random::<f64>() < cfg.hard_fraction;
    let mut scene = Scene::default();
    if target != Cause::NothingAtCentre {
        let heap = rng.random::<f64>() < cfg.heap_fraction;
        let z0 = if heap {
            let base = heap_base(rng);
            let z = base.shape.top_m();
            scene.objects.push(base);
            z
        } else {
            0.0
        };
        let (kind, want) = centre_want(rng, target, hard, cfg);
        if !fits_height(kind, want.width_m, want.height_m) {
            return (scene.clone(), judge(&scene, &cfg.rule));
        }
        let at = centre_offset(rng, target, &want, cfg);
        let Some(mut obj) = object_for(rng, kind, at, z0, &want) else {
            return (scene.clone(), judge(&scene, &cfg.rule));
        };
        if heap {
            if !rests_on(&obj.shape, &scene.objects[0].shape) {
                return (scene.clone(), judge(&scene, &cfg.rule));
            }
            obj.resting_on = Some(0);
        }
        scene.objects.push(obj);
        let before = if target == Cause::FingerBlocked {
            Cause::Graspable
        } else {
            target
        };
        let verdict = judge(&scene, &cfg.rule);
        if verdict.cause != before {
            return (scene, verdict);
        }
        // a neighbour at a finger: blocking for the target, or just clear of it (hard cases)
        let want_neighbour = target == Cause::FingerBlocked
            || (target == Cause::Graspable && hard && rng.random::<f64>() < 0.5);
        if want_neighbour {
            let block = target == Cause::FingerBlocked;
            if let Some(mut n) = finger_neighbour(rng, &scene, &verdict, block, hard, z0, cfg) {
                let free = if heap {
                    // on the heap's base, clear of the centre object
                    n.resting_on = Some(0);
                    rests_on(&n.shape, &scene.objects[0].shape)
                        && !touches(&scene.objects[1].shape, &n.shape)
                } else {
                    !scene.objects.iter().any(|o| touches(&o.shape, &n.shape))
                };
                if free {
                    scene.objects.push(n);
                }
            }
        }
    } else if hard {
        // something close to the centre that does not cover it
        if let Some(o) = clutter_object(rng) {
            let (x, y) = o.shape.footprint_centre();
            let d = math::hypot(x, y).max(1e-6);
            let reach = o.shape.footprint_radius() * uniform(rng, 0.7, 1.1);
            let moved = shift(&o, (x / d * reach - x, y / d * reach - y));
            scene.objects.push(moved);
        }
    }
    let verdict = judge(&scene, &cfg.rule);
    if verdict.cause != target {
        return (scene, verdict);
    }
    // clutter that leaves the verdict as it is
    let n = math::poisson(rng, cfg.clutter);
    let n = if target == Cause::NothingAtCentre {
        n.max(1)
    } else {
        n
    };
    for _ in 0..n {
        for _try in 0..8 {
            let Some(o) = clutter_object(rng) else {
                continue;
            };
            if scene
                .objects
                .iter()
                .filter(|e| e.resting_on.is_none())
                .any(|e| touches(&e.shape, &o.shape))
            {
                continue;
            }
            scene.objects.push(o);
            if judge(&scene, &cfg.rule).cause == target {
                break;
            }
            scene.objects.pop();
        }
    }
    let verdict = judge(&scene, &cfg.rule);
    (scene, verdict)
}

/// The object moved by (dx, dy).
fn shift(o: &SceneObject, (dx, dy): (f64, f64)) -> SceneObject {
    let mut o = *o;
    match &mut o.shape {
        Shape::Box { centre_m, .. }
        | Shape::LyingCylinder { centre_m, .. }
        | Shape::Sphere { centre_m, .. } => {
            centre_m[0] += dx;
            centre_m[1] += dy;
        }
        Shape::Cylinder { base_m, .. } | Shape::Cup { base_m, .. } => {
            base_m[0] += dx;
            base_m[1] += dy;
        }
    }
    o
}

/// A random camera: `camera_distance_m` from a point near the scene centre, looking down at
/// an elevation in `camera_elevation_rad`, from any side.
pub fn draw_camera(rng: &mut ChaCha8Rng, cfg: &SynthConfig) -> RigidTransform {
    let az = uniform(rng, -PI, PI);
    let el = uniform(
        rng,
        cfg.camera_elevation_rad[0],
        cfg.camera_elevation_rad[1],
    );
    let dist = uniform(rng, cfg.camera_distance_m[0], cfg.camera_distance_m[1]);
    let target = [
        uniform(rng, -0.01, 0.01),
        uniform(rng, -0.01, 0.01),
        uniform(rng, 0.0, 0.03),
    ];
    let pos = [
        target[0] + dist * math::sin_cos(el).1 * math::sin_cos(az).1,
        target[1] + dist * math::sin_cos(el).1 * math::sin_cos(az).0,
        target[2] + dist * math::sin_cos(el).0,
    ];
    look_at(pos, target, uniform(rng, -0.04, 0.04))
}

/// Generates one complete scene (objects, verdict, camera, points) from its own random stream.
pub fn generate_scene(rng: &mut ChaCha8Rng, target: Cause, cfg: &SynthConfig) -> GeneratedScene {
    let (scene, verdict) = draw_scene(rng, target, cfg);
    let table_from_camera = draw_camera(rng, cfg);
    let half = cfg.rule.scene_half_m + cfg.sensor.margin_m;
    let (points_in_camera, stats) = render(&scene, &table_from_camera, &cfg.sensor, half, rng);
    GeneratedScene {
        camera: pose_of(&table_from_camera),
        scene,
        verdict,
        target,
        table_from_camera,
        points_in_camera,
        render: stats,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn every_target_is_reached() {
        let cfg = SynthConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for target in Cause::ALL {
            let mut hits = 0;
            for _ in 0..20 {
                let (scene, verdict) = draw_scene(&mut rng, target, &cfg);
                assert_eq!(judge(&scene, &cfg.rule), verdict);
                hits += usize::from(verdict.cause == target);
            }
            assert!(hits >= 19, "{target}: {hits}/20");
        }
    }
}
