//! `DATA binary` (packed records) and `DATA binary_compressed` (LZF, field-major).

use super::header::ParsedHeader;
use crate::error::{CloudError, Place, Result};
use crate::lzf;

/// The bytes of `POINTS` packed records after the header, checked against the file's length.
/// Returns the records and warnings (bytes after the last record).
pub(crate) fn records<'a>(
    bytes: &'a [u8],
    ph: &ParsedHeader,
    file: &str,
) -> Result<(&'a [u8], Vec<String>)> {
    let header = &ph.header;
    let start = ph.data_start;
    let ps = header.point_size();
    let available = bytes.len() - start;
    let need = header.points.checked_mul(ps).filter(|&b| b <= available);
    let Some(need) = need else {
        return Err(CloudError::format(
            file,
            Place::Byte(bytes.len()),
            format!(
                "truncated data: POINTS {} x {ps} bytes per point needs {} bytes after the header \
                 (from byte offset {start}), found {available} ({} whole points)",
                header.points,
                header
                    .points
                    .checked_mul(ps)
                    .map_or_else(|| "more than 2^64".to_string(), |b| b.to_string()),
                available / ps
            ),
        ));
    };
    let mut warnings = Vec::new();
    if available > need {
        warnings.push(format!(
            "{file}: byte offset {}: {} bytes after the last of POINTS {} points ignored",
            start + need,
            available - need,
            header.points
        ));
    }
    Ok((&bytes[start..start + need], warnings))
}

/// The decompressed, field-major data of a `binary_compressed` file (all values of the first
/// field, then all of the second, ...). Bytes after the LZF stream are allowed.
pub(crate) fn decompress(bytes: &[u8], ph: &ParsedHeader, file: &str) -> Result<Vec<u8>> {
    let header = &ph.header;
    let start = ph.data_start;
    let data = &bytes[start..];
    if data.len() < 8 {
        return Err(CloudError::format(
            file,
            Place::Byte(bytes.len()),
            format!(
                "truncated data: expected 8 bytes (compressed size, raw size) at byte offset {start}, found {}",
                data.len()
            ),
        ));
    }
    let compressed = u32::from_le_bytes([data[0], data[1], data[2], data[3]]) as usize;
    let raw = u32::from_le_bytes([data[4], data[5], data[6], data[7]]) as usize;
    let ps = header.point_size();
    let expected = header.points.checked_mul(ps);
    if expected != Some(raw) {
        return Err(CloudError::format(
            file,
            Place::Byte(start + 4),
            format!(
                "raw size {raw} differs from POINTS {} x {ps} bytes per point = {}: expected them equal",
                header.points,
                expected.map_or_else(|| "more than 2^64".to_string(), |b| b.to_string())
            ),
        ));
    }
    let stream_start = start + 8;
    if compressed > data.len() - 8 {
        return Err(CloudError::format(
            file,
            Place::Byte(bytes.len()),
            format!(
                "truncated data: compressed size {compressed} but only {} bytes follow byte offset {stream_start}",
                data.len() - 8
            ),
        ));
    }
    if raw > compressed.saturating_mul(lzf::MAX_EXPANSION) {
        return Err(CloudError::format(
            file,
            Place::Byte(start),
            format!(
                "corrupt LZF data: raw size {raw} cannot come from {compressed} compressed bytes \
                 (at most {} x as many)",
                lzf::MAX_EXPANSION
            ),
        ));
    }
    lzf::decompress(&data[8..8 + compressed], raw).map_err(|e| {
        CloudError::format(
            file,
            Place::Byte(stream_start + e.offset),
            format!("corrupt LZF data: {}", e.message),
        )
    })
}

/// Field-major data (as stored compressed) to packed records.
pub(crate) fn field_major_to_records(data: &[u8], header: &super::PcdHeader) -> Vec<u8> {
    let n = header.points;
    let ps = header.point_size();
    let mut out = vec![0u8; n * ps];
    let mut region = 0usize;
    let mut offset = 0usize;
    for f in &header.fields {
        let b = f.bytes();
        for i in 0..n {
            out[i * ps + offset..i * ps + offset + b]
                .copy_from_slice(&data[region + i * b..region + (i + 1) * b]);
        }
        region += n * b;
        offset += b;
    }
    out
}

/// Packed records to field-major data (for writing binary_compressed).
pub(crate) fn records_to_field_major(records: &[u8], header: &super::PcdHeader) -> Vec<u8> {
    let n = header.points;
    let ps = header.point_size();
    let mut out = Vec::with_capacity(n * ps);
    let mut offset = 0usize;
    for f in &header.fields {
        let b = f.bytes();
        for i in 0..n {
            out.extend_from_slice(&records[i * ps + offset..i * ps + offset + b]);
        }
        offset += b;
    }
    out
}
