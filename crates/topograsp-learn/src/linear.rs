//! Bulk scoring of the linear learners (`svm-linear`, `sgd`, `logistic`): `w . x + b` for every
//! row, a matrix-vector product.
//!
//! Each row's value is exactly [`crate::svm::dot`]`(w, row) + b`, the same additions in the
//! same order, whatever the CPU or the number of rows (tested against that reference): eight
//! accumulators over the row's chunks of eight, combined pairwise, then the tail. What is faster
//! than one `dot` per row:
//! * four rows go through the kernel together, so their chains of additions overlap instead
//!   of each waiting on the adder's latency;
//! * the kernel is compiled for AVX-512 or AVX2 when the CPU has them (chosen at run time;
//!   no fused multiply-add is involved, so every build gives the same bits), 8 or 4 of the
//!   accumulators per instruction; the AVX-512 one is written with intrinsics, one register
//!   per row, as the compiler's own vectorisation of it was half as fast;
//! * the kernel asks for the rows two blocks of four ahead (a prefetch hint): four rows side
//!   by side are four short streams the hardware prefetcher is slow to follow, and the batch
//!   is read from memory (1.2-1.45x on the planner-sized batch, docs/benchmarks.md);
//! * blocks of rows run on both cores for batches worth splitting;
//! * the finite-value check is fused: a row holding a NaN or an infinity scores NaN or an
//!   infinity (the weights are finite), so the rows are read once, and only when some score is
//!   not finite is the matrix checked value by value for the error naming the first bad one.

use rayon::prelude::*;

use crate::{LearnError, MatRef, Result};

/// Rows per parallel task.
const ROWS_PER_TASK: usize = 512;

/// Below this many values the rows are scored on the calling thread.
const PARALLEL_MIN_VALUES: usize = 1 << 16;

/// `w . x + b` for every row of `x`, after checking its columns and values: the decision
/// function of every linear learner. A non-finite value is an error naming the first one (as
/// [`MatRef::check_finite`]); a score that overflows is [`LearnError::ScoreOverflow`].
pub(crate) fn linear_scores(w: &[f64], b: f64, x: MatRef<'_>) -> Result<Vec<f64>> {
    x.check_cols(w.len())?;
    let scores = linear_decision(w, b, x);
    if !crate::simd::all_finite(&scores) {
        // A non-finite value makes its row's score non-finite: the first such value is the
        // error. Finite features and weights can still overflow (1e300 x 1e10): say so,
        // never a NaN.
        x.check_finite()?;
        if let Some(row) = scores.iter().position(|s| !s.is_finite()) {
            return Err(LearnError::ScoreOverflow {
                row,
                value: scores[row],
            });
        }
    }
    Ok(scores)
}

/// `w . x + b` for every row (no checks), in parallel for large inputs.
pub(crate) fn linear_decision(w: &[f64], b: f64, x: MatRef<'_>) -> Vec<f64> {
    let nf = x.n_cols;
    let n_rows = x.n_rows();
    let mut out = vec![0.0; n_rows];
    if nf == 0 {
        out.fill(b);
        return out;
    }
    if x.data.len() >= PARALLEL_MIN_VALUES {
        out.par_chunks_mut(ROWS_PER_TASK)
            .zip(x.data.par_chunks(ROWS_PER_TASK * nf))
            .for_each(|(o, rows)| rows_into(w, b, rows, nf, o));
    } else {
        rows_into(w, b, x.data, nf, &mut out);
    }
    out
}

/// Scores the rows `rows` (`nf` values each) into `out`, with the best kernel the CPU has.
fn rows_into(w: &[f64], b: f64, rows: &[f64], nf: usize, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the only requirement of `rows_avx512` is AVX-512F, checked just above.
            return unsafe { rows_avx512(w, b, rows, nf, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the only requirement of `rows_avx2` is AVX2, checked just above.
            return unsafe { rows_avx2(w, b, rows, nf, out) };
        }
    }
    rows_body(w, b, rows, nf, out, sums4)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn rows_avx512(w: &[f64], b: f64, rows: &[f64], nf: usize, out: &mut [f64]) {
    // SAFETY: AVX-512F is enabled here, the only requirement of `sums4_avx512`.
    rows_body(w, b, rows, nf, out, |wc, r| unsafe { sums4_avx512(wc, r) })
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rows_avx2(w: &[f64], b: f64, rows: &[f64], nf: usize, out: &mut [f64]) {
    rows_body(w, b, rows, nf, out, sums4)
}

/// The accumulators of four rows over the whole chunks `wc` of the weights: accumulator `k`
/// of a row sums `w[c * 8 + k] * x[c * 8 + k]` over the chunks `c` in order, a multiply then
/// an add (as [`crate::svm::dot`]).
#[inline(always)]
fn sums4(wc: &[f64], r: [&[f64]; 4]) -> [[f64; ACC]; 4] {
    let mut acc = [[0.0f64; ACC]; 4];
    for (c, wk) in wc.chunks_exact(ACC).enumerate() {
        let at = c * ACC;
        for (a, r) in acc.iter_mut().zip(r) {
            let x = &r[at..at + ACC];
            for k in 0..ACC {
                a[k] += wk[k] * x[k];
            }
        }
    }
    acc
}

/// [`sums4`] with AVX-512 written out: each row's eight accumulators in one register, the
/// same multiply then add per lane, so the same bits. The compiler vectorised the portable
/// loop across the four rows instead, in 128-bit halves with shuffles and spills, at half
/// the rate.
///
/// # Safety
/// The CPU must have AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn sums4_avx512(wc: &[f64], r: [&[f64]; 4]) -> [[f64; ACC]; 4] {
    use std::arch::x86_64::{
        _mm512_add_pd, _mm512_loadu_pd, _mm512_mul_pd, _mm512_setzero_pd, _mm512_storeu_pd,
    };
    let n = wc.len() / ACC * ACC;
    assert!(r.iter().all(|x| x.len() >= n));
    let mut a = [_mm512_setzero_pd(); 4];
    let mut at = 0;
    while at < n {
        // SAFETY: at + 8 <= n, and every row and `wc` hold at least n values (asserted).
        unsafe {
            let w = _mm512_loadu_pd(wc.as_ptr().add(at));
            for (a, x) in a.iter_mut().zip(r) {
                *a = _mm512_add_pd(*a, _mm512_mul_pd(w, _mm512_loadu_pd(x.as_ptr().add(at))));
            }
        }
        at += ACC;
    }
    let mut out = [[0.0f64; ACC]; 4];
    for (o, a) in out.iter_mut().zip(a) {
        // SAFETY: `o` holds eight f64.
        unsafe { _mm512_storeu_pd(o.as_mut_ptr(), a) };
    }
    out
}

/// Accumulators per row, as [`crate::svm::dot`].
const ACC: usize = 8;

/// How many blocks of four rows ahead the kernel asks for the rows it will read.
const PREFETCH_BLOCKS: usize = 2;

#[inline(always)]
fn rows_body<S>(w: &[f64], b: f64, rows: &[f64], nf: usize, out: &mut [f64], sums: S)
where
    S: Fn(&[f64], [&[f64]; 4]) -> [[f64; ACC]; 4],
{
    let w = &w[..nf.min(w.len())];
    let chunks = w.len() / ACC;
    let (wc, wt) = w.split_at(chunks * ACC);
    let mut blocks = rows.chunks_exact(4 * nf);
    let mut o4 = out.chunks_exact_mut(4);
    let mut ahead = rows.chunks(4 * nf).skip(PREFETCH_BLOCKS);
    for (r4, o) in (&mut blocks).zip(&mut o4) {
        if let Some(next) = ahead.next() {
            crate::simd::prefetch(next);
        }
        let (r0, rest) = r4.split_at(nf);
        let (r1, rest) = rest.split_at(nf);
        let (r2, r3) = rest.split_at(nf);
        let acc = sums(wc, [r0, r1, r2, r3]);
        for ((o, a), r) in o.iter_mut().zip(&acc).zip([r0, r1, r2, r3]) {
            *o = finish(a, wt, &r[chunks * ACC..]) + b;
        }
    }
    for (r, o) in blocks.remainder().chunks_exact(nf).zip(o4.into_remainder()) {
        let mut a = [0.0f64; ACC];
        for (c, wk) in wc.chunks_exact(ACC).enumerate() {
            let x = &r[c * ACC..c * ACC + ACC];
            for k in 0..ACC {
                a[k] += wk[k] * x[k];
            }
        }
        *o = finish(&a, wt, &r[chunks * ACC..]) + b;
    }
}

/// The end of [`crate::svm::dot`]: the tail's sum, then the accumulators pairwise.
#[inline(always)]
fn finish(acc: &[f64; ACC], w_tail: &[f64], x_tail: &[f64]) -> f64 {
    let mut tail = 0.0;
    for (a, b) in w_tail.iter().zip(x_tail) {
        tail += a * b;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svm::dot;
    use rand::{Rng, SeedableRng};

    /// The reference: one [`dot`] per row, as the learners scored before issue 21.
    fn reference(w: &[f64], b: f64, x: &[f64]) -> Vec<f64> {
        x.chunks_exact(w.len()).map(|r| dot(w, r) + b).collect()
    }

    #[test]
    fn every_row_equals_the_dot_product_reference_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        // Widths around the chunk size and the thesis's 343 (and 323, 7); row counts around
        // the block of four, the parallel task and the parallel threshold.
        for nf in [1, 7, 8, 9, 16, 323, 343] {
            for n in [0, 1, 3, 4, 5, 513, 1100] {
                let w: Vec<f64> = (0..nf).map(|_| rng.random_range(-2.0..2.0)).collect();
                let x: Vec<f64> = (0..n * nf)
                    .map(|_| rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-3..3)))
                    .collect();
                let b = rng.random_range(-1.0..1.0);
                let m = MatRef::new(&x, nf).unwrap();
                let got = linear_decision(&w, b, m);
                let want = reference(&w, b, &x);
                let bits = |v: &[f64]| v.iter().map(|s| s.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(&want), "nf {nf} n {n}");
                // The baseline build too, and each kernel this CPU has.
                let mut base = vec![0.0; n];
                rows_body(&w, b, &x, nf, &mut base, sums4);
                assert_eq!(bits(&base), bits(&want), "baseline nf {nf} n {n}");
                #[cfg(target_arch = "x86_64")]
                {
                    if std::arch::is_x86_feature_detected!("avx512f") {
                        let mut v = vec![0.0; n];
                        // SAFETY: AVX-512F checked just above.
                        unsafe { rows_avx512(&w, b, &x, nf, &mut v) };
                        assert_eq!(bits(&v), bits(&want), "avx512 nf {nf} n {n}");
                    }
                    if std::arch::is_x86_feature_detected!("avx2") {
                        let mut v = vec![0.0; n];
                        // SAFETY: AVX2 checked just above.
                        unsafe { rows_avx2(&w, b, &x, nf, &mut v) };
                        assert_eq!(bits(&v), bits(&want), "avx2 nf {nf} n {n}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_non_finite_value_is_the_error_check_finite_gives() {
        let w = vec![0.0, 1.0, -1.0];
        let mut x = vec![0.5; 3 * 600];
        // A zero weight on an infinity still makes the score NaN: found.
        x[3 * 400] = f64::INFINITY;
        x[3 * 500 + 2] = f64::NAN;
        let m = MatRef::new(&x, 3).unwrap();
        let e = linear_scores(&w, 0.0, m).unwrap_err().to_string();
        assert_eq!(e, m.check_finite().unwrap_err().to_string());
        assert!(e.contains("400"), "{e}");
        // Finite values whose score overflows: the overflow error naming the row.
        let big = vec![0.0, 0.0, 1e308, 1e308];
        let e = linear_scores(&[10.0, 10.0], 0.0, MatRef::new(&big, 2).unwrap()).unwrap_err();
        assert!(
            matches!(e, LearnError::ScoreOverflow { row: 1, value } if value == f64::INFINITY),
            "{e}"
        );
        // The width is checked first.
        assert!(linear_scores(&w, 0.0, MatRef::new(&x[..4], 2).unwrap()).is_err());
    }
}
