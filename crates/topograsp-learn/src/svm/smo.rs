//! The SMO solver of the C-SVC dual, after libsvm's `Solver` (Chang and Lin, LIBSVM: a library
//! for support vector machines; Fan, Chen and Lin 2005 for the working-set selection):
//!
//! minimise `0.5 a'Qa - e'a` subject to `0 <= a_i <= C`, `y'a = 0`, with `Q_ij = y_i y_j K_ij`.
//!
//! - working set by second-order information (WSS3),
//! - shrinking of bounded variables every `min(l, 1000)` iterations, with gradient
//!   reconstruction when the shrunk problem is optimal (and once at `10 * tol`),
//! - kernel rows from an LRU [`RowCache`], computed only for the active prefix, in parallel for
//!   long rows.
//!
//! Variables are permuted so that the active set is a prefix, as in libsvm; the solution is
//! returned in the original order.

use super::cache::RowCache;
use super::dot;
use rayon::prelude::*;

const TAU: f64 = 1e-12;

/// The kernel of the problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel {
    /// `x . z`
    Linear,
    /// `exp(-gamma |x - z|^2)`
    Rbf {
        /// The width parameter.
        gamma: f64,
    },
}

/// The solved dual.
#[derive(Debug, Clone)]
pub struct Solution {
    /// `alpha_i` in the original row order.
    pub alpha: Vec<f64>,
    /// The offset: decision = `sum y_i alpha_i K(x_i, x) - rho`.
    pub rho: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Whether the stopping tolerance was reached (else `max_iter` stopped it).
    pub converged: bool,
}

struct QMatrix<'a> {
    x: &'a [f64],
    d: usize,
    kernel: Kernel,
    /// Original row of each position.
    perm: Vec<usize>,
    /// Squared norm of each position's row.
    norms: Vec<f64>,
    y: Vec<f64>,
    cache: RowCache,
    /// The whole matrix (`l x l`, original order) when it fits in the cache budget: computed
    /// at once by blocked matrix products, then read through `perm` (no swapping needed).
    full: Vec<f32>,
}

/// A row of Q as the solver sees it (entries by position).
#[derive(Clone, Copy)]
struct Row<'a> {
    data: &'a [f32],
    perm: Option<&'a [usize]>,
}

impl Row<'_> {
    #[inline(always)]
    fn at(&self, k: usize) -> f64 {
        f64::from(match self.perm {
            Some(p) => self.data[p[k]],
            None => self.data[k],
        })
    }
}

/// `Q_ab = y_a y_b K(x_a, x_b)` for all rows, as `f32`: the upper triangle by row blocks in
/// parallel (one matrix product per block, a vectorised exponential), then mirrored.
fn full_q(x: &[f64], d: usize, y: &[f64], norms: &[f64], kernel: Kernel) -> Vec<f32> {
    const BLOCK: usize = 128;
    let l = y.len();
    let mut q = vec![0.0f32; l * l];
    q.par_chunks_mut(BLOCK * l)
        .enumerate()
        .for_each(|(b, out)| {
            let r0 = b * BLOCK;
            let rows = out.len() / l;
            let w = l - r0;
            let mut g = vec![0.0; rows * w];
            super::gram(&x[r0 * d..(r0 + rows) * d], &x[r0 * d..], d, &mut g);
            for r in 0..rows {
                let a = r0 + r;
                let (ya, na) = (y[a], norms[a]);
                let gr = &g[r * w..(r + 1) * w];
                let orow = &mut out[r * l + r0..(r + 1) * l];
                let (yc, nc) = (&y[r0..], &norms[r0..]);
                match kernel {
                    Kernel::Linear => {
                        for c in 0..w {
                            orow[c] = (ya * yc[c] * gr[c]) as f32;
                        }
                    }
                    Kernel::Rbf { gamma } => {
                        for c in 0..w {
                            let dist = (na + nc[c] - 2.0 * gr[c]).max(0.0);
                            orow[c] = (ya * yc[c] * super::exp_neg(-gamma * dist)) as f32;
                        }
                    }
                }
            }
        });
    // Mirror the upper triangle into the lower one, tile by tile (cache-friendly transpose).
    const TILE: usize = 64;
    for bi in (0..l).step_by(TILE) {
        for bj in (0..=bi).step_by(TILE) {
            for a in bi..(bi + TILE).min(l) {
                for c in bj..(bj + TILE).min(a) {
                    q[a * l + c] = q[c * l + a];
                }
            }
        }
    }
    q
}

impl QMatrix<'_> {
    #[inline]
    fn k(&self, a: usize, b: usize) -> f64 {
        let (ra, rb) = (self.perm[a], self.perm[b]);
        let xa = &self.x[ra * self.d..(ra + 1) * self.d];
        let xb = &self.x[rb * self.d..(rb + 1) * self.d];
        let xy = dot(xa, xb);
        match self.kernel {
            Kernel::Linear => xy,
            Kernel::Rbf { gamma } => {
                (-gamma * (self.norms[a] + self.norms[b] - 2.0 * xy).max(0.0)).exp()
            }
        }
    }

    #[inline]
    fn row(&self, i: usize) -> Row<'_> {
        if self.full.is_empty() {
            Row {
                data: self.cache.row(i),
                perm: None,
            }
        } else {
            let l = self.perm.len();
            let r = self.perm[i];
            Row {
                data: &self.full[r * l..(r + 1) * l],
                perm: Some(&self.perm),
            }
        }
    }

    /// Ensures row `i` of Q holds the first `len` columns.
    fn ensure(&mut self, i: usize, len: usize) {
        if !self.full.is_empty() {
            return;
        }
        let x = self.x;
        let d = self.d;
        let kernel = self.kernel;
        let perm = &self.perm;
        let norms = &self.norms;
        let y = &self.y;
        let ri = perm[i];
        let xi = &x[ri * d..(ri + 1) * d];
        let (yi, ni) = (y[i], norms[i]);
        let entry = move |p: usize| -> f32 {
            let rp = perm[p];
            let xy = dot(xi, &x[rp * d..(rp + 1) * d]);
            let k = match kernel {
                Kernel::Linear => xy,
                Kernel::Rbf { gamma } => (-gamma * (ni + norms[p] - 2.0 * xy).max(0.0)).exp(),
            };
            (yi * y[p] * k) as f32
        };
        self.cache.ensure(i, len, |row, start| {
            const PAR_CHUNK: usize = 512;
            if row.len() * d >= 1 << 17 {
                row.par_chunks_mut(PAR_CHUNK)
                    .enumerate()
                    .for_each(|(c, part)| {
                        for (k, v) in part.iter_mut().enumerate() {
                            *v = entry(start + c * PAR_CHUNK + k);
                        }
                    });
            } else {
                for (k, v) in row.iter_mut().enumerate() {
                    *v = entry(start + k);
                }
            }
        });
    }

    fn swap_index(&mut self, i: usize, j: usize) {
        if self.full.is_empty() {
            self.cache.swap_index(i, j);
        }
        self.perm.swap(i, j);
        self.norms.swap(i, j);
        self.y.swap(i, j);
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Lower,
    Upper,
    Free,
}

struct Solver<'a> {
    q: QMatrix<'a>,
    l: usize,
    c: f64,
    eps: f64,
    active_size: usize,
    alpha: Vec<f64>,
    status: Vec<Status>,
    g: Vec<f64>,
    g_bar: Vec<f64>,
    qd: Vec<f64>,
    unshrink: bool,
}

/// Solves the C-SVC dual for rows `x` (`n x d`, row-major) with labels `y` (+1/-1).
/// `cache_bytes` bounds the kernel cache; `max_iter = 0` means libsvm's default
/// (`max(10^7, 100 n)`).
pub fn solve(
    x: &[f64],
    d: usize,
    y: &[i8],
    kernel: Kernel,
    c: f64,
    eps: f64,
    shrinking: bool,
    cache_bytes: usize,
    max_iter: usize,
) -> Solution {
    let l = y.len();
    let yf: Vec<f64> = y.iter().map(|&v| f64::from(v)).collect();
    let norms = super::row_norms(x, d);
    let mut q = QMatrix {
        x,
        d,
        kernel,
        perm: (0..l).collect(),
        norms,
        y: yf,
        cache: RowCache::new(0, 0),
        full: Vec::new(),
    };
    if l.saturating_mul(l)
        .saturating_mul(std::mem::size_of::<f32>())
        <= cache_bytes
    {
        q.full = full_q(x, d, &q.y, &q.norms, kernel);
    } else {
        q.cache = RowCache::new(l, cache_bytes);
    }
    let qd: Vec<f64> = (0..l).map(|i| q.k(i, i)).collect();
    q.norms.shrink_to_fit();
    let mut s = Solver {
        q,
        l,
        c,
        eps,
        active_size: l,
        alpha: vec![0.0; l],
        status: vec![Status::Lower; l],
        g: vec![-1.0; l],
        g_bar: vec![0.0; l],
        qd,
        unshrink: false,
    };
    let max_iter = if max_iter == 0 {
        10_000_000usize.max(l.saturating_mul(100))
    } else {
        max_iter
    };
    let (iterations, converged) = s.run(shrinking, max_iter);
    let rho = s.rho();
    let mut alpha = vec![0.0; l];
    for p in 0..l {
        alpha[s.q.perm[p]] = s.alpha[p];
    }
    Solution {
        alpha,
        rho,
        iterations,
        converged,
    }
}

impl Solver<'_> {
    fn update_status(&mut self, i: usize) {
        self.status[i] = if self.alpha[i] >= self.c {
            Status::Upper
        } else if self.alpha[i] <= 0.0 {
            Status::Lower
        } else {
            Status::Free
        };
    }

    fn swap_index(&mut self, i: usize, j: usize) {
        self.q.swap_index(i, j);
        self.alpha.swap(i, j);
        self.status.swap(i, j);
        self.g.swap(i, j);
        self.g_bar.swap(i, j);
        self.qd.swap(i, j);
    }

    fn run(&mut self, shrinking: bool, max_iter: usize) -> (usize, bool) {
        let l = self.l;
        let mut iter = 0;
        let mut counter = l.min(1000) + 1;
        let mut converged = false;
        while iter < max_iter {
            counter -= 1;
            if counter == 0 {
                counter = l.min(1000);
                if shrinking {
                    self.do_shrinking();
                }
            }
            let (i, j) = match self.select_working_set() {
                Some(ij) => ij,
                None => {
                    self.reconstruct_gradient();
                    self.active_size = l;
                    match self.select_working_set() {
                        Some(ij) => {
                            counter = 1;
                            ij
                        }
                        None => {
                            converged = true;
                            break;
                        }
                    }
                }
            };
            iter += 1;
            self.step(i, j);
        }
        if !converged {
            self.reconstruct_gradient();
            self.active_size = l;
        }
        (iter, converged)
    }

    fn step(&mut self, i: usize, j: usize) {
        let n = self.active_size;
        self.q.ensure(i, n);
        self.q.ensure(j, n);
        let c = self.c;
        let yi = self.q.y[i];
        let yj = self.q.y[j];
        let (old_i, old_j) = (self.alpha[i], self.alpha[j]);
        let qij = self.q.row(i).at(j);
        let (mut ai, mut aj) = (old_i, old_j);
        if yi != yj {
            let mut quad = self.qd[i] + self.qd[j] + 2.0 * qij;
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (-self.g[i] - self.g[j]) / quad;
            let diff = ai - aj;
            ai += delta;
            aj += delta;
            if diff > 0.0 {
                if aj < 0.0 {
                    aj = 0.0;
                    ai = diff;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = -diff;
            }
            if diff > 0.0 {
                if ai > c {
                    ai = c;
                    aj = c - diff;
                }
            } else if aj > c {
                aj = c;
                ai = c + diff;
            }
        } else {
            let mut quad = self.qd[i] + self.qd[j] - 2.0 * qij;
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (self.g[i] - self.g[j]) / quad;
            let sum = ai + aj;
            ai -= delta;
            aj += delta;
            if sum > c {
                if ai > c {
                    ai = c;
                    aj = sum - c;
                }
            } else if aj < 0.0 {
                aj = 0.0;
                ai = sum;
            }
            if sum > c {
                if aj > c {
                    aj = c;
                    ai = sum - c;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = sum;
            }
        }
        self.alpha[i] = ai;
        self.alpha[j] = aj;
        let (dai, daj) = (ai - old_i, aj - old_j);
        {
            let qi = self.q.row(i);
            let qj = self.q.row(j);
            match qi.perm {
                None => {
                    for ((g, &a), &b) in
                        self.g[..n].iter_mut().zip(&qi.data[..n]).zip(&qj.data[..n])
                    {
                        *g += f64::from(a) * dai + f64::from(b) * daj;
                    }
                }
                Some(p) => {
                    for (g, &pk) in self.g[..n].iter_mut().zip(&p[..n]) {
                        *g += f64::from(qi.data[pk]) * dai + f64::from(qj.data[pk]) * daj;
                    }
                }
            }
        }
        let ui = self.status[i] == Status::Upper;
        let uj = self.status[j] == Status::Upper;
        self.update_status(i);
        self.update_status(j);
        for (k, was_upper) in [(i, ui), (j, uj)] {
            if was_upper != (self.status[k] == Status::Upper) {
                self.q.ensure(k, self.l);
                let qk = self.q.row(k);
                let sign = if was_upper { -c } else { c };
                for (t, gb) in self.g_bar.iter_mut().enumerate() {
                    *gb += sign * qk.at(t);
                }
            }
        }
    }

    /// WSS3; `None` when the maximal violation is below `eps`.
    fn select_working_set(&mut self) -> Option<(usize, usize)> {
        let n = self.active_size;
        let mut gmax = f64::NEG_INFINITY;
        let mut gmax_idx = usize::MAX;
        for t in 0..n {
            if self.q.y[t] > 0.0 {
                if self.status[t] != Status::Upper && -self.g[t] >= gmax {
                    gmax = -self.g[t];
                    gmax_idx = t;
                }
            } else if self.status[t] != Status::Lower && self.g[t] >= gmax {
                gmax = self.g[t];
                gmax_idx = t;
            }
        }
        let i = gmax_idx;
        if i != usize::MAX {
            self.q.ensure(i, n);
        }
        let mut gmax2 = f64::NEG_INFINITY;
        let mut gmin_idx = usize::MAX;
        let mut obj_diff_min = f64::INFINITY;
        let qi = if i != usize::MAX {
            self.q.row(i)
        } else {
            Row {
                data: &[],
                perm: None,
            }
        };
        let yi = if i != usize::MAX { self.q.y[i] } else { 0.0 };
        let qd_i = if i != usize::MAX { self.qd[i] } else { 0.0 };
        for j in 0..n {
            let gj = self.g[j];
            if self.q.y[j] > 0.0 {
                if self.status[j] != Status::Lower {
                    let grad_diff = gmax + gj;
                    if gj >= gmax2 {
                        gmax2 = gj;
                    }
                    if grad_diff > 0.0 {
                        let quad = qd_i + self.qd[j] - 2.0 * yi * qi.at(j);
                        let obj = -(grad_diff * grad_diff) / if quad > 0.0 { quad } else { TAU };
                        if obj <= obj_diff_min {
                            gmin_idx = j;
                            obj_diff_min = obj;
                        }
                    }
                }
            } else if self.status[j] != Status::Upper {
                let grad_diff = gmax - gj;
                if -gj >= gmax2 {
                    gmax2 = -gj;
                }
                if grad_diff > 0.0 {
                    let quad = qd_i + self.qd[j] + 2.0 * yi * qi.at(j);
                    let obj = -(grad_diff * grad_diff) / if quad > 0.0 { quad } else { TAU };
                    if obj <= obj_diff_min {
                        gmin_idx = j;
                        obj_diff_min = obj;
                    }
                }
            }
        }
        if gmax + gmax2 < self.eps || gmin_idx == usize::MAX {
            None
        } else {
            Some((i, gmin_idx))
        }
    }

    fn be_shrunk(&self, i: usize, gmax1: f64, gmax2: f64) -> bool {
        let yi = self.q.y[i];
        match self.status[i] {
            Status::Upper => {
                if yi > 0.0 {
                    -self.g[i] > gmax1
                } else {
                    -self.g[i] > gmax2
                }
            }
            Status::Lower => {
                if yi > 0.0 {
                    self.g[i] > gmax2
                } else {
                    self.g[i] > gmax1
                }
            }
            Status::Free => false,
        }
    }

    fn do_shrinking(&mut self) {
        let mut gmax1 = f64::NEG_INFINITY;
        let mut gmax2 = f64::NEG_INFINITY;
        for i in 0..self.active_size {
            let g = self.g[i];
            if self.q.y[i] > 0.0 {
                if self.status[i] != Status::Upper {
                    gmax1 = gmax1.max(-g);
                }
                if self.status[i] != Status::Lower {
                    gmax2 = gmax2.max(g);
                }
            } else {
                if self.status[i] != Status::Upper {
                    gmax2 = gmax2.max(-g);
                }
                if self.status[i] != Status::Lower {
                    gmax1 = gmax1.max(g);
                }
            }
        }
        if !self.unshrink && gmax1 + gmax2 <= self.eps * 10.0 {
            self.unshrink = true;
            self.reconstruct_gradient();
            self.active_size = self.l;
        }
        let mut i = 0;
        while i < self.active_size {
            if self.be_shrunk(i, gmax1, gmax2) {
                self.active_size -= 1;
                while self.active_size > i {
                    if !self.be_shrunk(self.active_size, gmax1, gmax2) {
                        self.swap_index(i, self.active_size);
                        break;
                    }
                    self.active_size -= 1;
                }
            }
            i += 1;
        }
    }

    fn reconstruct_gradient(&mut self) {
        let (n, l) = (self.active_size, self.l);
        if n == l {
            return;
        }
        for j in n..l {
            self.g[j] = self.g_bar[j] - 1.0;
        }
        let nr_free = (0..n).filter(|&j| self.status[j] == Status::Free).count();
        if nr_free * l > 2 * n * (l - n) {
            for i in n..l {
                self.q.ensure(i, n);
                let qi = self.q.row(i);
                let mut s = 0.0;
                for j in 0..n {
                    if self.status[j] == Status::Free {
                        s += self.alpha[j] * qi.at(j);
                    }
                }
                self.g[i] += s;
            }
        } else {
            for i in 0..n {
                if self.status[i] == Status::Free {
                    self.q.ensure(i, l);
                    let qi = self.q.row(i);
                    let a = self.alpha[i];
                    for j in n..l {
                        self.g[j] += a * qi.at(j);
                    }
                }
            }
        }
    }

    fn rho(&self) -> f64 {
        let mut nr_free = 0usize;
        let (mut ub, mut lb, mut sum_free) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for i in 0..self.active_size {
            let yg = self.q.y[i] * self.g[i];
            match self.status[i] {
                Status::Upper => {
                    if self.q.y[i] < 0.0 {
                        ub = ub.min(yg);
                    } else {
                        lb = lb.max(yg);
                    }
                }
                Status::Lower => {
                    if self.q.y[i] > 0.0 {
                        ub = ub.min(yg);
                    } else {
                        lb = lb.max(yg);
                    }
                }
                Status::Free => {
                    nr_free += 1;
                    sum_free += yg;
                }
            }
        }
        if nr_free > 0 {
            sum_free / nr_free as f64
        } else {
            (ub + lb) / 2.0
        }
    }
}
