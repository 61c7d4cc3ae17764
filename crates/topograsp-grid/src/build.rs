//! Binning points into a height grid.
//!
//! # The rule, exactly
//! For a grid of `N` rows, `M` columns and cell edge `res`, a point `(x, y, z)` of the grid frame
//! goes to row `i = floor((x + N*res/2) / res)` and column `j = floor((y + M*res/2) / res)` when
//! `-N*res/2 < x < N*res/2` and `-M*res/2 < y < M*res/2` (strict on both sides); a cell keeps the
//! highest `z` of its points; a cell without points gets the [`Fill`] value.
//!
//! # Arithmetic
//! * Coordinates are the `f32` values of the grid frame. When a transform is given, each point is
//!   transformed in `f64` with exactly the operations of [`RigidTransform::apply_f32`] and rounded
//!   to `f32`, so [`build_grid_transformed`]`(p, t)` equals [`build_grid`] of
//!   `Cloud::transformed(t)` bit for bit.
//! * Binning is done in `f64` as `t = x * (1/res) + N/2`; a point is kept when `0 < t < N` and
//!   lands in row `floor(t)` (likewise for y). For resolutions that are powers of two (0.25,
//!   0.5, ...) and for `x = 0` this is exact, so a point on an inner border goes to the higher
//!   cell and one on the outer bound is dropped. For decimal resolutions "on the border" is
//!   decided by the `f32` value: `0.03f32` is `0.0299999993...`, below the border at 0.03.
//! * Points with a NaN coordinate are never binned.

use topograsp_cloud::RigidTransform;

use crate::{Fill, GridConfig, HeightGrid};

/// The grid of points already in the grid frame (see the module docs for the exact rule).
///
/// `cfg` should be [validated](GridConfig::validate); an invalid one never panics but gives a
/// grid of fill values (or an empty grid when `rows` or `cols` is 0).
pub fn build_grid(points_in_grid_frame: &[[f32; 3]], cfg: &GridConfig) -> HeightGrid {
    let mut g = empty_with_room(cfg);
    build_grid_into(points_in_grid_frame, None, cfg, &mut g);
    g
}

/// The grid of `points` after `grid_from_input`, fused: no transformed copy of the cloud is
/// made. This is the planner's hot path.
pub fn build_grid_transformed(
    points: &[[f32; 3]],
    grid_from_input: &RigidTransform,
    cfg: &GridConfig,
) -> HeightGrid {
    let mut g = empty_with_room(cfg);
    build_grid_into(points, Some(grid_from_input), cfg, &mut g);
    g
}

/// An empty grid whose buffer has room for the cells and the binning's one extra cell.
fn empty_with_room(cfg: &GridConfig) -> HeightGrid {
    HeightGrid {
        rows: cfg.rows,
        cols: cfg.cols,
        resolution_m: cfg.resolution_m,
        cells: Vec::with_capacity(cfg.rows * cfg.cols + 1),
    }
}

/// Builds into `out`, reusing its buffer (no allocation once `out` has `rows * cols` cells).
/// `transform` = `None` means the points are already in the grid frame.
pub fn build_grid_into(
    points: &[[f32; 3]],
    transform: Option<&RigidTransform>,
    cfg: &GridConfig,
    out: &mut HeightGrid,
) {
    let map = match transform {
        None => Mapping::Identity,
        Some(t) => Mapping::Rigid(t),
    };
    build_mapped_into(points, map, cfg, out);
}

/// Builds into `out` the grid of `points` turned by `angle_rad` about the z axis
/// (`x' = cos a x - sin a y`, `y' = sin a x + cos a y`, `z' = z`), fused with binning. For
/// finite points this is the grid of [`build_grid_into`] with `RigidTransform::rot_z(angle_rad)`
/// (the zero terms of the general product add nothing to a finite value), at a third of the
/// arithmetic: the planner turns one prepared cloud to every gripper roll this way. A point
/// with an infinite coordinate may land differently than through the general product (which
/// turns it into NaN); give finite points.
pub fn build_grid_turned_into(
    points: &[[f32; 3]],
    angle_rad: f64,
    cfg: &GridConfig,
    out: &mut HeightGrid,
) {
    // The same cosine and sine as RigidTransform::rot_z.
    let (s, c) = angle_rad.sin_cos();
    build_mapped_into(points, Mapping::TurnZ { c, s }, cfg, out);
}

/// How points reach the grid frame.
#[derive(Clone, Copy)]
enum Mapping<'a> {
    /// Already there.
    Identity,
    /// Through a rigid transform.
    Rigid(&'a RigidTransform),
    /// Turned about z by the angle with this cosine and sine.
    TurnZ { c: f64, s: f64 },
}

fn build_mapped_into(
    points: &[[f32; 3]],
    transform: Mapping<'_>,
    cfg: &GridConfig,
    out: &mut HeightGrid,
) {
    bin_points_into(points.len(), cfg, out, |range, cells| {
        bin_any(&points[range], transform, cfg, cells)
    });
}

/// Resets `out` to `cfg`'s grid with every cell empty, bins `n_points` points into its cells
/// with `bin_range(range of the points, cells)`, and fills the cells left empty. The one driver
/// of every binning (this module's and [`crate::turned`]'s): clouds of at least
/// [`PARALLEL_MIN_POINTS`] are binned in two halves on rayon's pool, merged by max, which gives
/// the same cells as one pass (max is order-free), whatever the number of threads.
pub(crate) fn bin_points_into<B>(
    n_points: usize,
    cfg: &GridConfig,
    out: &mut HeightGrid,
    bin_range: B,
) where
    B: Fn(std::ops::Range<usize>, &mut Vec<f32>) + Sync,
{
    out.rows = cfg.rows;
    out.cols = cfg.cols;
    out.resolution_m = cfg.resolution_m;
    out.cells.clear();
    out.cells.reserve(cfg.rows * cfg.cols + 1);
    out.cells.resize(cfg.rows * cfg.cols, f32::NEG_INFINITY);
    if cfg.rows > 0 && cfg.cols > 0 {
        if n_points >= PARALLEL_MIN_POINTS {
            let half = n_points / 2;
            let mut scratch = SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
            scratch.clear();
            scratch.reserve(cfg.rows * cfg.cols + 1);
            scratch.resize(cfg.rows * cfg.cols, f32::NEG_INFINITY);
            let cells = &mut out.cells;
            rayon::join(
                || bin_range(0..half, cells),
                || bin_range(half..n_points, &mut scratch),
            );
            for (c, s) in out.cells.iter_mut().zip(scratch.iter()) {
                *c = c.max(*s);
            }
            SCRATCH.with(|s| *s.borrow_mut() = scratch);
        } else {
            bin_range(0..n_points, &mut out.cells);
        }
    }
    apply_fill(&mut out.cells, cfg.fill);
}

/// Clouds at least this large are binned in two halves in parallel.
pub const PARALLEL_MIN_POINTS: usize = 32_768;

thread_local! {
    /// The second half's cells, kept per thread so repeated builds do not allocate.
    static SCRATCH: std::cell::RefCell<Vec<f32>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn bin_any(points: &[[f32; 3]], transform: Mapping<'_>, cfg: &GridConfig, cells: &mut Vec<f32>) {
    // The same body, compiled with AVX2 when the CPU has it (about twice as fast: 4 doubles
    // per instruction instead of 2). No fused multiply-add is involved (Rust never fuses on
    // its own), so both builds compute bit-identical grids.
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the only requirement of `bin_any_avx2` is AVX2, checked just above.
        unsafe { bin_any_avx2(points, transform, cfg, cells) };
        return;
    }
    bin_any_body(points, transform, cfg, cells);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn bin_any_avx2(
    points: &[[f32; 3]],
    transform: Mapping<'_>,
    cfg: &GridConfig,
    cells: &mut Vec<f32>,
) {
    bin_any_body(points, transform, cfg, cells);
}

#[inline(always)]
fn bin_any_body(
    points: &[[f32; 3]],
    transform: Mapping<'_>,
    cfg: &GridConfig,
    cells: &mut Vec<f32>,
) {
    match transform {
        Mapping::Identity => bin(points, cfg, cells, |p| p),
        Mapping::TurnZ { c, s } => bin(points, cfg, cells, move |p| {
            let (x, y) = (p[0] as f64, p[1] as f64);
            [(c * x + -s * y) as f32, (s * x + c * y) as f32, p[2]]
        }),
        Mapping::Rigid(t) => {
            let r = t.rotation;
            let tr = t.translation;
            bin(points, cfg, cells, move |p| {
                let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
                // The same operations, in the same order, as RigidTransform::apply_f32.
                [
                    (r[0][0] * x + r[0][1] * y + r[0][2] * z + tr[0]) as f32,
                    (r[1][0] * x + r[1][1] * y + r[1][2] * z + tr[1]) as f32,
                    (r[2][0] * x + r[2][1] * y + r[2][2] * z + tr[2]) as f32,
                ]
            })
        }
    }
}

/// Points per block: the arithmetic of a block runs as a straight loop the compiler vectorises,
/// then the block's cells are updated.
pub(crate) const BLOCK: usize = 256;

#[inline(always)]
fn bin<F: Fn([f32; 3]) -> [f32; 3]>(
    points: &[[f32; 3]],
    cfg: &GridConfig,
    cells: &mut Vec<f32>,
    f: F,
) {
    let dump = cfg.rows * cfg.cols;
    cells.push(f32::NEG_INFINITY);
    let Some(binner) = Binner::new(cfg) else {
        cells.truncate(dump);
        return;
    };
    let mut ks = [0u32; BLOCK];
    let mut zs = [0f32; BLOCK];
    for chunk in points.chunks(BLOCK) {
        for ((&p, k), z) in chunk.iter().zip(ks.iter_mut()).zip(zs.iter_mut()) {
            let q = f(p);
            *k = binner.cell(q[0], q[1]);
            *z = q[2];
        }
        for (&k, &z) in ks.iter().zip(zs.iter()).take(chunk.len()) {
            // `max` ignores a NaN z.
            cells[k as usize] = cells[k as usize].max(z);
        }
    }
    cells.truncate(dump);
}

/// The binning rule of the module docs for one grid: the number of the cell of a point in the
/// grid frame, `row * cols + col`, or of the "dump" cell `rows * cols` for a point outside the
/// grid. The one copy of the rule, for every binning loop (this module's and
/// [`crate::turned`]'s).
///
/// Branch-free: a point outside goes to the extra dump cell the loops put after the grid's and
/// remove afterwards (inside/outside is unpredictable for real clouds, and a mispredicted
/// branch costs more than binning a point). Cell numbers are `u32` (a valid grid has at most
/// 4096 x 4096 cells): 32-bit conversions and products vectorise, 64-bit ones do not (SSE2 has
/// no f64 -> u64 conversion).
#[derive(Clone, Copy)]
pub(crate) struct Binner {
    inv_res: f64,
    rows: f64,
    cols: f64,
    half_rows: f64,
    half_cols: f64,
    cols32: u32,
    dump32: u32,
}

impl Binner {
    /// The rule of `cfg`'s grid; `None` for a grid too large for `u32` cell numbers or `i32`
    /// rows and columns (invalid, so it stays all fill values, as documented).
    #[inline(always)]
    pub(crate) fn new(cfg: &GridConfig) -> Option<Binner> {
        i32::try_from(cfg.rows).ok()?;
        i32::try_from(cfg.cols).ok()?;
        let (rows, cols) = (cfg.rows as f64, cfg.cols as f64);
        Some(Binner {
            inv_res: 1.0 / cfg.resolution_m,
            rows,
            cols,
            half_rows: rows / 2.0,
            half_cols: cols / 2.0,
            cols32: u32::try_from(cfg.cols).ok()?,
            dump32: u32::try_from(cfg.rows * cfg.cols).ok()?,
        })
    }

    /// The cell of the grid-frame point `(x, y)`.
    #[inline(always)]
    pub(crate) fn cell(&self, x: f32, y: f32) -> u32 {
        let tx = x as f64 * self.inv_res + self.half_rows;
        let ty = y as f64 * self.inv_res + self.half_cols;
        let inside = (tx > 0.0) & (tx < self.rows) & (ty > 0.0) & (ty < self.cols);
        // Inside the grid tx, ty are positive and below rows, cols, so truncation is floor and
        // the cell number is exact; outside, the wrapped value is never used. Clamped first
        // (a NaN to 0), the truncations cannot overflow `i32` (`new` checks rows and cols), so
        // they need not saturate: a saturating `as` is converted lane by lane, this one a whole
        // vector at once (the binning loops' hot spot).
        let floor = |t: f64, limit: f64| {
            // SAFETY: `t.max(0.0).min(limit)` is finite and in 0..=limit <= i32::MAX.
            unsafe { t.max(0.0).min(limit).to_int_unchecked::<i32>() as u32 }
        };
        let cell = floor(tx, self.rows)
            .wrapping_mul(self.cols32)
            .wrapping_add(floor(ty, self.cols));
        if inside {
            cell
        } else {
            self.dump32
        }
    }
}

/// Replaces the "empty" marker (negative infinity) by the fill value.
pub(crate) fn apply_fill(cells: &mut [f32], fill: Fill) {
    let value = match fill {
        Fill::Zero => 0.0,
        Fill::Nan => f32::NAN,
        Fill::Value(v) => v,
        Fill::Min => {
            let m = cells
                .iter()
                .copied()
                .filter(|v| *v != f32::NEG_INFINITY)
                .fold(f32::INFINITY, f32::min);
            if m == f32::INFINITY {
                0.0
            } else {
                m
            }
        }
    };
    for c in cells.iter_mut() {
        if *c == f32::NEG_INFINITY {
            *c = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 4 x 4 cells of 0.25 m: the grid covers -0.5 < x, y < 0.5; every number here is exact.
    fn cfg4() -> GridConfig {
        GridConfig::square(4, 0.25)
    }

    #[test]
    fn known_cells_by_hand() {
        let pts = [
            [-0.4, -0.4, 1.0], // (0, 0)
            [0.1, 0.3, 2.0],   // (2, 3)
            [0.1, 0.3, 1.5],   // same cell, lower: ignored
            [0.4, -0.1, -0.5], // (3, 1): a negative height is kept (it is the highest)
            [0.2, -0.2, 0.25], // (2, 1)
        ];
        let g = build_grid(&pts, &cfg4());
        let mut want = vec![0.0f32; 16];
        want[0] = 1.0;
        want[2 * 4 + 3] = 2.0;
        want[3 * 4 + 1] = -0.5;
        want[2 * 4 + 1] = 0.25;
        assert_eq!(g.cells, want);
        assert_eq!((g.rows, g.cols, g.resolution_m), (4, 4, 0.25));
    }

    #[test]
    fn inner_borders_go_to_the_higher_cell() {
        // x = -0.25, 0, 0.25 are the inner borders between rows 0|1, 1|2, 2|3.
        let pts = [
            [-0.25, 0.1, 1.0], // row 1, col 2
            [0.0, 0.1, 2.0],   // row 2, col 2
            [0.25, 0.1, 3.0],  // row 3, col 2
            [0.1, -0.25, 4.0], // row 2, col 1
            [0.1, 0.0, 5.0],   // row 2, col 2 -> 5 beats 2
            [-0.1, 0.25, 6.0], // row 1, col 3
        ];
        let g = build_grid(&pts, &cfg4());
        assert_eq!(g.get(1, 2), 1.0);
        assert_eq!(g.get(2, 2), 5.0);
        assert_eq!(g.get(3, 2), 3.0);
        assert_eq!(g.get(2, 1), 4.0);
        assert_eq!(g.get(1, 3), 6.0);
        assert_eq!(g.cells.iter().filter(|v| **v != 0.0).count(), 5);
    }

    #[test]
    fn the_outer_bound_is_strict_on_both_sides() {
        let on_bound = [
            [-0.5, 0.0, 1.0],
            [0.5, 0.0, 1.0],
            [0.0, -0.5, 1.0],
            [0.0, 0.5, 1.0],
            [0.5, 0.5, 1.0],
            [-0.5, -0.5, 1.0],
        ];
        let g = build_grid(&on_bound, &cfg4());
        assert!(g.cells.iter().all(|v| *v == 0.0), "{:?}", g.cells);
        // Just inside: the largest f32 below 0.5 and the smallest above -0.5.
        let inside_hi = 0.5f32 - f32::EPSILON / 4.0;
        let inside_lo = -0.5f32 + f32::EPSILON / 4.0;
        assert!(inside_hi < 0.5 && inside_lo > -0.5);
        let g = build_grid(
            &[[inside_hi, inside_lo, 1.0], [inside_lo, inside_hi, 2.0]],
            &cfg4(),
        );
        assert_eq!(g.get(3, 0), 1.0);
        assert_eq!(g.get(0, 3), 2.0);
    }

    #[test]
    fn decimal_resolution_follows_the_f32_value() {
        // 14 x 14 of 1 cm: x = 0 is the border of rows 6|7 (exact): row 7.
        let cfg = GridConfig::default();
        let g = build_grid(&[[0.0, 0.0, 0.5]], &cfg);
        assert_eq!(g.get(7, 7), 0.5);
        // 0.03f32 = 0.029999999329..., just below the 9|10 border at 0.03: row 9.
        // 0.05f32 = 0.050000000745..., just above the 11|12 border: row 12.
        let g = build_grid(&[[0.03, 0.05, 0.5]], &cfg);
        assert_eq!(g.get(9, 12), 0.5);
        // 0.07f32 = 0.0700000003 is outside (> 0.07), -0.0699999f32 inside at row 0.
        let g = build_grid(&[[0.07, 0.0, 0.5], [-0.069999, 0.0, 0.25]], &cfg);
        assert_eq!(g.get(0, 7), 0.25);
        assert_eq!(g.cells.iter().filter(|v| **v != 0.0).count(), 1);
    }

    #[test]
    fn non_square_grids_use_rows_for_x_and_cols_for_y() {
        let cfg = GridConfig {
            rows: 2,
            cols: 6,
            resolution_m: 0.5,
            fill: Fill::Zero,
        };
        // x in (-0.5, 0.5), y in (-1.5, 1.5)
        let g = build_grid(
            &[[0.25, -1.25, 1.0], [-0.25, 1.4, 2.0], [0.6, 0.0, 9.0]],
            &cfg,
        );
        assert_eq!(g.get(1, 0), 1.0);
        assert_eq!(g.get(0, 5), 2.0);
        assert_eq!(g.cells.iter().filter(|v| **v != 0.0).count(), 2);
    }

    #[test]
    fn fill_policies() {
        let pts = [[0.1, 0.1, 0.5], [-0.3, -0.3, 0.2]];
        let mut cfg = cfg4();
        cfg.fill = Fill::Nan;
        let g = build_grid(&pts, &cfg);
        assert_eq!(g.cells.iter().filter(|v| v.is_nan()).count(), 14);
        assert_eq!(g.get(2, 2), 0.5);
        cfg.fill = Fill::Min;
        let g = build_grid(&pts, &cfg);
        assert_eq!(g.get(3, 3), 0.2);
        assert_eq!(g.get(0, 0), 0.2);
        assert_eq!(build_grid(&[], &cfg).cells, vec![0.0; 16]);
        cfg.fill = Fill::Value(-1.0);
        let g = build_grid(&pts, &cfg);
        assert_eq!(g.get(1, 3), -1.0);
        assert_eq!(g.get(2, 2), 0.5);
    }

    #[test]
    fn nan_points_are_skipped_and_bad_configs_do_not_panic() {
        let pts = [
            [f32::NAN, 0.1, 1.0],
            [0.1, f32::NAN, 1.0],
            [0.1, 0.1, f32::NAN],
        ];
        assert!(build_grid(&pts, &cfg4()).cells.iter().all(|v| *v == 0.0));
        let bad = GridConfig { rows: 0, ..cfg4() };
        assert!(build_grid(&pts, &bad).cells.is_empty());
        let bad = GridConfig {
            resolution_m: 0.0,
            ..cfg4()
        };
        assert!(build_grid(&[[0.1, 0.1, 1.0]], &bad)
            .cells
            .iter()
            .all(|v| *v == 0.0));
    }

    #[test]
    fn fused_transform_equals_transform_then_bin() {
        use topograsp_cloud::{frames::GraspFrame, Cloud};
        let mut pts = Vec::new();
        let mut s = 12345u64;
        for _ in 0..5000 {
            let mut r = || {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 33) as f64 / (1u64 << 31) as f64) as f32
            };
            pts.push([r() * 0.6 - 0.3 + 0.4, r() * 0.6 - 0.3 - 0.2, r() * 0.2]);
        }
        let frame = GraspFrame {
            centre_m: [0.41, -0.18, 0.0],
            approach: [0.2, -0.1, 1.0],
            z_offset_m: 0.15,
            roll_rad: 0.7,
        };
        let t = frame.grasp_from_input();
        let cfg = GridConfig::square(56, 0.01);
        let fused = build_grid_transformed(&pts, &t, &cfg);
        let moved = Cloud::from_points(pts.clone()).transformed(&t);
        let plain = build_grid(&moved.points, &cfg);
        assert_eq!(fused, plain);
        assert!(fused.cells.iter().filter(|v| **v != 0.0).count() > 1000);
        // Large clouds are binned in two parallel halves: same cells as a plain loop.
        let big: Vec<[f32; 3]> = (0..8).flat_map(|_| pts.iter().copied()).collect();
        assert!(big.len() >= PARALLEL_MIN_POINTS);
        let par = build_grid_transformed(&big, &t, &cfg);
        let mut plain = vec![f32::NEG_INFINITY; 56 * 56];
        for &p in &big {
            let q = t.apply_f32(p);
            let (i, j) = (
                (q[0] as f64 / 0.01 + 28.0).floor(),
                (q[1] as f64 / 0.01 + 28.0).floor(),
            );
            if q[0].abs() < 0.28 && q[1].abs() < 0.28 {
                let k = i as usize * 56 + j as usize;
                plain[k] = plain[k].max(q[2]);
            }
        }
        plain
            .iter_mut()
            .filter(|v| **v == f32::NEG_INFINITY)
            .for_each(|v| *v = 0.0);
        assert_eq!(par.cells, plain);
        assert_eq!(par, fused);
        // The baseline build of the binning loop gives the cells of the dispatched one (AVX2
        // on most x86-64 machines).
        for map in [Mapping::Rigid(&t), Mapping::TurnZ { c: 0.6, s: -0.8 }] {
            let mut a = vec![f32::NEG_INFINITY; 56 * 56];
            let mut b = a.clone();
            bin_any(&pts, map, &cfg, &mut a);
            bin_any_body(&pts, map, &cfg, &mut b);
            assert_eq!(a, b);
        }
        // Turning about z (the planner's rolls) equals the general product with rot_z, for
        // small and large (parallel) clouds, at angles whose sine or cosine is 0 or negative.
        for angle in [0.0, 0.7, std::f64::consts::FRAC_PI_2, 2.9, -1.1] {
            let rz = RigidTransform::rot_z(angle);
            for p in [&pts, &big] {
                let mut turned = HeightGrid::zeros(0, 0, 1.0);
                build_grid_turned_into(p, angle, &cfg, &mut turned);
                assert_eq!(
                    turned,
                    build_grid_transformed(p, &rz, &cfg),
                    "angle {angle}"
                );
            }
        }
        // Reusing a buffer gives the same grid.
        let mut buf = HeightGrid::zeros(3, 3, 1.0);
        build_grid_into(&pts, Some(&t), &cfg, &mut buf);
        assert_eq!(buf, fused);
    }
}
