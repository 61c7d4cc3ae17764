//! Pictures of failures: the table's top view (height map of the cloud, table frame), the
//! true outlines of the objects (white, from the exact geometry) and the grasps (the top-1 in
//! red, the others cyan): each finger's footprint and the closing line.
//!
//! Layout: x to the right, y up, `px_per_m` pixels per metre over the table (`table_size_m`;
//! [`PX_PER_M`] = 1 px per mm for the benchmark), heights on the viridis ramp from the table
//! (dark) to the highest point (yellow) in 4 mm cells; grey where the camera saw nothing.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use topograsp_grid::picture::colour;
use topograsp_judge::{Gripper, Outcome, ParallelGrasp};
use topograsp_planner::picture::Picture;
use topograsp_synth::scene::{Scene, Shape};

use crate::run::BenchRun;

/// Pixels per metre of the benchmark's pictures.
pub const PX_PER_M: f64 = 1000.0;
const CELL_M: f64 = 0.004;
const OUTLINE: [u8; 3] = [255, 255, 255];
const TOP1: [u8; 3] = [230, 20, 20];
const OTHER: [u8; 3] = [0, 230, 255];
const BACKGROUND: [u8; 3] = [40, 40, 40];

/// Up to `n` positions (in `run.tables`) of graspable tables where method `m`'s top-1 grasp
/// failed, drawn with `seed`, in table order.
pub fn failure_sample(run: &BenchRun, m: usize, n: usize, seed: u64) -> Vec<usize> {
    let mut failed: Vec<usize> = (0..run.tables.len())
        .filter(|&k| {
            let t = &run.tables[k];
            t.graspable && t.attempts[m].top1() != Some(Outcome::Success)
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(m as u64);
    failed.shuffle(&mut rng);
    failed.truncate(n);
    failed.sort_unstable();
    failed
}

/// The picture of one table with `grasps` (the first is the top-1).
pub fn draw_failure(
    points_in_table: &[[f32; 3]],
    scene: &Scene,
    grasps: &[ParallelGrasp],
    gripper: &Gripper,
    table_size_m: [f64; 2],
    px_per_m: f64,
) -> Picture {
    let (hx, hy) = (table_size_m[0] / 2.0, table_size_m[1] / 2.0);
    let width = (table_size_m[0] * px_per_m).round().max(1.0) as u32;
    let height = (table_size_m[1] * px_per_m).round().max(1.0) as u32;
    let mut pic = Picture {
        width,
        height,
        rgb: BACKGROUND.repeat((width * height) as usize),
    };
    // heights in 4 mm cells
    let (cols, rows) = (
        (table_size_m[0] / CELL_M).ceil() as usize,
        (table_size_m[1] / CELL_M).ceil() as usize,
    );
    let mut cells = vec![f32::NAN; cols * rows];
    for p in points_in_table {
        let (c, r) = ((p[0] as f64 + hx) / CELL_M, (hy - p[1] as f64) / CELL_M);
        if c >= 0.0 && r >= 0.0 && (c as usize) < cols && (r as usize) < rows && p[2].is_finite() {
            let k = r as usize * cols + c as usize;
            cells[k] = if cells[k].is_nan() {
                p[2]
            } else {
                cells[k].max(p[2])
            };
        }
    }
    let top = cells
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.01f32, f32::max);
    let cell_px = CELL_M * px_per_m;
    for r in 0..rows {
        for c in 0..cols {
            let v = cells[r * cols + c];
            if v.is_nan() {
                continue;
            }
            let col = colour(v.max(0.0) / top);
            for dy in 0..cell_px.ceil() as i64 {
                for dx in 0..cell_px.ceil() as i64 {
                    pic.put(
                        (c as f64 * cell_px) as i64 + dx,
                        (r as f64 * cell_px) as i64 + dy,
                        col,
                    );
                }
            }
        }
    }
    let to_px = |x: f64, y: f64| ((x + hx) * px_per_m, (hy - y) * px_per_m);
    for o in &scene.objects {
        let ring = outline(&o.shape);
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            pic.line(to_px(a.0, a.1), to_px(b.0, b.1), 0, OUTLINE);
        }
    }
    for (k, g) in grasps.iter().enumerate().rev() {
        let c = if k == 0 { TOP1 } else { OTHER };
        let [f1, f2] = g.finger_points;
        pic.line(to_px(f1[0], f1[1]), to_px(f2[0], f2[1]), 0, c);
        let (dx, dy) = (f2[0] - f1[0], f2[1] - f1[1]);
        let len = dx.hypot(dy).max(1e-12);
        let (ux, uy) = (dx / len, dy / len);
        let (t, w) = (gripper.finger_thickness_m, gripper.finger_width_m / 2.0);
        for (f, out) in [(f1, -1.0), (f2, 1.0)] {
            // the finger's footprint: from the finger point outwards by its thickness
            let corners = [
                (f[0] - uy * w, f[1] + ux * w),
                (f[0] + uy * w, f[1] - ux * w),
                (f[0] + uy * w + out * ux * t, f[1] - ux * w + out * uy * t),
                (f[0] - uy * w + out * ux * t, f[1] + ux * w + out * uy * t),
            ];
            for i in 0..4 {
                let (a, b) = (corners[i], corners[(i + 1) % 4]);
                pic.line(
                    to_px(a.0, a.1),
                    to_px(b.0, b.1),
                    if k == 0 { 1 } else { 0 },
                    c,
                );
            }
        }
    }
    pic
}

/// The footprint outline of a primitive, table frame: a rectangle or a 48-gon.
fn outline(s: &Shape) -> Vec<(f64, f64)> {
    let rect = |(cx, cy): (f64, f64), hu: f64, hv: f64, yaw: f64| {
        let (sn, cs) = yaw.sin_cos();
        [(-hu, -hv), (hu, -hv), (hu, hv), (-hu, hv)]
            .iter()
            .map(|&(u, v)| (cx + cs * u - sn * v, cy + sn * u + cs * v))
            .collect()
    };
    let circle = |(cx, cy): (f64, f64), r: f64| {
        (0..48)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 48.0;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .collect()
    };
    match *s {
        Shape::Box {
            centre_m,
            size_m,
            yaw_rad,
        } => rect(
            (centre_m[0], centre_m[1]),
            size_m[0] / 2.0,
            size_m[1] / 2.0,
            yaw_rad,
        ),
        Shape::LyingCylinder {
            centre_m,
            radius_m,
            length_m,
            yaw_rad,
        } => rect(
            (centre_m[0], centre_m[1]),
            length_m / 2.0,
            radius_m,
            yaw_rad,
        ),
        Shape::Cylinder {
            base_m, radius_m, ..
        }
        | Shape::Cup {
            base_m, radius_m, ..
        } => circle((base_m[0], base_m[1]), radius_m),
        Shape::Sphere { centre_m, radius_m } => circle((centre_m[0], centre_m[1]), radius_m),
    }
}
