//! Fast extraction: a feature set compiled into a flat program of rectangle ops and ring reads.
//!
//! Every window is evaluated the same way, wherever it comes from (a grid dataset, one position
//! of a large grid, an integral image): its 196 heights are copied into a local buffer, a local
//! 15 x 15 summed-area table is built from them when the set has HAF/SHAF features, and the
//! ring statistics (sum, weighted sum, max, min per ring) are gathered once when it has circle
//! features. A rectangle sum is then four loads from a fixed-size table by `u8` offsets, and
//! a circle feature a few operations on the ring statistics. Nothing is allocated per window or
//! per feature; outputs go into caller-provided contiguous rows.
//!
//! Heights are `f32`; sums are accumulated in `f64`, which holds the sum of 196 `f32` heights
//! of ordinary magnitude exactly, so a rectangle sum equals the plain cell-by-cell sum.

use crate::circles::{rings, RINGS};
use crate::defs::{FeatureDef, NamedFeature};
use crate::WINDOW;

/// Cells of a window.
pub const CELLS: usize = WINDOW * WINDOW;
/// Side of the local summed-area table.
const P: usize = WINDOW + 1;

#[derive(Debug, Clone, Copy)]
struct RegionOp {
    /// Offsets into the local table: `+c[0] - c[1] - c[2] + c[3]`.
    c: [u8; 4],
    weight: f64,
}

#[derive(Debug, Clone, Copy)]
enum Instr {
    Haf { start: u32, end: u32 },
    Shaf { start: u32 },
    Cf(u8),
    Dicf(u8),
    Bcf(u8),
}

/// A compiled feature set.
#[derive(Debug, Clone)]
pub(crate) struct Program {
    instrs: Vec<Instr>,
    regions: Vec<RegionOp>,
    needs_table: bool,
    /// Rings whose statistics are needed (max radius + 1, or 0).
    rings_needed: usize,
    strict_shaf: bool,
}

/// Per-thread working memory for one window (on the stack, reused).
pub(crate) struct Scratch {
    pub(crate) cells: [f64; CELLS],
    table: [f64; 256],
    sum: [f64; RINGS],
    wsum: [f64; RINGS],
    max: [f64; RINGS],
    min: [f64; RINGS],
}

impl Scratch {
    pub(crate) fn new() -> Self {
        Scratch {
            cells: [0.0; CELLS],
            table: [0.0; 256],
            sum: [0.0; RINGS],
            wsum: [0.0; RINGS],
            max: [0.0; RINGS],
            min: [0.0; RINGS],
        }
    }
}

fn region_op(r: &crate::Region) -> RegionOp {
    let (x1, x2, y1, y2) = (r.x1 as usize, r.x2 as usize, r.y1 as usize, r.y2 as usize);
    RegionOp {
        c: [
            ((x2 + 1) * P + y2 + 1) as u8,
            (x1 * P + y2 + 1) as u8,
            ((x2 + 1) * P + y1) as u8,
            (x1 * P + y1) as u8,
        ],
        weight: r.weight,
    }
}

impl Program {
    /// Compiles checked definitions. `strict_shaf` = haf_grasping's mode: SHAF rule GDiff > 0
    /// and a HAF's 4th region ignored.
    pub(crate) fn compile(features: &[NamedFeature], strict_shaf: bool) -> Program {
        let mut instrs = Vec::with_capacity(features.len());
        let mut regions = Vec::new();
        let mut needs_table = false;
        let mut rings_needed = 0usize;
        for f in features {
            let ins = match &f.def {
                FeatureDef::Haf { regions: rs } => {
                    needs_table = true;
                    let start = regions.len() as u32;
                    // haf_grasping never stores a 4th weight: in its mode a 4th region is ignored.
                    let n = if strict_shaf {
                        rs.len().min(3)
                    } else {
                        rs.len()
                    };
                    regions.extend(rs[..n].iter().map(region_op));
                    Instr::Haf {
                        start,
                        end: regions.len() as u32,
                    }
                }
                FeatureDef::Shaf { regions: rs } => {
                    needs_table = true;
                    let start = regions.len() as u32;
                    regions.extend(rs.iter().map(region_op));
                    Instr::Shaf { start }
                }
                FeatureDef::Cf { radius } => {
                    rings_needed = rings_needed.max(*radius as usize + 1);
                    Instr::Cf(*radius)
                }
                FeatureDef::Dicf { radius } => {
                    // I_r uses rings 0..r-1 only.
                    rings_needed = rings_needed.max(*radius as usize);
                    Instr::Dicf(*radius)
                }
                FeatureDef::Bcf { radius } => {
                    rings_needed = rings_needed.max(*radius as usize + 1);
                    Instr::Bcf(*radius)
                }
            };
            instrs.push(ins);
        }
        Program {
            instrs,
            regions,
            needs_table,
            rings_needed,
            strict_shaf,
        }
    }

    /// Evaluates the window whose heights are in `s.cells` into `out` (`out.len() == len()`).
    #[inline]
    pub(crate) fn eval(&self, s: &mut Scratch, out: &mut [f64]) {
        assert_eq!(out.len(), self.instrs.len(), "output row length");
        if self.needs_table {
            // Same accumulation order as `topograsp_grid::IntegralImage`.
            for b in 0..P {
                s.table[b] = 0.0;
            }
            for a in 0..WINDOW {
                let mut row_sum = 0.0f64;
                s.table[(a + 1) * P] = 0.0;
                for b in 0..WINDOW {
                    row_sum += s.cells[a * WINDOW + b];
                    s.table[(a + 1) * P + b + 1] = s.table[a * P + b + 1] + row_sum;
                }
            }
        }
        if self.rings_needed > 0 {
            let rt = rings();
            for r in 0..self.rings_needed {
                let (mut sum, mut wsum) = (0.0f64, 0.0f64);
                let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
                for rc in rt.ring(r) {
                    let h = s.cells[rc.cell as usize];
                    sum += h;
                    wsum += rc.bcf_weight * h;
                    max = max.max(h);
                    min = min.min(h);
                }
                s.sum[r] = sum;
                s.wsum[r] = wsum;
                s.max[r] = max;
                s.min[r] = min;
            }
        }
        let t = &s.table;
        let rsum = |op: &RegionOp| -> f64 {
            t[op.c[0] as usize] - t[op.c[1] as usize] - t[op.c[2] as usize] + t[op.c[3] as usize]
        };
        for (o, ins) in out.iter_mut().zip(&self.instrs) {
            *o = match *ins {
                Instr::Haf { start, end } => {
                    let mut v = 0.0;
                    for op in &self.regions[start as usize..end as usize] {
                        v += op.weight * rsum(op);
                    }
                    v
                }
                Instr::Shaf { start } => {
                    let ops = &self.regions[start as usize..start as usize + 3];
                    let first = ops[0].weight * rsum(&ops[0]);
                    let mid = ops[1].weight * rsum(&ops[1]);
                    let last = ops[2].weight * rsum(&ops[2]);
                    let gdiff = mid - first.max(last);
                    let ok = if self.strict_shaf {
                        mid > first && mid > last
                    } else {
                        gdiff >= 0.0
                    };
                    if ok {
                        gdiff
                    } else {
                        -1.0
                    }
                }
                Instr::Cf(r) => {
                    let r = r as usize;
                    let rt = rings();
                    let border = s.sum[r] / rt.count(r) as f64;
                    let inside = if r == 0 {
                        0.0
                    } else {
                        let mut sum = 0.0;
                        for k in 0..r {
                            sum += s.sum[k];
                        }
                        sum / rt.starts[r] as f64
                    };
                    border - inside
                }
                Instr::Dicf(r) => {
                    let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
                    for k in 0..r as usize {
                        max = max.max(s.max[k]);
                        min = min.min(s.min[k]);
                    }
                    max - min
                }
                Instr::Bcf(r) => s.wsum[r as usize] / rings().bcf_weight_sums[r as usize],
            };
        }
    }
}

/// Copies the 14 x 14 window at (`top`, `left`) of a row-major `f32` grid with `cols` columns.
#[inline]
pub(crate) fn load_window(
    cells: &[f32],
    cols: usize,
    top: usize,
    left: usize,
    out: &mut [f64; CELLS],
) {
    for a in 0..WINDOW {
        let src = &cells[(top + a) * cols + left..(top + a) * cols + left + WINDOW];
        let dst = &mut out[a * WINDOW..(a + 1) * WINDOW];
        for (d, &h) in dst.iter_mut().zip(src) {
            *d = h as f64;
        }
    }
}
