//! The text header of a PCD file: parsed forgivingly (any line order, missing `VERSION`, extra
//! spaces, comments, `COLUMNS` for `FIELDS`), validated strictly.

use crate::error::{CloudError, Place, Result};

/// How the data after the header is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PcdEncoding {
    /// One line of whitespace-separated numbers per point.
    Ascii,
    /// Packed little-endian records, one per point.
    Binary,
    /// `u32` compressed size, `u32` raw size, then an LZF stream of the records stored field by
    /// field (all x values, then all y values, ...).
    BinaryCompressed,
}

impl PcdEncoding {
    /// The word after `DATA` in the header.
    pub fn keyword(self) -> &'static str {
        match self {
            PcdEncoding::Ascii => "ascii",
            PcdEncoding::Binary => "binary",
            PcdEncoding::BinaryCompressed => "binary_compressed",
        }
    }

    /// All encodings, in the order ascii, binary, binary_compressed.
    pub const ALL: [PcdEncoding; 3] = [
        PcdEncoding::Ascii,
        PcdEncoding::Binary,
        PcdEncoding::BinaryCompressed,
    ];
}

/// The `TYPE` of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldKind {
    /// Signed integer (`I`).
    Signed,
    /// Unsigned integer (`U`).
    Unsigned,
    /// IEEE float (`F`), 4 or 8 bytes.
    Float,
}

impl FieldKind {
    /// The letter used in the `TYPE` line.
    pub fn letter(self) -> char {
        match self {
            FieldKind::Signed => 'I',
            FieldKind::Unsigned => 'U',
            FieldKind::Float => 'F',
        }
    }
}

/// One entry of `FIELDS` with its `SIZE`, `TYPE` and `COUNT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PcdField {
    /// The field's name (`x`, `rgb`, `_` for padding, ...).
    pub name: String,
    /// Bytes per element: 1, 2, 4 or 8.
    pub size: usize,
    /// The element type.
    pub kind: FieldKind,
    /// Elements per point (at least 1).
    pub count: usize,
}

impl PcdField {
    /// A one-element field.
    pub fn new(name: &str, size: usize, kind: FieldKind) -> Self {
        Self {
            name: name.to_string(),
            size,
            kind,
            count: 1,
        }
    }

    /// Bytes the field takes in one point record.
    pub fn bytes(&self) -> usize {
        self.size * self.count
    }
}

/// A parsed and validated PCD header.
#[derive(Debug, Clone, PartialEq)]
pub struct PcdHeader {
    /// The `VERSION` value as written (`0.7`, `.7`, ...), `None` when the line is missing.
    pub version: Option<String>,
    /// The fields in record order.
    pub fields: Vec<PcdField>,
    /// `WIDTH` (points per row of an organized cloud, or all points).
    pub width: usize,
    /// `HEIGHT` (rows of an organized cloud; 1 when unorganized).
    pub height: usize,
    /// `VIEWPOINT`: translation (tx ty tz) and quaternion (qw qx qy qz).
    pub viewpoint: [f64; 7],
    /// `POINTS`, the number of point records in the data.
    pub points: usize,
    /// The `DATA` kind.
    pub encoding: PcdEncoding,
}

/// The default viewpoint: no translation, identity rotation.
pub const DEFAULT_VIEWPOINT: [f64; 7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];

impl PcdHeader {
    /// A header for `points` points of the given fields, unorganized (HEIGHT 1).
    pub fn unorganized(fields: Vec<PcdField>, points: usize, encoding: PcdEncoding) -> Self {
        Self {
            version: Some("0.7".to_string()),
            fields,
            width: points,
            height: 1,
            viewpoint: DEFAULT_VIEWPOINT,
            points,
            encoding,
        }
    }

    /// Bytes in one point record.
    pub fn point_size(&self) -> usize {
        self.fields.iter().map(PcdField::bytes).sum()
    }

    /// Byte offset of each field inside a record.
    pub fn offsets(&self) -> Vec<usize> {
        let mut at = 0;
        self.fields
            .iter()
            .map(|f| {
                let o = at;
                at += f.bytes();
                o
            })
            .collect()
    }

    /// Index of the first field called `name`.
    pub fn field_index(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|f| f.name == name)
    }

    /// Values per point (the sum of the counts), the number of tokens on an ascii data line.
    pub fn values_per_point(&self) -> usize {
        self.fields.iter().map(|f| f.count).sum()
    }

    /// The header text, ending with the `DATA` line and its newline.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let join = |f: &dyn Fn(&PcdField) -> String| {
            self.fields.iter().map(f).collect::<Vec<_>>().join(" ")
        };
        let _ = writeln!(s, "# .PCD v0.7 - Point Cloud Data file format");
        let _ = writeln!(s, "VERSION {}", self.version.as_deref().unwrap_or("0.7"));
        let _ = writeln!(s, "FIELDS {}", join(&|f| f.name.clone()));
        let _ = writeln!(s, "SIZE {}", join(&|f| f.size.to_string()));
        let _ = writeln!(s, "TYPE {}", join(&|f| f.kind.letter().to_string()));
        let _ = writeln!(s, "COUNT {}", join(&|f| f.count.to_string()));
        let _ = writeln!(s, "WIDTH {}", self.width);
        let _ = writeln!(s, "HEIGHT {}", self.height);
        let vp: Vec<String> = self.viewpoint.iter().map(|v| v.to_string()).collect();
        let _ = writeln!(s, "VIEWPOINT {}", vp.join(" "));
        let _ = writeln!(s, "POINTS {}", self.points);
        let _ = writeln!(s, "DATA {}", self.encoding.keyword());
        s
    }
}

/// A header as read from a file: where the data starts and what looked odd.
#[derive(Debug, Clone)]
pub struct ParsedHeader {
    /// The header.
    pub header: PcdHeader,
    /// Byte offset of the first data byte.
    pub data_start: usize,
    /// 1-based line number of the first data line (for ascii errors).
    pub data_line: usize,
    /// Whether `WIDTH * HEIGHT` differs from `POINTS` (a warning once the data agrees with `POINTS`).
    pub size_mismatch: Option<String>,
    /// Other oddities (unknown header lines).
    pub warnings: Vec<String>,
}

/// The tokens of one header line and its line number.
struct Line<'a> {
    number: usize,
    tokens: Vec<&'a str>,
}

fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r' || b == b'\x0b' || b == b'\x0c'
}

/// Header lines longer than this are not a PCD header (protects against scanning binary junk).
const MAX_HEADER_LINE: usize = 1 << 20;
/// Unknown header lines tolerated (each a warning) before the file is declared not a PCD file.
const MAX_UNKNOWN_LINES: usize = 16;

const KEYWORDS: &str = "VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA";

/// Parses the header at the start of `bytes`.
pub fn parse_header(bytes: &[u8], file: &str) -> Result<ParsedHeader> {
    let mut pos = 0usize;
    let mut number = 0usize;
    let mut version = None;
    let mut fields: Option<Line> = None;
    let mut size: Option<Line> = None;
    let mut kind: Option<Line> = None;
    let mut count: Option<Line> = None;
    let mut width: Option<(usize, usize)> = None;
    let mut height: Option<(usize, usize)> = None;
    let mut points: Option<(usize, usize)> = None;
    let mut viewpoint = DEFAULT_VIEWPOINT;
    let mut warnings = Vec::new();
    let mut unknown = 0usize;
    loop {
        if pos >= bytes.len() {
            return Err(CloudError::format(
                file,
                Place::Line(number.max(1)),
                "the header ends without a DATA line (expected DATA ascii, binary or binary_compressed)",
            ));
        }
        number += 1;
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |k| pos + k);
        let raw = &bytes[pos..end];
        let line_start = pos;
        pos = (end + 1).min(bytes.len());
        if raw.len() > MAX_HEADER_LINE {
            return Err(CloudError::format(
                file,
                Place::Line(number),
                format!(
                    "header line of {} bytes: expected a PCD header line",
                    raw.len()
                ),
            ));
        }
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(CloudError::format(
                file,
                Place::Line(number),
                format!(
                    "bytes that are not text at byte offset {}: expected a PCD header line",
                    line_start
                ),
            ));
        };
        let text = text.trim_matches(|c: char| c.is_ascii() && is_space(c as u8));
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let tokens: Vec<&str> = text.split_ascii_whitespace().collect();
        let keyword = tokens[0].to_ascii_uppercase();
        let line = Line {
            number,
            tokens: tokens[1..].to_vec(),
        };
        let once = |slot_name: &str, seen: bool| -> Result<()> {
            if seen {
                Err(CloudError::format(
                    file,
                    Place::Line(number),
                    format!("a second {slot_name} line: expected each header line once"),
                ))
            } else {
                Ok(())
            }
        };
        match keyword.as_str() {
            "VERSION" => {
                once("VERSION", version.is_some())?;
                version = Some(line.tokens.join(" "));
            }
            "FIELDS" | "COLUMNS" => {
                once("FIELDS", fields.is_some())?;
                fields = Some(line);
            }
            "SIZE" => {
                once("SIZE", size.is_some())?;
                size = Some(line);
            }
            "TYPE" => {
                once("TYPE", kind.is_some())?;
                kind = Some(line);
            }
            "COUNT" => {
                once("COUNT", count.is_some())?;
                count = Some(line);
            }
            "WIDTH" => {
                once("WIDTH", width.is_some())?;
                width = Some((one_number(&line, "WIDTH", file)?, number));
            }
            "HEIGHT" => {
                once("HEIGHT", height.is_some())?;
                height = Some((one_number(&line, "HEIGHT", file)?, number));
            }
            "POINTS" => {
                once("POINTS", points.is_some())?;
                points = Some((one_number(&line, "POINTS", file)?, number));
            }
            "VIEWPOINT" => {
                if line.tokens.len() != 7 {
                    return Err(CloudError::format(
                        file,
                        Place::Line(number),
                        format!(
                            "VIEWPOINT has {} values: expected 7 (tx ty tz qw qx qy qz)",
                            line.tokens.len()
                        ),
                    ));
                }
                for (k, t) in line.tokens.iter().enumerate() {
                    viewpoint[k] = t.parse::<f64>().map_err(|_| {
                        CloudError::format(
                            file,
                            Place::Line(number),
                            format!("VIEWPOINT value {} is {t:?}: expected a number", k + 1),
                        )
                    })?;
                }
            }
            "DATA" => {
                let encoding = match line.tokens.as_slice() {
                    [w] if w.eq_ignore_ascii_case("ascii") => PcdEncoding::Ascii,
                    [w] if w.eq_ignore_ascii_case("binary") => PcdEncoding::Binary,
                    [w] if w.eq_ignore_ascii_case("binary_compressed") => {
                        PcdEncoding::BinaryCompressed
                    }
                    other => {
                        return Err(CloudError::format(
                            file,
                            Place::Line(number),
                            format!(
                            "unknown DATA kind {:?}: expected ascii, binary or binary_compressed",
                            other.join(" ")
                        ),
                        ))
                    }
                };
                let header = finish(
                    file, version, fields, size, kind, count, width, height, points, viewpoint,
                    encoding,
                )?;
                let size_mismatch = match (header.width.checked_mul(header.height), points) {
                    (Some(wh), Some(_)) if wh != header.points => Some(format!(
                        "WIDTH {} x HEIGHT {} = {wh} differs from POINTS {}; using POINTS",
                        header.width, header.height, header.points
                    )),
                    (None, Some(_)) => Some(format!(
                        "WIDTH {} x HEIGHT {} overflows; using POINTS {}",
                        header.width, header.height, header.points
                    )),
                    _ => None,
                };
                return Ok(ParsedHeader {
                    header,
                    data_start: pos,
                    data_line: number + 1,
                    size_mismatch,
                    warnings,
                });
            }
            _ => {
                unknown += 1;
                if unknown > MAX_UNKNOWN_LINES {
                    return Err(CloudError::format(
                        file,
                        Place::Line(number),
                        format!(
                            "{unknown} unknown header lines: this does not look like a PCD file (expected {KEYWORDS})"
                        ),
                    ));
                }
                let shown: String = tokens[0].chars().take(40).collect();
                warnings.push(format!(
                    "{file}: line {number}: unknown header line {shown:?} ignored"
                ));
            }
        }
    }
}

fn one_number(line: &Line, what: &str, file: &str) -> Result<usize> {
    match line.tokens.as_slice() {
        [t] => t.parse::<usize>().map_err(|_| {
            CloudError::format(
                file,
                Place::Line(line.number),
                format!("{what} is {t:?}: expected a whole number >= 0"),
            )
        }),
        other => Err(CloudError::format(
            file,
            Place::Line(line.number),
            format!("{what} has {} values: expected 1", other.len()),
        )),
    }
}

#[allow(clippy::too_many_arguments)]
fn finish(
    file: &str,
    version: Option<String>,
    fields: Option<Line>,
    size: Option<Line>,
    kind: Option<Line>,
    count: Option<Line>,
    width: Option<(usize, usize)>,
    height: Option<(usize, usize)>,
    points: Option<(usize, usize)>,
    viewpoint: [f64; 7],
    encoding: PcdEncoding,
) -> Result<PcdHeader> {
    let Some(fields) = fields else {
        return Err(CloudError::format(
            file,
            Place::Line(1),
            "no FIELDS line before DATA: expected e.g. FIELDS x y z",
        ));
    };
    if fields.tokens.is_empty() {
        return Err(CloudError::format(
            file,
            Place::Line(fields.number),
            "FIELDS names no field: expected e.g. FIELDS x y z",
        ));
    }
    let n = fields.tokens.len();
    let check_len = |line: &Option<Line>, what: &str| -> Result<()> {
        match line {
            Some(l) if l.tokens.len() != n => Err(CloudError::format(
                file,
                Place::Line(l.number),
                format!(
                    "{what} has {} values: expected {n}, one per field of FIELDS (line {})",
                    l.tokens.len(),
                    fields.number
                ),
            )),
            _ => Ok(()),
        }
    };
    check_len(&size, "SIZE")?;
    check_len(&kind, "TYPE")?;
    check_len(&count, "COUNT")?;
    let place = |line: &Line, k: usize| Place::Field {
        line: line.number,
        column: k + 1,
        name: fields.tokens[k].to_string(),
    };
    let mut out = Vec::with_capacity(n);
    for (k, name) in fields.tokens.iter().enumerate() {
        // PCL's defaults when SIZE / TYPE / COUNT are missing: 4-byte floats, one element.
        let sz = match &size {
            Some(l) => match l.tokens[k] {
                "1" => 1,
                "2" => 2,
                "4" => 4,
                "8" => 8,
                t => {
                    return Err(CloudError::format(
                        file,
                        place(l, k),
                        format!("SIZE {t:?}: expected 1, 2, 4 or 8"),
                    ))
                }
            },
            None => 4,
        };
        let fk = match &kind {
            Some(l) => match l.tokens[k] {
                "F" | "f" => FieldKind::Float,
                "I" | "i" => FieldKind::Signed,
                "U" | "u" => FieldKind::Unsigned,
                t => {
                    return Err(CloudError::format(
                        file,
                        place(l, k),
                        format!("TYPE {t:?}: expected I, U or F"),
                    ))
                }
            },
            None => FieldKind::Float,
        };
        if fk == FieldKind::Float && sz != 4 && sz != 8 {
            let l = size.as_ref().or(kind.as_ref()).unwrap_or(&fields);
            return Err(CloudError::format(
                file,
                place(l, k),
                format!("TYPE F with SIZE {sz}: expected SIZE 4 or 8 for floats"),
            ));
        }
        let c = match &count {
            Some(l) => match l.tokens[k].parse::<usize>() {
                Ok(c) if c >= 1 => c,
                _ => {
                    return Err(CloudError::format(
                        file,
                        place(l, k),
                        format!("COUNT {:?}: expected a whole number >= 1", l.tokens[k]),
                    ))
                }
            },
            None => 1,
        };
        out.push(PcdField {
            name: name.to_string(),
            size: sz,
            kind: fk,
            count: c,
        });
    }
    let mut point_size = 0usize;
    for f in &out {
        point_size = f
            .size
            .checked_mul(f.count)
            .and_then(|b| point_size.checked_add(b))
            .ok_or_else(|| {
                CloudError::format(
                    file,
                    Place::Line(fields.number),
                    "the point record size overflows: expected sensible COUNT values",
                )
            })?;
    }
    for axis in ["x", "y", "z"] {
        match out.iter().find(|f| f.name == axis) {
            None => {
                return Err(CloudError::format(
                    file,
                    Place::Line(fields.number),
                    format!(
                        "FIELDS {:?} has no {axis}: expected fields x, y and z",
                        fields.tokens.join(" ")
                    ),
                ))
            }
            Some(f) if f.count != 1 => {
                return Err(CloudError::format(
                    file,
                    Place::Line(count.as_ref().map_or(fields.number, |l| l.number)),
                    format!("field {axis} has COUNT {}: expected 1", f.count),
                ))
            }
            Some(_) => {}
        }
    }
    let height_v = height.map_or(1, |h| h.0);
    let (width_v, points_v) = match (width, points) {
        (Some((w, _)), Some((p, _))) => (w, p),
        (Some((w, line)), None) => {
            let p = w.checked_mul(height_v).ok_or_else(|| {
                CloudError::format(
                    file,
                    Place::Line(line),
                    "WIDTH x HEIGHT overflows: expected a POINTS line",
                )
            })?;
            (w, p)
        }
        (None, Some((p, _))) => (p / height_v.max(1), p),
        (None, None) => {
            return Err(CloudError::format(
                file,
                Place::Line(1),
                "no POINTS and no WIDTH line before DATA: expected POINTS N",
            ))
        }
    };
    Ok(PcdHeader {
        version,
        fields: out,
        width: width_v,
        height: height_v,
        viewpoint,
        points: points_v,
        encoding,
    })
}
