//! haf_grasping's own height grid and integral image, in its `f32` arithmetic, for
//! `--haf-grasping-compat`.
//!
//! topograsp's binning ([`crate::build`]) works in `f64` on any grid; haf_grasping's server
//! bins into a fixed 56 x 56 grid of 1 cm cells in `f32`, and the two disagree on points that
//! lie on (or within a rounding of) a cell border:
//!
//! * a point of the grasp frame is kept when `-0.28f < x < 0.28f` (likewise y), where
//!   `0.28f = (float)((0.5 * 56.0f) / 100.0)`, and lands in row
//!   `floor(100 * (x - (-0.28f)))`, every operation in `f32`. So x = -0.2 goes to row 8
//!   (`-0.2f + 0.28f` = 0.0799999982, times 100 rounds to 8.0f), where the `f64` rule gives
//!   row 7 (`-0.2f` is -0.200000003, so x + 0.28 = 0.079999997 < 0.08);
//! * every cell starts at -1, keeps the highest z of its points, and a cell still below -0.99
//!   afterwards becomes 0 (an empty cell, or one whose points all lie below -0.99 m);
//! * the integral image is OpenCV's `integral` in `f64` over the `f32` heights (the same sums,
//!   in the same order, as [`IntegralImage`]), stored into a `float` table; region sums are
//!   then differences of those rounded `f32` prefix sums, computed in `f32` as
//!   `((s[x2+1][y2+1] - s[x1][y2+1]) - s[x2+1][y1]) + s[x1][y1]`. Prefix sums of a whole
//!   56 x 56 grid reach hundreds, so a region sum carries errors of a few 1e-6 m: on a flat
//!   region of equal heights the middle of three equal strips can come out an ulp larger than
//!   its neighbours, which haf_grasping's strict SHAF comparison then sees.

use topograsp_cloud::frames::HafGraspTransform;

use crate::{HeightGrid, IntegralImage};

/// Cells per side of haf_grasping's grid (`#define HEIGHT 56`, `WIDTH 56`).
pub const HAF_GRID_SIDE: usize = 56;

/// haf_grasping's half extent of the grid, metres, as `f32`:
/// `float r_row_m = (0.5 * (float)nr_rows) / 100.0`.
pub fn haf_half_extent_m() -> f32 {
    (0.5 * HAF_GRID_SIDE as f32 as f64 / 100.0) as f32
}

/// The row (or column) haf_grasping bins a grasp-frame coordinate into, or `None` outside
/// `-0.28f < v < 0.28f` (a NaN is outside): `floor(100 * (v - (-0.28f)))` in `f32`.
#[inline]
pub fn haf_cell(v: f32) -> Option<usize> {
    let r = haf_half_extent_m();
    if v > -r && v < r {
        let t = 100.0f32 * (v - (-r));
        // t > 0 as v > -r, so truncation is `floor`; t < 56 as no f32 below 0.28f reaches
        // 0.56f when added to it (the sum rounds to even, 0.55999994). The clamp only keeps
        // the index in bounds.
        Some((t as usize).min(HAF_GRID_SIDE - 1))
    } else {
        None
    }
}

/// Builds haf_grasping's 56 x 56 height grid (1 cm cells) of `points` (input frame) moved
/// into the grasp frame by `to_grasp`, into `out` (its buffer reused): every cell starts at
/// -1, keeps the highest z, and a cell below -0.99 afterwards becomes 0.
pub fn build_haf_grid_into(
    points: &[[f32; 3]],
    to_grasp: &HafGraspTransform,
    out: &mut HeightGrid,
) {
    // The same body, compiled with AVX2 when the CPU has it (8 floats per instruction). No
    // fused multiply-add is involved (Rust never fuses on its own), so both builds compute
    // bit-identical grids.
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the only requirement of `build_avx2` is AVX2, checked just above.
        unsafe { build_avx2(points, to_grasp, out) };
        return;
    }
    build_body(points, to_grasp, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn build_avx2(points: &[[f32; 3]], to_grasp: &HafGraspTransform, out: &mut HeightGrid) {
    build_body(points, to_grasp, out);
}

#[inline(always)]
fn build_body(points: &[[f32; 3]], to_grasp: &HafGraspTransform, out: &mut HeightGrid) {
    let n = HAF_GRID_SIDE;
    out.rows = n;
    out.cols = n;
    out.resolution_m = 0.01;
    out.cells.clear();
    out.cells.resize(n * n, -1.0);
    // Blocks of points: the transform and cell numbers as a straight loop the compiler
    // vectorises (the same f32 operations as `haf_cell`), then the cells are updated; a point
    // outside the grid goes to one extra "dump" cell at the end, removed afterwards.
    const BLOCK: usize = 256;
    let dump = (n * n) as u32;
    out.cells.push(-1.0);
    let r = haf_half_extent_m();
    let mut ks = [0u32; BLOCK];
    let mut zs = [0f32; BLOCK];
    for chunk in points.chunks(BLOCK) {
        for ((p, k), z) in chunk.iter().zip(ks.iter_mut()).zip(zs.iter_mut()) {
            let q = to_grasp.apply(*p);
            let inside = (q[0] > -r) & (q[0] < r) & (q[1] > -r) & (q[1] < r);
            // As in `haf_cell`: positive inside, so truncation is floor.
            let i = ((100.0f32 * (q[0] - (-r))) as u32).min(n as u32 - 1);
            let j = ((100.0f32 * (q[1] - (-r))) as u32).min(n as u32 - 1);
            *k = if inside { i * n as u32 + j } else { dump };
            *z = q[2];
        }
        for (&k, &z) in ks.iter().zip(zs.iter()).take(chunk.len()) {
            // `if (height < pnt.z) height = pnt.z`: a NaN z never replaces a height.
            let c = &mut out.cells[k as usize];
            if *c < z {
                *c = z;
            }
        }
    }
    out.cells.truncate(n * n);
    for c in out.cells.iter_mut() {
        // `if (h < -0.99) h = 0`: the float promoted to double, compared with the double.
        if (*c as f64) < -0.99 {
            *c = 0.0;
        }
    }
}

/// haf_grasping's `float integralimageroll[57][57]`: the `f64` prefix sums of
/// [`IntegralImage`], each rounded to `f32`.
#[derive(Debug, Clone, PartialEq)]
pub struct HafIntegralImage {
    /// Rows of the source grid.
    pub rows: usize,
    /// Columns of the source grid.
    pub cols: usize,
    /// `(rows + 1) * (cols + 1)` prefix sums, row-major: `sums[i * (cols + 1) + j]` = sum of
    /// cells `0..i` x `0..j`.
    pub sums: Vec<f32>,
}

impl HafIntegralImage {
    /// The table of `grid`.
    pub fn new(grid: &HeightGrid) -> Self {
        let exact = IntegralImage::new(grid);
        HafIntegralImage {
            rows: exact.rows,
            cols: exact.cols,
            sums: exact.sums.iter().map(|&v| v as f32).collect(),
        }
    }

    /// Columns of the table (`cols + 1`).
    #[inline]
    pub fn stride(&self) -> usize {
        self.cols + 1
    }

    /// The sum of rows `x1..=x2`, columns `y1..=y2`, as haf_grasping computes it from its
    /// `f32` table: `((s[x2+1][y2+1] - s[x1][y2+1]) - s[x2+1][y1]) + s[x1][y1]` in `f32`.
    /// Requires `x1 <= x2 < rows` and `y1 <= y2 < cols`.
    #[inline]
    pub fn rect_sum(&self, x1: usize, x2: usize, y1: usize, y2: usize) -> f32 {
        let w = self.stride();
        let s = &self.sums;
        s[(x2 + 1) * w + y2 + 1] - s[x1 * w + y2 + 1] - s[(x2 + 1) * w + y1] + s[x1 * w + y1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_border_point_x_minus_0_2_lands_in_haf_grasping_s_row_8() {
        // -0.2f + 0.28f = 0.0799999982f (0.08f), times 100 = 7.99999982, which rounds to
        // 8.0f: row 8.
        let sum = std::hint::black_box(-0.2f32) + 0.28f32;
        assert_eq!(sum, 0.08f32);
        assert_eq!(100.0f32 * sum, 8.0f32);
        assert_eq!(haf_cell(-0.2), Some(8));
        // topograsp's f64 rule puts it in row 7: (-0.2f as f64) * 100 + 28 = 7.99999997.
        let g = crate::build_grid(&[[-0.2, 0.0, 0.5]], &crate::GridConfig::square(56, 0.01));
        assert_eq!(g.get(7, 28), 0.5);
        // Ends of the range: strict on both sides; the largest f32 below 0.28 is in row 55.
        let below = f32::from_bits(0.28f32.to_bits() - 1);
        assert_eq!(haf_cell(below), Some(55));
        assert_eq!(haf_cell(-below), Some(0));
        assert_eq!(haf_cell(0.28), None);
        assert_eq!(haf_cell(-0.28), None);
        assert_eq!(haf_cell(f32::NAN), None);
        assert_eq!(haf_cell(0.0), Some(28));
        assert_eq!(haf_half_extent_m(), 0.28f32);
    }

    #[test]
    fn haf_grid_keeps_the_highest_point_and_zeroes_cells_below_minus_0_99() {
        let to_grasp = HafGraspTransform::new([0.0; 3], [0.0, 0.0, 1.0], 0.0, 0.0);
        let pts = [
            [0.001, 0.001, 0.5],  // (28, 28)
            [0.002, 0.003, 0.7],  // (28, 28): higher
            [-0.2, 0.0, -0.5],    // (8, 28): a negative height is kept
            [0.1, 0.1, -0.995],   // (38, 38): below -0.99 -> 0
            [0.1, -0.1, -2.0],    // (38, 18): below the start value -1 -> 0
            [0.3, 0.0, 9.0],      // outside
            [0.0, 0.0, f32::NAN], // (28, 28): a NaN height changes nothing
        ];
        let mut g = HeightGrid::zeros(0, 0, 0.01);
        build_haf_grid_into(&pts, &to_grasp, &mut g);
        assert_eq!((g.rows, g.cols), (56, 56));
        assert_eq!(g.get(28, 28), 0.7);
        assert_eq!(g.get(8, 28), -0.5);
        assert_eq!(g.get(38, 38), 0.0);
        assert_eq!(g.get(38, 18), 0.0);
        assert_eq!(g.cells.iter().filter(|&&v| v != 0.0).count(), 2);
    }

    #[test]
    fn flat_region_sums_carry_haf_grasping_s_float_rounding() {
        // Every cell 0.15 (an empty table after the 0.15 m lift): the f32 table's region sums
        // are those of rounded prefix sums, not 0.15 x cells.
        let mut g = HeightGrid::zeros(56, 56, 0.01);
        g.cells.fill(0.15);
        let ii = HafIntegralImage::new(&g);
        let exact = IntegralImage::new(&g);
        for (a, b) in ii.sums.iter().zip(&exact.sums) {
            assert_eq!(*a, *b as f32);
        }
        // A 4 x 10 strip by hand: four f32 prefix sums, differences in f32.
        let (x1, x2, y1, y2) = (20usize, 23usize, 30usize, 39usize);
        let s = |i: usize, j: usize| exact.sums[i * 57 + j] as f32;
        let by_hand = s(x2 + 1, y2 + 1) - s(x1, y2 + 1) - s(x2 + 1, y1) + s(x1, y1);
        assert_eq!(ii.rect_sum(x1, x2, y1, y2), by_hand);
        // It is not 40 x 0.15f: the rounding shows.
        assert_ne!(by_hand, (40.0 * 0.15f32 as f64) as f32);
        assert!((by_hand as f64 - 40.0 * 0.15f32 as f64).abs() < 1e-4);
    }
    #[test]
    fn blockwise_binning_equals_the_point_by_point_rule() {
        // Points on a 0.5 mm lattice (borders everywhere) and off it, over and beyond the
        // grid, with a roll that is not a multiple of 90 degrees.
        let roll = HafGraspTransform::roll_angle_rad(3, 15);
        let t = HafGraspTransform::new([0.01, -0.02, 0.0], [0.0, 0.0, 1.0], 0.15, roll);
        let mut pts = Vec::new();
        let mut seed = 12345u64;
        for a in -700..700 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let z = (seed >> 40) as f32 / (1u64 << 24) as f32 * 0.2 - 0.05;
            pts.push([a as f32 * 0.0005, (a % 37) as f32 * 0.0005, z]);
            pts.push([
                (seed >> 20) as u16 as f32 * 1e-5 - 0.3,
                a as f32 * 0.0004,
                z,
            ]);
        }
        let mut g = HeightGrid::zeros(0, 0, 0.01);
        build_haf_grid_into(&pts, &t, &mut g);
        let mut want = vec![-1f32; 56 * 56];
        for p in &pts {
            let q = t.apply(*p);
            if let (Some(i), Some(j)) = (haf_cell(q[0]), haf_cell(q[1])) {
                if want[i * 56 + j] < q[2] {
                    want[i * 56 + j] = q[2];
                }
            }
        }
        for w in want.iter_mut() {
            if (*w as f64) < -0.99 {
                *w = 0.0;
            }
        }
        assert_eq!(g.cells, want);
        assert!(g.cells.iter().filter(|&&v| v != 0.0).count() > 500);
    }
}
