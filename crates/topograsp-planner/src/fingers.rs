//! The grasp of a scored window: the fingers fitted on the object across the closing line (half
//! a cell beyond it on each side), and, with `centre_on_object`, the window first slid to the
//! middle of the object (`crate::refit`). Split from `crate::search`, which finds and scores
//! the windows; this file turns a chosen window into finger points.

use topograsp_cloud::RigidTransform;
use topograsp_features::WINDOW;
use topograsp_grid::HeightGrid;

use crate::choice::{Grasp, GraspCell};
use crate::near::Near;
use crate::PlannerConfig;

/// The grasp the search returns for a chosen window: [`grasp_at`], moved to the middle of the
/// object across the closing line with `centre_on_object` (see `crate::refit`; the score stays
/// the chosen window's). `scored` is the roll's grid as the search scored it, which holds the
/// cells of every scored window but maybe not those beyond ([`Near::same_cells`]); `whole`
/// gives the grid of every point, asked for only when the refit reads a cell where `scored`
/// may differ from it.
pub(crate) fn chosen_grasp<'w>(
    cfg: &PlannerConfig,
    near: &Near,
    scored: &HeightGrid,
    whole: impl FnOnce() -> &'w HeightGrid,
    cell: GraspCell,
    roll: f64,
    score: f64,
) -> Option<Grasp> {
    if cfg.centre_on_object && cfg.opening_m.is_none() {
        let half = WINDOW / 2;
        let (i, j) = (cell.top + half, cell.left + half);
        let min_h = cfg.object_min_height_m;
        // The fingers on the chosen window read its cells only, the same in both grids.
        if let Some(fit) = fitted_fingers(scored, i, j, min_h) {
            // The refit reads the window's rows only: in the columns its run crossed and, when
            // it moves, in those of the moved window. Where those cells are the same in
            // `scored`, so is every value it read (read by read), so its answer is.
            let (mut to, read) = crate::refit::centred_run(scored, j, fit, min_h);
            let cols = match to {
                Some(t) => read.start.min(t - half)..read.end.max(t + half),
                None => read,
            };
            let rows = cell.top..cell.top + WINDOW;
            let mut g = scored;
            if !near.same_cells(scored.rows, cfg.resolution_m, rows, cols) {
                g = whole();
                to = crate::refit::centred_column(g, j, fit, min_h);
            }
            if let Some(to) = to {
                let c = GraspCell {
                    left: to - half,
                    ..cell
                };
                if let Some(grasp) = grasp_at(cfg, near, g, c, roll, score) {
                    return Some(grasp);
                }
            }
        }
    }
    grasp_at(cfg, near, scored, cell, roll, score)
}

/// The grasp of the window at `cell` of roll grid `g`. With a fitted opening, `None` when the
/// closing line crosses no object within a cell of the centre (the fingers would close on
/// nothing), when the object runs past the window's edge along the closing line, or when the
/// grasp is wider than `max_opening_m`.
pub(crate) fn grasp_at(
    cfg: &PlannerConfig,
    near: &Near,
    g: &HeightGrid,
    cell: GraspCell,
    roll: f64,
    score: f64,
) -> Option<Grasp> {
    let n = g.rows;
    let res = cfg.resolution_m;
    let half = WINDOW / 2;
    let (i, j) = (cell.top + half, cell.left + half);
    let x = (i as f64 - n as f64 / 2.0) * res;
    let y = (j as f64 - n as f64 / 2.0) * res;
    // The highest cell of the 8 x 8 cells around the centre, minus the finger depth.
    let mut top = f32::NEG_INFINITY;
    for a in i.saturating_sub(4)..(i + 4).min(n) {
        for b in j.saturating_sub(4)..(j + 4).min(n) {
            top = top.max(g.get(a, b));
        }
    }
    let z = if top.is_finite() { top as f64 } else { 0.0 } - cfg.finger_depth_m;
    let back = cfg.grasp_frame(roll).input_from_grasp();
    let (x1, x2) = match cfg.opening_m {
        Some(o) => (x - o / 2.0, x + o / 2.0),
        None => {
            let (lo, hi, base) = fitted_fingers(g, i, j, cfg.object_min_height_m)?;
            let cell_x = |r: f64| (r - n as f64 / 2.0) * res;
            // Refined on the points: the object's points on the closing line (within a
            // cell of it, in the object's rows) give its exact extent; each finger goes
            // half a cell beyond it.
            let to_grasp = RigidTransform::rot_z(roll);
            let (edge_lo, edge_hi) = (cell_x(lo as f64 + 1.0), cell_x(hi as f64));
            let min_z = base as f64 + cfg.object_min_height_m;
            let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
            // Only points in the box around the strip `edge_lo <= x < edge_hi`,
            // `|y' - y| <= res` (grasp frame) can pass the test, so only the buckets of its
            // bounding box in the roll-0 frame are read (with a margin far above the `f32`
            // rounding of the turn); min and max do not depend on the order.
            near.for_each_in(
                strip_box(roll, [edge_lo, edge_hi], [y - res, y + res], 1e-4),
                |p| {
                    let q = to_grasp.apply_f32(*p);
                    let (qx, qy, qz) = (q[0] as f64, q[1] as f64, q[2] as f64);
                    if (qy - y).abs() <= res && qx >= edge_lo && qx < edge_hi && qz > min_z {
                        xmin = xmin.min(qx);
                        xmax = xmax.max(qx);
                    }
                },
            );
            if xmin <= xmax {
                (xmin - res / 2.0, xmax + res / 2.0)
            } else {
                (cell_x(lo as f64 + 0.5), cell_x(hi as f64 + 0.5))
            }
        }
    };
    let f1 = back.apply([x1, y, z]);
    let f2 = back.apply([x2, y, z]);
    let centre = back.apply([(x1 + x2) / 2.0, y, z]);
    let a = cfg.approach;
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if cfg.opening_m.is_none() && cfg.max_opening_m.is_some_and(|m| x2 - x1 > m + 1e-12) {
        return None;
    }
    Some(Grasp {
        finger_points: [f1, f2],
        center: centre,
        approach: [a[0] / norm, a[1] / norm, a[2] / norm],
        roll_deg: roll.to_degrees(),
        opening_m: x2 - x1,
        score,
        cell,
    })
}

/// The bounding box `[x0, x1, y0, y1]` in the roll-0 frame of the rectangle `xs x ys` of the
/// frame turned by `roll` (a point `p` of the roll-0 frame is `R(roll) p` there), grown by
/// `margin_m` on every side.
pub(crate) fn strip_box(roll: f64, xs: [f64; 2], ys: [f64; 2], margin_m: f64) -> [f64; 4] {
    // p = R(-roll) q.
    let (c, s) = (roll.cos(), roll.sin());
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for qx in xs {
        for qy in ys {
            let (px, py) = (c * qx + s * qy, -s * qx + c * qy);
            b = [b[0].min(px), b[1].max(px), b[2].min(py), b[3].max(py)];
        }
    }
    [
        b[0] - margin_m,
        b[1] + margin_m,
        b[2] - margin_m,
        b[3] + margin_m,
    ]
}

/// The rows of the two fingers for the window centred on corner (`i`, `j`), or `None` when
/// the closing line crosses no object near the centre. Along the closing direction (rows),
/// over the two centre columns `j - 1`, `j`, a row is object when either cell is more than
/// `min_height_m` above the window's lowest cell. The object is the run of object rows
/// through the row nearest the centre among `i - 1`, `i` (half a cell away), then `i - 2`,
/// `i + 1` (a cell and a half): a thin rim one cell off the centre still counts. Each finger
/// goes into the first row beyond the run, at most 7 rows from the centre (the window's edge);
/// `None` too when the run reaches the window's edge on a side (the object is not bounded
/// inside the window along the closing line). Also returns the window's lowest height.
pub(crate) fn fitted_fingers(
    g: &HeightGrid,
    i: usize,
    j: usize,
    min_height_m: f64,
) -> Option<(usize, usize, f32)> {
    let half = WINDOW / 2;
    let mut base = f32::INFINITY;
    for a in i - half..i + half {
        for b in j - half..j + half {
            base = base.min(g.get(a, b));
        }
    }
    let object = |a: usize| -> bool {
        [j - 1, j]
            .iter()
            .any(|&b| (g.get(a, b) as f64) > base as f64 + min_height_m)
    };
    let start = [i - 1, i, i - 2, i + 1].into_iter().find(|&a| object(a))?;
    // The first free row on each side; none means the object runs past the window's edge, so
    // its far side is unseen and a finger there would stand on it (issue 15).
    let lo = (i - half..start).rev().find(|&a| !object(a))?;
    let hi = (start + 1..i + half).find(|&a| !object(a))?;
    Some((lo, hi, base))
}
