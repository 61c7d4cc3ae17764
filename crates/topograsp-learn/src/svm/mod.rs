//! Shared machinery of the SVM learners: dot products, the SMO solver with its kernel cache,
//! blocked decision values and Platt scaling.
//!
//! [`crate::svm_linear`] and [`crate::svm_rbf`] hold the learners themselves.

pub mod cache;
pub mod platt;
pub mod smo;

/// Dot product of two equally long slices with eight independent accumulators, so that the
/// compiler vectorises it (one chain of additions would serialise on the adder latency).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let chunks = n / 8;
    for c in 0..chunks {
        let (x, y) = (&a[c * 8..c * 8 + 8], &b[c * 8..c * 8 + 8]);
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for k in chunks * 8..n {
        tail += a[k] * b[k];
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// `exp(x)` for `x <= 0`, branch-free so that loops over it vectorise: `2^k exp(r)` with
/// `k = round(x / ln 2)` (by the 1.5 * 2^52 trick), `r = x - k ln 2` in two parts
/// (Cody-Waite), and a degree-11 Taylor polynomial on `|r| <= ln(2) / 2`; relative error
/// below 1e-14 (tested against `f64::exp`). Returns 0 below -708 (where exp underflows).
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    const LN2_HI: f64 = 0.693_147_180_369_123_8;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let xc = x.max(-708.0);
    let t = xc * std::f64::consts::LOG2_E + SHIFT;
    let kf = t - SHIFT;
    let k = (t.to_bits() as i64).wrapping_sub(SHIFT.to_bits() as i64);
    let r = (xc - kf * LN2_HI) - kf * LN2_LO;
    // Horner: sum r^n / n!, n = 0..=11.
    let mut p = 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    let scale = f64::from_bits(((k + 1023) as u64) << 52);
    if x < -708.0 {
        0.0
    } else {
        p * scale
    }
}

/// Squared Euclidean norm of every row of a row-major matrix with `n_cols` columns.
pub fn row_norms(data: &[f64], n_cols: usize) -> Vec<f64> {
    data.chunks_exact(n_cols).map(|r| dot(r, r)).collect()
}

/// `out[i * n_b + j] = a_i . b_j` for the rows of `a` (`n_a x d`) and of `b` (`n_b x d`), by
/// the `matrixmultiply` crate's SIMD matrix product (runtime-detected AVX/FMA kernels).
pub fn gram(a: &[f64], b: &[f64], d: usize, out: &mut [f64]) {
    let n_a = a.len() / d;
    let n_b = b.len() / d;
    assert_eq!(a.len(), n_a * d);
    assert_eq!(b.len(), n_b * d);
    assert_eq!(out.len(), n_a * n_b);
    if n_a == 0 || n_b == 0 {
        return;
    }
    // SAFETY: `a` is n_a x d row-major (row stride d, column stride 1); `b` read as its
    // transpose, d x n_b (row stride 1, column stride d); `out` is n_a x n_b row-major. All three
    // lengths were checked above, so every access of dgemm stays in bounds, and `out` does not
    // alias the inputs (it is a distinct &mut).
    unsafe {
        matrixmultiply::dgemm(
            n_a,
            d,
            n_b,
            1.0,
            a.as_ptr(),
            d as isize,
            1,
            b.as_ptr(),
            1,
            d as isize,
            0.0,
            out.as_mut_ptr(),
            n_b as isize,
            1,
        );
    }
}

/// RBF decision values `sum_k coef_k exp(-gamma |x - sv_k|^2) - rho` for every row of `x`,
/// computed in blocks of rows with one matrix product per block, blocks in parallel.
pub fn rbf_decision(
    x: &[f64],
    d: usize,
    sv: &[f64],
    sv_norms: &[f64],
    coef: &[f64],
    gamma: f64,
    rho: f64,
) -> Vec<f64> {
    use rayon::prelude::*;
    const BLOCK: usize = 64;
    let n = x.len() / d;
    let n_sv = coef.len();
    let mut out = vec![0.0; n];
    out.par_chunks_mut(BLOCK)
        .enumerate()
        .for_each(|(b, out_block)| {
            let rows = &x[b * BLOCK * d..(b * BLOCK + out_block.len()) * d];
            let mut g = vec![0.0; out_block.len() * n_sv];
            gram(rows, sv, d, &mut g);
            for (r, o) in out_block.iter_mut().enumerate() {
                let xr = &rows[r * d..(r + 1) * d];
                let xn = dot(xr, xr);
                let gr = &g[r * n_sv..(r + 1) * n_sv];
                let mut s = 0.0;
                for k in 0..n_sv {
                    let dist = (xn + sv_norms[k] - 2.0 * gr[k]).max(0.0);
                    s += coef[k] * exp_neg(-gamma * dist);
                }
                *o = s - rho;
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_naive_sum_for_all_tail_lengths() {
        for n in 0..20 {
            let a: Vec<f64> = (0..n).map(|i| i as f64 * 0.5 - 2.0).collect();
            let b: Vec<f64> = (0..n).map(|i| (i * i) as f64 * 0.25).collect();
            let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot(&a, &b) - naive).abs() < 1e-12, "n = {n}");
        }
    }

    #[test]
    fn exp_neg_matches_std_exp() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -(i as f64) * 0.0035; // 0 .. -700
            let (a, b) = (exp_neg(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
        }
        assert!(worst < 1e-14, "relative error {worst}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-800.0), 0.0);
        assert_eq!(exp_neg(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn gram_is_the_matrix_of_row_dot_products() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; // 2 x 3
        let b = [1.0, 0.0, -1.0, 2.0, 2.0, 2.0, 0.5, 0.0, 0.0]; // 3 x 3
        let mut g = vec![0.0; 6];
        gram(&a, &b, 3, &mut g);
        assert_eq!(g, vec![-2.0, 12.0, 0.5, -2.0, 30.0, 2.0]);
    }
}
