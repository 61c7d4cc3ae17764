//! One cloud binned at many turns about z (the planner's gripper rolls, issue 21): the points
//! are kept as columns (x and y already in `f64`, z in `f32`) so each turn's arithmetic runs on
//! contiguous lanes (AVX-512 or AVX2, chosen at run time) instead of unpacking `[f32; 3]`
//! triples, with exactly the operations of [`crate::build_grid_turned_into`]: the same cells,
//! bit for bit (tested against it). The binning rule and the driver around it (the two
//! parallel halves, the fill) are `build.rs`'s, shared.

use std::ops::Range;

use crate::build::{bin_points_into, Binner, BLOCK};
use crate::{GridConfig, HeightGrid};

/// A cloud's points as columns, for binning it at many turns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TurnablePoints {
    /// x of each point, as `f64` (exactly the `f32` value).
    pub xs: Vec<f64>,
    /// y of each point, as `f64`.
    pub ys: Vec<f64>,
    /// z of each point.
    pub zs: Vec<f32>,
}

impl TurnablePoints {
    /// The columns of `points` (in their order).
    pub fn new(points: &[[f32; 3]]) -> Self {
        TurnablePoints {
            xs: points.iter().map(|p| p[0] as f64).collect(),
            ys: points.iter().map(|p| p[1] as f64).collect(),
            zs: points.iter().map(|p| p[2]).collect(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.zs.len()
    }

    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.zs.is_empty()
    }

    /// The points of `range` of [`Self::cols`].
    fn range(&self, range: Range<usize>) -> Cols<'_> {
        let c = self.cols();
        Cols {
            xs: &c.xs[range.clone()],
            ys: &c.ys[range.clone()],
            zs: &c.zs[range],
        }
    }

    fn cols(&self) -> Cols<'_> {
        let n = self.len().min(self.xs.len()).min(self.ys.len());
        Cols {
            xs: &self.xs[..n],
            ys: &self.ys[..n],
            zs: &self.zs[..n],
        }
    }
}

/// The columns of the points in iterator order: a filtered cloud goes straight into columns,
/// without a list of the kept points first.
impl FromIterator<[f32; 3]> for TurnablePoints {
    fn from_iter<I: IntoIterator<Item = [f32; 3]>>(points: I) -> Self {
        let mut c = TurnablePoints::default();
        for p in points {
            c.xs.push(p[0] as f64);
            c.ys.push(p[1] as f64);
            c.zs.push(p[2]);
        }
        c
    }
}

#[derive(Clone, Copy)]
struct Cols<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    zs: &'a [f32],
}

/// [`crate::build_grid_turned_into`] of the points `pts` (the same grid, bit for bit, split
/// into the same two halves on rayon's pool for large clouds).
pub fn build_grid_turned_columns_into(
    pts: &TurnablePoints,
    angle_rad: f64,
    cfg: &GridConfig,
    out: &mut HeightGrid,
) {
    // The same cosine and sine as RigidTransform::rot_z.
    let (s, c) = angle_rad.sin_cos();
    bin_points_into(pts.cols().zs.len(), cfg, out, |range, cells| {
        bin_cols(pts.range(range), c, s, cfg, cells)
    });
}

fn bin_cols(p: Cols<'_>, c: f64, s: f64, cfg: &GridConfig, cells: &mut Vec<f32>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the only requirement of `bin_cols_avx512` is AVX-512F, checked.
            unsafe { bin_cols_avx512(p, c, s, cfg, cells) };
            return;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the only requirement of `bin_cols_avx2` is AVX2, checked.
            unsafe { bin_cols_avx2(p, c, s, cfg, cells) };
            return;
        }
    }
    bin_cols_body(p, c, s, cfg, cells);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn bin_cols_avx512(p: Cols<'_>, c: f64, s: f64, cfg: &GridConfig, cells: &mut Vec<f32>) {
    bin_cols_body(p, c, s, cfg, cells);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn bin_cols_avx2(p: Cols<'_>, c: f64, s: f64, cfg: &GridConfig, cells: &mut Vec<f32>) {
    bin_cols_body(p, c, s, cfg, cells);
}

/// The loop of `build.rs`'s `bin` with the `TurnZ` mapping, on columns.
#[inline(always)]
fn bin_cols_body(p: Cols<'_>, c: f64, s: f64, cfg: &GridConfig, cells: &mut Vec<f32>) {
    let dump = cfg.rows * cfg.cols;
    cells.push(f32::NEG_INFINITY);
    let Some(binner) = Binner::new(cfg) else {
        cells.truncate(dump);
        return;
    };
    let mut ks = [0u32; BLOCK];
    for ((xs, ys), zs) in
        p.xs.chunks(BLOCK)
            .zip(p.ys.chunks(BLOCK))
            .zip(p.zs.chunks(BLOCK))
    {
        for ((&x, &y), k) in xs.iter().zip(ys).zip(ks.iter_mut()) {
            *k = binner.cell((c * x + -s * y) as f32, (s * x + c * y) as f32);
        }
        for (&k, &z) in ks.iter().zip(zs) {
            cells[k as usize] = cells[k as usize].max(z);
        }
    }
    cells.truncate(dump);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::build_grid_turned_into;

    #[test]
    fn collected_columns_equal_the_columns_of_the_list() {
        let pts = [
            [0.5f32, -0.25, 1.0],
            [f32::NAN, 3.0, -0.0],
            [1e-30, 2.5, 7.0],
        ];
        let (got, want): (TurnablePoints, _) =
            (pts.iter().copied().collect(), TurnablePoints::new(&pts));
        let bits64 = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let bits32 = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits64(&got.xs), bits64(&want.xs));
        assert_eq!(bits64(&got.ys), bits64(&want.ys));
        assert_eq!(bits32(&got.zs), bits32(&want.zs));
        assert_eq!(got.len(), 3);
    }

    #[test]
    fn the_same_cells_as_turning_the_triples() {
        // A spiral of points with heights of both signs, NaN and infinite heights, points on
        // cell borders and outside the grid; small (one pass) and large (two halves) clouds.
        for n in [1000usize, 70_000] {
            let mut pts = Vec::with_capacity(n);
            for k in 0..n {
                let a = k as f32 * 0.0137;
                let r = (k % 997) as f32 * 0.0004;
                let z = match k % 11 {
                    0 => f32::NAN,
                    1 => -0.25,
                    2 => f32::INFINITY,
                    _ => (k % 37) as f32 * 0.003,
                };
                pts.push([r * a.cos(), r * a.sin(), z]);
            }
            pts.push([0.03, -0.28, 1.0]);
            pts.push([0.5, 0.0, 2.0]);
            let cols = TurnablePoints::new(&pts);
            for cfg in [GridConfig::square(56, 0.01), GridConfig::square(13, 0.037)] {
                for deg in [0.0f64, 15.0, 90.0, 135.0, 165.0, -33.0] {
                    let mut want = HeightGrid::zeros(0, 0, 0.01);
                    build_grid_turned_into(&pts, deg.to_radians(), &cfg, &mut want);
                    let mut got = HeightGrid::zeros(3, 3, 0.5);
                    build_grid_turned_columns_into(&cols, deg.to_radians(), &cfg, &mut got);
                    let wb: Vec<u32> = want.cells.iter().map(|v| v.to_bits()).collect();
                    let gb: Vec<u32> = got.cells.iter().map(|v| v.to_bits()).collect();
                    assert_eq!((got.rows, got.cols), (want.rows, want.cols));
                    assert_eq!(gb, wb, "{n} points, {deg} degrees");
                }
            }
        }
    }
}
