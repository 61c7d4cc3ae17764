//! Eight windows at a time (issue 21): the program of [`Program::eval`] with every value a
//! lane of eight, one lane per window, so one vector instruction does the work of eight windows.
//!
//! Each lane goes through exactly the operations `eval` does for one window, in the same order
//! (the same local summed-area table, rectangle sums, ring statistics and feature formulas,
//! no fused multiply-add: Rust never contracts), so every feature value has the same bits as
//! the one-window path whatever the vector width (tested in `tests/lanes.rs` and below). The
//! body is compiled three times (AVX-512, AVX2, baseline) and chosen at run time.

use super::{Instr, Program, P};
use crate::circles::RINGS;
use crate::WINDOW;

/// Windows per evaluation.
pub(crate) const LANES: usize = 8;

/// One value per lane.
type L = [f64; LANES];

/// Per-thread working memory for eight windows (reused across blocks).
pub(crate) struct LaneScratch {
    /// The windows' heights: `cells[i * 14 + j][lane]`.
    cells: Vec<L>,
    table: Vec<L>,
    rect_sums: Vec<L>,
    sum: [L; RINGS],
    wsum: [L; RINGS],
    max: [L; RINGS],
    min: [L; RINGS],
}

impl LaneScratch {
    pub(crate) fn new() -> Self {
        LaneScratch {
            cells: vec![[0.0; LANES]; WINDOW * WINDOW],
            table: vec![[0.0; LANES]; P * P],
            rect_sums: Vec::new(),
            sum: [[0.0; LANES]; RINGS],
            wsum: [[0.0; LANES]; RINGS],
            max: [[0.0; LANES]; RINGS],
            min: [[0.0; LANES]; RINGS],
        }
    }
}

impl Program {
    /// Loads the windows whose top-left cells are at `origins` (`top * cols + left`, at most
    /// [`LANES`]) of a row-major grid with `cols` columns, one per lane, as [`Program::load`]
    /// does for one. Lanes past `origins.len()` keep what they held (their results are not
    /// used). The caller checks that every window fits the grid.
    #[inline(always)]
    fn load_lanes(&self, cells: &[f32], cols: usize, origins: &[usize], s: &mut LaneScratch) {
        debug_assert!(origins.len() <= LANES);
        if origins.len() == LANES && origins.windows(2).all(|w| w[1] == w[0] + 1) {
            // Eight neighbouring windows along a row (the usual case of a planner's mask and
            // of every window of a grid): cell (a, b) of lane k is cell (a, b + k) of the first
            // window, so each cell of all lanes is one load of eight consecutive heights.
            let o = origins[0];
            let mut put = |c: usize| {
                let (a, b) = (c / WINDOW, c % WINDOW);
                let at = o + a * cols + b;
                let src: &[f32; LANES] = cells[at..at + LANES].try_into().expect("eight cells");
                let dst = &mut s.cells[c];
                for k in 0..LANES {
                    dst[k] = src[k] as f64;
                }
            };
            if self.needs_table {
                (0..WINDOW * WINDOW).for_each(&mut put);
            } else {
                self.ring_cells.iter().for_each(|&c| put(c as usize));
            }
            return;
        }
        if self.needs_table {
            for (k, &o) in origins.iter().enumerate() {
                for a in 0..WINDOW {
                    let src = &cells[o + a * cols..o + a * cols + WINDOW];
                    for (b, &h) in src.iter().enumerate() {
                        s.cells[a * WINDOW + b][k] = h as f64;
                    }
                }
            }
        } else {
            for (k, &o) in origins.iter().enumerate() {
                let base = &cells[o..];
                for &c in &self.ring_cells {
                    let (a, b) = (c as usize / WINDOW, c as usize % WINDOW);
                    s.cells[c as usize][k] = base[a * cols + b] as f64;
                }
            }
        }
    }

    /// The features of the windows whose top-left cells are `origins` (at most [`LANES`];
    /// offsets into `cells`, a row-major layout with `cols` columns; every window fits) into
    /// `out`: one row of `self.instrs.len()` features per window.
    pub(crate) fn eval_block(
        &self,
        cells: &[f32],
        cols: usize,
        origins: &[usize],
        s: &mut LaneScratch,
        out: &mut [f64],
    ) {
        assert!(origins.len() <= LANES, "at most {LANES} windows per block");
        assert_eq!(
            out.len(),
            origins.len() * self.instrs.len(),
            "output length"
        );
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the only requirement of `eval_block_avx512` is AVX-512F, checked.
                unsafe { self.eval_block_avx512(cells, cols, origins, s, out) };
                return;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the only requirement of `eval_block_avx2` is AVX2, checked.
                unsafe { self.eval_block_avx2(cells, cols, origins, s, out) };
                return;
            }
        }
        self.load_lanes(cells, cols, origins, s);
        self.eval_lanes_body(s, origins.len(), out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn eval_block_avx512(
        &self,
        cells: &[f32],
        cols: usize,
        origins: &[usize],
        s: &mut LaneScratch,
        out: &mut [f64],
    ) {
        self.load_lanes(cells, cols, origins, s);
        self.eval_lanes_body(s, origins.len(), out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn eval_block_avx2(
        &self,
        cells: &[f32],
        cols: usize,
        origins: &[usize],
        s: &mut LaneScratch,
        out: &mut [f64],
    ) {
        self.load_lanes(cells, cols, origins, s);
        self.eval_lanes_body(s, origins.len(), out);
    }

    /// The evaluation of [`Program::eval_block`]; every `for k in 0..LANES` loop is one lane-wise
    /// operation of `Program::eval`.
    #[inline(always)]
    fn eval_lanes_body(&self, s: &mut LaneScratch, n: usize, out: &mut [f64]) {
        let nf = self.instrs.len();
        if self.needs_table {
            let t = &mut s.table[..];
            for v in t.iter_mut().take(P) {
                *v = [0.0; LANES];
            }
            for a in 0..WINDOW {
                let mut row_sum = [0.0f64; LANES];
                t[(a + 1) * P] = [0.0; LANES];
                for b in 0..WINDOW {
                    let c = s.cells[a * WINDOW + b];
                    let up = t[a * P + b + 1];
                    let mut v = [0.0; LANES];
                    for k in 0..LANES {
                        row_sum[k] += c[k];
                        v[k] = up[k] + row_sum[k];
                    }
                    t[(a + 1) * P + b + 1] = v;
                }
            }
            let t = &s.table[..];
            // A plain loop, not `extend` with a closure: a generic helper that is not inlined
            // would be compiled without this function's vector extensions.
            s.rect_sums.resize(self.rects.len(), [0.0; LANES]);
            for (v, c) in s.rect_sums.iter_mut().zip(&self.rects) {
                let (t0, t1, t2, t3) = (
                    t[c[0] as usize],
                    t[c[1] as usize],
                    t[c[2] as usize],
                    t[c[3] as usize],
                );
                for k in 0..LANES {
                    v[k] = t0[k] - t1[k] - t2[k] + t3[k];
                }
            }
        }
        for r in 0..self.rings_needed {
            let (lo, hi) = (self.ring_starts[r], self.ring_starts[r + 1]);
            let mut sum = [0.0f64; LANES];
            let mut wsum = [0.0f64; LANES];
            let mut max = [f64::NEG_INFINITY; LANES];
            let mut min = [f64::INFINITY; LANES];
            for (&c, &w) in self.ring_cells[lo..hi]
                .iter()
                .zip(&self.ring_weights[lo..hi])
            {
                let h = s.cells[c as usize];
                for k in 0..LANES {
                    sum[k] += h[k];
                    wsum[k] += w * h[k];
                    max[k] = if h[k] > max[k] { h[k] } else { max[k] };
                    min[k] = if h[k] < min[k] { h[k] } else { min[k] };
                }
            }
            s.sum[r] = sum;
            s.wsum[r] = wsum;
            s.max[r] = max;
            s.min[r] = min;
        }
        let rs = &s.rect_sums[..];
        let value = |rect: u16, weight: f64| -> L {
            let x = rs[rect as usize];
            let mut v = [0.0; LANES];
            for k in 0..LANES {
                v[k] = weight * x[k];
            }
            v
        };
        for (f, ins) in self.instrs.iter().enumerate() {
            let mut v = [0.0f64; LANES];
            match *ins {
                Instr::Haf { start, end } => {
                    for t in &self.terms[start as usize..end as usize] {
                        let x = value(t.rect, t.weight);
                        for k in 0..LANES {
                            v[k] += x[k];
                        }
                    }
                }
                Instr::Shaf { start } => {
                    let t = &self.terms[start as usize..start as usize + 3];
                    let first = value(t[0].rect, t[0].weight);
                    let mid = value(t[1].rect, t[1].weight);
                    let last = value(t[2].rect, t[2].weight);
                    for k in 0..LANES {
                        let gdiff = mid[k] - first[k].max(last[k]);
                        let ok = if self.strict_shaf {
                            mid[k] > first[k] && mid[k] > last[k]
                        } else {
                            gdiff >= 0.0
                        };
                        v[k] = if ok { gdiff } else { -1.0 };
                    }
                }
                Instr::Cf(r) => {
                    let r = r as usize;
                    let nb = self.n_border[r];
                    if r == 0 {
                        for k in 0..LANES {
                            v[k] = s.sum[0][k] / nb;
                        }
                    } else {
                        let mut inside = [0.0f64; LANES];
                        for q in 0..r {
                            for k in 0..LANES {
                                inside[k] += s.sum[q][k];
                            }
                        }
                        let ni = self.n_inside[r];
                        for k in 0..LANES {
                            v[k] = s.sum[r][k] / nb - inside[k] / ni;
                        }
                    }
                }
                Instr::Dicf(r) => {
                    let mut max = [f64::NEG_INFINITY; LANES];
                    let mut min = [f64::INFINITY; LANES];
                    for q in 0..r as usize {
                        for k in 0..LANES {
                            max[k] = max[k].max(s.max[q][k]);
                            min[k] = min[k].min(s.min[q][k]);
                        }
                    }
                    for k in 0..LANES {
                        v[k] = max[k] - min[k];
                    }
                }
                Instr::Bcf(r) => {
                    let (w, d) = (&s.wsum[r as usize], self.bcf_sum[r as usize]);
                    for k in 0..LANES {
                        v[k] = w[k] / d;
                    }
                }
            }
            for (k, &x) in v.iter().enumerate().take(n) {
                out[k * nf + f] = x;
            }
        }
    }
}
