//! The points of a scene that can land in some roll's grid, in the roll-0 grasp frame, with a
//! bucket index for the finger fitting: built once per search and shared by the window search
//! (`crate::search`) and the finger fitting (`crate::fingers`).

use std::ops::Range;

use rayon::prelude::*;
use topograsp_features::WINDOW;
use topograsp_grid::TurnablePoints;

use crate::PlannerConfig;

/// The points of a scene in the roll-0 grasp frame that can land in some roll's grid, and a
/// bucket index of them for the finger fitting.
pub(crate) struct Near {
    /// The points, in the order of the input cloud.
    pub(crate) points: Vec<[f32; 3]>,
    /// For the search ([`Near::for_search`]): about the points that can land in a window the
    /// search scores, or `None` when the search bins every point.
    pub(crate) inner: Option<Inner>,
    /// For the search: the points it bins (`inner`'s when there is one, else `points`) as
    /// columns, for the rolls' grids.
    pub(crate) columns: TurnablePoints,
    /// `order[starts[b]..starts[b + 1]]`: the points (indices into `points`, all of them, as
    /// the refit of `crate::fingers` may read beyond the scored windows) of bucket `b`, buckets
    /// row-major over `side x side` squares of `bucket_m` from `origin_m` in x and y.
    pub(crate) order: Vec<u32>,
    pub(crate) starts: Vec<u32>,
    pub(crate) side: usize,
    pub(crate) bucket_m: f64,
    pub(crate) origin_m: f64,
}

/// What the search knows of the points within reach of the scored windows (binned from
/// [`Near::columns`]): where their grid is that of every point, and how far a rectangle sum of
/// their grid (or of the grid of all points) may be from the exact sum.
pub(crate) struct Inner {
    /// A cell of any roll's grid whose corners are all within this distance of the grid's
    /// centre (metres) holds the same in the grid of the inner points as in that of every
    /// point: every point landing in it is an inner point.
    pub(crate) same_within_m: f64,
    /// A bound on the rounding error of any rectangle sum of any roll's `IntegralImage`,
    /// whether of the grid of all points or of the inner points (metres).
    pub(crate) sum_error_m: f64,
}

impl Near {
    /// The points of `points` (input frame) that can land in some roll's grid: within the
    /// grid's half-diagonal of the approach axis, and finite, in the roll-0 grasp frame. The
    /// grid of roll `θ` is then that of these points turned by `θ` about the approach axis,
    /// because the roll is the grasp frame's last rotation
    /// (`topograsp_cloud::frames::GraspFrame::grasp_from_input`). Transforming the cloud once
    /// instead of per roll, and dropping the far points (most of a table scene), make the
    /// per-roll grids several times cheaper.
    pub(crate) fn new(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Near {
        let (near, radius_m) = Near::all_points(cfg, points);
        Near::index(near, radius_m, cfg.resolution_m)
    }

    /// [`Near::new`] for the search, which reads a grid only inside the windows it scores:
    /// only the points within reach of such a window are binned (about half of the grid's
    /// disc for the default area). Those cells of the grid are then the same; the emptiness
    /// test's rectangle sums could still differ in their last bits (the whole grid's prefix
    /// sums round differently), so `crate::search`'s `roll_windows` checks each against the
    /// bound kept here and bins every point for a roll where a sum is that close to the
    /// threshold. The refit of `centre_on_object` may read the chosen window's rows up to the
    /// grid's edge: where it reads a cell the inner points may not fill exactly
    /// ([`Near::same_cells`]) it gets the roll's grid of every point (built once per roll),
    /// and the bucket index holds every point. Every point is binned when a height is -0 (where
    /// `max` may keep either zero, the cells could differ in sign) or when the scored windows
    /// reach the whole disc anyway.
    pub(crate) fn for_search(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Near {
        let (near, radius_m) = Near::all_points(cfg, points);
        let res = cfg.resolution_m;
        let (hx, hy) = (cfg.area_m[0] / 2.0, cfg.area_m[1] / 2.0);
        // A scored window's centre is within the search rectangle (turned by the roll), its
        // cells within 7 cells of the centre in x and y; one more cell of margin covers the
        // f32 rounding of the turn by far.
        let half = (WINDOW / 2) as f64;
        let reach_m = (hx * hx + hy * hy).sqrt() + (half * std::f64::consts::SQRT_2 + 1.0) * res;
        let neg_zero = near.iter().any(|p| p[2].to_bits() == (-0.0f32).to_bits());
        if neg_zero || reach_m >= radius_m {
            return Near::binning_all(near, radius_m, res);
        }
        let r2 = reach_m * reach_m;
        let inner: TurnablePoints = near
            .iter()
            .filter(|p| {
                let (x, y) = (p[0] as f64, p[1] as f64);
                x * x + y * y <= r2
            })
            .copied()
            .collect();
        // Every cell holds 0 or a point's height, so |cell| <= max |z|; each prefix sum of the
        // table goes through at most rows + cols additions and a rectangle sum three more, so
        // its error is below 8 (rows + cols + 3) u A with A = cells x max |z| the sum of every
        // |cell| (u = 2^-53; a generous form of the recursive-summation bound).
        let max_z = near.iter().fold(0.0f64, |m, p| m.max((p[2] as f64).abs()));
        let n = cfg.grid_side() as f64;
        let a = n * n * max_z;
        let sum_error_m = 8.0 * (2.0 * n + 3.0) * f64::EPSILON / 2.0 * a;
        let mut near = Near::index(near, radius_m, res);
        near.columns = inner;
        near.inner = Some(Inner {
            // a scored window's cells are within `reach_m - res`: half a cell of the margin
            // is kept for the rounding of the turn
            same_within_m: reach_m - res / 2.0,
            sum_error_m,
        });
        near
    }

    /// [`Near::for_search`] binning every point (no `inner`): what the search did before it
    /// kept the inner points with the refit on, and the reference its tests compare with.
    #[cfg(test)]
    pub(crate) fn for_search_binning_all(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Near {
        let (near, radius_m) = Near::all_points(cfg, points);
        Near::binning_all(near, radius_m, cfg.resolution_m)
    }

    /// The index of `near` (within `radius_m`) with every point binned.
    fn binning_all(near: Vec<[f32; 3]>, radius_m: f64, res: f64) -> Near {
        let mut all = Near::index(near, radius_m, res);
        all.columns = TurnablePoints::new(&all.points);
        all
    }

    /// The finite points of `points` within the grid's half-diagonal, in the roll-0 grasp
    /// frame, and that radius.
    fn all_points(cfg: &PlannerConfig, points: &[[f32; 3]]) -> (Vec<[f32; 3]>, f64) {
        let t = cfg.grasp_frame(0.0).grasp_from_input();
        let half = cfg.grid_side() as f64 * cfg.resolution_m / 2.0;
        // A grid cell is strictly inside |x|, |y| < half; the margin only keeps points a
        // rounding away from a corner.
        let r2 = 2.0 * half * half * (1.0 + 1e-6);
        let near: Vec<[f32; 3]> = points
            .par_iter()
            .with_min_len(4096)
            .filter_map(|p| {
                let q = t.apply_f32(*p);
                let (x, y) = (q[0] as f64, q[1] as f64);
                (q[2].is_finite() && x * x + y * y <= r2).then_some(q)
            })
            .collect();
        (near, r2.sqrt())
    }

    /// Sorts `points` (all within `radius_m` of the origin in x, y) into buckets of
    /// `bucket_m` (a counting sort: one pass to count, one to place); no `inner`, no columns.
    pub(crate) fn index(points: Vec<[f32; 3]>, radius_m: f64, bucket_m: f64) -> Near {
        let origin_m = -radius_m - bucket_m;
        let side = ((2.0 * (radius_m + bucket_m) / bucket_m).ceil() as usize).clamp(1, 4096);
        let last = (side - 1) as f64;
        let bucket = |p: &[f32; 3]| -> u32 {
            // `(q as usize).min(side - 1)`, with the clamp first (a NaN to 0) so that the
            // truncation cannot overflow and need not saturate: it then runs on whole vectors.
            let b = |v: f32| {
                let q = ((v as f64 - origin_m) / bucket_m).max(0.0).min(last);
                // SAFETY: q is finite and in 0..=side - 1 <= 4095.
                unsafe { q.to_int_unchecked::<i32>() as u32 }
            };
            b(p[0]) * side as u32 + b(p[1])
        };
        // Each point's bucket once (two divisions a point, in a loop of its own), then the
        // counting sort reads them twice.
        let buckets: Vec<u32> = points.iter().map(bucket).collect();
        let mut starts = vec![0u32; side * side + 1];
        for &b in &buckets {
            starts[b as usize + 1] += 1;
        }
        for b in 0..side * side {
            starts[b + 1] += starts[b];
        }
        let mut fill = starts.clone();
        let mut order = vec![0u32; points.len()];
        for (i, &b) in buckets.iter().enumerate() {
            order[fill[b as usize] as usize] = i as u32;
            fill[b as usize] += 1;
        }
        Near {
            points,
            inner: None,
            columns: TurnablePoints::default(),
            order,
            starts,
            side,
            bucket_m,
            origin_m,
        }
    }

    /// Whether the cells of `rows` x `cols` of a roll's `n x n` grid of `res` cells are the
    /// same in the grid the search binned as in the grid of every point: always when it binned
    /// every point, else when the rectangle's corners are within [`Inner::same_within_m`] of
    /// the grid's centre (cell `(a, b)` spans `x` from `(a - n/2) res` to `(a + 1 - n/2) res`,
    /// `y` likewise with `b`).
    pub(crate) fn same_cells(
        &self,
        n: usize,
        res: f64,
        rows: Range<usize>,
        cols: Range<usize>,
    ) -> bool {
        let Some(inner) = &self.inner else {
            return true;
        };
        let h = n as f64 / 2.0;
        let far = |r: &Range<usize>| (r.start as f64 - h).abs().max((r.end as f64 - h).abs()) * res;
        let (x, y) = (far(&rows), far(&cols));
        x * x + y * y <= inner.same_within_m * inner.same_within_m
    }

    /// Calls `f` with every point whose x, y lie in `[x0, x1] x [y0, y1]` (roll-0 frame), and
    /// with others of the buckets that box touches (`f` tests each point itself).
    pub(crate) fn for_each_in(&self, [x0, x1, y0, y1]: [f64; 4], mut f: impl FnMut(&[f32; 3])) {
        let b = |v: f64| {
            let k = ((v - self.origin_m) / self.bucket_m).floor();
            k.clamp(0.0, (self.side - 1) as f64) as usize
        };
        let (bx0, bx1, by0, by1) = (b(x0), b(x1), b(y0), b(y1));
        let points = &self.points;
        for bx in bx0..=bx1 {
            let row = bx * self.side;
            let (lo, hi) = (
                self.starts[row + by0] as usize,
                self.starts[row + by1 + 1] as usize,
            );
            for &i in &self.order[lo..hi] {
                f(&points[i as usize]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bucket of each point is `((v - origin) / bucket) as usize`, capped at the last
    /// bucket, in x and y: the rule `for_each_in` looks buckets up by. Points on bucket
    /// edges, at the radius and past it (a cap), in one index.
    #[test]
    fn each_point_is_in_the_bucket_of_the_plain_rule() {
        let (radius_m, bucket_m) = (0.05, 0.01);
        let edges = [
            -0.06f32, -0.05, -0.0499, -0.01, -0.0, 0.0, 0.005, 0.01, 0.03, 0.05, 0.07,
        ];
        let points: Vec<[f32; 3]> = edges
            .iter()
            .flat_map(|&x| edges.iter().map(move |&y| [x, y, 0.1]))
            .collect();
        let near = Near::index(points.clone(), radius_m, bucket_m);
        let side = near.side;
        let plain = |v: f32| (((v as f64 - near.origin_m) / bucket_m) as usize).min(side - 1);
        for b in 0..side * side {
            for &i in &near.order[near.starts[b] as usize..near.starts[b + 1] as usize] {
                let p = points[i as usize];
                assert_eq!(b, plain(p[0]) * side + plain(p[1]), "{p:?}");
            }
        }
        // every point once, in input order within a bucket
        let mut seen = near.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..points.len() as u32).collect::<Vec<_>>());
        for b in 0..side * side {
            let run = &near.order[near.starts[b] as usize..near.starts[b + 1] as usize];
            assert!(run.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
