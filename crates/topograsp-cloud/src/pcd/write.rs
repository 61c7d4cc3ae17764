//! Encoding a [`PcdCloud`] in any of the three encodings.

use super::ascii::is_packed_colour;
use super::binary::records_to_field_major;
use super::header::{FieldKind, PcdEncoding};
use super::values::read_value;
use super::PcdCloud;
use crate::error::{CloudError, Place, Result};
use crate::lzf;
use std::io::Write;

pub(crate) fn encode(pcd: &PcdCloud, encoding: PcdEncoding) -> Result<Vec<u8>> {
    let ps = pcd.header.point_size();
    let expected = pcd.header.points.checked_mul(ps);
    if expected != Some(pcd.records.len()) {
        return Err(CloudError::format(
            "PcdCloud",
            Place::Byte(pcd.records.len()),
            format!(
                "the records hold {} bytes: expected POINTS {} x {ps} bytes per point",
                pcd.records.len(),
                pcd.header.points
            ),
        ));
    }
    let mut header = pcd.header.clone();
    header.encoding = encoding;
    let mut out = header.to_text().into_bytes();
    match encoding {
        PcdEncoding::Binary => out.extend_from_slice(&pcd.records),
        PcdEncoding::BinaryCompressed => {
            let raw = records_to_field_major(&pcd.records, &header);
            let packed = lzf::compress(&raw);
            let (Ok(packed_len), Ok(raw_len)) =
                (u32::try_from(packed.len()), u32::try_from(raw.len()))
            else {
                return Err(CloudError::format(
                    "PcdCloud",
                    Place::Byte(raw.len()),
                    format!(
                        "{} bytes of point data: binary_compressed holds at most 4 GiB (u32 sizes)",
                        raw.len()
                    ),
                ));
            };
            out.extend_from_slice(&packed_len.to_le_bytes());
            out.extend_from_slice(&raw_len.to_le_bytes());
            out.extend_from_slice(&packed);
        }
        PcdEncoding::Ascii => write_ascii(pcd, &mut out),
    }
    Ok(out)
}

fn write_ascii(pcd: &PcdCloud, out: &mut Vec<u8>) {
    let header = &pcd.header;
    let ps = header.point_size();
    out.reserve(header.points * header.values_per_point() * 12);
    let mut layout = Vec::new();
    let mut offset = 0;
    for f in &header.fields {
        let rgb = is_packed_colour(&f.name, f.kind, f.size);
        for _ in 0..f.count {
            layout.push((f.kind, f.size, offset, rgb));
            offset += f.size;
        }
    }
    for record in pcd.records.chunks_exact(ps.max(1)) {
        for (v, &(kind, size, offset, rgb)) in layout.iter().enumerate() {
            if v > 0 {
                out.push(b' ');
            }
            let b = &record[offset..offset + size];
            // Writing into a Vec cannot fail.
            let _ = match (kind, size) {
                (FieldKind::Float, 4) => {
                    let x = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                    if rgb {
                        write!(out, "{}", x.to_bits())
                    } else {
                        write_f32(out, x)
                    }
                }
                (FieldKind::Float, _) => {
                    let x = f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]);
                    if x.is_nan() {
                        write!(out, "nan")
                    } else {
                        write!(out, "{x}")
                    }
                }
                (FieldKind::Signed, 8) => write!(
                    out,
                    "{}",
                    i64::from_le_bytes(b.try_into().unwrap_or([0; 8]))
                ),
                (FieldKind::Unsigned, 8) => write!(
                    out,
                    "{}",
                    u64::from_le_bytes(b.try_into().unwrap_or([0; 8]))
                ),
                _ => write!(out, "{}", read_value(b, kind, size) as i64),
            };
        }
        out.push(b'\n');
    }
}

fn write_f32(out: &mut Vec<u8>, x: f32) -> std::io::Result<()> {
    if x.is_nan() {
        write!(out, "nan")
    } else {
        // Rust prints the shortest decimal that parses back to the same f32.
        write!(out, "{x}")
    }
}
