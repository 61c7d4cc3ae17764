//! The text readers of feature files (svmlight and csv) behind [`crate::files`]: labels,
//! values and the bounds on what a file may claim (`topograsp_io::limits`), with errors naming
//! the file and line.
//!
//! They read at the speed of the bytes (issue 21): the file is read in blocks (streaming,
//! never whole in memory as text), each line is split and its numbers parsed straight from
//! the bytes, with no allocation per line or token. They accept exactly what the `str`-based
//! readers before them accepted (kept as the tests' reference, `files_text/reference.rs`) and
//! give the same values and the same error texts:
//! * a number that `fast-float2` reads whole to a finite value is a plain decimal
//!   (`[+-]digits[.digits][e[+-]digits]`, or `[+-].digits...`: its grammar, which is
//!   `str::parse`'s for decimals) and correctly rounded, so the same `f64` as `str::parse`
//!   gives; any other text (`inf`, `NaN`, overflow, garbage) goes to `str::parse`, which decides;
//! * an index is a run of at most 18 digits; anything else goes to `str::parse::<usize>`;
//! * a line holding a byte outside ASCII (where `split_whitespace` and `trim` know more
//!   whitespace than ASCII's) is read by the `str` code itself;
//! * as `read_to_string` did, a file that is not UTF-8 is an I/O error, even when an earlier
//!   line has an error of its own: after a bad line the rest of the file is still checked.
//!
//! Hand-written around `fast-float2` (the numbers) and `memchr` (line ends, comments) rather
//! than taken from a crate: the svmlight readers on crates.io allocate per line or token and
//! have their own error texts and rules (0-based indices, `qid` handling), and the errors here
//! must stay those users already see.

use std::io::Read;
use std::path::Path;

use topograsp_io::limits::{MAX_DENSE_VALUES, MAX_FEATURES};

use crate::{FeatureError, Result};

pub(crate) use csv::read_csv;

mod csv;
#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;

/// What a text reader found.
pub(crate) struct Parsed {
    pub(crate) x: Vec<f64>,
    pub(crate) n_features: usize,
    pub(crate) labels: Vec<i8>,
    pub(crate) names: Option<Vec<String>>,
    pub(crate) lines: Vec<usize>,
    pub(crate) no_labels: Option<String>,
}

/// Bytes read from the file at a time.
const BLOCK: usize = 1 << 20;

/// The lines of a file, read in blocks: `each(line_number, bytes)` for every line (without its
/// `\n`), as `str::lines` numbers them. The first error `each` returns stops the parsing, but
/// the rest of the file is still read and checked to be UTF-8 (a file that is not is an I/O
/// error, whatever else is wrong, as `read_to_string` made it).
fn for_each_line(path: &Path, mut each: impl FnMut(usize, &[u8]) -> Result<()>) -> Result<()> {
    let io = |e| FeatureError::io(path, e);
    let mut f = std::fs::File::open(path).map_err(io)?;
    let mut buf: Vec<u8> = Vec::with_capacity(BLOCK + 4096);
    let mut line_no = 0usize;
    let mut failed: Option<FeatureError> = None;
    let mut valid_utf8 = true;
    let mut eof = false;
    while !eof {
        let start = buf.len();
        buf.resize(start + BLOCK, 0);
        let got = loop {
            match f.read(&mut buf[start..]) {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(io(e)),
            }
        };
        buf.truncate(start + got);
        eof = got == 0;
        // Complete lines: up to the last `\n` (all of it at the end of the file). What was
        // left from the block before holds no `\n`.
        let end = if eof {
            buf.len()
        } else {
            match memchr::memrchr(b'\n', &buf[start..]) {
                Some(p) => start + p + 1,
                None => continue,
            }
        };
        let mut rest = &buf[..end];
        while !rest.is_empty() {
            let (line, next) = match memchr::memchr(b'\n', rest) {
                Some(p) => (&rest[..p], &rest[p + 1..]),
                None => (rest, &rest[rest.len()..]),
            };
            rest = next;
            if !line.is_ascii() && std::str::from_utf8(line).is_err() {
                valid_utf8 = false;
                break;
            }
            line_no += 1;
            if failed.is_none() {
                if let Err(e) = each(line_no, line) {
                    failed = Some(e);
                }
            }
        }
        if !valid_utf8 {
            break;
        }
        buf.drain(..end);
    }
    if !valid_utf8 {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        )));
    }
    failed.map_or(Ok(()), Err)
}

/// `str::lines` drops a `\r` before the `\n`; the ASCII paths treat `\r` as whitespace, the
/// `str` paths get the line as `lines` gave it.
fn as_str_line(line: &[u8]) -> &str {
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    // Checked by `for_each_line`.
    std::str::from_utf8(line).unwrap_or("")
}

/// `char::is_whitespace` for ASCII bytes (which `u8::is_ascii_whitespace` is not: it leaves out
/// the vertical tab).
#[inline(always)]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\x0b' | b'\x0c' | b'\r')
}

/// `tok.parse::<f64>()` of an ASCII token, the plain decimals by `fast-float2`.
#[inline]
fn parse_f64(tok: &[u8]) -> Option<f64> {
    // A finite value read from every byte came from fast-float2's decimal grammar (its
    // `inf` / `nan` give no finite value), which accepts exactly the decimals `str::parse`
    // does (tests/numbers_parse_to_the_bits_str_parse_gives).
    if let Ok((v, used)) = fast_float2::parse_partial::<f64, _>(tok) {
        if used == tok.len() && v.is_finite() {
            return Some(v);
        }
    }
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// Drops the whitespace at the start of `rest`.
#[inline]
fn skip_spaces(rest: &mut &[u8]) {
    let n = rest
        .iter()
        .position(|&b| !is_space(b))
        .unwrap_or(rest.len());
    *rest = &rest[n..];
}

/// The next whitespace-separated token of `rest` (as `split(is_space)` without the empty
/// pieces would give it), and `rest` after it.
#[inline]
fn next_token<'a>(rest: &mut &'a [u8]) -> Option<&'a [u8]> {
    skip_spaces(rest);
    if rest.is_empty() {
        return None;
    }
    let n = rest.iter().position(|&b| is_space(b)).unwrap_or(rest.len());
    let tok = &rest[..n];
    *rest = &rest[n..];
    Some(tok)
}

/// A token `digits:decimal` at the start of `rest`, followed by whitespace or the end:
/// (index, finite value, bytes used), exactly what `parse_index` and `parse_f64` give for its
/// two halves; `None` for any other token (read by the general path).
#[inline]
fn index_value(rest: &[u8]) -> Option<(usize, f64, usize)> {
    let digits = rest
        .iter()
        .take(19)
        .take_while(|b| b.is_ascii_digit())
        .count();
    if digits == 0 || digits > 18 || rest.get(digits) != Some(&b':') {
        return None;
    }
    let i = rest[..digits]
        .iter()
        .fold(0usize, |v, &d| v * 10 + usize::from(d - b'0'));
    let value = &rest[digits + 1..];
    let (v, used) = fast_float2::parse_partial::<f64, _>(value).ok()?;
    // As in `parse_f64`: finite and up to a token end, so a plain decimal.
    let end = digits + 1 + used;
    (used > 0 && v.is_finite() && rest.get(end).is_none_or(|&b| is_space(b))).then_some((i, v, end))
}

/// `tok.parse::<usize>()` of an ASCII token.
#[inline]
fn parse_index(tok: &[u8]) -> Option<usize> {
    if !tok.is_empty() && tok.len() <= 18 && tok.iter().all(u8::is_ascii_digit) {
        return Some(
            tok.iter()
                .fold(0usize, |v, &d| v * 10 + usize::from(d - b'0')),
        );
    }
    std::str::from_utf8(tok).ok()?.parse::<usize>().ok()
}

/// `str::trim` of an ASCII field.
fn trim(f: &[u8]) -> &[u8] {
    let s = f.iter().position(|&b| !is_space(b)).unwrap_or(f.len());
    let e = f.iter().rposition(|&b| !is_space(b)).map_or(s, |e| e + 1);
    &f[s..e.max(s)]
}

/// The text of `tok`, which is ASCII or a slice of a `str` (so never `""` in fact).
fn ascii(tok: &[u8]) -> &str {
    std::str::from_utf8(tok).unwrap_or("")
}

/// The label of a row: +1, -1 or 0 (unlabelled).
pub(crate) fn parse_label(tok: &str, place: &str) -> Result<i8> {
    label_of(tok.parse::<f64>().ok(), tok, place)
}

fn label_of(v: Option<f64>, tok: &str, place: &str) -> Result<i8> {
    match v {
        Some(1.0) => Ok(1),
        Some(-1.0) => Ok(-1),
        Some(0.0) => Ok(0),
        _ => Err(FeatureError::file(
            place,
            format!(
                "label {tok:?} is not +1, -1 or 0 (expected +1 = grasp succeeds, -1 = fails, \
                 0 = unlabelled)"
            ),
        )),
    }
}

/// A feature value: a finite number.
pub(crate) fn parse_value(tok: &str, place: &str, what: &str) -> Result<f64> {
    value_of(tok.parse::<f64>().ok(), tok, place, what)
}

/// The feature value `v` parsed from `tok` (`None`: not a number).
#[inline]
fn value_of(v: Option<f64>, tok: &str, place: &str, what: &str) -> Result<f64> {
    match v {
        Some(v) if v.is_finite() => Ok(v),
        // Every learner needs finite features: say where, not later "feature 3 of row 17".
        Some(_) => Err(FeatureError::file(
            place,
            format!("{what}: {tok:?} is not finite (features must be finite numbers)"),
        )),
        None => Err(FeatureError::file(
            place,
            format!("{what}: {tok:?} is not a number"),
        )),
    }
}

/// An svmlight file: `label index:value ...` per line, `#` comments, 1-based increasing
/// indices (at most `n_features` when the sidecar names that many), zeros omitted.
// A function of its own in profiles (callgrind figures in docs/benchmarks.md).
#[inline(never)]
pub(crate) fn read_svmlight(path: &Path, name: &str, n_features: Option<usize>) -> Result<Parsed> {
    // (index, value) of every row, one after the other; an index is at most `MAX_FEATURES`.
    let mut values: Vec<(u32, f64)> = Vec::new();
    let mut row_ends: Vec<usize> = Vec::new();
    let mut y = Vec::new();
    let mut at = Vec::new();
    let mut max_index = 0usize;
    let place = |k: usize| format!("{name}:{k}");
    for_each_line(path, |k, line| {
        // `check_index` bounds the index by `MAX_FEATURES`, far below `u32::MAX`.
        let mut push = |i: usize, v: f64| values.push((i as u32, v));
        let last = if line.is_ascii() {
            let line = match memchr::memchr(b'#', line) {
                Some(p) => &line[..p],
                None => line,
            };
            let mut rest = line;
            let Some(label) = next_token(&mut rest) else {
                return Ok(());
            };
            let l = label_of(parse_f64(label), ascii(label), &place(k))?;
            y.push(l);
            at.push(k);
            let mut last = 0usize;
            loop {
                skip_spaces(&mut rest);
                // The common token, `digits:decimal` then a space or the end, in one scan.
                if let Some((i, v, used)) = index_value(rest) {
                    let i = check_index(Some(i), b"", b"", last, n_features, k, &place)?;
                    last = i;
                    push(i, v);
                    rest = &rest[used..];
                    continue;
                }
                let Some(tok) = next_token(&mut rest) else {
                    break;
                };
                let Some(c) = memchr::memchr(b':', tok) else {
                    return Err(FeatureError::file(
                        place(k),
                        format!("{:?} is not index:value", ascii(tok)),
                    ));
                };
                let (i, v) = (&tok[..c], &tok[c + 1..]);
                if i == b"qid" {
                    continue;
                }
                let i = check_index(parse_index(i), i, tok, last, n_features, k, &place)?;
                last = i;
                let v = match parse_f64(v) {
                    Some(x) if x.is_finite() => x,
                    x => value_of(x, ascii(v), &place(k), &format!("value of index {i}"))?,
                };
                push(i, v);
            }
            last
        } else {
            let line = as_str_line(line);
            let line = line.split('#').next().unwrap_or("");
            let mut toks = line.split_whitespace();
            let Some(label) = toks.next() else {
                return Ok(());
            };
            y.push(parse_label(label, &place(k))?);
            at.push(k);
            let mut last = 0usize;
            for tok in toks {
                let (i, v) = tok.split_once(':').ok_or_else(|| {
                    FeatureError::file(place(k), format!("{tok:?} is not index:value"))
                })?;
                if i == "qid" {
                    continue;
                }
                let i = check_index(
                    i.parse().ok(),
                    i.as_bytes(),
                    tok.as_bytes(),
                    last,
                    n_features,
                    k,
                    &place,
                )?;
                last = i;
                push(
                    i,
                    parse_value(v, &place(k), &format!("value of index {i}"))?,
                );
            }
            last
        };
        max_index = max_index.max(last);
        row_ends.push(values.len());
        Ok(())
    })?;
    let d = n_features.unwrap_or(max_index).max(1);
    // Zeros are omitted, so a short file can describe a large matrix: bound it before
    // allocating.
    if row_ends
        .len()
        .checked_mul(d)
        .is_none_or(|v| v > MAX_DENSE_VALUES)
    {
        return Err(FeatureError::file(
            name,
            format!(
                "{} rows of {d} features are more than the limit of {MAX_DENSE_VALUES} values \
                 for a sparse file",
                row_ends.len()
            ),
        ));
    }
    let mut x = vec![0.0; row_ends.len() * d];
    let mut start = 0;
    for (r, &end) in row_ends.iter().enumerate() {
        let row = &mut x[r * d..(r + 1) * d];
        for &(i, v) in &values[start..end] {
            row[i as usize - 1] = v;
        }
        start = end;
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

/// An index `i` (parsed from text `text` of token `tok`) after the row's previous one `last`.
fn check_index(
    i: Option<usize>,
    text: &[u8],
    tok: &[u8],
    last: usize,
    n_features: Option<usize>,
    k: usize,
    place: &impl Fn(usize) -> String,
) -> Result<usize> {
    let Some(i) = i else {
        // Both are text (`str` slices, or ASCII), decoded only for the error.
        let (text, tok) = (ascii(text), ascii(tok));
        return Err(FeatureError::file(
            place(k),
            format!("index {text:?} in {tok:?} is not a positive integer"),
        ));
    };
    if i <= last {
        return Err(FeatureError::file(
            place(k),
            format!("index {i} after {last} (expected 1-based increasing indices)"),
        ));
    }
    if i > MAX_FEATURES {
        return Err(FeatureError::file(
            place(k),
            format!("index {i} is above the limit of {MAX_FEATURES} features"),
        ));
    }
    if let Some(d) = n_features {
        if i > d {
            return Err(FeatureError::file(
                place(k),
                format!("index {i} is beyond the {d} attributes named in the sidecar"),
            ));
        }
    }
    Ok(i)
}
