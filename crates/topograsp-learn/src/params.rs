//! Learner parameters as text: `name=value` pairs from the command line and experiment files.
//!
//! Each learner's parameter struct implements [`Params`]; the helpers below parse one value and
//! produce errors that name the learner, the parameter and what is accepted.

use crate::{LearnError, Result};

/// One parameter of a learner, as `topograsp learners` lists it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParamInfo {
    /// Name as written in `name=value`.
    pub name: &'static str,
    /// The default, as text.
    pub default: String,
    /// Accepted values, e.g. `> 0`, `1..=1000`, `gini | entropy`.
    pub range: &'static str,
    /// One-line meaning.
    pub meaning: &'static str,
}

/// A learner's parameters: settable by name from text, listable, printable.
pub trait Params: Clone + Default {
    /// The learner's name as used on the CLI (`svm-rbf`, `knn`, ...).
    const LEARNER: &'static str;

    /// Every parameter with its default, range and meaning.
    fn describe() -> Vec<ParamInfo>;

    /// Sets parameter `name` from `value`; unknown names and bad values are errors that list
    /// the learner's parameters (see [`unknown_param`]).
    fn set(&mut self, name: &str, value: &str) -> Result<()>;

    /// The effective value of every parameter, as text, in [`Params::describe`]'s order.
    fn values(&self) -> Vec<(String, String)>;

    /// Parameters from `name=value` pairs applied to the defaults.
    fn from_pairs(pairs: &[(String, String)]) -> Result<Self> {
        let mut p = Self::default();
        for (k, v) in pairs {
            p.set(k, v)?;
        }
        Ok(p)
    }
}

/// A learner: parameters that fit a model. Implemented by every learner's parameter struct;
/// `fit` validates the parameters and the data (see [`crate::Dataset::check_trainable`]) first.
pub trait Learner: Params {
    /// The fitted model.
    type Fitted: crate::Model + Clone + serde::Serialize + serde::de::DeserializeOwned;

    /// Fits a model on `data`.
    fn fit(&self, data: &crate::Dataset) -> Result<Self::Fitted>;
}

/// Splits `name=value`; the error names the text.
pub fn split_pair(text: &str) -> Result<(String, String)> {
    match text.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(LearnError::Param(format!(
            "parameter {text:?} is not of the form name=value"
        ))),
    }
}

/// The error for an unknown parameter name: lists every parameter of the learner.
pub fn unknown_param<P: Params>(name: &str) -> LearnError {
    let list: Vec<String> = P::describe()
        .iter()
        .map(|p| format!("{} (default {}; {})", p.name, p.default, p.range))
        .collect();
    LearnError::Param(format!(
        "learner {} has no parameter {name:?}; its parameters are: {}",
        P::LEARNER,
        list.join(", ")
    ))
}

/// The error for a bad value: names learner, parameter, value and the accepted range.
pub fn bad_value(learner: &str, name: &str, value: &str, expected: &str) -> LearnError {
    LearnError::Param(format!(
        "learner {learner}: parameter {name} = {value:?} is not valid (expected {expected})"
    ))
}

/// Parses a finite `f64` that satisfies `ok`, else a [`bad_value`] error with `expected`.
pub fn parse_f64(
    learner: &str,
    name: &str,
    value: &str,
    expected: &str,
    ok: impl Fn(f64) -> bool,
) -> Result<f64> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() && ok(v) => Ok(v),
        _ => Err(bad_value(learner, name, value, expected)),
    }
}

/// Parses a `usize` that satisfies `ok`, else a [`bad_value`] error with `expected`.
pub fn parse_usize(
    learner: &str,
    name: &str,
    value: &str,
    expected: &str,
    ok: impl Fn(usize) -> bool,
) -> Result<usize> {
    match value.parse::<usize>() {
        Ok(v) if ok(v) => Ok(v),
        _ => Err(bad_value(learner, name, value, expected)),
    }
}

/// Parses a `u64` seed.
pub fn parse_u64(learner: &str, name: &str, value: &str) -> Result<u64> {
    value
        .parse::<u64>()
        .map_err(|_| bad_value(learner, name, value, "a whole number >= 0"))
}

/// Parses `true`/`false` (also `1`/`0`, `yes`/`no`).
pub fn parse_bool(learner: &str, name: &str, value: &str) -> Result<bool> {
    match value.to_ascii_lowercase().as_str() {
        "true" | "1" | "yes" => Ok(true),
        "false" | "0" | "no" => Ok(false),
        _ => Err(bad_value(learner, name, value, "true or false")),
    }
}

/// Parses one of `choices` (exact, lower case).
pub fn parse_choice<'c>(
    learner: &str,
    name: &str,
    value: &str,
    choices: &[&'c str],
) -> Result<&'c str> {
    choices
        .iter()
        .find(|c| **c == value)
        .copied()
        .ok_or_else(|| bad_value(learner, name, value, &choices.join(" | ")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_errors_name_learner_parameter_and_range() {
        let e = parse_f64("svm-rbf", "C", "-1", "> 0", |v| v > 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "learner svm-rbf: parameter C = \"-1\" is not valid (expected > 0)"
        );
        assert!(parse_f64("svm-rbf", "C", "nan", "> 0", |v| v > 0.0).is_err());
        assert_eq!(parse_usize("knn", "k", "3", ">= 1", |v| v >= 1).unwrap(), 3);
        assert!(parse_bool("svm-rbf", "probability", "maybe").is_err());
        assert_eq!(
            parse_choice("tree", "criterion", "gini", &["gini", "entropy"]).unwrap(),
            "gini"
        );
        assert_eq!(split_pair(" C = 10").unwrap(), ("C".into(), "10".into()));
        assert!(split_pair("=3").is_err());
    }
}
