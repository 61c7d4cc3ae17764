//! Structural checks of fitted models read from files: shared pieces of the learners'
//! `check` methods. Each returns a message saying what is wrong and what was expected; the
//! model file reader puts the file and the learner in front of it.

/// The message type of the checks (wrapped into a [`crate::LearnError::File`] by the reader).
pub(crate) type Check = std::result::Result<(), String>;

/// Every value of `values` is finite; else names the first bad one as `what[i]`.
pub(crate) fn all_finite(what: &str, values: &[f64]) -> Check {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!(
            "{what}[{i}] is {} (every value must be finite)",
            values[i]
        )),
        None => Ok(()),
    }
}

/// `value` is finite; else names it.
pub(crate) fn finite(what: &str, value: f64) -> Check {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("{what} is {value} (it must be finite)"))
    }
}

/// A Platt sigmoid `(A, B)`, if any, is finite.
pub(crate) fn platt(prob_ab: Option<(f64, f64)>) -> Check {
    match prob_ab {
        Some((a, b)) if !(a.is_finite() && b.is_finite()) => Err(format!(
            "the Platt sigmoid (A, B) = ({a}, {b}) is not finite"
        )),
        _ => Ok(()),
    }
}

/// A linear model `w . x + intercept`: at least one weight, all finite, a finite intercept.
pub(crate) fn linear(w: &[f64], intercept: f64) -> Check {
    if w.is_empty() {
        return Err("it has no weights (expected one per feature)".into());
    }
    all_finite("weight w", w)?;
    finite("the intercept", intercept)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_first_bad_value() {
        assert_eq!(
            all_finite("w", &[1.0, f64::NAN, f64::INFINITY]).unwrap_err(),
            "w[1] is NaN (every value must be finite)"
        );
        assert_eq!(all_finite("w", &[1.0, -2.0]), Ok(()));
        assert_eq!(
            finite("rho", f64::NEG_INFINITY).unwrap_err(),
            "rho is -inf (it must be finite)"
        );
        assert_eq!(
            platt(Some((f64::NAN, 0.5))).unwrap_err(),
            "the Platt sigmoid (A, B) = (NaN, 0.5) is not finite"
        );
        assert_eq!(platt(None), Ok(()));
        assert_eq!(
            linear(&[], 0.0).unwrap_err(),
            "it has no weights (expected one per feature)"
        );
        assert_eq!(
            linear(&[0.5], f64::NAN).unwrap_err(),
            "the intercept is NaN (it must be finite)"
        );
    }
}
