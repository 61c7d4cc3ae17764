//! Reading input files with a size limit, so that a wrong path (a disk image, a video) gives a
//! clear error instead of an allocation the size of the file.

use std::io::Read;
use std::path::Path;

/// The largest point cloud read (a Cornell cloud is about 10 MB of text).
pub const MAX_CLOUD_BYTES: u64 = 1 << 30;
/// The largest rectangle file, object mapping or list of pairs read.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The bytes of `path`, or an error naming the file when it cannot be read or holds more than
/// `max_bytes` (what `what` calls it, e.g. "a point cloud").
pub fn read_limited(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>, String> {
    let name = path.display();
    let file = std::fs::File::open(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let len = file
        .metadata()
        .map_err(|e| format!("{name}: cannot read: {e}"))?
        .len();
    if len > max_bytes {
        return Err(format!(
            "{name}: {len} bytes: expected {what} of at most {max_bytes} bytes"
        ));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // `take` bounds the read should the file grow meanwhile.
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{name}: cannot read: {e}"))?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!(
            "{name}: more than {max_bytes} bytes: expected {what} of at most {max_bytes} bytes"
        ));
    }
    Ok(bytes)
}

/// The text of `path` (UTF-8), read as [`read_limited`] does.
pub fn read_text(path: &Path, max_bytes: u64, what: &str) -> Result<String, String> {
    let bytes = read_limited(path, max_bytes, what)?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "{}: byte offset {}: not UTF-8 text: expected {what}",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_enforced_and_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.txt");
        std::fs::write(&p, "0123456789").unwrap();
        assert_eq!(read_limited(&p, 10, "x").unwrap().len(), 10);
        let e = read_limited(&p, 9, "a rectangle file").unwrap_err();
        assert_eq!(
            e,
            format!(
                "{}: 10 bytes: expected a rectangle file of at most 9 bytes",
                p.display()
            )
        );
        std::fs::write(&p, [b'a', 0xff, b'b']).unwrap();
        let e = read_text(&p, 100, "a rectangle file").unwrap_err();
        assert!(
            e.ends_with("byte offset 1: not UTF-8 text: expected a rectangle file"),
            "{e}"
        );
        let e = read_limited(&dir.path().join("none"), 9, "x").unwrap_err();
        assert!(e.contains("none: cannot read:"), "{e}");
    }
}
