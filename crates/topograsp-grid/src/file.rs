//! One height grid in a file, as `topograsp grid --format csv|json|npy` writes it: the reader
//! that `topograsp show` and `topograsp features extract --grid` share (and a fuzz target
//! calls), so both accept the same files with the same errors.
//!
//! Nothing is allocated for a size read from the file before it is checked: csv and JSON
//! grids hold what their text holds, and an `.npy` must hold exactly the bytes its shape needs.
//!
//! ```
//! use topograsp_grid::file::{parse_grid, GridFileFormat};
//! let g = parse_grid(b"0,0.5\n1,2\n", "g.csv", GridFileFormat::Csv, 0.01).unwrap();
//! assert_eq!((g.rows, g.cols, g.cells.clone()), (2, 2, vec![0.0, 0.5, 1.0, 2.0]));
//! let e = parse_grid(b"0,1\n2\n", "g.csv", GridFileFormat::Csv, 0.01).unwrap_err();
//! assert_eq!(e.to_string(), "g.csv, line 2: 1 values, expected 2 like line 1");
//! ```

use std::path::{Path, PathBuf};

use crate::{GridError, HeightGrid, Result};

/// The three grid file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridFileFormat {
    /// One line per grid row, comma-separated heights in metres (`nan` for an empty cell).
    Csv,
    /// `{"rows", "cols", "resolution_m", "cells": [[row 0], ...]}` (`null` for an empty cell).
    Json,
    /// A 2-D float32 (or float64) array.
    Npy,
}

impl GridFileFormat {
    /// The format of a `.csv`, `.json` or `.npy` name (any case); `None` for another one.
    pub fn from_extension(path: &Path) -> Option<GridFileFormat> {
        let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
        match ext.as_str() {
            "csv" => Some(GridFileFormat::Csv),
            "json" => Some(GridFileFormat::Json),
            "npy" => Some(GridFileFormat::Npy),
            _ => None,
        }
    }

    /// The format by content: the `.npy` magic, a JSON object, else csv.
    pub fn sniff(bytes: &[u8]) -> GridFileFormat {
        if bytes.starts_with(b"\x93NUMPY") {
            GridFileFormat::Npy
        } else if bytes.trim_ascii_start().starts_with(b"{") {
            GridFileFormat::Json
        } else {
            GridFileFormat::Csv
        }
    }
}

fn format_error(name: &str, line: Option<usize>, reason: String) -> GridError {
    GridError::Format {
        path: PathBuf::from(name),
        line,
        reason,
    }
}

/// Reads the grid in `path`, in the format of its extension, else by its content (see
/// [`GridFileFormat::sniff`]). A csv grid and a JSON grid without `resolution_m` get
/// `default_resolution_m`; an `.npy` grid always does.
pub fn read_grid_file(path: &Path, default_resolution_m: f64) -> Result<HeightGrid> {
    let bytes = std::fs::read(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = GridFileFormat::from_extension(path).unwrap_or(GridFileFormat::sniff(&bytes));
    parse_grid(
        &bytes,
        &path.display().to_string(),
        format,
        default_resolution_m,
    )
}

/// Parses a grid file's bytes in `format`; `name` names the file in errors.
pub fn parse_grid(
    bytes: &[u8],
    name: &str,
    format: GridFileFormat,
    default_resolution_m: f64,
) -> Result<HeightGrid> {
    match format {
        GridFileFormat::Npy => parse_npy(bytes, name, default_resolution_m),
        GridFileFormat::Csv | GridFileFormat::Json => {
            let text = std::str::from_utf8(bytes).map_err(|e| {
                format_error(
                    name,
                    None,
                    format!(
                        "byte offset {}: not UTF-8 text (expected a grid .csv, .json or .npy)",
                        e.valid_up_to()
                    ),
                )
            })?;
            if format == GridFileFormat::Csv {
                parse_csv(text, name, default_resolution_m)
            } else {
                parse_json(text, name, default_resolution_m)
            }
        }
    }
}

fn parse_npy(bytes: &[u8], name: &str, resolution_m: f64) -> Result<HeightGrid> {
    let npy_error = |reason: String| {
        GridError::Npy(topograsp_io::npy::NpyError::Format {
            path: PathBuf::from(name),
            reason,
        })
    };
    let (shape, cells) = match topograsp_io::npy::decode::<f32>(bytes) {
        Ok(a) => (a.shape, a.data),
        Err(e32) => match topograsp_io::npy::decode::<f64>(bytes) {
            Ok(a) => (a.shape, a.data.iter().map(|&v| v as f32).collect()),
            // Report the float32 reading's problem unless the file is float64.
            Err(e64) if e32.starts_with("element type <f8") => return Err(npy_error(e64)),
            Err(_) => return Err(npy_error(e32)),
        },
    };
    if shape.len() != 2 {
        return Err(format_error(
            name,
            None,
            format!("array of shape {shape:?} (expected a 2-D grid: rows x cols)"),
        ));
    }
    check_size(name, shape[0], shape[1])?;
    Ok(HeightGrid {
        rows: shape[0],
        cols: shape[1],
        resolution_m,
        cells,
    })
}

/// A grid has at least one cell (an `.npy` of shape `(0, 2^64 - 1)` holds no data).
fn check_size(name: &str, rows: usize, cols: usize) -> Result<()> {
    if rows == 0 || cols == 0 {
        return Err(format_error(
            name,
            None,
            format!("a {rows} x {cols} grid has no cell (expected at least one row and column)"),
        ));
    }
    Ok(())
}

fn parse_csv(text: &str, name: &str, resolution_m: f64) -> Result<HeightGrid> {
    let mut cells = Vec::new();
    let mut cols = 0;
    let mut rows = 0;
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let vals: Vec<&str> = line.split(',').map(str::trim).collect();
        if rows == 0 {
            cols = vals.len();
        } else if vals.len() != cols {
            return Err(format_error(
                name,
                Some(n + 1),
                format!("{} values, expected {cols} like line 1", vals.len()),
            ));
        }
        for (k, v) in vals.iter().enumerate() {
            let h: f32 = v.parse().map_err(|_| {
                format_error(
                    name,
                    Some(n + 1),
                    format!(
                        "value {}: {v:?} is not a number (expected comma-separated heights)",
                        k + 1
                    ),
                )
            })?;
            cells.push(h);
        }
        rows += 1;
    }
    if rows == 0 {
        return Err(format_error(
            name,
            None,
            "no grid rows (expected lines of comma-separated heights)".into(),
        ));
    }
    Ok(HeightGrid {
        rows,
        cols,
        resolution_m,
        cells,
    })
}

/// Parses a grid as `topograsp grid --format json` writes it: an object with `cells`, an
/// array of rows of heights in metres (`null` = NaN), and optionally `rows`, `cols` (checked
/// against `cells`) and `resolution_m` (else `default_resolution_m`).
fn parse_json(text: &str, name: &str, default_resolution_m: f64) -> Result<HeightGrid> {
    use serde_json::Value;
    const EXPECTED: &str =
        "expected {\"rows\", \"cols\", \"resolution_m\", \"cells\": [[row 0], ...]} \
                            as `topograsp grid --format json` writes it";
    let bad = |reason: String| format_error(name, None, reason);
    let v: Value = serde_json::from_str(text)
        .map_err(|e| bad(format!("not a JSON grid ({EXPECTED}): {e}")))?;
    let Some(obj) = v.as_object() else {
        return Err(bad(format!("the JSON is not an object ({EXPECTED})")));
    };
    let Some(cells_v) = obj.get("cells") else {
        return Err(bad(format!("no \"cells\" field ({EXPECTED})")));
    };
    let Some(rows_v) = cells_v.as_array() else {
        return Err(bad(format!(
            "\"cells\" is not an array of rows ({EXPECTED})"
        )));
    };
    if rows_v.is_empty() {
        return Err(bad(
            "\"cells\" holds no row (expected at least one row of heights)".into(),
        ));
    }
    let mut cells = Vec::new();
    let mut cols = 0;
    for (i, r) in rows_v.iter().enumerate() {
        let Some(r) = r.as_array() else {
            return Err(bad(format!(
                "cells[{i}] is not an array (expected a row of heights)"
            )));
        };
        if i == 0 {
            cols = r.len();
            if cols == 0 {
                return Err(bad("cells[0] is empty (expected a row of heights)".into()));
            }
        } else if r.len() != cols {
            return Err(bad(format!(
                "cells[{i}] has {} values, expected {cols} like cells[0]",
                r.len()
            )));
        }
        for (j, c) in r.iter().enumerate() {
            cells.push(match c {
                Value::Null => f32::NAN,
                c => c.as_f64().ok_or_else(|| {
                    bad(format!(
                        "cells[{i}][{j}] is {c}, not a number (expected a height in metres or null)"
                    ))
                })? as f32,
            });
        }
    }
    for (key, actual) in [("rows", rows_v.len()), ("cols", cols)] {
        if let Some(x) = obj.get(key) {
            if x.as_u64() != Some(actual as u64) {
                return Err(bad(format!(
                    "\"{key}\" is {x} but \"cells\" holds {actual} (expected them equal)"
                )));
            }
        }
    }
    let resolution_m = match obj.get("resolution_m") {
        None => default_resolution_m,
        Some(x) => match x.as_f64() {
            Some(r) if r.is_finite() && r > 0.0 => r,
            _ => {
                return Err(bad(format!(
                    "\"resolution_m\" is {x} (expected metres > 0)"
                )))
            }
        },
    };
    Ok(HeightGrid {
        rows: rows_v.len(),
        cols,
        resolution_m,
        cells,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(text: &str) -> Result<HeightGrid> {
        parse_grid(text.as_bytes(), "g.csv", GridFileFormat::Csv, 0.01)
    }

    #[test]
    fn the_three_formats_read_the_same_grid() {
        let from_csv = csv("0,0.5,nan\n1,2,3\n").unwrap();
        let json = br#"{"rows": 2, "cols": 3, "resolution_m": 0.02, "cells": [[0, 0.5, null], [1, 2, 3]]}"#;
        let from_json = parse_grid(json, "g.json", GridFileFormat::Json, 0.01).unwrap();
        let npy = topograsp_io::npy::encode(&[2, 3], &from_csv.cells);
        let from_npy = parse_grid(&npy, "g.npy", GridFileFormat::Npy, 0.01).unwrap();
        let npy64 = topograsp_io::npy::encode(
            &[2, 3],
            &from_csv.cells.iter().map(|&v| v as f64).collect::<Vec<_>>(),
        );
        let from_npy64 = parse_grid(&npy64, "g.npy", GridFileFormat::Npy, 0.01).unwrap();
        for g in [&from_json, &from_npy, &from_npy64] {
            assert_eq!((g.rows, g.cols), (2, 3));
            assert_eq!(&g.cells[..2], &from_csv.cells[..2]);
            assert!(g.cells[2].is_nan());
            assert_eq!(&g.cells[3..], &[1.0, 2.0, 3.0]);
        }
        assert_eq!(from_json.resolution_m, 0.02);
        assert_eq!(from_npy.resolution_m, 0.01);
        assert_eq!(GridFileFormat::sniff(&npy), GridFileFormat::Npy);
        assert_eq!(GridFileFormat::sniff(b"  {\"cells\""), GridFileFormat::Json);
        assert_eq!(GridFileFormat::sniff(b"0,1"), GridFileFormat::Csv);
    }

    #[test]
    fn errors_name_the_file_the_line_and_what_was_expected() {
        let e = |text: &str| csv(text).unwrap_err().to_string();
        assert_eq!(
            e("0,1,2\n0,x,2\n"),
            "g.csv, line 2: value 2: \"x\" is not a number (expected comma-separated heights)"
        );
        assert_eq!(
            e("\n \n"),
            "g.csv: no grid rows (expected lines of comma-separated heights)"
        );
        let bad = parse_grid(b"0,\xff", "g.csv", GridFileFormat::Csv, 0.01).unwrap_err();
        assert_eq!(
            bad.to_string(),
            "g.csv: byte offset 2: not UTF-8 text (expected a grid .csv, .json or .npy)"
        );
        let one_d = topograsp_io::npy::encode(&[3], &[0.0f32; 3]);
        let bad = parse_grid(&one_d, "g.npy", GridFileFormat::Npy, 0.01).unwrap_err();
        assert_eq!(
            bad.to_string(),
            "g.npy: array of shape [3] (expected a 2-D grid: rows x cols)"
        );
        let ints = b"\x93NUMPY\x01\x00\x10\x00{'descr': '<i4'}";
        let bad = parse_grid(ints, "g.npy", GridFileFormat::Npy, 0.01).unwrap_err();
        assert_eq!(
            bad.to_string(),
            "g.npy: not a supported .npy file: element type <i4 (expected <f4)"
        );
    }

    /// Issue 16: an `.npy` whose shape claims more cells than its bytes hold, or none, is
    /// refused before anything is allocated for it (a shape with a zero axis needs no data).
    #[test]
    fn issue_16_npy_grid_shapes_are_bounded() {
        let npy = |shape: &str| {
            let mut h = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
            while !(10 + h.len() + 1).is_multiple_of(64) {
                h.push(' ');
            }
            h.push('\n');
            let mut b = b"\x93NUMPY\x01\x00".to_vec();
            b.extend_from_slice(&(h.len() as u16).to_le_bytes());
            b.extend_from_slice(h.as_bytes());
            b
        };
        let e = parse_grid(
            &npy("(0, 18446744073709551615)"),
            "g.npy",
            GridFileFormat::Npy,
            0.01,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "g.npy: a 0 x 18446744073709551615 grid has no cell (expected at least one row and column)"
        );
        let e = parse_grid(
            &npy("(4294967296, 4294967296)"),
            "g.npy",
            GridFileFormat::Npy,
            0.01,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "g.npy: not a supported .npy file: shape overflows"
        );
    }
}
