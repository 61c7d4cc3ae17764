//! The points of a scene that can land in some roll's grid, in the roll-0 grasp frame, with a
//! bucket index for the finger fitting: built once per search and shared by the window search
//! (`crate::search`) and the finger fitting (`crate::fingers`).

use rayon::prelude::*;
use topograsp_features::WINDOW;
use topograsp_grid::TurnablePoints;

use crate::PlannerConfig;

/// The points of a scene in the roll-0 grasp frame that can land in some roll's grid, and a
/// bucket index of them for the finger fitting.
pub(crate) struct Near {
    /// The points, in the order of the input cloud.
    pub(crate) points: Vec<[f32; 3]>,
    /// For the search ([`Near::for_search`]): the points that can land in a window the search
    /// scores, in the same order, or `None` when the search bins every point.
    pub(crate) inner: Option<Inner>,
    /// For the search: the binned points ([`Near::binned`]) as columns, for the rolls' grids.
    pub(crate) columns: TurnablePoints,
    /// `order[starts[b]..starts[b + 1]]`: the points (indices into `inner` when there is one,
    /// else `points`) of bucket `b`, buckets row-major over `side x side` squares of
    /// `bucket_m` from `origin_m` in x and y.
    pub(crate) order: Vec<u32>,
    pub(crate) starts: Vec<u32>,
    pub(crate) side: usize,
    pub(crate) bucket_m: f64,
    pub(crate) origin_m: f64,
}

/// The points within reach of the scored windows, and how far a rectangle sum of the grid
/// binned from them (or from all points) may be from the exact sum.
pub(crate) struct Inner {
    pub(crate) points: Vec<[f32; 3]>,
    /// A bound on the rounding error of any rectangle sum of any roll's `IntegralImage`,
    /// whether of the grid of all points or of `points` (metres).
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
        Near::index(near, None, radius_m, cfg.resolution_m)
    }

    /// [`Near::new`] for the search, which reads a grid only inside the windows it scores:
    /// only the points within reach of such a window are binned and indexed (about half of
    /// the grid's disc for the default area). Those cells of the grid are then the same; the
    /// emptiness test's rectangle sums could still differ in their last bits (the whole grid's
    /// prefix sums round differently), so [`roll_windows`] checks each against the bound kept
    /// here and bins every point for a roll where a sum is that close to the threshold. Not
    /// used with `centre_on_object` (the refit reads up to a window beyond the chosen one) or
    /// when a height is -0 (where `max` may keep either zero, the cells could differ in sign).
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
        if cfg.centre_on_object || neg_zero || reach_m >= radius_m {
            let mut all = Near::index(near, None, radius_m, res);
            all.columns = TurnablePoints::new(&all.points);
            return all;
        }
        let r2 = reach_m * reach_m;
        let inner: Vec<[f32; 3]> = near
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
        let mut near = Near::index(
            near,
            Some(Inner {
                points: inner,
                sum_error_m,
            }),
            radius_m,
            res,
        );
        near.columns = TurnablePoints::new(near.binned());
        near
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

    /// The points the search bins (all of them, or those within reach of a scored window).
    fn binned(&self) -> &[[f32; 3]] {
        self.inner.as_ref().map_or(&self.points, |i| &i.points)
    }

    /// Sorts the points of the index (`inner`'s when given, else `points`; all within
    /// `radius_m` of the origin in x, y) into buckets of `bucket_m` (a counting sort: one
    /// pass to count, one to place).
    pub(crate) fn index(
        points: Vec<[f32; 3]>,
        inner: Option<Inner>,
        radius_m: f64,
        bucket_m: f64,
    ) -> Near {
        let origin_m = -radius_m - bucket_m;
        let side = ((2.0 * (radius_m + bucket_m) / bucket_m).ceil() as usize).clamp(1, 4096);
        let bucket = |p: &[f32; 3]| -> usize {
            let b = |v: f32| (((v as f64 - origin_m) / bucket_m) as usize).min(side - 1);
            b(p[0]) * side + b(p[1])
        };
        let indexed = inner.as_ref().map_or(&points, |i| &i.points);
        let mut starts = vec![0u32; side * side + 1];
        for p in indexed {
            starts[bucket(p) + 1] += 1;
        }
        for b in 0..side * side {
            starts[b + 1] += starts[b];
        }
        let mut fill = starts.clone();
        let mut order = vec![0u32; indexed.len()];
        for (i, p) in indexed.iter().enumerate() {
            let b = bucket(p);
            order[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        Near {
            points,
            inner,
            columns: TurnablePoints::default(),
            order,
            starts,
            side,
            bucket_m,
            origin_m,
        }
    }

    /// Calls `f` with every point whose x, y lie in `[x0, x1] x [y0, y1]` (roll-0 frame), and
    /// with others of the buckets that box touches (`f` tests each point itself).
    pub(crate) fn for_each_in(&self, [x0, x1, y0, y1]: [f64; 4], mut f: impl FnMut(&[f32; 3])) {
        let b = |v: f64| {
            let k = ((v - self.origin_m) / self.bucket_m).floor();
            k.clamp(0.0, (self.side - 1) as f64) as usize
        };
        let (bx0, bx1, by0, by1) = (b(x0), b(x1), b(y0), b(y1));
        let points = self.binned();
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
