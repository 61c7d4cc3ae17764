//! Option text the front ends share: the search area as `XxY` centimetres (`topograsp grasp
//! --area`, `topograsp-ros ros2 --area`), and numbers printed short in the errors about
//! options (a `{}` of 1e300 is 301 digits).

use crate::{PlannerError, Result};

/// The search area written `XxY` in centimetres (`18x30`; `x` or `X`, spaces allowed around
/// the numbers), in metres. `option` names the text in errors (e.g. `--area`).
///
/// ```
/// assert_eq!(topograsp_planner::parse_area_cm("--area", "18x30").unwrap(), [0.18, 0.30]);
/// ```
pub fn parse_area_cm(option: &str, text: &str) -> Result<[f64; 2]> {
    let bad = |m: String| PlannerError::Options(format!("{option} {text:?}: {m}"));
    let parts: Vec<&str> = text.split(['x', 'X']).map(str::trim).collect();
    if parts.len() != 2 {
        return Err(bad("expected XxY in centimetres, e.g. 18x30".into()));
    }
    let mut area_m = [0.0; 2];
    for (k, p) in parts.iter().enumerate() {
        let cm: f64 = p
            .parse()
            .map_err(|_| bad(format!("{p:?} is not a number of centimetres")))?;
        if !(cm.is_finite() && cm > 0.0) {
            return Err(bad(format!(
                "{p:?} is not a positive, finite number of centimetres"
            )));
        }
        area_m[k] = cm / 100.0;
    }
    Ok(area_m)
}

/// `v` as `{}` prints it (`0.25`, `-1`, `0.000000001`), unless that takes more than 20
/// characters: then in exponent form (`1e300` rather than a 1 and 300 zeros, `5e-324`).
///
/// ```
/// assert_eq!(topograsp_planner::short_number(1e300), "1e300");
/// assert_eq!(topograsp_planner::short_number(0.25), "0.25");
/// assert_eq!(topograsp_planner::short_number(1e-30_f32), "1e-30");
/// ```
pub fn short_number<T: std::fmt::Display + std::fmt::LowerExp>(v: T) -> String {
    let plain = v.to_string();
    if plain.len() <= 20 {
        plain
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area_err(text: &str) -> String {
        parse_area_cm("--area", text).unwrap_err().to_string()
    }

    #[test]
    fn areas_parse_to_metres() {
        assert_eq!(parse_area_cm("--area", "18x30").unwrap(), [0.18, 0.30]);
        assert_eq!(parse_area_cm("--area", " 32 X 44 ").unwrap(), [0.32, 0.44]);
        assert_eq!(parse_area_cm("--area", "0.5x1e1").unwrap(), [0.005, 0.1]);
    }

    #[test]
    fn bad_areas_name_the_option_the_text_and_what_was_expected() {
        for text in ["18", "18by30", "18x30x5", ""] {
            assert_eq!(
                area_err(text),
                format!("--area {text:?}: expected XxY in centimetres, e.g. 18x30")
            );
        }
        assert_eq!(
            area_err("axe30"),
            "--area \"axe30\": \"a\" is not a number of centimetres"
        );
        assert_eq!(
            area_err("18x"),
            "--area \"18x\": \"\" is not a number of centimetres"
        );
        for (text, part) in [
            ("0x30", "0"),
            ("18x-3", "-3"),
            ("infx30", "inf"),
            ("18xNaN", "NaN"),
        ] {
            assert_eq!(
                area_err(text),
                format!(
                    "--area {text:?}: {part:?} is not a positive, finite number of centimetres"
                )
            );
        }
        assert_eq!(
            parse_area_cm("area", "1").unwrap_err().to_string(),
            "area \"1\": expected XxY in centimetres, e.g. 18x30"
        );
    }

    #[test]
    fn numbers_print_short() {
        assert_eq!(short_number(1e300), "1e300");
        assert_eq!(short_number(-1.5e300), "-1.5e300");
        assert_eq!(short_number(5e-324), "5e-324");
        assert_eq!(short_number(1e20), "1e20");
        // up to 20 characters as `{}` prints them
        assert_eq!(short_number(1e19), "10000000000000000000");
        assert_eq!(short_number(1e-9), "0.000000001");
        assert_eq!(short_number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(short_number(-1.0), "-1");
        assert_eq!(short_number(f64::INFINITY), "inf");
        assert_eq!(short_number(f64::NAN), "NaN");
    }
}
