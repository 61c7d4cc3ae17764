//! LZF (Marc Lehmann's liblzf format), as PCL uses it for `DATA binary_compressed`.
//!
//! Written here because the `lzf` crate is marked deprecated by its author and `pcd-rs`, which has
//! its own copy, rejects PCD files without a `VERSION` line. The format is tiny:
//!
//! * a control byte `c < 32` starts a literal run of `c + 1` bytes that follow it;
//! * otherwise `len = c >> 5` (when 7, a further byte is added) and the back reference starts
//!   `((c & 0x1f) << 8) + next + 1` bytes before the output position; `len + 2` bytes are copied
//!   from there (the source may overlap the bytes being written).
//!
//! ```
//! use topograsp_cloud::lzf;
//! let data = b"abcabcabcabcabcabcabc, and more abcabcabc".to_vec();
//! let packed = lzf::compress(&data);
//! assert!(packed.len() < data.len());
//! assert_eq!(lzf::decompress(&packed, data.len()).unwrap(), data);
//! ```

use std::fmt;

/// Longest distance a back reference can reach (13 bits, plus one).
const MAX_OFFSET: usize = 1 << 13;
/// Longest back reference: 7 + 255 + 2 bytes.
const MAX_REF_LEN: usize = 264;
/// Longest literal run.
const MAX_LITERAL: usize = 32;
/// The most output one input byte can produce: a 3-byte back reference of 264 bytes. Callers
/// use this to reject a claimed raw size before allocating for it.
pub const MAX_EXPANSION: usize = 88;

/// A corrupt LZF stream: where in the compressed stream it broke and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LzfError {
    /// Offset into the compressed stream (0-based) of the control byte at fault.
    pub offset: usize,
    /// What was wrong.
    pub message: String,
}

impl fmt::Display for LzfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "corrupt LZF stream at byte {} of the stream: {}",
            self.offset, self.message
        )
    }
}

impl std::error::Error for LzfError {}

/// Decompresses `input`, which must expand to exactly `raw_len` bytes.
///
/// Allocates `raw_len` bytes; callers that take `raw_len` from a file should first check it
/// against `input.len() * MAX_EXPANSION`.
pub fn decompress(input: &[u8], raw_len: usize) -> Result<Vec<u8>, LzfError> {
    let mut out = vec![0u8; raw_len];
    decompress_into(input, &mut out)?;
    Ok(out)
}

/// Decompresses `input` into `out`, which it must fill exactly.
pub fn decompress_into(input: &[u8], out: &mut [u8]) -> Result<(), LzfError> {
    let raw_len = out.len();
    let n = input.len();
    let mut ip = 0usize;
    let mut op = 0usize;
    while ip < n {
        let ctrl = input[ip] as usize;
        if ctrl < 32 {
            let len = ctrl + 1;
            if ip + 1 + MAX_LITERAL <= n && op + MAX_LITERAL <= raw_len {
                // Fast path: a fixed 32-byte copy (two vector moves); the bytes past `len` are
                // overwritten by what follows.
                out[op..op + MAX_LITERAL].copy_from_slice(&input[ip + 1..ip + 1 + MAX_LITERAL]);
            } else {
                if ip + 1 + len > n {
                    return Err(literal_error(ip, len, n - ip - 1));
                }
                if op + len > raw_len {
                    return Err(LzfError {
                        offset: ip,
                        message: format!(
                            "literal run of {len} bytes overruns the raw size {raw_len}"
                        ),
                    });
                }
                out[op..op + len].copy_from_slice(&input[ip + 1..ip + 1 + len]);
            }
            ip += 1 + len;
            op += len;
        } else {
            let at = ip;
            let mut len = ctrl >> 5;
            ip += 1;
            if len == 7 {
                let Some(&extra) = input.get(ip) else {
                    return Err(cut_error(at, "first"));
                };
                len += extra as usize;
                ip += 1;
            }
            len += 2;
            let Some(&low) = input.get(ip) else {
                return Err(cut_error(at, "offset"));
            };
            ip += 1;
            let distance = ((ctrl & 0x1f) << 8) + low as usize + 1;
            if distance > op {
                return Err(LzfError {
                    offset: at,
                    message: format!(
                        "back reference {distance} bytes back, but only {op} bytes written so far"
                    ),
                });
            }
            if op + len > raw_len {
                return Err(LzfError {
                    offset: at,
                    message: format!(
                        "back reference of {len} bytes overruns the raw size {raw_len}"
                    ),
                });
            }
            let from = op - distance;
            if distance >= 16 && op + len + 16 <= raw_len {
                // Non-overlapping 16-byte chunks; the last may write past `len`, into bytes
                // that later control bytes overwrite.
                let mut k = 0;
                while k < len {
                    let (head, tail) = out.split_at_mut(op + k);
                    tail[..16].copy_from_slice(&head[from + k..from + k + 16]);
                    k += 16;
                }
            } else if distance >= len {
                out.copy_within(from..from + len, op);
            } else {
                // Overlapping copy: each byte may be one just written.
                for k in 0..len {
                    out[op + k] = out[from + k];
                }
            }
            op += len;
        }
    }
    if op != raw_len {
        return Err(LzfError {
            offset: n,
            message: format!("stream ends after {op} bytes of the raw size {raw_len}"),
        });
    }
    Ok(())
}

#[cold]
fn literal_error(at: usize, len: usize, left: usize) -> LzfError {
    LzfError {
        offset: at,
        message: format!("literal run of {len} bytes but only {left} bytes left in the stream"),
    }
}

#[cold]
fn cut_error(at: usize, what: &str) -> LzfError {
    LzfError {
        offset: at,
        message: if what == "first" {
            "back reference cut off after its first byte".into()
        } else {
            "back reference cut off before its offset byte".into()
        },
    }
}

const HASH_LOG: u32 = 14;

#[inline]
fn hash(v: u32) -> usize {
    (v.wrapping_mul(2_654_435_761) >> (32 - HASH_LOG)) as usize
}

#[inline]
fn triple(data: &[u8], i: usize) -> u32 {
    (data[i] as u32) << 16 | (data[i + 1] as u32) << 8 | data[i + 2] as u32
}

#[inline]
fn u64_at(data: &[u8], i: usize) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&data[i..i + 8]);
    u64::from_le_bytes(a)
}

/// Length of the common run of `data[r..]` and `data[ip..]` (r < ip), at least 3 (already
/// checked) and at most `max_len`; compares 8 bytes at a time.
#[inline]
fn match_len(data: &[u8], r: usize, ip: usize, max_len: usize) -> usize {
    let mut len = 3;
    while len + 8 <= max_len {
        let x = u64_at(data, r + len) ^ u64_at(data, ip + len);
        if x != 0 {
            return len + (x.trailing_zeros() / 8) as usize;
        }
        len += 8;
    }
    while len < max_len && data[r + len] == data[ip + len] {
        len += 1;
    }
    len
}

fn emit_literals(out: &mut Vec<u8>, mut lit: &[u8]) {
    while !lit.is_empty() {
        let n = lit.len().min(MAX_LITERAL);
        out.push((n - 1) as u8);
        out.extend_from_slice(&lit[..n]);
        lit = &lit[n..];
    }
}

/// Compresses `input` into an LZF stream that [`decompress`] (and liblzf) expands back.
///
/// Greedy matching through a hash table of 3-byte prefixes, like liblzf's default mode. The
/// output is at most `input.len() + input.len() / 32 + 1` bytes.
pub fn compress(input: &[u8]) -> Vec<u8> {
    let n = input.len();
    let mut out = Vec::with_capacity(n / 2 + 16);
    // table[h] = 1 + the last position whose 3-byte prefix hashed to h (0 = none).
    let mut table = vec![0usize; 1 << HASH_LOG];
    let mut lit_start = 0usize;
    let mut ip = 0usize;
    while ip + 2 < n {
        let h = hash(triple(input, ip));
        let cand = table[h] as usize;
        table[h] = ip + 1;
        if cand > 0 {
            let r = cand - 1;
            let distance = ip - r;
            if distance <= MAX_OFFSET && input[r..r + 3] == input[ip..ip + 3] {
                let len = match_len(input, r, ip, MAX_REF_LEN.min(n - ip));
                emit_literals(&mut out, &input[lit_start..ip]);
                let off = distance - 1;
                let l = len - 2;
                if l < 7 {
                    out.push(((off >> 8) + (l << 5)) as u8);
                } else {
                    out.push(((off >> 8) + (7 << 5)) as u8);
                    out.push((l - 7) as u8);
                }
                out.push((off & 0xff) as u8);
                // Remember the last two positions of the match (liblzf's VERY_FAST mode).
                let end = ip + len;
                for k in end.saturating_sub(2).max(ip + 1)..end {
                    if k + 2 < n {
                        table[hash(triple(input, k))] = k + 1;
                    }
                }
                ip = end;
                lit_start = ip;
                continue;
            }
        }
        ip += 1;
    }
    emit_literals(&mut out, &input[lit_start..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(data: &[u8]) {
        let packed = compress(data);
        assert!(packed.len() <= data.len() + data.len() / 32 + 1);
        assert_eq!(decompress(&packed, data.len()).unwrap(), data);
    }

    #[test]
    fn hand_made_stream_decodes() {
        // literal "ab" (ctrl 1), then a back reference of 4 bytes (len field 2) 2 bytes back.
        let stream = [1u8, b'a', b'b', 2 << 5, 1];
        assert_eq!(decompress(&stream, 6).unwrap(), b"ababab");
        // long reference: len field 7 + 3 extra = 10, +2 = 12 bytes, 1 back (run of 'x').
        let stream = [0u8, b'x', 7 << 5, 3, 0];
        assert_eq!(decompress(&stream, 13).unwrap(), vec![b'x'; 13]);
    }

    #[test]
    fn round_trips() {
        round_trip(b"");
        round_trip(b"a");
        round_trip(b"ab");
        round_trip(b"abc");
        round_trip(&[7u8; 10_000]);
        let mut state = 12345u32;
        let noise: Vec<u8> = (0..5000)
            .map(|_| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
                (state >> 16) as u8
            })
            .collect();
        round_trip(&noise);
        let text: Vec<u8> = b"the quick brown fox jumps over the lazy dog "
            .iter()
            .cycle()
            .take(20_000)
            .copied()
            .collect();
        round_trip(&text);
        // Matches beyond the 8 KiB window must not be used.
        let mut far = noise.clone();
        far.extend(vec![0u8; 9000]);
        far.extend_from_slice(&noise);
        round_trip(&far);
    }

    #[test]
    fn repetitive_data_shrinks() {
        let data = vec![0u8; 100_000];
        assert!(compress(&data).len() < 100_000 / 80);
    }

    #[test]
    fn corrupt_streams_are_errors_not_panics() {
        let e = decompress(&[5, b'a'], 6).unwrap_err();
        assert_eq!(e.offset, 0);
        assert!(e.message.contains("literal run of 6 bytes"), "{e}");
        let e = decompress(&[0, b'a', 1 << 5, 5], 4).unwrap_err();
        assert_eq!(e.offset, 2);
        assert!(e.message.contains("6 bytes back"), "{e}");
        let e = decompress(&[0, b'a', 7 << 5], 10).unwrap_err();
        assert!(e.message.contains("cut off"), "{e}");
        let e = decompress(&[0, b'a', 1 << 5], 10).unwrap_err();
        assert!(e.message.contains("cut off"), "{e}");
        let e = decompress(&[1, b'a', b'b'], 5).unwrap_err();
        assert!(e.message.contains("stream ends after 2 bytes"), "{e}");
        let e = decompress(&[1, b'a', b'b'], 1).unwrap_err();
        assert!(e.message.contains("overruns"), "{e}");
        let e = decompress(&[0, b'a', 1 << 5, 0], 2).unwrap_err();
        assert!(e.message.contains("overruns"), "{e}");
    }

    #[test]
    fn every_truncation_is_an_error() {
        let data: Vec<u8> = (0..3000u32)
            .map(|i| (i % 251) as u8 ^ (i / 97) as u8)
            .collect();
        let packed = compress(&data);
        for cut in 0..packed.len() {
            assert!(decompress(&packed[..cut], data.len()).is_err(), "cut {cut}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 300, ..Default::default() })]

        /// Data built from repeated random pieces exercises literals, short and long, near and
        /// overlapping references, and the slow paths near the end of the output.
        #[test]
        fn random_structured_data_round_trips(
            pieces in proptest::collection::vec(
                (proptest::collection::vec(0u8..4, 1..40), 1usize..20), 0..30),
        ) {
            let mut data = Vec::new();
            for (piece, times) in pieces {
                for _ in 0..times {
                    data.extend_from_slice(&piece);
                }
            }
            round_trip(&data);
        }

        #[test]
        fn random_streams_never_panic(
            stream in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300),
            raw_len in 0usize..2000,
        ) {
            let _ = decompress(&stream, raw_len);
        }
    }
}
