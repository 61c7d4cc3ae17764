//! The f32 matrix product at the heart of k-NN's brute-force search, by the two crates that can
//! do it, side by side in one run: `matrixmultiply` (AVX2 + FMA kernels; the search used it
//! until issue 21) and `gemm` (AVX-512 kernels when the CPU has them; the search uses it now).
//! The shape is the search's: blocks of 512 query rows times blocks of 256 training rows
//! (stored transposed, d x n_train), d = 343, the product added to a block of norms, each
//! block on one thread and the blocks on both cores through rayon, for 22,188 queries against
//! 11,476 training rows (the planner-sized batch of `bench/compare_sklearn_py.py` against the
//! thesis preset's training set).
//!
//! Figures are GFLOP (2 n_q n_t d) per wall second and per CPU-second of the process (Linux
//! `/proc/self/stat`, all threads); compare them with the peak of `--example machine_limits`.
//!
//! `cargo run --release -p topograsp-learn --example knn_product`

#[path = "../benches/common/mod.rs"]
mod common;

use common::{cpu_s, load_average};
use rayon::prelude::*;
use std::time::Instant;

const N_Q: usize = 22_188;
const N_T: usize = 11_476;
const D: usize = 343;
/// Block sizes of the search (`QUERY_BLOCK` / `TRAIN_BLOCK` in the environment try others).
fn block(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[derive(Clone, Copy, PartialEq)]
enum Crate {
    MatrixMultiply,
    Gemm,
}

/// Every block product of the search; returns a checksum of the products.
fn run(which: Crate, q: &[f32], bt: &[f32], norms: &[f32]) -> f64 {
    let (query_block, train_block) = (block("QUERY_BLOCK", 512), block("TRAIN_BLOCK", 256));
    let starts: Vec<usize> = (0..N_Q).step_by(query_block).collect();
    starts
        .par_iter()
        .map(|&start| {
            let m = query_block.min(N_Q - start);
            let qb = &q[start * D..(start + m) * D];
            let mut g = vec![0.0f32; m * train_block];
            let mut check = 0.0f64;
            for c0 in (0..N_T).step_by(train_block) {
                let nc = train_block.min(N_T - c0);
                for r in 0..m {
                    g[r * nc..(r + 1) * nc].copy_from_slice(&norms[c0..c0 + nc]);
                }
                // SAFETY: qb is m x D row-major, bt is D x N_T row-major of which columns
                // c0..c0 + nc are read, g holds m x nc row-major: every access is in bounds.
                unsafe {
                    match which {
                        Crate::MatrixMultiply => matrixmultiply::sgemm(
                            m,
                            D,
                            nc,
                            -2.0,
                            qb.as_ptr(),
                            D as isize,
                            1,
                            bt.as_ptr().add(c0),
                            N_T as isize,
                            1,
                            1.0,
                            g.as_mut_ptr(),
                            nc as isize,
                            1,
                        ),
                        Crate::Gemm => gemm::gemm(
                            m,
                            nc,
                            D,
                            g.as_mut_ptr(),
                            1,
                            nc as isize,
                            true,
                            qb.as_ptr(),
                            1,
                            D as isize,
                            bt.as_ptr().add(c0),
                            1,
                            N_T as isize,
                            1.0f32,
                            -2.0f32,
                            false,
                            false,
                            false,
                            gemm::Parallelism::None,
                        ),
                    }
                }
                check += f64::from(g[(m / 2) * nc + nc / 2]);
            }
            check
        })
        .sum()
}

fn main() {
    println!(
        "{N_Q} queries x {N_T} training rows x {D} features (f32), blocks {} x {}; load average {}",
        block("QUERY_BLOCK", 512),
        block("TRAIN_BLOCK", 256),
        load_average()
    );
    let mut s = 1u32;
    let mut next = move || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1u32 << 24) as f32 - 0.5
    };
    let q: Vec<f32> = (0..N_Q * D).map(|_| next()).collect();
    let bt: Vec<f32> = (0..D * N_T).map(|_| next()).collect();
    let norms: Vec<f32> = (0..N_T).map(|_| next() + 1.0).collect();
    let flop = 2.0 * (N_Q * N_T * D) as f64;
    // In turns, twice each, so a change of load hits both.
    let mut answers = Vec::new();
    for round in 0..2 {
        for (name, which) in [
            ("matrixmultiply", Crate::MatrixMultiply),
            ("gemm", Crate::Gemm),
        ] {
            let (c0, t0) = (cpu_s(), Instant::now());
            let check = run(which, &q, &bt, &norms);
            let wall = t0.elapsed().as_secs_f64();
            let cpu = cpu_s() - c0;
            println!(
                "round {round} {name:<15} {:>7.3} s wall {:>7.3} CPU-s  {:>6.1} GFLOP/s wall {:>6.1} GFLOP/CPU-s  (checksum {check:.3})",
                wall,
                cpu,
                flop / wall * 1e-9,
                flop / cpu * 1e-9
            );
            answers.push(check);
        }
    }
    // Both compute the same products up to f32 rounding (summation order, FMA).
    let rel = (answers[0] - answers[1]).abs() / answers[0].abs().max(1.0);
    println!("checksums agree to {rel:.1e} (relative)");
}
