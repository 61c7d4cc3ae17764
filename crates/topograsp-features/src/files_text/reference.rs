//! The `str`-based svmlight and csv readers as they were before issue 21 (main at the
//! rebase), kept as the reference the byte-level readers are tested against: same rows, same
//! bits, same error texts.

use std::path::Path;

use topograsp_io::limits::{MAX_DENSE_VALUES, MAX_FEATURES};

use super::Parsed;
use crate::{FeatureError, Result};

fn parse_label(tok: &str, place: &str) -> Result<i8> {
    match tok.parse::<f64>() {
        Ok(1.0) => Ok(1),
        Ok(-1.0) => Ok(-1),
        Ok(0.0) => Ok(0),
        _ => Err(FeatureError::file(
            place,
            format!(
                "label {tok:?} is not +1, -1 or 0 (expected +1 = grasp succeeds, -1 = fails, \
                 0 = unlabelled)"
            ),
        )),
    }
}

fn parse_value(tok: &str, place: &str, what: &str) -> Result<f64> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        // Every learner needs finite features: say where, not later "feature 3 of row 17".
        Ok(_) => Err(FeatureError::file(
            place,
            format!("{what}: {tok:?} is not finite (features must be finite numbers)"),
        )),
        Err(_) => Err(FeatureError::file(
            place,
            format!("{what}: {tok:?} is not a number"),
        )),
    }
}

pub(super) fn read_csv(path: &Path, name: &str) -> Result<Parsed> {
    let text = std::fs::read_to_string(path).map_err(|e| FeatureError::io(path, e))?;
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((k, l)) => break (k, l),
            None => {
                return Err(FeatureError::file(
                    name,
                    "empty file (expected a header `label,<names>`)",
                ))
            }
        }
    };
    let hplace = format!("{name}:{}", header.0 + 1);
    let cols: Vec<String> = header.1.split(',').map(|s| s.trim().to_string()).collect();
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
    if let Some(k) = names
        .iter()
        .position(|c| c.is_empty() || c.parse::<f64>().is_ok())
    {
        return Err(FeatureError::file(
            hplace,
            format!(
                "header field {} is {:?}, not an attribute name (expected a header \
                 `label,<attribute names>`, or `<attribute names>` for unlabelled rows)",
                k + 1 + usize::from(labelled),
                names[k]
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
    let first_value = usize::from(labelled);
    let mut x = Vec::new();
    let mut y = Vec::new();
    let mut at = Vec::new();
    for (k, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let place = format!("{name}:{}", k + 1);
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != d + first_value {
            let expected = if labelled {
                format!("{}: the label and {d} attributes", d + 1)
            } else {
                format!("{d} attributes, as the header without `label` names")
            };
            return Err(FeatureError::file(
                place,
                format!("{} fields (expected {expected})", fields.len()),
            ));
        }
        y.push(if labelled {
            parse_label(fields[0], &place)?
        } else {
            0
        });
        for (c, f) in fields[first_value..].iter().enumerate() {
            x.push(parse_value(
                f,
                &place,
                &format!("column {} ({})", c + 1 + first_value, names[c]),
            )?);
        }
        at.push(k + 1);
    }
    Ok(Parsed {
        x,
        n_features: d,
        labels: y,
        names: Some(names.to_vec()),
        lines: at,
        no_labels: (!labelled).then(|| "the csv header has no `label` column".to_string()),
    })
}
pub(super) fn read_svmlight(path: &Path, name: &str, n_features: Option<usize>) -> Result<Parsed> {
    let text = std::fs::read_to_string(path).map_err(|e| FeatureError::io(path, e))?;
    let mut rows: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut y = Vec::new();
    let mut at = Vec::new();
    let mut max_index = 0usize;
    for (k, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut toks = line.split_whitespace();
        let Some(label) = toks.next() else { continue };
        let place = format!("{name}:{}", k + 1);
        y.push(parse_label(label, &place)?);
        at.push(k + 1);
        let mut row = Vec::new();
        let mut last = 0usize;
        for tok in toks {
            let (i, v) = tok
                .split_once(':')
                .ok_or_else(|| FeatureError::file(&place, format!("{tok:?} is not index:value")))?;
            if i == "qid" {
                continue;
            }
            let i: usize = i.parse().map_err(|_| {
                FeatureError::file(
                    &place,
                    format!("index {i:?} in {tok:?} is not a positive integer"),
                )
            })?;
            if i <= last {
                return Err(FeatureError::file(
                    &place,
                    format!("index {i} after {last} (expected 1-based increasing indices)"),
                ));
            }
            if i > MAX_FEATURES {
                return Err(FeatureError::file(
                    &place,
                    format!("index {i} is above the limit of {MAX_FEATURES} features"),
                ));
            }
            if let Some(d) = n_features {
                if i > d {
                    return Err(FeatureError::file(
                        &place,
                        format!("index {i} is beyond the {d} attributes named in the sidecar"),
                    ));
                }
            }
            last = i;
            row.push((i, parse_value(v, &place, &format!("value of index {i}"))?));
        }
        max_index = max_index.max(last);
        rows.push(row);
    }
    let d = n_features.unwrap_or(max_index).max(1);
    // Zeros are omitted, so a short file can describe a large matrix: bound it before
    // allocating.
    if rows
        .len()
        .checked_mul(d)
        .is_none_or(|v| v > MAX_DENSE_VALUES)
    {
        return Err(FeatureError::file(
            name,
            format!(
                "{} rows of {d} features are more than the limit of {MAX_DENSE_VALUES} values \
                 for a sparse file",
                rows.len()
            ),
        ));
    }
    let mut x = vec![0.0; rows.len() * d];
    for (r, row) in rows.iter().enumerate() {
        for &(i, v) in row {
            x[r * d + i - 1] = v;
        }
    }
    Ok(Parsed {
        x,
        n_features: d,
        labels: y,
        names: None,
        lines: at,
        no_labels: None,
    })
}
