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

mod data;
mod header;

use crate::error::{CloudError, Place, Result};
use crate::{Cloud, LoadedCloud};
use header::{err, parse_header, Property};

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
        PlyFormat::Ascii => data::ascii_vertices(bytes, &header, vi, axis, file)?,
        PlyFormat::BinaryLittleEndian => {
            data::binary_vertices(bytes, &header, vi, axis, false, file)?
        }
        PlyFormat::BinaryBigEndian => data::binary_vertices(bytes, &header, vi, axis, true, file)?,
    };
    Ok(LoadedCloud {
        cloud: Cloud { points },
        dropped_non_finite: dropped,
        warnings: Vec::new(),
    })
}
