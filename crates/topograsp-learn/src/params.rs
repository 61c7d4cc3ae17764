//! Learner parameters as text: `name=value` pairs from the command line and experiment files.
//!
//! Each learner's parameter struct implements [`Params`]; the helpers below parse one value and
//! produce errors that name the learner, the parameter and what is accepted.
//!
//! Inside the crate a learner writes its parameters once, as a table given to the
//! `learner_params!` macro: one line per parameter with its name (and aliases), the field, how
//! its text is parsed ([`number`], [`count`], [`flag`], [`seed`], [`choice`] or a closure),
//! its range text and its meaning. The macro derives `describe` (the defaults shown as
//! [`ParamText`] of `Default::default()`), `set` and `values` from it, so the three always list
//! the same parameters in the same order.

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

/// How a parameter's value is written as text (in `values()` and as its default); parsing
/// the text back gives the same value.
pub trait ParamText {
    /// The value as text.
    fn param_text(&self) -> String;
}

impl ParamText for f64 {
    fn param_text(&self) -> String {
        self.to_string()
    }
}

impl ParamText for usize {
    fn param_text(&self) -> String {
        self.to_string()
    }
}

impl ParamText for u64 {
    fn param_text(&self) -> String {
        self.to_string()
    }
}

impl ParamText for bool {
    fn param_text(&self) -> String {
        self.to_string()
    }
}

/// An optional number: `none` or the number.
impl ParamText for Option<f64> {
    fn param_text(&self) -> String {
        self.map_or("none".into(), |v| v.to_string())
    }
}

/// A parameter that takes one of a fixed set of names.
pub trait Choice: Copy + PartialEq + 'static {
    /// Every accepted name with its value, in the order errors list them; a value's first
    /// name is its text.
    const CHOICES: &'static [(&'static str, Self)];

    /// The value's text: its first name in [`Choice::CHOICES`].
    fn choice_name(&self) -> &'static str {
        Self::CHOICES
            .iter()
            .find(|(_, v)| v == self)
            .map_or("?", |(name, _)| name)
    }
}

impl<T: Choice> ParamText for T {
    fn param_text(&self) -> String {
        self.choice_name().into()
    }
}

/// A finite number satisfying `ok`; `expected` is shown when it does not.
pub fn number(
    expected: &'static str,
    ok: fn(f64) -> bool,
) -> impl Fn(&str, &str, &str) -> Result<f64> {
    move |learner, name, value| parse_f64(learner, name, value, expected, ok)
}

/// A whole number satisfying `ok`; `expected` is shown when it does not.
pub fn count(
    expected: &'static str,
    ok: fn(usize) -> bool,
) -> impl Fn(&str, &str, &str) -> Result<usize> {
    move |learner, name, value| parse_usize(learner, name, value, expected, ok)
}

/// `true` / `false` (see [`parse_bool`]).
pub fn flag() -> impl Fn(&str, &str, &str) -> Result<bool> {
    parse_bool
}

/// A whole number >= 0 (see [`parse_u64`]).
pub fn seed() -> impl Fn(&str, &str, &str) -> Result<u64> {
    parse_u64
}

/// One of `T`'s names (see [`parse_choice`]).
pub fn choice<T: Choice>() -> impl Fn(&str, &str, &str) -> Result<T> {
    |learner, name, value| {
        let names: Vec<&str> = T::CHOICES.iter().map(|(n, _)| *n).collect();
        let picked = parse_choice(learner, name, value, &names)?;
        Ok(T::CHOICES
            .iter()
            .find(|(n, _)| *n == picked)
            .map(|(_, v)| *v)
            .expect("a name parse_choice accepted"))
    }
}

/// Implements [`Params`] for a parameter struct from one table line per parameter:
///
/// ```text
/// learner_params! {
///     StructName, "learner-name";
///     "name" | "alias" => field = parser, "range text", "meaning text";
///     ...
/// }
/// ```
///
/// `parser` is one of [`number`], [`count`], [`flag`], [`seed`], [`choice`] or any closure
/// `|learner, name, value| -> Result<T>`; the field's type implements [`ParamText`]. Errors name
/// the parameter by its first name, also when it was set through an alias.
macro_rules! learner_params {
    (
        $ty:ty, $learner:expr;
        $( $name:literal $(| $alias:literal)* => $field:ident = $parse:expr, $range:literal, $meaning:literal; )+
    ) => {
        impl $crate::params::Params for $ty {
            const LEARNER: &'static str = $learner;

            fn describe() -> Vec<$crate::params::ParamInfo> {
                let d = <$ty as Default>::default();
                vec![$(
                    $crate::params::ParamInfo {
                        name: $name,
                        default: $crate::params::ParamText::param_text(&d.$field),
                        range: $range,
                        meaning: $meaning,
                    },
                )+]
            }

            fn set(&mut self, name: &str, value: &str) -> $crate::Result<()> {
                match name {
                    $( $name $(| $alias)* => {
                        self.$field = $crate::params::parse_with(&$parse, $learner, $name, value)?
                    } )+
                    _ => return Err($crate::params::unknown_param::<Self>(name)),
                }
                Ok(())
            }

            fn values(&self) -> Vec<(String, String)> {
                vec![$(
                    ($name.to_string(), $crate::params::ParamText::param_text(&self.$field)),
                )+]
            }
        }
    };
}
pub(crate) use learner_params;

/// Runs `parse` on one value: a parser takes `(learner, parameter, value)` and returns the
/// value or an error naming all three and what is accepted. (The macro calls it so that a
/// closure's argument types are known.)
#[doc(hidden)]
pub fn parse_with<T>(
    parse: &impl Fn(&str, &str, &str) -> Result<T>,
    learner: &str,
    name: &str,
    value: &str,
) -> Result<T> {
    parse(learner, name, value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Shape {
        Round,
        Square,
    }

    impl Choice for Shape {
        const CHOICES: &'static [(&'static str, Self)] = &[
            ("round", Shape::Round),
            ("circle", Shape::Round),
            ("square", Shape::Square),
        ];
    }

    #[derive(Debug, Clone, PartialEq)]
    struct Demo {
        c: f64,
        n: usize,
        shape: Shape,
        tol: Option<f64>,
        on: bool,
        seed: u64,
    }

    impl Default for Demo {
        fn default() -> Self {
            Self {
                c: 0.5,
                n: 3,
                shape: Shape::Square,
                tol: None,
                on: true,
                seed: 7,
            }
        }
    }

    fn parse_tol(learner: &str, name: &str, value: &str) -> Result<Option<f64>> {
        match value {
            "none" => Ok(None),
            _ => parse_f64(learner, name, value, "> 0 | none", |v| v > 0.0).map(Some),
        }
    }

    learner_params! {
        Demo, "demo";
        "C" | "c" => c = number("> 0", |v| v > 0.0), "> 0", "a penalty";
        "n" => n = count(">= 2", |v| v >= 2), ">= 2 (or more)", "a count";
        "shape" => shape = choice(), "round | square", "a choice";
        "tol" => tol = parse_tol, "> 0 | none", "an optional number";
        "on" => on = flag(), "true | false", "a flag";
        "seed" => seed = seed(), ">= 0", "a seed";
    }

    #[test]
    fn the_table_gives_describe_set_and_values_in_one_order() {
        let info = Demo::describe();
        let shown: Vec<_> = info
            .iter()
            .map(|p| format!("{} {} [{}] {}", p.name, p.default, p.range, p.meaning))
            .collect();
        assert_eq!(
            shown,
            [
                "C 0.5 [> 0] a penalty",
                "n 3 [>= 2 (or more)] a count",
                "shape square [round | square] a choice",
                "tol none [> 0 | none] an optional number",
                "on true [true | false] a flag",
                "seed 7 [>= 0] a seed",
            ]
        );
        let p = Demo::from_pairs(&[
            ("c".into(), "2".into()),
            ("n".into(), "4".into()),
            ("shape".into(), "circle".into()),
            ("tol".into(), "0.25".into()),
            ("on".into(), "no".into()),
            ("seed".into(), "11".into()),
        ])
        .unwrap();
        assert_eq!(
            p,
            Demo {
                c: 2.0,
                n: 4,
                shape: Shape::Round,
                tol: Some(0.25),
                on: false,
                seed: 11,
            }
        );
        // A value's text is its first name; values() parse back to the same parameters.
        let values = p.values();
        assert_eq!(values[2], ("shape".to_string(), "round".to_string()));
        assert_eq!(Demo::from_pairs(&values).unwrap(), p);
        let keys: Vec<_> = values.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["C", "n", "shape", "tol", "on", "seed"]);
    }

    #[test]
    fn table_errors_name_the_first_name_and_what_is_accepted() {
        let err = |k: &str, v: &str| {
            Demo::from_pairs(&[(k.into(), v.into())])
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("c", "0"),
            "learner demo: parameter C = \"0\" is not valid (expected > 0)"
        );
        assert_eq!(
            err("n", "1"),
            "learner demo: parameter n = \"1\" is not valid (expected >= 2)"
        );
        assert_eq!(
            err("shape", "oval"),
            "learner demo: parameter shape = \"oval\" is not valid (expected round | circle | \
             square)"
        );
        assert_eq!(
            err("tol", "-1"),
            "learner demo: parameter tol = \"-1\" is not valid (expected > 0 | none)"
        );
        assert_eq!(
            err("on", "maybe"),
            "learner demo: parameter on = \"maybe\" is not valid (expected true or false)"
        );
        assert_eq!(
            err("seed", "-3"),
            "learner demo: parameter seed = \"-3\" is not valid (expected a whole number >= 0)"
        );
        assert_eq!(
            err("size", "1"),
            "learner demo has no parameter \"size\"; its parameters are: C (default 0.5; > 0), \
             n (default 3; >= 2 (or more)), shape (default square; round | square), tol (default \
             none; > 0 | none), on (default true; true | false), seed (default 7; >= 0)"
        );
    }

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
