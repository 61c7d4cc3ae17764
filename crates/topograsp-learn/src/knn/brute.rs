//! k-NN's brute-force search: the blocked f32 distance product that selects candidates and the
//! exact f64 recheck that decides (see the parent module for why no rounding can change an
//! answer). Its own file because the block sizes, the product call and the candidate scan are
//! what the performance work of issue 21 tunes, apart from the parameters and the voting.

use super::{sq_dist, Best, KnnModel, Prepared, F32_SAFE};
use crate::MatRef;
use rayon::prelude::*;

/// Most query rows per block of the brute-force product (a block is one parallel task).
/// `--example knn_product` measured the blocks side by side: 512 x 256 gave about 140 GFLOP
/// per CPU-second, 128 x 2048 (the sizes before issue 21) 111, on this project's machine.
const QUERY_BLOCK: usize = 512;
/// Fewest query rows per block, when a small batch is split so that every core gets work.
const QUERY_BLOCK_MIN: usize = 64;
/// Training rows per block of the brute-force product (keeps the block of products and the
/// packed training block in the core's L2 cache).
const TRAIN_BLOCK: usize = 256;

/// Query rows per block for `n_q` queries: [`QUERY_BLOCK`], or fewer (not below
/// [`QUERY_BLOCK_MIN`]) so that each of rayon's threads gets about four blocks.
fn query_block(n_q: usize) -> usize {
    let per = n_q.div_ceil(4 * rayon::current_num_threads().max(1));
    per.clamp(QUERY_BLOCK_MIN, QUERY_BLOCK)
}
/// Approximate distances tested at once for a candidate.
const SCAN_CHUNK: usize = 32;

impl KnnModel {
    /// Builds the f32 copy of the training rows that [`Self::brute`] multiplies with.
    pub(super) fn prepare(&self) -> Prepared {
        let d = self.n_features;
        let n_t = self.y.len();
        // Centre on the training mean: distances are unchanged and the norms (hence the
        // rounding-error bound of the f32 product) are smaller.
        let mut mean = vec![0.0f64; d];
        for row in self.x.chunks_exact(d) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
        for m in &mut mean {
            *m /= n_t as f64;
        }
        // The centred training rows in f32, transposed (d x n_t, row-major) so that the
        // product's packing reads contiguous memory.
        let mut bt = vec![0.0f32; d * n_t];
        bt.par_chunks_mut(n_t).enumerate().for_each(|(c, out)| {
            for (j, o) in out.iter_mut().enumerate() {
                *o = (self.x[j * d + c] - mean[c]) as f32;
            }
        });
        let t_norm2: Vec<f64> = self
            .x
            .par_chunks(d)
            .map(|row| {
                row.iter()
                    .zip(&mean)
                    .map(|(v, m)| {
                        let f = (v - m) as f32 as f64;
                        f * f
                    })
                    .sum()
            })
            .collect();
        // ||t||^2 in f32, broadcast into every product block (the product then yields
        // ||t||^2 - 2 q.t directly).
        let t_norm2_f32: Vec<f32> = t_norm2.iter().map(|&v| v as f32).collect();
        let max_t_norm = t_norm2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
        Prepared {
            mean,
            bt,
            t_norm2_f32,
            max_t_norm,
        }
    }

    pub(super) fn brute(&self, x: MatRef<'_>) -> Vec<Vec<(f64, u32)>> {
        let d = self.n_features;
        let n_t = self.y.len();
        let k = self.k;
        let train_big = *self
            .train_big
            .0
            .get_or_init(|| self.x.iter().any(|v| v.abs() > F32_SAFE));
        if train_big || x.data.iter().any(|v| v.abs() > F32_SAFE) {
            // Values out of f32 range: plain exact scan.
            return (0..x.n_rows())
                .into_par_iter()
                .map(|q| {
                    let mut best = Best::new(k);
                    for (j, t) in self.x.chunks_exact(d).enumerate() {
                        best.offer(sq_dist(x.row(q), t), j as u32);
                    }
                    best.items
                })
                .collect();
        }
        let Prepared {
            mean,
            bt,
            t_norm2_f32,
            max_t_norm,
        } = self.prepared.0.get_or_init(|| self.prepare());
        let max_t_norm = *max_t_norm;
        // Error bound of the approximate squared distance ||q32||^2 + ||t32||^2 - 2 g:
        // rounding q and t to f32 moves the distance by at most 2u(|q| + |t|)^2, and the f32
        // dot product g (any summation order, FMA or not) errs by at most gamma_d |q| |t|,
        // counted twice; the whole bound is doubled for safety.
        let u = f32::EPSILON as f64 / 2.0;
        let du = (d as f64 + 2.0) * u;
        let gamma = du / (1.0 - du);
        let n_q = x.n_rows();
        let qb = query_block(n_q);
        let blocks: Vec<usize> = (0..n_q).step_by(qb).collect();
        let per_block: Vec<Vec<Vec<(f64, u32)>>> = blocks
            .par_iter()
            .map(|&start| {
                let m = qb.min(n_q - start);
                let mut q32 = vec![0.0f32; m * d];
                let mut margin = vec![0.0f64; m];
                for r in 0..m {
                    let row = x.row(start + r);
                    let mut qn2 = 0.0f64;
                    for c in 0..d {
                        let v = (row[c] - mean[c]) as f32;
                        q32[r * d + c] = v;
                        qn2 += (v as f64) * (v as f64);
                    }
                    let (qn, tn) = (qn2.sqrt() * (1.0 + 1e-6), max_t_norm * (1.0 + 1e-6));
                    // Plus the f32 rounding of ||t||^2 and of the sum ||t||^2 - 2 q.t.
                    let e = 2.0
                        * (2.0 * gamma * qn * tn
                            + 2.0 * u * (qn + tn) * (qn + tn)
                            + 4.0 * u * (tn * tn + 2.0 * qn * tn))
                        + 1e-9 * (qn2 + tn * tn);
                    // Candidates lie within twice the bound of the k-th approximate distance.
                    margin[r] = 2.0 * e;
                }
                // Per query: the k smallest approximate values so far and every candidate.
                let mut kth: Vec<Vec<f64>> = vec![Vec::with_capacity(k + 1); m];
                let mut cand: Vec<Vec<(f64, u32)>> = vec![Vec::new(); m];
                let mut g = vec![0.0f32; m * TRAIN_BLOCK.min(n_t)];
                for c0 in (0..n_t).step_by(TRAIN_BLOCK) {
                    let nc = TRAIN_BLOCK.min(n_t - c0);
                    for r in 0..m {
                        g[r * nc..(r + 1) * nc].copy_from_slice(&t_norm2_f32[c0..c0 + nc]);
                    }
                    // g = g - 2 q32 bt[:, c0..c0 + nc], on this thread (the blocks are the
                    // parallel tasks).
                    // SAFETY: q32 holds m x d (row-major), bt holds d x n_t (row-major) of
                    // which columns c0..c0+nc are read, g holds at least m x nc (row-major,
                    // row stride nc) and aliases neither, so every access of the product is in
                    // bounds.
                    unsafe {
                        gemm::gemm(
                            m,
                            nc,
                            d,
                            g.as_mut_ptr(),
                            1,
                            nc as isize,
                            true,
                            q32.as_ptr(),
                            1,
                            d as isize,
                            bt.as_ptr().add(c0),
                            1,
                            n_t as isize,
                            1.0f32,
                            -2.0f32,
                            false,
                            false,
                            false,
                            gemm::Parallelism::None,
                        );
                    }
                    for r in 0..m {
                        let top = &mut kth[r];
                        let cands = &mut cand[r];
                        let grow = &g[r * nc..(r + 1) * nc];
                        let mut limit = if top.len() == k {
                            top[k - 1]
                        } else {
                            f64::INFINITY
                        };
                        for (ci, chunk) in grow.chunks(SCAN_CHUNK).enumerate() {
                            // Most chunks hold no candidate: a branch-free test first.
                            let thr = (limit + margin[r]) as f32;
                            if !chunk.iter().fold(false, |acc, &v| acc | (v <= thr)) {
                                continue;
                            }
                            for (jj, &gv) in chunk.iter().enumerate() {
                                // ||q||^2 is the same for every j: left out.
                                let a = gv as f64;
                                if a <= limit + margin[r] {
                                    let j = c0 + ci * SCAN_CHUNK + jj;
                                    cands.push((a, j as u32));
                                    if a < limit || top.len() < k {
                                        let p = top.partition_point(|&v| v <= a);
                                        top.insert(p, a);
                                        top.truncate(k);
                                        if top.len() == k {
                                            limit = top[k - 1];
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
                let mut out = Vec::with_capacity(m);
                for r in 0..m {
                    let limit = kth[r][k - 1] + margin[r];
                    let qrow = x.row(start + r);
                    let mut best = Best::new(k);
                    for &(a, j) in &cand[r] {
                        if a <= limit {
                            let j = j as usize;
                            best.offer(sq_dist(qrow, &self.x[j * d..(j + 1) * d]), j as u32);
                        }
                    }
                    out.push(best.items);
                }
                out
            })
            .collect();
        per_block.into_iter().flatten().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_blocks_split_small_batches_and_cap_large_ones() {
        let threads = rayon::current_num_threads();
        assert_eq!(query_block(1), QUERY_BLOCK_MIN);
        assert_eq!(query_block(1_000_000), QUERY_BLOCK);
        let n = 300 * 4 * threads;
        assert_eq!(query_block(n), 300);
    }
}
