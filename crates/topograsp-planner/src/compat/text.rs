//! Numbers as they come back from text: haf_grasping passes features through two text files.
//!
//! It writes each feature value with `setprecision(4)` (C++ streams: `printf("%.4g")`), then
//! `svm-scale` reads that with `strtod` and writes each scaled value with `printf("%g")`
//! (6 significant digits), which `svm-predict` reads with `strtod` again. A value therefore
//! reaches the model rounded twice. [`printf_g_round_in_place`] gives the values such a round
//! trip yields, without building strings: glibc prints the exact binary value correctly rounded
//! to the digits (ties to even) and `strtod` reads the decimal back correctly rounded, so the
//! result is `r * 10^k` rounded once, `r` the integer of the first digits.
//!
//! The fast path scales by a power of ten (an error below 3e-7 of the last digit for up to
//! 9 digits, 2e-10 for 6) and divides the rounded digits by an exact power of ten; a value within 1e-6 of
//! a rounding tie, or with an exponent beyond the exact powers of ten, takes Rust's own exact
//! formatting (correctly rounded, ties to even as glibc's) and parse.

/// The powers of ten that are exact in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The value `strtod` reads from `printf("%.{digits}g", v)` (`digits` in 1..=9). Zeros
/// (with their sign), infinities and NaN come back unchanged. (The planner rounds whole
/// rows with [`printf_g_round_in_place`]; this one value at a time is what the tests check.)
#[cfg(test)]
pub fn printf_g_value(v: f64, digits: u32) -> f64 {
    let (out, slow) = fast(v, digits);
    if slow {
        exact(v, digits)
    } else {
        out
    }
}

/// [`printf_g_value`] of every value, in place: blocks of values go through the branch-free
/// fast path (compiled with AVX2 when the CPU has it: no fused multiply-add is involved, so
/// both builds give the same values), then the few that need it through the exact one.
pub fn printf_g_round_in_place(values: &mut [f64], digits: u32) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the only requirement of `round_avx2` is AVX2, checked just above.
        unsafe { round_avx2(values, digits) };
        return;
    }
    round_body(values, digits);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn round_avx2(values: &mut [f64], digits: u32) {
    round_body(values, digits);
}

#[inline(always)]
fn round_body(values: &mut [f64], digits: u32) {
    const BLOCK: usize = 64;
    let mut out = [0f64; BLOCK];
    let mut slow = [false; BLOCK];
    for chunk in values.chunks_mut(BLOCK) {
        for ((v, o), s) in chunk.iter().zip(out.iter_mut()).zip(slow.iter_mut()) {
            (*o, *s) = fast(*v, digits);
        }
        for (k, v) in chunk.iter_mut().enumerate() {
            *v = if slow[k] { exact(*v, digits) } else { out[k] };
        }
    }
}

/// Powers of ten from 1e-22 to 1e22 (`SCALE[k]` = 10^(k - 22)), to scale a value into its
/// digits; those below 1 are rounded, which moves the scaled value by at most 2e-16 of it.
const SCALE: [f64; 45] = [
    1e-22, 1e-21, 1e-20, 1e-19, 1e-18, 1e-17, 1e-16, 1e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10,
    1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
    1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The fast path, without branches on the data: the value, and whether it must be redone
/// exactly (zero, not finite, outside the exact powers of ten, or within 1e-6 of a rounding
/// tie in its last digit; the last also covers the scaling error).
#[inline(always)]
fn fast(v: f64, digits: u32) -> (f64, bool) {
    let a = v.abs();
    // a is in [2^e, 2^(e+1)), so floor(log10 a) is `est` or `est + 1`, with
    // est = floor(e log10 2) = (e * 1233) >> 12 for the exponents of f64.
    let e = (a.to_bits() >> 52) as i32 - 1023;
    let est = (e * 1233) >> 12;
    let p0 = digits as i32 - 1 - est;
    let in_range = (-21..=22).contains(&p0) && a > 0.0 && a < f64::INFINITY;
    let p0 = p0.clamp(-21, 22);
    // m = a 10^p in [10^(digits-1), 10^digits): the product with p0 is at least
    // 10^(digits-1) up to the scaling error; when it reaches 10^digits the exponent was
    // est + 1.
    let m0 = a * SCALE[(p0 + 22) as usize];
    let big = m0 >= POW10[digits as usize];
    let p = p0 - big as i32;
    let m = a * SCALE[(p + 22) as usize];
    // Truncation is floor for 0 <= m < 2^31.
    let whole = m as i32 as f64;
    let frac = m - whole;
    let near_tie = (frac - 0.5).abs() < 1e-6;
    let r = whole + (frac > 0.5) as i32 as f64;
    // r 10^-p rounded once, from exact powers of ten: what strtod reads.
    let divided = r / POW10[p.clamp(0, 22) as usize];
    let multiplied = r * POW10[(-p).clamp(0, 22) as usize];
    let out = if p >= 0 { divided } else { multiplied };
    (out.copysign(v), !in_range || near_tie)
}

/// The slow, exact path: Rust's correctly rounded formatting, parsed back (zeros, infinities
/// and NaN unchanged).
fn exact(v: f64, digits: u32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let text = format!("{:.*e}", digits as usize - 1, v);
    text.parse()
        .expect("Rust's exponent formatting of a finite f64 parses")
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn known_values_as_printf_prints_them() {
        // Each pair: the value and what printf("%.4g") / printf("%g") prints (checked against
        // C's printf: Python's '%.4g' % v gives the same digits).
        let four = [
            (0.15f64, "0.15"),
            (0.123456, "0.1235"),
            (1234.5, "1234"),  // a tie (1234.5 is exact): to even
            (1235.5, "1236"),  // a tie: to even
            (1.0625, "1.062"), // a tie
            (9999.5, "1e+04"),
            (0.00012345, "0.0001234"), // not a tie: 0.00012345 is below it in binary
            (-2.34567, "-2.346"),
            (123456789.0, "1.235e+08"),
            (6.02e-23, "6.02e-23"),
            (-1.0, "-1"),
            (3.8146973e-6, "3.815e-06"),
        ];
        for (v, text) in four {
            let want: f64 = text.parse().unwrap();
            assert_eq!(printf_g_value(v, 4), want, "{v}");
        }
        let six = [
            (0.1234565f64, "0.123456"), // below the tie in binary
            (-0.98765432, "-0.987654"),
            (0.5, "0.5"),
            (1e-7, "1e-07"),
            (2.5e-7, "2.5e-07"),
            (0.9999995, "1"), // above the tie in binary: rounds up to 1
        ];
        for (v, text) in six {
            let want: f64 = text.parse().unwrap();
            assert_eq!(printf_g_value(v, 6), want, "{v}");
        }
        assert_eq!(printf_g_value(-0.0, 4).to_bits(), (-0.0f64).to_bits());
        assert_eq!(printf_g_value(0.0, 6), 0.0);
        assert!(printf_g_value(f64::NAN, 6).is_nan());
        assert_eq!(printf_g_value(f64::INFINITY, 4), f64::INFINITY);
    }

    #[test]
    fn fast_path_equals_exact_formatting() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20);
        for _ in 0..200_000 {
            // f32 features of all sizes (as haf_grasping writes them) and f64 scaled values.
            let f: f32 = rng.random_range(-1.0f32..1.0) * 10f32.powi(rng.random_range(-12..9));
            let v = f as f64;
            assert_eq!(printf_g_value(v, 4), exact(v, 4), "{v:e}");
            let s: f64 = rng.random_range(-1.5..1.5) * 10f64.powi(rng.random_range(-9..4));
            assert_eq!(printf_g_value(s, 6), exact(s, 6), "{s:e}");
        }
        // Around powers of ten, where the exponent estimate is off by one.
        for k in -30..30 {
            let p = 10f64.powi(k);
            for v in [p, p.next_up(), p.next_down(), p * 0.99995, p * 0.9999995] {
                for d in [4, 6] {
                    assert_eq!(printf_g_value(v, d), exact(v, d), "{v:e} {d}");
                }
            }
        }
        // Subnormal and huge values go the slow way and still agree.
        for v in [1e-310, 5e-324, 1.7e308, -2.2e-308] {
            assert_eq!(printf_g_value(v, 4), exact(v, 4));
        }
    }
}
