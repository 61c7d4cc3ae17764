//! The data of a PLY file: the vertex coordinates, from ascii or binary.

use super::header::{err, Element, Header, Property, Scalar};
use crate::error::{CloudError, Place, Result};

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

pub(crate) fn ascii_vertices(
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

pub(crate) fn binary_vertices(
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
