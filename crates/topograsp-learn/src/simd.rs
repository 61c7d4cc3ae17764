//! Dot products and axpy for the per-row updates of `svm-linear` and `sgd`.
//!
//! A sequential sum cannot be vectorised (floating-point addition is not associative, so the
//! compiler keeps the order), so every kernel here sums into [`ACC`] independent accumulators
//! (four 4-lane AVX registers) and combines them pairwise at the end. The same portable body is
//! compiled twice: for the baseline target (SSE2 on x86-64) and, chosen at run time when the CPU
//! has it, with AVX2 enabled. No fused multiply-add is used, so both builds add in the same
//! order and give bit-identical results: a model does not depend on the CPU it was trained on.

/// Independent accumulators per kernel: enough to hide the latency of vector additions.
const ACC: usize = 16;

/// Whether the AVX2 build of the kernels can run here (cached by the standard library).
#[inline(always)]
fn have_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Pairwise sum of the accumulators (fixed order).
#[inline(always)]
fn combine(acc: &[f64; ACC]) -> f64 {
    let mut a = *acc;
    let mut width = ACC / 2;
    while width > 0 {
        for k in 0..width {
            a[k] += a[k + width];
        }
        width /= 2;
    }
    a[0]
}

#[inline(always)]
fn dot_f64_body(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; ACC];
    let (ca, cb) = (a.chunks_exact(ACC), b.chunks_exact(ACC));
    let (ta, tb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..ACC {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ta.iter().zip(tb) {
        tail += x * y;
    }
    combine(&acc) + tail
}

#[inline(always)]
fn dot_mixed_body(w: &[f64], x: &[f32]) -> f64 {
    let n = w.len().min(x.len());
    let (w, x) = (&w[..n], &x[..n]);
    let mut acc = [0.0f64; ACC];
    let (cw, cx) = (w.chunks_exact(ACC), x.chunks_exact(ACC));
    let (tw, tx) = (cw.remainder(), cx.remainder());
    for (a, b) in cw.zip(cx) {
        for k in 0..ACC {
            acc[k] += a[k] * f64::from(b[k]);
        }
    }
    let mut tail = 0.0;
    for (a, &b) in tw.iter().zip(tx) {
        tail += a * f64::from(b);
    }
    combine(&acc) + tail
}

#[inline(always)]
fn axpy_f64_body(y: &mut [f64], a: f64, x: &[f64]) {
    for (yk, &xk) in y.iter_mut().zip(x) {
        *yk += xk * a;
    }
}

#[inline(always)]
fn axpy_mixed_body(y: &mut [f64], a: f64, x: &[f32]) {
    for (yk, &xk) in y.iter_mut().zip(x) {
        *yk += a * f64::from(xk);
    }
}

/// Whether every value is finite, without a branch per value (so it vectorises).
#[inline(always)]
fn all_finite_body(v: &[f64]) -> bool {
    let mut ok = true;
    for c in v.chunks(64) {
        ok &= c.iter().fold(true, |a, x| a & x.is_finite());
        if !ok {
            break;
        }
    }
    ok
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    // SAFETY (all four): callable only where AVX2 is present; the callers check
    // `have_avx2()` first. The bodies are safe Rust (slice indexing stays bounds-checked or
    // provably in bounds), so the only requirement is the CPU feature.
    #[target_feature(enable = "avx2")]
    pub(super) fn dot_f64(a: &[f64], b: &[f64]) -> f64 {
        super::dot_f64_body(a, b)
    }
    #[target_feature(enable = "avx2")]
    pub(super) fn dot_mixed(w: &[f64], x: &[f32]) -> f64 {
        super::dot_mixed_body(w, x)
    }
    #[target_feature(enable = "avx2")]
    pub(super) fn axpy_f64(y: &mut [f64], a: f64, x: &[f64]) {
        super::axpy_f64_body(y, a, x)
    }
    #[target_feature(enable = "avx2")]
    pub(super) fn all_finite(v: &[f64]) -> bool {
        super::all_finite_body(v)
    }
    #[target_feature(enable = "avx2")]
    pub(super) fn axpy_mixed(y: &mut [f64], a: f64, x: &[f32]) {
        super::axpy_mixed_body(y, a, x)
    }
}

/// `a . b` over the common length.
#[inline]
pub(crate) fn dot_f64(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if have_avx2() {
        // SAFETY: AVX2 is present (checked just above).
        return unsafe { avx2::dot_f64(a, b) };
    }
    dot_f64_body(a, b)
}

/// `w . x` for f64 weights and f32 features (each feature widened exactly to f64).
#[inline]
pub(crate) fn dot_mixed(w: &[f64], x: &[f32]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if have_avx2() {
        // SAFETY: AVX2 is present (checked just above).
        return unsafe { avx2::dot_mixed(w, x) };
    }
    dot_mixed_body(w, x)
}

/// `y += a x` over the common length.
#[inline]
pub(crate) fn axpy_f64(y: &mut [f64], a: f64, x: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if have_avx2() {
        // SAFETY: AVX2 is present (checked just above).
        return unsafe { avx2::axpy_f64(y, a, x) };
    }
    axpy_f64_body(y, a, x)
}

/// `y += a x` for f64 `y` and f32 `x` over the common length.
#[inline]
pub(crate) fn axpy_mixed(y: &mut [f64], a: f64, x: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    if have_avx2() {
        // SAFETY: AVX2 is present (checked just above).
        return unsafe { avx2::axpy_mixed(y, a, x) };
    }
    axpy_mixed_body(y, a, x)
}

/// Whether every value of `v` is finite: the check of `MatRef::check_finite` as a yes or no,
/// for the predict paths that check each block of rows where they score it (one pass over the
/// data instead of two); on a no they call `check_finite` for its error, which names the first
/// bad value.
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if have_avx2() {
        // SAFETY: AVX2 is present (checked just above).
        return unsafe { avx2::all_finite(v) };
    }
    all_finite_body(v)
}

/// Asks the CPU to start loading `row` into the caches (a hint; no effect on results).
///
/// The coordinate-descent and SGD passes visit the rows in a shuffled order, which the
/// hardware prefetcher cannot guess, so each row would start with a cache miss per line;
/// issuing the loads of the next row while the current one is processed hides that latency.
#[inline(always)]
pub(crate) fn prefetch<T>(row: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let bytes = std::mem::size_of_val(row);
        let base = row.as_ptr().cast::<i8>();
        let mut off = 0;
        while off < bytes {
            // SAFETY: a prefetch never faults and reads nothing architecturally; the address
            // is inside `row` (off < its size in bytes), and SSE is part of x86-64's baseline.
            #[allow(unused_unsafe)]
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(base.add(off))
            };
            off += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = row;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values whose products and partial sums are exact in f64, so any summation order gives
    /// the same answer as the hand-computed one.
    fn ints(n: usize, mul: i64) -> Vec<f64> {
        (0..n).map(|k| ((k as i64 * mul) % 17 - 8) as f64).collect()
    }

    #[test]
    fn dots_match_the_plain_sum_at_every_length() {
        for n in [0, 1, 7, 15, 16, 17, 33, 343] {
            let (a, b) = (ints(n, 3), ints(n, 5));
            let want: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert_eq!(dot_f64(&a, &b), want, "n = {n}");
            assert_eq!(dot_f64_body(&a, &b), want, "n = {n}");
            let bf: Vec<f32> = b.iter().map(|&v| v as f32).collect();
            assert_eq!(dot_mixed(&a, &bf), want, "n = {n}");
            assert_eq!(dot_mixed_body(&a, &bf), want, "n = {n}");
        }
    }

    #[test]
    fn axpys_add_a_times_x() {
        for n in [0, 5, 16, 343] {
            let x = ints(n, 7);
            let xf: Vec<f32> = x.iter().map(|&v| v as f32).collect();
            let want: Vec<f64> = (0..n).map(|k| k as f64 - 2.5 * x[k]).collect();
            let mut y: Vec<f64> = (0..n).map(|k| k as f64).collect();
            axpy_f64(&mut y, -2.5, &x);
            assert_eq!(y, want);
            let mut y: Vec<f64> = (0..n).map(|k| k as f64).collect();
            axpy_mixed(&mut y, -2.5, &xf);
            assert_eq!(y, want);
        }
    }

    #[test]
    fn all_finite_finds_any_bad_value() {
        let mut v: Vec<f64> = (0..1000).map(|k| k as f64 * 0.5 - 3.0).collect();
        assert!(all_finite(&v) && all_finite_body(&v) && all_finite(&[]));
        for (at, bad) in [
            (0, f64::NAN),
            (63, f64::INFINITY),
            (64, f64::NEG_INFINITY),
            (999, f64::NAN),
        ] {
            let keep = v[at];
            v[at] = bad;
            assert!(!all_finite(&v) && !all_finite_body(&v), "{at}");
            v[at] = keep;
        }
        assert!(all_finite(&[f64::MAX, f64::MIN_POSITIVE, -0.0, 5e-324]));
    }

    #[test]
    fn both_builds_give_bit_identical_sums() {
        let a: Vec<f64> = (0..343).map(|k| (k as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..343).map(|k| (k as f64 * 1.91).cos()).collect();
        let bf: Vec<f32> = b.iter().map(|&v| v as f32).collect();
        assert_eq!(dot_f64(&a, &b).to_bits(), dot_f64_body(&a, &b).to_bits());
        assert_eq!(
            dot_mixed(&a, &bf).to_bits(),
            dot_mixed_body(&a, &bf).to_bits()
        );
        let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot_f64(&a, &b) - naive).abs() < 1e-12);
    }
}
