//! The csv reader of feature files (see [`super`] for the rules both text readers keep):
//! a header naming the attributes, then one row of comma-separated numbers per line.

use std::path::Path;

use topograsp_io::limits::MAX_FEATURES;

use super::{
    as_str_line, ascii, for_each_line, label_of, parse_f64, parse_label, parse_value, skip_spaces,
    trim, value_of, Parsed,
};
use crate::{FeatureError, Result};

/// A csv file: a header `label,<names>` (or `<names>` for unlabelled rows), then one line of
/// fields per row; blank lines are skipped.
// A function of its own in profiles (callgrind figures in docs/benchmarks.md).
#[inline(never)]
pub(crate) fn read_csv(path: &Path, name: &str) -> Result<Parsed> {
    let mut header: Option<(usize, Vec<String>, bool)> = None;
    let mut x = Vec::new();
    let mut y = Vec::new();
    let mut at = Vec::new();
    for_each_line(path, |k, line| {
        let Some((_, names, labelled)) = &header else {
            let l = as_str_line(line);
            if l.trim().is_empty() {
                return Ok(());
            }
            header = Some(csv_header(l, k, name)?);
            return Ok(());
        };
        let (d, first_value) = (names.len(), usize::from(*labelled));
        let place = || format!("{name}:{k}");
        let wrong_count = |n: usize| {
            let expected = if *labelled {
                format!("{}: the label and {d} attributes", d + 1)
            } else {
                format!("{d} attributes, as the header without `label` names")
            };
            FeatureError::file(place(), format!("{n} fields (expected {expected})"))
        };
        if let Some(label) = csv_row_plain(line, d + first_value, *labelled, &mut x) {
            y.push(label);
            at.push(k);
            return Ok(());
        }
        let what = |c: usize| format!("column {} ({})", c + 1 + first_value, names[c]);
        if line.is_ascii() {
            if trim(line).is_empty() {
                return Ok(());
            }
            // The count first (its error comes before any field's), then the fields.
            let n = line.iter().filter(|&&b| b == b',').count() + 1;
            if n != d + first_value {
                return Err(wrong_count(n));
            }
            let mut fs = line.split(|&b| b == b',').map(trim);
            let label = if *labelled {
                let f = fs.next().unwrap_or_default();
                label_of(parse_f64(f), ascii(f), &place())?
            } else {
                0
            };
            for (c, f) in fs.enumerate() {
                let v = match parse_f64(f) {
                    Some(v) if v.is_finite() => v,
                    v => value_of(v, ascii(f), &place(), &what(c))?,
                };
                x.push(v);
            }
            y.push(label);
        } else {
            let l = as_str_line(line);
            if l.trim().is_empty() {
                return Ok(());
            }
            let fs: Vec<&str> = l.split(',').map(str::trim).collect();
            if fs.len() != d + first_value {
                return Err(wrong_count(fs.len()));
            }
            y.push(if *labelled {
                parse_label(fs[0], &place())?
            } else {
                0
            });
            for (c, f) in fs[first_value..].iter().enumerate() {
                x.push(parse_value(f, &place(), &what(c))?);
            }
        }
        at.push(k);
        Ok(())
    })?;
    let Some((_, names, labelled)) = header else {
        return Err(FeatureError::file(
            name,
            "empty file (expected a header `label,<names>`)",
        ));
    };
    Ok(Parsed {
        x,
        n_features: names.len(),
        labels: y,
        names: Some(names),
        lines: at,
        no_labels: (!labelled).then(|| "the csv header has no `label` column".to_string()),
    })
}

/// A csv row of `fields` plain decimals read in one scan (issue 21: `split`, `trim` and the
/// comma count each walked the line again): each field's number is parsed where it starts
/// (after ASCII spaces), then only ASCII spaces may come before its comma or the line's end,
/// which is exactly the field `trim` gives to `parse_f64` (the number's bytes, read whole).
/// The label (`+1`, `-1` or `0`, when `labelled`) is returned and the values pushed onto `x`.
/// `None`, with `x` as it was, for any other row: a field count off, a blank line, a field that
/// is not a finite plain decimal, a non-ASCII byte; the general path then reads the row and
/// gives its error, so values and errors are those of before (`files_text/tests.rs` compares
/// both with the reference readers on generated files).
#[inline]
fn csv_row_plain(line: &[u8], fields: usize, labelled: bool, x: &mut Vec<f64>) -> Option<i8> {
    if fields == 0 {
        return None;
    }
    let start = x.len();
    let mut rest = line;
    let mut label = 0i8;
    for c in 0..fields {
        skip_spaces(&mut rest);
        let number = fast_float2::parse_partial::<f64, _>(rest)
            .ok()
            .filter(|&(v, used)| used > 0 && v.is_finite());
        let Some((v, used)) = number else {
            x.truncate(start);
            return None;
        };
        rest = &rest[used..];
        skip_spaces(&mut rest);
        let last = c + 1 == fields;
        match rest.split_first() {
            None if last => {}
            Some((b',', after)) if !last => rest = after,
            _ => {
                x.truncate(start);
                return None;
            }
        }
        if labelled && c == 0 {
            label = match v {
                1.0 => 1,
                -1.0 => -1,
                0.0 => 0,
                _ => return None,
            };
        } else {
            x.push(v);
        }
    }
    Some(label)
}

/// The header line `line` (number `k`): the attribute names and whether a label comes first.
fn csv_header(line: &str, k: usize, name: &str) -> Result<(usize, Vec<String>, bool)> {
    let hplace = format!("{name}:{k}");
    let cols: Vec<String> = line.split(',').map(|s| s.trim().to_string()).collect();
    // `label,<names>`: labelled (or label 0) rows; `<names>` alone: unlabelled rows, as
    // `write_unlabelled` writes them.
    let labelled = cols.first().map(String::as_str) == Some("label");
    let names = if labelled { &cols[1..] } else { &cols[..] };
    if names.is_empty() {
        return Err(FeatureError::file(
            hplace,
            "the header must be `label,<attribute names>` with at least one attribute",
        ));
    }
    if let Some(c) = names
        .iter()
        .position(|c| c.is_empty() || c.parse::<f64>().is_ok())
    {
        return Err(FeatureError::file(
            hplace,
            format!(
                "header field {} is {:?}, not an attribute name (expected a header \
                 `label,<attribute names>`, or `<attribute names>` for unlabelled rows)",
                c + 1 + usize::from(labelled),
                names[c]
            ),
        ));
    }
    let d = names.len();
    if d > MAX_FEATURES {
        return Err(FeatureError::file(
            hplace,
            format!("{d} attributes are above the limit of {MAX_FEATURES} features"),
        ));
    }
    Ok((k, names.to_vec(), labelled))
}
