//! The PLY header: format, elements and their properties.

use super::PlyFormat;
use crate::error::{CloudError, Place, Result};

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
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
    pub(crate) fn parse(name: &str) -> Option<Scalar> {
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

    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value at the start of `b` (which holds at least `size()` bytes).
    #[inline]
    pub(crate) fn read(self, b: &[u8], big_endian: bool) -> f64 {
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
pub(crate) enum Property {
    Scalar { name: String, kind: Scalar },
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub name: String,
    pub count: usize,
    pub properties: Vec<Property>,
    pub line: usize,
}

pub(crate) struct Header {
    pub format: PlyFormat,
    pub elements: Vec<Element>,
    pub data_start: usize,
    pub data_line: usize,
}

pub(crate) fn err(file: &str, place: Place, message: impl Into<String>) -> CloudError {
    CloudError::format(file, place, message)
}

pub(crate) fn parse_header(bytes: &[u8], file: &str) -> Result<Header> {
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
