//! NumPy `.npy` files (format version 1.0): little-endian `f32` or `f64`, C order, any shape.
//!
//! Written by hand rather than through `ndarray-npy` because the project keeps its matrices in
//! plain `Vec`s and needs only these two element types; the format is a fixed magic, a Python
//! dict literal header padded to 64 bytes, then the raw data.

use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// Element types an `.npy` file can hold here.
pub trait NpyElement: Copy + Default {
    /// NumPy's `descr` string, e.g. `<f4`.
    const DESCR: &'static str;
    /// Size in bytes.
    const SIZE: usize;
    /// Appends the little-endian bytes of `self`.
    fn put(self, out: &mut Vec<u8>);
    /// Reads one value from exactly `SIZE` little-endian bytes.
    fn get(bytes: &[u8]) -> Self;
}

impl NpyElement for f32 {
    const DESCR: &'static str = "<f4";
    const SIZE: usize = 4;
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn get(b: &[u8]) -> Self {
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    }
}

impl NpyElement for f64 {
    const DESCR: &'static str = "<f8";
    const SIZE: usize = 8;
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn get(b: &[u8]) -> Self {
        let mut a = [0u8; 8];
        a.copy_from_slice(&b[..8]);
        f64::from_le_bytes(a)
    }
}

/// Errors reading an `.npy` file.
#[derive(Debug, thiserror::Error)]
pub enum NpyError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The file is not an `.npy` file this reader understands.
    #[error("{path}: not a supported .npy file: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What was wrong and what was expected.
        reason: String,
    },
}

/// An array read from an `.npy` file.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray<T> {
    /// The shape, outermost axis first.
    pub shape: Vec<usize>,
    /// The values in C order.
    pub data: Vec<T>,
}

/// Encodes `data` with `shape` as `.npy` bytes.
///
/// # Panics
/// Never for consistent input; a `shape` whose product differs from `data.len()` is a bug of the
/// caller and is reported by `debug_assert`.
pub fn encode<T: NpyElement>(shape: &[usize], data: &[T]) -> Vec<u8> {
    debug_assert_eq!(shape.iter().product::<usize>(), data.len());
    let shape_txt = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        T::DESCR,
        shape_txt
    );
    // magic (6) + version (2) + header length (2) + header + '\n' is a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    header.extend(std::iter::repeat_n(' ', pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len() * T::SIZE);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for &v in data {
        v.put(&mut out);
    }
    out
}

/// Writes an `.npy` file atomically.
pub fn write<T: NpyElement>(path: &Path, shape: &[usize], data: &[T]) -> Result<(), NpyError> {
    let bytes = encode(shape, data);
    crate::write_atomic(path, |w| w.write_all(&bytes)).map_err(|source| NpyError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads an `.npy` file of element type `T`.
pub fn read<T: NpyElement>(path: &Path) -> Result<NpyArray<T>, NpyError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|source| NpyError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    decode(&bytes).map_err(|reason| NpyError::Format {
        path: path.to_path_buf(),
        reason,
    })
}

/// Decodes `.npy` bytes; the error says what was wrong.
pub fn decode<T: NpyElement>(bytes: &[u8]) -> Result<NpyArray<T>, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("missing the \\x93NUMPY magic at byte 0".into());
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(format!("format version {v} (expected 1, 2 or 3)")),
    };
    let header = bytes
        .get(start..start + hlen)
        .ok_or_else(|| format!("header of {hlen} bytes runs past the end of the file"))?;
    let header = std::str::from_utf8(header).map_err(|_| "header is not text".to_string())?;
    let descr = dict_value(header, "descr").ok_or("header has no 'descr'")?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != T::DESCR {
        return Err(format!("element type {descr} (expected {})", T::DESCR));
    }
    if dict_value(header, "fortran_order").map(|v| v.trim()) != Some("False") {
        return Err("fortran_order is not False (expected C order)".into());
    }
    let shape_txt = dict_value(header, "shape").ok_or("header has no 'shape'")?;
    let shape_txt = shape_txt
        .trim()
        .trim_start_matches('(')
        .trim_end_matches(')');
    let mut shape = Vec::new();
    for part in shape_txt
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        shape.push(
            part.parse::<usize>()
                .map_err(|_| format!("shape entry {part:?} is not a whole number"))?,
        );
    }
    let count = shape
        .iter()
        .try_fold(1usize, |a, &b| a.checked_mul(b))
        .ok_or("shape overflows")?;
    let body = &bytes[start + hlen..];
    let need = count.checked_mul(T::SIZE).ok_or("shape overflows")?;
    if body.len() != need {
        return Err(format!(
            "data holds {} bytes, shape {:?} needs {need}",
            body.len(),
            shape
        ));
    }
    let data = body.chunks_exact(T::SIZE).map(T::get).collect();
    Ok(NpyArray { shape, data })
}

/// The text of `key`'s value in a Python dict literal (up to the next top-level comma).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let at = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = &header[at + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':')?;
    let mut depth = 0i32;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_padded_to_64_and_round_trips() {
        let data: Vec<f32> = (0..24).map(|i| i as f32 * 0.5).collect();
        let bytes = encode(&[2, 3, 4], &data);
        let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
        assert!(
            header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 4), }")
        );
        let back: NpyArray<f32> = decode(&bytes).unwrap();
        assert_eq!(back.shape, vec![2, 3, 4]);
        assert_eq!(back.data, data);
    }

    #[test]
    fn one_dimensional_shape_has_trailing_comma() {
        let bytes = encode(&[3], &[1.0f64, 2.0, 3.0]);
        assert!(std::str::from_utf8(&bytes[10..74])
            .unwrap()
            .contains("'shape': (3,)"));
        let back: NpyArray<f64> = decode(&bytes).unwrap();
        assert_eq!(back.data, vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn wrong_type_and_truncation_are_errors() {
        let bytes = encode(&[2], &[1.0f64, 2.0]);
        assert_eq!(
            decode::<f32>(&bytes).unwrap_err(),
            "element type <f8 (expected <f4)"
        );
        assert!(decode::<f64>(&bytes[..bytes.len() - 1])
            .unwrap_err()
            .contains("needs 16"));
        assert!(decode::<f64>(b"hello").is_err());
        for cut in 0..bytes.len() {
            let _ = decode::<f64>(&bytes[..cut]);
        }
    }
}
