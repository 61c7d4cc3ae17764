//! `DATA ascii`: one line of whitespace-separated values per point.
//!
//! Parsed straight from the byte slice (no per-token allocation) with `fast-float2`, which
//! rounds correctly to `f32`, so an ascii value read back is bit-for-bit the value written.

use super::header::{FieldKind, ParsedHeader, PcdHeader};
use crate::error::{CloudError, Place, Result};

#[inline]
fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r' || b == b'\x0b' || b == b'\x0c'
}

#[inline]
fn is_separator(b: u8) -> bool {
    is_space(b) || b == b'\n'
}

/// Length of the token at the start of `rest`.
#[inline]
fn token_len(rest: &[u8]) -> usize {
    rest.iter()
        .position(|&b| is_separator(b))
        .unwrap_or(rest.len())
}

/// Printable form of a bad token for a message (at most 40 characters).
fn shown(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    let mut t: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        t.push('…');
    }
    t
}

/// What the ascii loop tells its caller.
trait Sink {
    /// Value `v` of the current point (0-based, over all elements of all fields).
    fn value(&mut self, v: usize, token: &[u8]) -> std::result::Result<(), String>;
    /// Value `v` from the start of `rest` (the rest of the data); returns the bytes it took.
    /// The caller checks that a separator follows. The default finds the token's end first.
    #[inline]
    fn value_prefix(&mut self, v: usize, rest: &[u8]) -> std::result::Result<usize, String> {
        let len = token_len(rest);
        self.value(v, &rest[..len]).map(|_| len)
    }
    /// The current point is complete.
    fn end_point(&mut self);
}

/// Runs over the data lines, calling `sink` for each value; returns warnings.
fn run(
    bytes: &[u8],
    ph: &ParsedHeader,
    file: &str,
    value_names: &[&str],
    sink: &mut impl Sink,
) -> Result<Vec<String>> {
    let header = &ph.header;
    let per_point = value_names.len();
    let n = bytes.len();
    let mut i = ph.data_start;
    let mut line = ph.data_line;
    let mut done = 0usize;
    while done < header.points {
        while i < n && is_space(bytes[i]) {
            i += 1;
        }
        if i >= n {
            break;
        }
        if bytes[i] == b'\n' {
            i += 1;
            line += 1;
            continue;
        }
        if bytes[i] == b'#' {
            while i < n && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        for v in 0..per_point {
            if v > 0 {
                while i < n && is_space(bytes[i]) {
                    i += 1;
                }
                if i >= n || bytes[i] == b'\n' {
                    return Err(CloudError::format(
                        file,
                        Place::Line(line),
                        format!(
                            "{v} values on a data line: expected {per_point} ({})",
                            value_names.join(" ")
                        ),
                    ));
                }
            }
            let start = i;
            let place = |line| Place::Field {
                line,
                column: v + 1,
                name: value_names[v].to_string(),
            };
            i += sink
                .value_prefix(v, &bytes[start..])
                .map_err(|msg| CloudError::format(file, place(line), msg))?;
            if i < n && !is_separator(bytes[i]) {
                // A number followed by more characters ("1.5x"): the token is not a number.
                let token = &bytes[start..start + token_len(&bytes[start..])];
                return Err(CloudError::format(
                    file,
                    place(line),
                    bad_number(token, "a number"),
                ));
            }
        }
        while i < n && is_space(bytes[i]) {
            i += 1;
        }
        if i < n && bytes[i] != b'\n' {
            let mut extra = 0;
            while i < n && bytes[i] != b'\n' {
                if !is_space(bytes[i]) && (i == 0 || is_separator(bytes[i - 1])) {
                    extra += 1;
                }
                i += 1;
            }
            return Err(CloudError::format(
                file,
                Place::Line(line),
                format!(
                    "{} values on a data line: expected {per_point} ({})",
                    per_point + extra,
                    value_names.join(" ")
                ),
            ));
        }
        sink.end_point();
        done += 1;
    }
    if done < header.points {
        return Err(CloudError::format(
            file,
            Place::Line(line),
            format!(
                "truncated data: POINTS is {} but the data ends after {done} points",
                header.points
            ),
        ));
    }
    let mut warnings = Vec::new();
    let rest = &bytes[i.min(n)..];
    if let Some(k) = rest.iter().position(|&b| !is_separator(b)) {
        let extra_line = line + rest[..k].iter().filter(|&&b| b == b'\n').count();
        warnings.push(format!(
            "{file}: line {extra_line}: data after the {} points of POINTS ignored",
            header.points
        ));
    }
    Ok(warnings)
}

/// `Some(warnings)` when there are no points to read; an error when the values of one point
/// cannot fit in the data (so nothing is allocated per value for an absurd `COUNT`).
fn nothing_to_parse(bytes: &[u8], ph: &ParsedHeader, file: &str) -> Result<Option<Vec<String>>> {
    let header = &ph.header;
    let available = bytes.len().saturating_sub(ph.data_start);
    if header.points == 0 {
        let rest = &bytes[ph.data_start.min(bytes.len())..];
        let mut warnings = Vec::new();
        if rest.iter().any(|&b| !is_separator(b)) {
            warnings.push(format!(
                "{file}: line {}: data after the 0 points of POINTS ignored",
                ph.data_line
            ));
        }
        return Ok(Some(warnings));
    }
    let per_point = header.values_per_point();
    if per_point > available {
        return Err(CloudError::format(
            file,
            Place::Line(ph.data_line),
            format!(
                "truncated data: a point has {per_point} values but only {available} bytes follow the header"
            ),
        ));
    }
    Ok(None)
}

/// The name of every value on a data line (`normal[1]` for the second element of `normal`).
fn value_names(header: &PcdHeader) -> Vec<String> {
    let mut names = Vec::with_capacity(header.values_per_point());
    for f in &header.fields {
        if f.count == 1 {
            names.push(f.name.clone());
        } else {
            names.extend((0..f.count).map(|k| format!("{}[{k}]", f.name)));
        }
    }
    names
}

/// At most this many points are reserved up front: no allocation sized by the header alone.
fn capacity(bytes: &[u8], ph: &ParsedHeader, per_point: usize) -> usize {
    let available = bytes.len().saturating_sub(ph.data_start);
    // Each value needs at least one character and one separator.
    ph.header.points.min(available / (2 * per_point.max(1)) + 1)
}

fn bad_number(token: &[u8], what: &str) -> String {
    if token.is_empty() {
        format!("empty value: expected {what}")
    } else {
        format!("{:?} is not a number: expected {what}", shown(token))
    }
}

/// An integer token of TYPE `kind` (`I` or `U`) and SIZE `size`, checked against its type's
/// range as the full reader checks it, as an `f32` coordinate.
fn int_as_f32(kind: FieldKind, size: usize, token: &[u8]) -> std::result::Result<f32, String> {
    Ok(match (kind, size) {
        (FieldKind::Signed, 1) => parse_int::<i8>(token, "an integer of TYPE I SIZE 1")? as f32,
        (FieldKind::Signed, 2) => parse_int::<i16>(token, "an integer of TYPE I SIZE 2")? as f32,
        (FieldKind::Signed, 4) => parse_int::<i32>(token, "an integer of TYPE I SIZE 4")? as f32,
        (FieldKind::Signed, _) => parse_int::<i64>(token, "an integer of TYPE I SIZE 8")? as f32,
        (FieldKind::Unsigned, 1) => parse_int::<u8>(token, "an integer of TYPE U SIZE 1")? as f32,
        (FieldKind::Unsigned, 2) => parse_int::<u16>(token, "an integer of TYPE U SIZE 2")? as f32,
        (FieldKind::Unsigned, 4) => parse_int::<u32>(token, "an integer of TYPE U SIZE 4")? as f32,
        (FieldKind::Unsigned, _) => parse_int::<u64>(token, "an integer of TYPE U SIZE 8")? as f32,
        (FieldKind::Float, _) => unreachable!("floats are parsed as floats"),
    })
}

/// Only x, y, z are kept; every value is checked against its TYPE and SIZE as the full reader
/// checks it (a file one reader accepts, the other does too).
struct XyzSink {
    roles: Vec<u8>, // 0, 1, 2 for x, y, z (as f32), 3 for any other value
    /// TYPE and SIZE of each value, and whether it is a packed colour.
    kinds: Vec<(FieldKind, usize, bool)>,
    current: [f32; 3],
    points: Vec<[f32; 3]>,
    dropped: usize,
}

impl Sink for XyzSink {
    #[inline]
    fn value(&mut self, v: usize, token: &[u8]) -> std::result::Result<(), String> {
        let role = self.roles[v];
        let (kind, size, rgb) = self.kinds[v];
        if kind != FieldKind::Float {
            let x = int_as_f32(kind, size, token)?;
            if role < 3 {
                self.current[role as usize] = x;
            }
        } else if rgb && !token.is_empty() && token.iter().all(u8::is_ascii_digit) {
            // PCL's packed colour as the integer of its bits, as the full reader reads it
            parse_int::<u32>(token, "the 32 bits of a packed colour")?;
        } else if role < 3 {
            match fast_float2::parse::<f32, _>(token) {
                Ok(x) => self.current[role as usize] = x,
                Err(_) => return Err(bad_number(token, "a number")),
            }
        } else if fast_float2::parse::<f64, _>(token).is_err() {
            return Err(bad_number(token, "a number"));
        }
        Ok(())
    }

    #[inline]
    fn value_prefix(&mut self, v: usize, rest: &[u8]) -> std::result::Result<usize, String> {
        let role = self.roles[v];
        let (kind, _, rgb) = self.kinds[v];
        if kind != FieldKind::Float || rgb {
            let len = token_len(rest);
            return self.value(v, &rest[..len]).map(|_| len);
        }
        // A float: parse and find the end in one pass.
        let parsed = if role < 3 {
            fast_float2::parse_partial::<f32, _>(rest).map(|(x, len)| {
                self.current[role as usize] = x;
                len
            })
        } else {
            fast_float2::parse_partial::<f64, _>(rest).map(|(_, len)| len)
        };
        parsed.map_err(|_| bad_number(&rest[..token_len(rest)], "a number"))
    }

    #[inline]
    fn end_point(&mut self) {
        let p = self.current;
        if p[0].is_finite() && p[1].is_finite() && p[2].is_finite() {
            self.points.push(p);
        } else {
            self.dropped += 1;
        }
    }
}

/// Parses ascii data keeping x, y, z only: `(points, dropped_non_finite, warnings)`.
pub(crate) fn parse_xyz(
    bytes: &[u8],
    ph: &ParsedHeader,
    file: &str,
) -> Result<(Vec<[f32; 3]>, usize, Vec<String>)> {
    let header = &ph.header;
    if let Some(warnings) = nothing_to_parse(bytes, ph, file)? {
        return Ok((Vec::new(), 0, warnings));
    }
    let names = value_names(header);
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut roles = vec![3u8; names.len()];
    let mut kinds = Vec::with_capacity(names.len());
    let mut v = 0;
    for f in &header.fields {
        let rgb = is_packed_colour(&f.name, f.kind, f.size);
        kinds.extend(std::iter::repeat_n((f.kind, f.size, rgb), f.count));
        let axis = match f.name.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => 3,
        };
        // Only the first field of each name counts (header.field_index).
        if axis < 3 && header.field_index(&f.name) == Some(v_field(header, v)) {
            roles[v] = axis;
        }
        v += f.count;
    }
    let mut sink = XyzSink {
        roles,
        kinds,
        current: [0.0; 3],
        points: Vec::with_capacity(capacity(bytes, ph, names.len())),
        dropped: 0,
    };
    let warnings = run(bytes, ph, file, &name_refs, &mut sink)?;
    Ok((sink.points, sink.dropped, warnings))
}

/// The field index of value `v`.
fn v_field(header: &PcdHeader, v: usize) -> usize {
    let mut at = 0;
    for (k, f) in header.fields.iter().enumerate() {
        if v < at + f.count {
            return k;
        }
        at += f.count;
    }
    header.fields.len()
}

/// Every value, encoded into packed little-endian records.
struct RecordSink {
    /// (kind, size, byte offset in the record, is packed rgb) of each value.
    layout: Vec<(FieldKind, usize, usize, bool)>,
    point_size: usize,
    records: Vec<u8>,
    at: usize,
}

fn parse_int<T: std::str::FromStr + TryFrom<i128>>(
    token: &[u8],
    what: &str,
) -> std::result::Result<T, String> {
    let text = std::str::from_utf8(token).map_err(|_| bad_number(token, what))?;
    if let Ok(v) = text.parse::<T>() {
        return Ok(v);
    }
    // Forgiving: an integral float such as "3.0" or "1e3".
    match text.parse::<f64>() {
        Ok(f) if f.is_finite() && f.fract() == 0.0 && f.abs() < 1.8e19 => T::try_from(f as i128)
            .map_err(|_| format!("{:?} is out of range: expected {what}", shown(token))),
        Ok(_) => Err(format!(
            "{:?} is not an integer: expected {what}",
            shown(token)
        )),
        Err(_) => Err(bad_number(token, what)),
    }
}

impl Sink for RecordSink {
    fn value(&mut self, v: usize, token: &[u8]) -> std::result::Result<(), String> {
        if v == 0 {
            self.at = self.records.len();
            self.records.resize(self.at + self.point_size, 0);
        }
        let (kind, size, offset, rgb) = self.layout[v];
        let out = &mut self.records[self.at + offset..self.at + offset + size];
        macro_rules! int {
            ($t:ty, $what:expr) => {{
                let x: $t = parse_int(token, $what)?;
                out.copy_from_slice(&x.to_le_bytes());
            }};
        }
        match (kind, size) {
            (FieldKind::Float, 4) => {
                // PCL writes a packed rgb / rgba float as the unsigned integer of its bits.
                let bits_token = rgb && token.iter().all(u8::is_ascii_digit) && !token.is_empty();
                let x = if bits_token {
                    let bits: u32 = parse_int(token, "the 32 bits of a packed colour")?;
                    f32::from_bits(bits)
                } else {
                    fast_float2::parse::<f32, _>(token)
                        .map_err(|_| bad_number(token, "a number"))?
                };
                out.copy_from_slice(&x.to_le_bytes());
            }
            (FieldKind::Float, _) => {
                let x = fast_float2::parse::<f64, _>(token)
                    .map_err(|_| bad_number(token, "a number"))?;
                out.copy_from_slice(&x.to_le_bytes());
            }
            (FieldKind::Signed, 1) => int!(i8, "an integer of TYPE I SIZE 1"),
            (FieldKind::Signed, 2) => int!(i16, "an integer of TYPE I SIZE 2"),
            (FieldKind::Signed, 4) => int!(i32, "an integer of TYPE I SIZE 4"),
            (FieldKind::Signed, _) => int!(i64, "an integer of TYPE I SIZE 8"),
            (FieldKind::Unsigned, 1) => int!(u8, "an integer of TYPE U SIZE 1"),
            (FieldKind::Unsigned, 2) => int!(u16, "an integer of TYPE U SIZE 2"),
            (FieldKind::Unsigned, 4) => int!(u32, "an integer of TYPE U SIZE 4"),
            (FieldKind::Unsigned, _) => int!(u64, "an integer of TYPE U SIZE 8"),
        }
        Ok(())
    }

    fn end_point(&mut self) {}
}

/// Whether a field holds a packed colour that PCL writes as an integer in ascii.
pub(crate) fn is_packed_colour(name: &str, kind: FieldKind, size: usize) -> bool {
    (name == "rgb" || name == "rgba") && kind == FieldKind::Float && size == 4
}

/// Parses ascii data into packed records (every field kept): `(records, warnings)`.
pub(crate) fn parse_records(
    bytes: &[u8],
    ph: &ParsedHeader,
    file: &str,
) -> Result<(Vec<u8>, Vec<String>)> {
    let header = &ph.header;
    if let Some(warnings) = nothing_to_parse(bytes, ph, file)? {
        return Ok((Vec::new(), warnings));
    }
    let names = value_names(header);
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut layout = Vec::with_capacity(names.len());
    let mut offset = 0;
    for f in &header.fields {
        let rgb = is_packed_colour(&f.name, f.kind, f.size);
        for _ in 0..f.count {
            layout.push((f.kind, f.size, offset, rgb));
            offset += f.size;
        }
    }
    let point_size = header.point_size();
    let mut sink = RecordSink {
        layout,
        point_size,
        records: Vec::with_capacity(capacity(bytes, ph, names.len()) * point_size),
        at: 0,
    };
    let warnings = run(bytes, ph, file, &name_refs, &mut sink)?;
    Ok((sink.records, warnings))
}
