//! The grid's parameters: size, cell edge and what empty cells hold.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::GridError;

/// Largest number of rows or columns a [`GridConfig`] accepts (a guard against typos such as
/// `--size 14000`; 4096 x 4096 cells are 64 MiB of `f32`).
pub const MAX_CELLS_PER_SIDE: usize = 4096;

/// What a cell that received no point holds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum Fill {
    /// 0 m, haf_grasping's choice (the table top in the table frame). The default.
    #[default]
    Zero,
    /// `NaN`, so "no data" stays visible; features over such cells are `NaN`.
    Nan,
    /// The lowest height among the occupied cells of the same grid (0 when no cell is occupied).
    Min,
    /// A fixed height in metres.
    Value(f32),
}

impl fmt::Display for Fill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fill::Zero => f.write_str("zero"),
            Fill::Nan => f.write_str("nan"),
            Fill::Min => f.write_str("min"),
            Fill::Value(v) => write!(f, "{v}"),
        }
    }
}

impl FromStr for Fill {
    type Err = GridError;
    /// `zero`, `nan`, `min` or a finite number of metres (e.g. `-0.01`).
    fn from_str(s: &str) -> Result<Self, GridError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "zero" | "0" => Ok(Fill::Zero),
            "nan" => Ok(Fill::Nan),
            "min" => Ok(Fill::Min),
            other => match other.parse::<f32>() {
                Ok(v) if v.is_finite() => Ok(Fill::Value(v)),
                _ => Err(GridError::Parse(format!(
                    "fill {s:?}: expected zero, nan, min or a finite height in metres"
                ))),
            },
        }
    }
}

impl From<Fill> for String {
    fn from(f: Fill) -> String {
        f.to_string()
    }
}

impl TryFrom<String> for Fill {
    type Error = GridError;
    fn try_from(s: String) -> Result<Self, GridError> {
        s.parse()
    }
}

/// How to build a height grid.
///
/// | field | default | range | meaning |
/// |---|---|---|---|
/// | `rows` | 14 | 1..=4096 | cells along x (row `i` from x) |
/// | `cols` | 14 | 1..=4096 | cells along y (column `j` from y) |
/// | `resolution_m` | 0.01 | finite, > 0 | cell edge, metres |
/// | `fill` | [`Fill::Zero`] | | what empty cells hold |
///
/// The grid is centred on the frame origin and covers `-rows*res/2 < x < rows*res/2` and
/// `-cols*res/2 < y < cols*res/2` (strict on both sides).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridConfig {
    /// Rows (cells along x).
    pub rows: usize,
    /// Columns (cells along y).
    pub cols: usize,
    /// Cell edge length, metres.
    pub resolution_m: f64,
    /// What empty cells hold.
    pub fill: Fill,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self {
            rows: 14,
            cols: 14,
            resolution_m: 0.01,
            fill: Fill::Zero,
        }
    }
}

impl GridConfig {
    /// A square `n x n` grid with the given resolution and the default fill.
    pub fn square(n: usize, resolution_m: f64) -> Self {
        Self {
            rows: n,
            cols: n,
            resolution_m,
            fill: Fill::Zero,
        }
    }

    /// Checks the ranges in the table above; the error names the field and the range.
    pub fn validate(&self) -> Result<(), GridError> {
        for (name, v) in [("rows", self.rows), ("cols", self.cols)] {
            if v == 0 || v > MAX_CELLS_PER_SIDE {
                return Err(GridError::Config(format!(
                    "{name} = {v}: expected 1..={MAX_CELLS_PER_SIDE}"
                )));
            }
        }
        if !(self.resolution_m.is_finite() && self.resolution_m > 0.0) {
            return Err(GridError::Config(format!(
                "resolution_m = {}: expected a finite number of metres > 0",
                self.resolution_m
            )));
        }
        if let Fill::Value(v) = self.fill {
            if !v.is_finite() {
                return Err(GridError::Config(format!(
                    "fill = {v}: expected a finite height"
                )));
            }
        }
        Ok(())
    }

    /// Half the extent along x, metres (`rows * resolution_m / 2`).
    pub fn half_extent_x_m(&self) -> f64 {
        self.rows as f64 * self.resolution_m / 2.0
    }

    /// Half the extent along y, metres (`cols * resolution_m / 2`).
    pub fn half_extent_y_m(&self) -> f64 {
        self.cols as f64 * self.resolution_m / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_bad_field() {
        assert!(GridConfig::default().validate().is_ok());
        let e = GridConfig {
            rows: 0,
            ..GridConfig::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "bad grid configuration: rows = 0: expected 1..=4096"
        );
        let e = GridConfig {
            resolution_m: -0.01,
            ..GridConfig::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("resolution_m = -0.01"), "{e}");
        assert!(GridConfig {
            resolution_m: f64::NAN,
            ..GridConfig::default()
        }
        .validate()
        .is_err());
        assert!(GridConfig {
            cols: 5000,
            ..GridConfig::default()
        }
        .validate()
        .is_err());
    }

    #[test]
    fn fill_parses_and_prints() {
        for (text, fill) in [
            ("zero", Fill::Zero),
            ("NaN", Fill::Nan),
            ("min", Fill::Min),
            ("-0.25", Fill::Value(-0.25)),
        ] {
            assert_eq!(text.parse::<Fill>().unwrap(), fill);
        }
        assert_eq!(Fill::Value(-0.25).to_string(), "-0.25");
        assert_eq!(Fill::Nan.to_string().parse::<Fill>().unwrap(), Fill::Nan);
        let e = "high".parse::<Fill>().unwrap_err().to_string();
        assert!(
            e.contains("expected zero, nan, min or a finite height"),
            "{e}"
        );
        assert!("inf".parse::<Fill>().is_err());
    }
}
