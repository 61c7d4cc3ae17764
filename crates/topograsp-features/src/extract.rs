//! Fast extraction: a feature set compiled into a flat program of rectangle ops and ring reads.
//!
//! Every window is evaluated the same way, wherever it comes from (a grid dataset, one position
//! of a large grid, an integral image): its 196 heights are copied into a local buffer, a local
//! 15 x 15 summed-area table is built from them when the set has HAF/SHAF features, and the
//! ring statistics (sum, weighted sum, max, min per ring) are gathered once when it has circle
//! features. A rectangle sum is then four loads from a fixed-size table by `u8` offsets, and
//! a circle feature a few operations on the ring statistics. Nothing is allocated per window or
//! per feature; outputs go into caller-provided contiguous rows. Batches of windows are
//! evaluated eight at a time, one window per vector lane, with the same arithmetic per lane
//! (`extract/lanes.rs`).
//!
//! Heights are `f32`; sums are accumulated in `f64`, which holds the sum of 196 `f32` heights
//! of ordinary magnitude exactly, so a rectangle sum equals the plain cell-by-cell sum.

use crate::circles::{rings, RINGS};
use crate::defs::{FeatureDef, NamedFeature};
use crate::WINDOW;

mod lanes;
pub(crate) use lanes::{LaneScratch, LANES};

/// Cells of a window.
pub const CELLS: usize = WINDOW * WINDOW;
/// Side of the local summed-area table.
const P: usize = WINDOW + 1;

/// One weighted rectangle of a HAF or SHAF: index into the program's unique rectangles.
#[derive(Debug, Clone, Copy)]
struct Term {
    rect: u16,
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
    /// Unique rectangles: offsets into the local table, `+c[0] - c[1] - c[2] + c[3]`.
    rects: Vec<[u8; 4]>,
    terms: Vec<Term>,
    needs_table: bool,
    /// Rings whose statistics are needed (max radius + 1, or 0).
    rings_needed: usize,
    /// Cells (`i * 14 + j`) of rings `0..rings_needed`, ring by ring, and their BCF weights.
    ring_cells: Vec<u8>,
    ring_weights: Vec<f64>,
    ring_starts: [usize; RINGS + 1],
    /// |B_r|, |I_r| and the sum of the BCF weights of B_r.
    n_border: [f64; RINGS],
    n_inside: [f64; RINGS],
    bcf_sum: [f64; RINGS],
    strict_shaf: bool,
}

/// Most unique rectangles a program may hold (the local buffer of rectangle sums).
const MAX_RECTS: usize = 4096;

/// Per-thread working memory for one window (reused across windows).
pub(crate) struct Scratch {
    /// The window's heights, row-major (`i * 14 + j`); 256 long so a `u8` index needs no check.
    pub(crate) cells: [f64; 256],
    table: [f64; 256],
    rect_sums: Vec<f64>,
    sum: [f64; RINGS],
    wsum: [f64; RINGS],
    max: [f64; RINGS],
    min: [f64; RINGS],
}

impl Scratch {
    pub(crate) fn new() -> Self {
        Scratch {
            cells: [0.0; 256],
            table: [0.0; 256],
            rect_sums: Vec::new(),
            sum: [0.0; RINGS],
            wsum: [0.0; RINGS],
            max: [0.0; RINGS],
            min: [0.0; RINGS],
        }
    }
}

fn corners(r: &crate::Region) -> [u8; 4] {
    let (x1, x2, y1, y2) = (r.x1 as usize, r.x2 as usize, r.y1 as usize, r.y2 as usize);
    [
        ((x2 + 1) * P + y2 + 1) as u8,
        (x1 * P + y2 + 1) as u8,
        ((x2 + 1) * P + y1) as u8,
        (x1 * P + y1) as u8,
    ]
}

impl Program {
    /// Compiles checked definitions. `strict_shaf` = haf_grasping's mode: SHAF rule GDiff > 0
    /// and a HAF's 4th region ignored.
    pub(crate) fn compile(features: &[NamedFeature], strict_shaf: bool) -> Program {
        let mut instrs = Vec::with_capacity(features.len());
        let mut rects: Vec<[u8; 4]> = Vec::new();
        let mut index: std::collections::HashMap<[u8; 4], u16> = Default::default();
        let mut terms = Vec::new();
        let mut rings_needed = 0usize;
        let mut term = |r: &crate::Region, rects: &mut Vec<[u8; 4]>| {
            let c = corners(r);
            let k = *index.entry(c).or_insert_with(|| {
                rects.push(c);
                (rects.len() - 1) as u16
            });
            Term {
                rect: k,
                weight: r.weight,
            }
        };
        for f in features {
            let ins = match &f.def {
                FeatureDef::Haf { regions: rs } => {
                    let start = terms.len() as u32;
                    // haf_grasping never stores a 4th weight: in its mode a 4th region is ignored.
                    let n = if strict_shaf {
                        rs.len().min(3)
                    } else {
                        rs.len()
                    };
                    for r in &rs[..n] {
                        terms.push(term(r, &mut rects));
                    }
                    Instr::Haf {
                        start,
                        end: terms.len() as u32,
                    }
                }
                FeatureDef::Shaf { regions: rs } => {
                    let start = terms.len() as u32;
                    for r in rs {
                        terms.push(term(r, &mut rects));
                    }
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
        assert!(rects.len() <= MAX_RECTS, "too many distinct rectangles");
        let rt = rings();
        let mut ring_cells = Vec::new();
        let mut ring_weights = Vec::new();
        let mut ring_starts = [0usize; RINGS + 1];
        let mut n_border = [0.0; RINGS];
        let mut n_inside = [0.0; RINGS];
        let mut bcf_sum = [0.0; RINGS];
        for r in 0..RINGS {
            ring_starts[r] = ring_cells.len();
            if r < rings_needed {
                for c in rt.ring(r) {
                    ring_cells.push(c.cell);
                    ring_weights.push(c.bcf_weight);
                }
            }
            n_border[r] = rt.count(r) as f64;
            n_inside[r] = rt.starts[r] as f64;
            bcf_sum[r] = rt.bcf_weight_sums[r];
        }
        ring_starts[RINGS] = ring_cells.len();
        Program {
            instrs,
            needs_table: !rects.is_empty(),
            rects,
            terms,
            rings_needed,
            ring_cells,
            ring_weights,
            ring_starts,
            n_border,
            n_inside,
            bcf_sum,
            strict_shaf,
        }
    }

    /// Loads the heights the program reads of the window at (`top`, `left`) of a row-major
    /// grid with `cols` columns into `s.cells`: all 196 when it has rectangles, else only the
    /// cells of the rings it needs.
    #[inline]
    pub(crate) fn load(
        &self,
        cells: &[f32],
        cols: usize,
        top: usize,
        left: usize,
        s: &mut Scratch,
    ) {
        if self.needs_table {
            load_window(cells, cols, top, left, &mut s.cells);
        } else {
            let base = &cells[top * cols + left..];
            for &c in &self.ring_cells {
                let (a, b) = (c as usize / WINDOW, c as usize % WINDOW);
                s.cells[c as usize] = base[a * cols + b] as f64;
            }
        }
    }

    /// Evaluates the window whose heights are in `s.cells` into `out` (`out.len()` = features).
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
            let t = &s.table;
            s.rect_sums.clear();
            s.rect_sums.extend(self.rects.iter().map(|c| {
                t[c[0] as usize] - t[c[1] as usize] - t[c[2] as usize] + t[c[3] as usize]
            }));
        }
        for r in 0..self.rings_needed {
            let (lo, hi) = (self.ring_starts[r], self.ring_starts[r + 1]);
            let (mut sum, mut wsum) = (0.0f64, 0.0f64);
            let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
            for (&c, &w) in self.ring_cells[lo..hi]
                .iter()
                .zip(&self.ring_weights[lo..hi])
            {
                let h = s.cells[c as usize];
                sum += h;
                wsum += w * h;
                max = if h > max { h } else { max };
                min = if h < min { h } else { min };
            }
            s.sum[r] = sum;
            s.wsum[r] = wsum;
            s.max[r] = max;
            s.min[r] = min;
        }
        let rs = &s.rect_sums[..];
        let value = |t: &Term| t.weight * rs[t.rect as usize];
        for (o, ins) in out.iter_mut().zip(&self.instrs) {
            *o = match *ins {
                Instr::Haf { start, end } => {
                    let mut v = 0.0;
                    for t in &self.terms[start as usize..end as usize] {
                        v += value(t);
                    }
                    v
                }
                Instr::Shaf { start } => {
                    let t = &self.terms[start as usize..start as usize + 3];
                    let (first, mid, last) = (value(&t[0]), value(&t[1]), value(&t[2]));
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
                    let border = s.sum[r] / self.n_border[r];
                    if r == 0 {
                        // Avg of the empty I_0 is 0.
                        border
                    } else {
                        let mut inside = 0.0;
                        for k in 0..r {
                            inside += s.sum[k];
                        }
                        border - inside / self.n_inside[r]
                    }
                }
                Instr::Dicf(r) => {
                    let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
                    for k in 0..r as usize {
                        max = max.max(s.max[k]);
                        min = min.min(s.min[k]);
                    }
                    max - min
                }
                Instr::Bcf(r) => s.wsum[r as usize] / self.bcf_sum[r as usize],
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
    out: &mut [f64; 256],
) {
    for a in 0..WINDOW {
        let src = &cells[(top + a) * cols + left..(top + a) * cols + left + WINDOW];
        let dst = &mut out[a * WINDOW..(a + 1) * WINDOW];
        for (d, &h) in dst.iter_mut().zip(src) {
            *d = h as f64;
        }
    }
}
