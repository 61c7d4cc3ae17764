//! Numbers as they come back from text: haf_grasping passes features through two text files.
//!
//! It writes each feature value with `setprecision(4)` (C++ streams: `printf("%.4g")`), then
//! `svm-scale` reads that with `strtod` and writes each scaled value with `printf("%g")`
//! (6 significant digits), which `svm-predict` reads with `strtod` again. A value therefore
//! reaches the model rounded twice. [`printf_g_value`] gives the value such a round trip
//! yields, without building strings: glibc prints the exact binary value correctly rounded
//! to the digits (ties to even) and `strtod` reads the decimal back correctly rounded, so the
//! result is `r * 10^k` rounded once, `r` the integer of the first digits.
//!
//! The fast path multiplies by an exact power of ten (an error below 2e-10 of the last
//! digit); a value within 1e-6 of a rounding tie, or with an exponent beyond the exact powers
//! of ten, takes Rust's own exact formatting (correctly rounded, ties to even as glibc's)
//! and parse.

/// The powers of ten that are exact in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The value `strtod` reads from `printf("%.{digits}g", v)` (`digits` in 1..=15). Zeros
/// (with their sign), infinities and NaN come back unchanged.
#[inline]
pub fn printf_g_value(v: f64, digits: u32) -> f64 {
    debug_assert!((1..=15).contains(&digits));
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let a = v.abs();
    let exp2 = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    // floor(exp2 * log10(2)), possibly one low; corrected below from the scaled value.
    let mut e10 = (exp2 * 1233) >> 12;
    let (lo, hi) = (POW10[digits as usize - 1], POW10[digits as usize]);
    for _ in 0..3 {
        let p = digits as i32 - 1 - e10;
        if p.unsigned_abs() as usize >= POW10.len() {
            break;
        }
        let m = if p >= 0 {
            a * POW10[p as usize]
        } else {
            a / POW10[(-p) as usize]
        };
        if m >= hi {
            e10 += 1;
            continue;
        }
        if m < lo {
            e10 -= 1;
            continue;
        }
        let whole = m.floor();
        let frac = m - whole;
        if (frac - 0.5).abs() < 1e-6 {
            break;
        }
        let r = if frac > 0.5 { whole + 1.0 } else { whole };
        let out = if p >= 0 {
            r / POW10[p as usize]
        } else {
            r * POW10[(-p) as usize]
        };
        return out.copysign(v);
    }
    exact(v, digits)
}

/// The slow, exact path: Rust's correctly rounded formatting, parsed back.
fn exact(v: f64, digits: u32) -> f64 {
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
