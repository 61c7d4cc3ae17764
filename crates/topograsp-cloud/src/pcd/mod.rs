//! PCD files (PCL's point cloud data format, v0.5 to v0.7): read and write.
//!
//! Reading is forgiving where real files are odd (header lines in any order, no `VERSION`
//! line, extra spaces, comments, any extra fields) and strict about the data: every error
//! names the file, the place (line, value or byte offset) and what was expected.
//!
//! * [`parse_pcd`] / [`crate::read_cloud`]: the x, y, z of every point (non-finite points
//!   dropped and counted), the fast path;
//! * [`parse_pcd_full`]: every field of every point, as a [`PcdCloud`] that writes back exactly;
//! * [`encode_pcd`] / [`write_pcd`]: a [`Cloud`] as `x y z` float fields in any encoding.
//!
//! ```
//! use topograsp_cloud::{Cloud, pcd::{encode_pcd, parse_pcd, PcdEncoding}};
//! let cloud = Cloud::from_points(vec![[0.1, -0.2, 0.3], [1.0, 2.0, 3.0]]);
//! for encoding in PcdEncoding::ALL {
//!     let bytes = encode_pcd(&cloud, encoding);
//!     let loaded = parse_pcd(&bytes, "memory.pcd").unwrap();
//!     assert_eq!(loaded.cloud, cloud);
//! }
//! ```

mod ascii;
mod binary;
mod header;
mod values;
mod write;

pub use header::{
    parse_header, FieldKind, ParsedHeader, PcdEncoding, PcdField, PcdHeader, DEFAULT_VIEWPOINT,
};

use crate::error::{CloudError, Result};
use crate::{Cloud, LoadedCloud};
use std::path::Path;
use values::Axis;

/// A PCD file with all of its fields: the header and the packed little-endian point records
/// (`header.points` records of `header.point_size()` bytes, fields in header order).
#[derive(Debug, Clone, PartialEq)]
pub struct PcdCloud {
    /// The header (its `encoding` is the one read; [`PcdCloud::encode`] takes its own).
    pub header: PcdHeader,
    /// The point records, row-major.
    pub records: Vec<u8>,
}

impl PcdCloud {
    /// A cloud as `x y z` 4-byte float fields, unorganized.
    pub fn from_cloud(cloud: &Cloud) -> Self {
        let fields = ["x", "y", "z"]
            .iter()
            .map(|n| PcdField::new(n, 4, FieldKind::Float))
            .collect();
        let header = PcdHeader::unorganized(fields, cloud.len(), PcdEncoding::Binary);
        let mut records = Vec::with_capacity(cloud.len() * 12);
        for p in &cloud.points {
            for v in p {
                records.extend_from_slice(&v.to_le_bytes());
            }
        }
        Self { header, records }
    }

    /// The x, y, z of the points with finite coordinates, and how many were dropped (only
    /// whole records are read, should `records` be shorter than `points` records).
    pub fn cloud(&self) -> (Cloud, usize) {
        let axes = Axis::records(&self.header);
        let whole = self.records.len() / self.header.point_size().max(1);
        let n = self.header.points.min(whole);
        let (points, dropped) = values::gather_xyz(&self.records, n, &axes);
        (Cloud { points }, dropped)
    }

    /// The values of element `element` of field `name` for every point, as `f64`, or `None`
    /// when there is no such field or element (or `records` is not `points` records long).
    pub fn field_values(&self, name: &str, element: usize) -> Option<Vec<f64>> {
        let k = self.header.field_index(name)?;
        let f = &self.header.fields[k];
        if element >= f.count {
            return None;
        }
        let offset = self.header.offsets()[k] + element * f.size;
        let ps = self.header.point_size();
        if self.header.points.checked_mul(ps) != Some(self.records.len()) {
            return None;
        }
        Some(
            (0..self.header.points)
                .map(|i| values::read_value(&self.records[i * ps + offset..], f.kind, f.size))
                .collect(),
        )
    }

    /// Every field other than `x`, `y` and `z`, for the points [`PcdCloud::cloud`] keeps (finite
    /// x, y and z, in file order): its name, its count (values per point) and the values as
    /// `f64`, point-major (`values[i * count + e]` is element `e` of point `i`). Empty when the
    /// cloud has no x, y and z fields or `records` is not `points` records long.
    pub fn extra_fields(&self) -> Vec<(String, usize, Vec<f64>)> {
        let axes: Option<Vec<Vec<f64>>> = ["x", "y", "z"]
            .iter()
            .map(|a| self.field_values(a, 0))
            .collect();
        let Some(axes) = axes else {
            return Vec::new();
        };
        let keep: Vec<usize> = (0..self.header.points)
            .filter(|&i| axes.iter().all(|a| (a[i] as f32).is_finite()))
            .collect();
        let mut out = Vec::new();
        for f in &self.header.fields {
            if matches!(f.name.as_str(), "x" | "y" | "z") {
                continue;
            }
            let columns: Vec<Vec<f64>> = (0..f.count)
                .filter_map(|e| self.field_values(&f.name, e))
                .collect();
            if columns.len() != f.count {
                continue;
            }
            let mut values = Vec::with_capacity(keep.len() * f.count);
            for &i in &keep {
                values.extend(columns.iter().map(|c| c[i]));
            }
            out.push((f.name.clone(), f.count, values));
        }
        out
    }

    /// The file's bytes in `encoding`. Binary encodings reproduce every record bit for bit;
    /// ascii writes floats in their shortest form that reads back to the same bits (packed
    /// `rgb`/`rgba` floats as the integer of their bits, as PCL does; a NaN reads back as a
    /// NaN, not necessarily with the same payload).
    ///
    /// Fails when `records` does not hold `points x point_size` bytes, or when
    /// binary_compressed is asked for more than 4 GiB of data (its sizes are `u32`).
    pub fn encode(&self, encoding: PcdEncoding) -> Result<Vec<u8>> {
        write::encode(self, encoding)
    }
}

/// Reads the x, y, z of a PCD file's points from its bytes; `file` names it in errors.
pub fn parse_pcd(bytes: &[u8], file: &str) -> Result<LoadedCloud> {
    let ph = parse_header(bytes, file)?;
    let header = &ph.header;
    let (points, dropped, mut warnings) = match header.encoding {
        PcdEncoding::Ascii => ascii::parse_xyz(bytes, &ph, file)?,
        PcdEncoding::Binary => {
            let (records, warnings) = binary::records(bytes, &ph, file)?;
            let (points, dropped) =
                values::gather_xyz(records, header.points, &Axis::records(header));
            (points, dropped, warnings)
        }
        PcdEncoding::BinaryCompressed => {
            let raw = binary::decompress(bytes, &ph, file)?;
            let (points, dropped) =
                values::gather_xyz(&raw, header.points, &Axis::field_major(header));
            (points, dropped, Vec::new())
        }
    };
    Ok(LoadedCloud {
        cloud: Cloud { points },
        dropped_non_finite: dropped,
        warnings: collect_warnings(&ph, file, &mut warnings),
    })
}

fn collect_warnings(ph: &ParsedHeader, file: &str, data: &mut Vec<String>) -> Vec<String> {
    let mut all = ph.warnings.clone();
    if let Some(m) = &ph.size_mismatch {
        all.push(format!("{file}: {m}"));
    }
    all.append(data);
    all
}

/// Reads every field of a PCD file's points from its bytes: the cloud and any warnings.
pub fn parse_pcd_full(bytes: &[u8], file: &str) -> Result<(PcdCloud, Vec<String>)> {
    let ph = parse_header(bytes, file)?;
    let header = &ph.header;
    let (records, mut warnings) = match header.encoding {
        PcdEncoding::Ascii => ascii::parse_records(bytes, &ph, file)?,
        PcdEncoding::Binary => {
            let (records, warnings) = binary::records(bytes, &ph, file)?;
            (records.to_vec(), warnings)
        }
        PcdEncoding::BinaryCompressed => {
            let raw = binary::decompress(bytes, &ph, file)?;
            (binary::field_major_to_records(&raw, header), Vec::new())
        }
    };
    let warnings = collect_warnings(&ph, file, &mut warnings);
    Ok((
        PcdCloud {
            header: ph.header,
            records,
        },
        warnings,
    ))
}

/// Reads a PCD file with every field (see [`parse_pcd_full`]).
pub fn read_pcd_full(path: &Path) -> Result<(PcdCloud, Vec<String>)> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CloudError::Io {
        file: file.clone(),
        action: "cannot read",
        source,
    })?;
    parse_pcd_full(&bytes, &file)
}

/// A cloud's PCD bytes: fields `x y z` (`F 4`), `WIDTH` = the number of points, `HEIGHT 1`.
///
/// # Panics
/// Only for binary_compressed of more than 357,913,941 points (4 GiB of data), which the
/// format's `u32` sizes cannot describe; [`try_encode_pcd`] returns an error instead.
pub fn encode_pcd(cloud: &Cloud, encoding: PcdEncoding) -> Vec<u8> {
    match try_encode_pcd(cloud, encoding) {
        Ok(bytes) => bytes,
        Err(e) => panic!("{e}"),
    }
}

/// A cloud's PCD bytes (see [`encode_pcd`]), or an error for a binary_compressed cloud too
/// large for the format.
pub fn try_encode_pcd(cloud: &Cloud, encoding: PcdEncoding) -> Result<Vec<u8>> {
    PcdCloud::from_cloud(cloud).encode(encoding)
}

/// Writes a cloud as a PCD file, atomically (a reader never sees a half-written file).
pub fn write_pcd(path: &Path, cloud: &Cloud, encoding: PcdEncoding) -> Result<()> {
    write_pcd_full(path, &PcdCloud::from_cloud(cloud), encoding)
}

/// Writes a [`PcdCloud`] (every field) as a PCD file, atomically.
pub fn write_pcd_full(path: &Path, pcd: &PcdCloud, encoding: PcdEncoding) -> Result<()> {
    let bytes = pcd.encode(encoding)?;
    topograsp_io::write_bytes_atomic(path, &bytes).map_err(|source| CloudError::Io {
        file: path.display().to_string(),
        action: "cannot write",
        source,
    })
}
