//! PLY files (Greg Turk's polygon format): the x, y, z of the `vertex` element.
//!
//! Reads `ascii`, `binary_little_endian` and `binary_big_endian`; the vertex's `x`, `y`, `z` may be
//! of any scalar type (float and double in practice); every other property (any type, lists
//! too) and every other element is skipped. Elements after `vertex` are not read at all.
//!
//! [`encode_ply`] / [`write_ply`] write a cloud's vertices (`float x y z`) in any of the three
//! formats, so clouds can be handed to tools that read PLY only.
//!
//! A small reader of our own rather than `ply-rs-bw`: that crate builds a map of properties
//! per vertex (an allocation per point), while this one reads the three coordinates straight
//! from the bytes, with error messages that name the line or byte offset like the PCD reader's.
//!
//! ```
//! let text = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
//! property float z\nend_header\n0 0 1\n0.5 0.25 1\n";
//! let loaded = topograsp_cloud::ply::parse_ply(text, "two.ply").unwrap();
//! assert_eq!(loaded.cloud.points, vec![[0.0, 0.0, 1.0], [0.5, 0.25, 1.0]]);
//! ```

use crate::error::{CloudError, Place, Result};
use crate::{Cloud, LoadedCloud};

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value at the start of `b` (which holds at least `size()` bytes).
    #[inline]
    fn read(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big_endian {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => get!(i8, 1),
            Scalar::U8 => get!(u8, 1),
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            Scalar::F32 => get!(f32, 4),
            Scalar::F64 => get!(f64, 8),
        }
    }
}

#[derive(Debug, Clone)]
enum Property {
    Scalar { name: String, kind: Scalar },
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
    line: usize,
}

/// The storage format of a PLY file's data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlyFormat {
    /// Whitespace-separated numbers, one element per line.
    Ascii,
    /// Packed little-endian values.
    BinaryLittleEndian,
    /// Packed big-endian values.
    BinaryBigEndian,
}

impl PlyFormat {
    /// The word after `format` in the header.
    pub fn keyword(self) -> &'static str {
        match self {
            PlyFormat::Ascii => "ascii",
            PlyFormat::BinaryLittleEndian => "binary_little_endian",
            PlyFormat::BinaryBigEndian => "binary_big_endian",
        }
    }

    /// All formats.
    pub const ALL: [PlyFormat; 3] = [
        PlyFormat::Ascii,
        PlyFormat::BinaryLittleEndian,
        PlyFormat::BinaryBigEndian,
    ];
}

/// A cloud as a PLY file: one `vertex` element with `float` properties `x`, `y`, `z`.
/// Ascii writes each value in the shortest form that reads back to the same `f32`.
pub fn encode_ply(cloud: &Cloud, format: PlyFormat) -> Vec<u8> {
    use std::io::Write;
    let mut out = format!(
        "ply\nformat {} 1.0\ncomment written by topograsp\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nend_header\n",
        format.keyword(),
        cloud.len()
    )
    .into_bytes();
    match format {
        PlyFormat::Ascii => {
            for p in &cloud.points {
                // Writing into a Vec cannot fail.
                let _ = writeln!(out, "{} {} {}", p[0], p[1], p[2]);
            }
        }
        PlyFormat::BinaryLittleEndian => {
            for v in cloud.points.iter().flatten() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        PlyFormat::BinaryBigEndian => {
            for v in cloud.points.iter().flatten() {
                out.extend_from_slice(&v.to_be_bytes());
            }
        }
    }
    out
}

/// Writes a cloud as a PLY file (see [`encode_ply`]), atomically.
pub fn write_ply(path: &std::path::Path, cloud: &Cloud, format: PlyFormat) -> Result<()> {
    topograsp_io::write_bytes_atomic(path, &encode_ply(cloud, format)).map_err(|source| {
        CloudError::Io {
            file: path.display().to_string(),
            action: "cannot write",
            source,
        }
    })
}

struct Header {
    format: PlyFormat,
    elements: Vec<Element>,
    data_start: usize,
    data_line: usize,
}

fn err(file: &str, place: Place, message: impl Into<String>) -> CloudError {
    CloudError::format(file, place, message)
}

fn parse_header(bytes: &[u8], file: &str) -> Result<Header> {
    let mut pos = 0usize;
    let mut number = 0usize;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= bytes.len() {
            return Err(err(
                file,
                Place::Line(number.max(1)),
                "the header ends without an end_header line",
            ));
        }
        number += 1;
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |k| pos + k);
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(err(
                file,
                Place::Line(number),
                "bytes that are not text: expected a PLY header line",
            ));
        };
        let tokens: Vec<&str> = text.split_ascii_whitespace().collect();
        if number == 1 {
            if tokens != ["ply"] {
                return Err(err(
                    file,
                    Place::Line(1),
                    "expected the magic line \"ply\" at the start of a PLY file",
                ));
            }
            continue;
        }
        match tokens.as_slice() {
            [] => {}
            ["comment", ..] | ["obj_info", ..] => {}
            ["format", kind, _version] => {
                format = Some(match *kind {
                    "ascii" => PlyFormat::Ascii,
                    "binary_little_endian" => PlyFormat::BinaryLittleEndian,
                    "binary_big_endian" => PlyFormat::BinaryBigEndian,
                    other => {
                        return Err(err(
                            file,
                            Place::Line(number),
                            format!(
                                "unknown format {other:?}: expected ascii, binary_little_endian or binary_big_endian"
                            ),
                        ))
                    }
                });
            }
            ["element", name, count] => {
                let count = count.parse::<usize>().map_err(|_| {
                    err(
                        file,
                        Place::Line(number),
                        format!("element count {count:?}: expected a whole number >= 0"),
                    )
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                    line: number,
                });
            }
            ["property", "list", count, item, _name] => {
                let (Some(count_t), Some(item_t)) = (Scalar::parse(count), Scalar::parse(item))
                else {
                    return Err(err(
                        file,
                        Place::Line(number),
                        format!("list types {count:?} {item:?}: expected PLY scalar types such as uchar int"),
                    ));
                };
                if matches!(count_t, Scalar::F32 | Scalar::F64) {
                    return Err(err(
                        file,
                        Place::Line(number),
                        format!("list count type {count:?}: expected an integer type"),
                    ));
                }
                let Some(e) = elements.last_mut() else {
                    return Err(err(
                        file,
                        Place::Line(number),
                        "property before any element line",
                    ));
                };
                e.properties.push(Property::List {
                    count: count_t,
                    item: item_t,
                });
            }
            ["property", kind, name] => {
                let Some(kind_t) = Scalar::parse(kind) else {
                    return Err(err(
                        file,
                        Place::Line(number),
                        format!("property type {kind:?}: expected char, uchar, short, ushort, int, uint, float or double"),
                    ));
                };
                let Some(e) = elements.last_mut() else {
                    return Err(err(
                        file,
                        Place::Line(number),
                        "property before any element line",
                    ));
                };
                e.properties.push(Property::Scalar {
                    name: name.to_string(),
                    kind: kind_t,
                });
            }
            ["end_header"] => {
                let Some(format) = format else {
                    return Err(err(
                        file,
                        Place::Line(number),
                        "no format line before end_header",
                    ));
                };
                return Ok(Header {
                    format,
                    elements,
                    data_start: pos,
                    data_line: number + 1,
                });
            }
            _ => {
                let shown: String = text.chars().take(60).collect();
                return Err(err(
                    file,
                    Place::Line(number),
                    format!("unknown header line {shown:?}: expected format, element, property, comment or end_header"),
                ));
            }
        }
    }
}

/// Reads the vertex coordinates of a PLY file from its bytes; `file` names it in errors.
pub fn parse_ply(bytes: &[u8], file: &str) -> Result<LoadedCloud> {
    let header = parse_header(bytes, file)?;
    let Some(vi) = header.elements.iter().position(|e| e.name == "vertex") else {
        return Err(err(
            file,
            Place::Line(1),
            "no \"element vertex\" line in the header",
        ));
    };
    let vertex = &header.elements[vi];
    let mut axis = [usize::MAX; 3];
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        axis[k] = vertex
            .properties
            .iter()
            .position(|p| matches!(p, Property::Scalar { name: n, .. } if n == name))
            .ok_or_else(|| {
                err(
                    file,
                    Place::Line(vertex.line),
                    format!("element vertex has no scalar property {name}: expected x, y and z"),
                )
            })?;
    }
    let (points, dropped) = match header.format {
        PlyFormat::Ascii => ascii_vertices(bytes, &header, vi, axis, file)?,
        PlyFormat::BinaryLittleEndian => binary_vertices(bytes, &header, vi, axis, false, file)?,
        PlyFormat::BinaryBigEndian => binary_vertices(bytes, &header, vi, axis, true, file)?,
    };
    Ok(LoadedCloud {
        cloud: Cloud { points },
        dropped_non_finite: dropped,
        warnings: Vec::new(),
    })
}

fn push_point(p: [f32; 3], points: &mut Vec<[f32; 3]>, dropped: &mut usize) {
    if p.iter().all(|v| v.is_finite()) {
        points.push(p);
    } else {
        *dropped += 1;
    }
}

/// Which coordinate (0, 1, 2) each vertex property is, if any.
fn roles(vertex: &Element, axis: [usize; 3]) -> Vec<Option<usize>> {
    (0..vertex.properties.len())
        .map(|k| axis.iter().position(|&a| a == k))
        .collect()
}

/// What an ascii number is, for error messages (built only when one is needed).
#[derive(Debug, Clone, Copy)]
enum What<'a> {
    Property(&'a str),
    ListLength,
    ListItem,
}

impl std::fmt::Display for What<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            What::Property(name) => write!(f, "property {name}"),
            What::ListLength => write!(f, "a list length"),
            What::ListItem => write!(f, "a list item"),
        }
    }
}

/// Whitespace-separated ascii numbers, with the line they are on.
struct AsciiReader<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    file: &'a str,
}

impl AsciiReader<'_> {
    /// The next number, parsed as `f32` for a `float` property (so it is rounded once, as a
    /// binary file would hold it) and as `f64` otherwise.
    fn number(&mut self, element: &Element, index: usize, what: What, kind: Scalar) -> Result<f64> {
        let b = self.bytes;
        while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
            if b[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= b.len() {
            return Err(err(
                self.file,
                Place::Line(self.line),
                format!(
                    "truncated data: the file ends in {} {index} of {} (expected {what})",
                    element.name, element.count
                ),
            ));
        }
        let start = self.pos;
        while self.pos < b.len() && !b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let token = &b[start..self.pos];
        let parsed = if kind == Scalar::F32 {
            fast_float2::parse::<f32, _>(token).map(f64::from)
        } else {
            fast_float2::parse::<f64, _>(token)
        };
        parsed.map_err(|_| {
            let shown: String = String::from_utf8_lossy(token).chars().take(40).collect();
            err(
                self.file,
                Place::Line(self.line),
                format!(
                    "{shown:?} is not a number: expected {what} of {} {index}",
                    element.name
                ),
            )
        })
    }

    /// Reads one property: its value for a scalar (lists are skipped, giving `None`).
    fn property(&mut self, element: &Element, index: usize, p: &Property) -> Result<Option<f64>> {
        match p {
            Property::Scalar { name, kind } => self
                .number(element, index, What::Property(name), *kind)
                .map(Some),
            Property::List { count, item } => {
                let line = self.line;
                let n = self.number(element, index, What::ListLength, *count)?;
                if n < 0.0 || n.fract() != 0.0 || n > self.bytes.len() as f64 {
                    return Err(err(
                        self.file,
                        Place::Line(line),
                        format!(
                            "list length {n}: expected a whole number >= 0 that fits in the file"
                        ),
                    ));
                }
                for _ in 0..n as usize {
                    self.number(element, index, What::ListItem, *item)?;
                }
                Ok(None)
            }
        }
    }
}

fn ascii_vertices(
    bytes: &[u8],
    header: &Header,
    vi: usize,
    axis: [usize; 3],
    file: &str,
) -> Result<(Vec<[f32; 3]>, usize)> {
    let mut r = AsciiReader {
        bytes,
        pos: header.data_start,
        line: header.data_line,
        file,
    };
    for element in &header.elements[..vi] {
        for i in 0..element.count {
            for p in &element.properties {
                r.property(element, i, p)?;
            }
        }
    }
    let vertex = &header.elements[vi];
    let role = roles(vertex, axis);
    let available = bytes.len().saturating_sub(header.data_start);
    // Each value takes at least two bytes: never reserve by the header's count alone.
    let mut points = Vec::with_capacity(vertex.count.min(available / 6 + 1));
    let mut dropped = 0;
    for i in 0..vertex.count {
        let mut p = [0f32; 3];
        for (k, prop) in vertex.properties.iter().enumerate() {
            let v = r.property(vertex, i, prop)?;
            if let (Some(a), Some(v)) = (role[k], v) {
                p[a] = v as f32;
            }
        }
        push_point(p, &mut points, &mut dropped);
    }
    Ok((points, dropped))
}

/// Binary records, read from a byte slice with bounds checked against its length.
struct BinaryReader<'a> {
    bytes: &'a [u8],
    big_endian: bool,
    file: &'a str,
}

impl BinaryReader<'_> {
    fn truncated(&self, pos: usize, element: &Element, i: usize, need: usize) -> CloudError {
        err(
            self.file,
            Place::Byte(pos),
            format!(
                "truncated data: {} {i} of {} needs {need} more bytes, found {}",
                element.name,
                element.count,
                self.bytes.len().saturating_sub(pos)
            ),
        )
    }

    /// Reads one property at `pos`: the position after it and a scalar's value.
    fn property(
        &self,
        pos: usize,
        element: &Element,
        i: usize,
        p: &Property,
    ) -> Result<(usize, Option<f64>)> {
        let b = self.bytes;
        match p {
            Property::Scalar { kind, .. } => {
                if kind.size() > b.len() - pos {
                    return Err(self.truncated(pos, element, i, kind.size()));
                }
                Ok((
                    pos + kind.size(),
                    Some(kind.read(&b[pos..], self.big_endian)),
                ))
            }
            Property::List { count, item } => {
                if count.size() > b.len() - pos {
                    return Err(self.truncated(pos, element, i, count.size()));
                }
                let n = count.read(&b[pos..], self.big_endian);
                if n < 0.0 {
                    return Err(err(
                        self.file,
                        Place::Byte(pos),
                        format!("list length {n}: expected a length >= 0"),
                    ));
                }
                let after = pos + count.size();
                let need = (n as usize).saturating_mul(item.size());
                if need > b.len() - after {
                    return Err(self.truncated(after, element, i, need));
                }
                Ok((after + need, None))
            }
        }
    }
}

fn binary_vertices(
    bytes: &[u8],
    header: &Header,
    vi: usize,
    axis: [usize; 3],
    big_endian: bool,
    file: &str,
) -> Result<(Vec<[f32; 3]>, usize)> {
    let r = BinaryReader {
        bytes,
        big_endian,
        file,
    };
    let mut pos = header.data_start;
    for element in &header.elements[..vi] {
        for i in 0..element.count {
            for p in &element.properties {
                pos = r.property(pos, element, i, p)?.0;
            }
        }
    }
    let vertex = &header.elements[vi];
    let mut dropped = 0;
    let all_scalar = vertex
        .properties
        .iter()
        .all(|p| matches!(p, Property::Scalar { .. }));
    if all_scalar {
        // Fixed-size records: check the length once, then read straight through.
        let mut offsets = Vec::with_capacity(vertex.properties.len());
        let mut stride = 0;
        for p in &vertex.properties {
            if let Property::Scalar { kind, .. } = p {
                offsets.push((stride, *kind));
                stride += kind.size();
            }
        }
        let available = bytes.len() - pos;
        if vertex
            .count
            .checked_mul(stride)
            .is_none_or(|n| n > available)
        {
            let whole = available / stride.max(1);
            return Err(r.truncated(pos + whole * stride, vertex, whole, stride));
        }
        let ax = axis.map(|k| offsets[k]);
        let mut points = Vec::with_capacity(vertex.count);
        for i in 0..vertex.count {
            let rec = &bytes[pos + i * stride..];
            let p = ax.map(|(o, kind)| kind.read(&rec[o..], big_endian) as f32);
            push_point(p, &mut points, &mut dropped);
        }
        return Ok((points, dropped));
    }
    let role = roles(vertex, axis);
    let available = bytes.len() - pos;
    let mut points = Vec::with_capacity(vertex.count.min(available / 4 + 1));
    for i in 0..vertex.count {
        let mut p = [0f32; 3];
        for (k, prop) in vertex.properties.iter().enumerate() {
            let (after, v) = r.property(pos, vertex, i, prop)?;
            pos = after;
            if let (Some(a), Some(v)) = (role[k], v) {
                p[a] = v as f32;
            }
        }
        push_point(p, &mut points, &mut dropped);
    }
    Ok((points, dropped))
}
