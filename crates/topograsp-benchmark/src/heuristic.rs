//! The model-free baseline: grasp the highest object blob across its narrowest horizontal
//! extent.
//!
//! The cloud (table frame) is binned into a top-view height map of `resolution_m` cells
//! (highest point per cell); cells more than `min_height_m` above the table are object cells,
//! grouped into 8-connected blobs of at least [`MIN_BLOB_CELLS`] cells. Blobs are taken
//! highest first. For each, the closing direction is the one (every `angle_step_rad` over
//! 0..180 degrees) along which the blob's cells span the least; the grasp closes along it
//! through the blob's centre (the middle of that span, the cells' mean across it), opened to
//! the span plus `clearance_m` a side, the fingertips `finger_depth_m` below the blob's top.
//! A blob wider than `max_opening_m` even that way is passed over for the next.

use serde::Serialize;
use topograsp_judge::ParallelGrasp;

/// Blobs smaller than this many cells are noise.
pub const MIN_BLOB_CELLS: usize = 4;

/// The heuristic's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeuristicConfig {
    /// Cell edge of the top view, metres.
    pub resolution_m: f64,
    /// Height above the table that makes a cell part of an object, metres.
    pub min_height_m: f64,
    /// Step of the closing directions tried, radians.
    pub angle_step_rad: f64,
    /// Gap between the blob and each finger, metres.
    pub clearance_m: f64,
    /// Fingertips this far below the blob's top, metres.
    pub finger_depth_m: f64,
    /// The widest opening, metres (the gripper's stroke).
    pub max_opening_m: f64,
}

impl Default for HeuristicConfig {
    fn default() -> Self {
        Self {
            resolution_m: 0.005,
            min_height_m: 0.01,
            angle_step_rad: 5f64.to_radians(),
            clearance_m: 0.005,
            finger_depth_m: 0.025,
            max_opening_m: 0.10,
        }
    }
}

/// One blob: its cells' centres and its top.
#[derive(Debug, Clone)]
struct Blob {
    cells: Vec<(f64, f64)>,
    top: f64,
}

fn blobs(points: &[[f32; 3]], cfg: &HeuristicConfig) -> Vec<Blob> {
    let finite = points.iter().filter(|p| p.iter().all(|v| v.is_finite()));
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in finite.clone() {
        x0 = x0.min(p[0] as f64);
        y0 = y0.min(p[1] as f64);
        x1 = x1.max(p[0] as f64);
        y1 = y1.max(p[1] as f64);
    }
    if x0 > x1 {
        return Vec::new();
    }
    let res = cfg.resolution_m;
    // bounded: a table of a few metres at >= 1 mm cells
    let rows = (((x1 - x0) / res).floor() as usize + 1).min(4096);
    let cols = (((y1 - y0) / res).floor() as usize + 1).min(4096);
    let mut h = vec![f64::NEG_INFINITY; rows * cols];
    for p in finite {
        let i = (((p[0] as f64 - x0) / res) as usize).min(rows - 1);
        let j = (((p[1] as f64 - y0) / res) as usize).min(cols - 1);
        h[i * cols + j] = h[i * cols + j].max(p[2] as f64);
    }
    let mut seen = vec![false; rows * cols];
    let mut out = Vec::new();
    for start in 0..rows * cols {
        if seen[start] || h[start] <= cfg.min_height_m {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut blob = Blob {
            cells: Vec::new(),
            top: f64::NEG_INFINITY,
        };
        while let Some(c) = stack.pop() {
            let (i, j) = (c / cols, c % cols);
            blob.cells
                .push((x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res));
            blob.top = blob.top.max(h[c]);
            for di in -1i64..=1 {
                for dj in -1i64..=1 {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    if a < 0 || b < 0 || a >= rows as i64 || b >= cols as i64 {
                        continue;
                    }
                    let n = a as usize * cols + b as usize;
                    if !seen[n] && h[n] > cfg.min_height_m {
                        seen[n] = true;
                        stack.push(n);
                    }
                }
            }
        }
        if blob.cells.len() >= MIN_BLOB_CELLS {
            out.push(blob);
        }
    }
    // highest first; equal tops in scan order (stable)
    out.sort_by(|a, b| b.top.total_cmp(&a.top));
    out
}

/// The grasp of one blob, or `None` when it is wider than the stroke every way.
fn blob_grasp(blob: &Blob, cfg: &HeuristicConfig) -> Option<ParallelGrasp> {
    let steps = ((std::f64::consts::PI / cfg.angle_step_rad).round() as usize).max(1);
    let mut best: Option<(f64, f64, f64, f64)> = None; // (span, angle, mid, across)
    for s in 0..steps {
        let angle = s as f64 * cfg.angle_step_rad;
        let (sn, cs) = angle.sin_cos();
        let (mut lo, mut hi, mut across) = (f64::MAX, f64::MIN, 0.0);
        for &(x, y) in &blob.cells {
            let along = cs * x + sn * y;
            lo = lo.min(along);
            hi = hi.max(along);
            across += -sn * x + cs * y;
        }
        let span = hi - lo + cfg.resolution_m;
        if best.is_none_or(|b| span < b.0 - 1e-12) {
            best = Some((
                span,
                angle,
                (lo + hi) / 2.0,
                across / blob.cells.len() as f64,
            ));
        }
    }
    let (span, angle, mid, across) = best?;
    let opening = span + 2.0 * cfg.clearance_m;
    if opening > cfg.max_opening_m + 1e-12 {
        return None;
    }
    let (sn, cs) = angle.sin_cos();
    let centre = [cs * mid - sn * across, sn * mid + cs * across];
    Some(ParallelGrasp::from_above(
        centre,
        angle,
        opening,
        blob.top - cfg.finger_depth_m,
    ))
}

/// Up to `k` grasps, one per blob, highest blob first.
pub fn heuristic_grasps(
    points_in_table: &[[f32; 3]],
    cfg: &HeuristicConfig,
    k: usize,
) -> Vec<ParallelGrasp> {
    blobs(points_in_table, cfg)
        .iter()
        .filter_map(|b| blob_grasp(b, cfg))
        .take(k)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table sampled every 2 mm over +-0.2 m with boxes (x0, x1, y0, y1, height).
    fn table(boxes: &[(f64, f64, f64, f64, f64)]) -> Vec<[f32; 3]> {
        let mut pts = Vec::new();
        for a in -100..=100 {
            for b in -100..=100 {
                let (x, y) = (a as f64 * 0.002, b as f64 * 0.002);
                let mut z: f64 = 0.0;
                for &(x0, x1, y0, y1, h) in boxes {
                    if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                        z = z.max(h);
                    }
                }
                pts.push([x as f32, y as f32, z as f32]);
            }
        }
        pts
    }

    #[test]
    fn the_highest_blob_is_closed_across_its_narrow_side() {
        // a low wide box and a tall 4 x 8 cm box: the tall one, closed along x (4 cm)
        let pts = table(&[
            (-0.15, -0.05, -0.1, 0.1, 0.03),
            (0.05, 0.09, -0.04, 0.04, 0.12),
        ]);
        let g = heuristic_grasps(&pts, &HeuristicConfig::default(), 5);
        assert_eq!(g.len(), 1, "the low box is 10 x 20 cm: too wide");
        let [f1, f2] = g[0].finger_points;
        // the cells of x 0.05..0.09 span 0.04 + a cell at most; plus 5 mm a side
        assert!((f1[1] - f2[1]).abs() < 1e-9, "closing along x: {g:?}");
        let opening = g[0].opening_m();
        assert!((0.05..=0.056).contains(&opening), "{opening}");
        assert!(((f1[0] + f2[0]) / 2.0 - 0.07).abs() < 0.003);
        assert!((f1[2] - (0.12 - 0.025)).abs() < 1e-6);
    }

    #[test]
    fn nothing_above_the_table_gives_nothing() {
        assert!(heuristic_grasps(&table(&[]), &HeuristicConfig::default(), 5).is_empty());
        assert!(heuristic_grasps(&[], &HeuristicConfig::default(), 5).is_empty());
    }
}
