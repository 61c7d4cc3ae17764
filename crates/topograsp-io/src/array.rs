//! Arrays handed over in memory (the Python binding's numpy arguments), read into row-major
//! values after every claim they make is checked.
//!
//! An array arrives as numpy describes it: a dtype string (`dtype.str`, e.g. `<f4`), a shape,
//! byte strides and the bytes of its buffer. None of these is trusted: the dtype must be the
//! element type the callee takes, the shape must have the expected dimensions, the element
//! count must not overflow, and every element the strides reach must lie inside the buffer.
//! An array may not claim more elements than its buffer holds bytes for (a broadcast view of
//! zero strides claiming a billion rows would otherwise make the copy allocate for each), so a
//! copy is never larger than memory the caller already has. Errors name the argument and what
//! was expected, as the Python layer's own messages do. The fuzz target `python_arrays`
//! (issue 16) runs this on any input.

use std::fmt;

/// An element type an array may hold: numpy's kind letter and item size.
pub trait ArrayElement: Copy {
    /// numpy's kind: `f` float, `i` signed, `u` unsigned integer.
    const KIND: char;
    /// Bytes per element.
    const SIZE: usize;
    /// numpy's name (`float32`).
    const NAME: &'static str;
    /// The element of `SIZE` bytes `b`, stored little-endian or big-endian.
    fn from_bytes(b: &[u8], big_endian: bool) -> Self;
}

macro_rules! element {
    ($t:ty, $kind:expr, $name:expr) => {
        impl ArrayElement for $t {
            const KIND: char = $kind;
            const SIZE: usize = std::mem::size_of::<$t>();
            const NAME: &'static str = $name;
            fn from_bytes(b: &[u8], big_endian: bool) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                if big_endian {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }
        }
    };
}

element!(f32, 'f', "float32");
element!(f64, 'f', "float64");
element!(i8, 'i', "int8");
element!(u8, 'u', "uint8");
element!(u64, 'u', "uint64");

/// An array as numpy describes it.
#[derive(Debug, Clone, Copy)]
pub struct ArrayRef<'a> {
    /// numpy's `dtype.str`: byte order (`<`, `>`, `=` or `|`), kind, item size (`<f8`).
    pub dtype: &'a str,
    /// The length of each dimension.
    pub shape: &'a [usize],
    /// Bytes from one element to the next along each dimension (may be negative or 0).
    pub strides: &'a [isize],
    /// Every byte the array may reach.
    pub buffer: &'a [u8],
    /// Where in `buffer` the first element (index 0, 0, ...) starts.
    pub offset: usize,
}

/// What the callee takes: the argument's name and its dimensions.
#[derive(Debug, Clone, Copy)]
pub struct Expected<'a> {
    /// The argument's name in messages (`points`, `X`).
    pub name: &'a str,
    /// One entry per dimension: `Some(n)` where the length must be `n`.
    pub dims: &'a [Option<usize>],
    /// The shape in words for messages (`(N, 3) points x, y, z`).
    pub shape: &'a str,
}

/// Why an array was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArrayError {
    /// The argument's name.
    pub name: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for ArrayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.name, self.message)
    }
}

impl std::error::Error for ArrayError {}

/// A checked array: its shape and whether it is stored in C order, little-endian.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The shape.
    pub shape: Vec<usize>,
    /// The element count (the product of the shape).
    pub len: usize,
    /// The elements are `buffer[offset..offset + len * SIZE]` in row-major order, little-endian.
    pub contiguous: bool,
    big_endian: bool,
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Checks `a` against `T` and `want` without reading an element.
pub fn check<T: ArrayElement>(a: &ArrayRef<'_>, want: &Expected<'_>) -> Result<Layout, ArrayError> {
    let err = |message: String| ArrayError {
        name: want.name.to_string(),
        message,
    };
    let native = if cfg!(target_endian = "big") {
        '>'
    } else {
        '<'
    };
    let expected_dtype = format!("{native}{}{}", T::KIND, T::SIZE);
    let bad_dtype = || {
        err(format!(
            "elements of dtype {:?}, expected {} ({expected_dtype})",
            a.dtype,
            T::NAME
        ))
    };
    let mut chars = a.dtype.chars();
    let order = chars.next().ok_or_else(bad_dtype)?;
    let kind = chars.next().ok_or_else(bad_dtype)?;
    let size: usize = chars.as_str().parse().map_err(|_| bad_dtype())?;
    let big_endian = match order {
        '<' => false,
        '>' => true,
        '=' => cfg!(target_endian = "big"),
        '|' if size == 1 => false,
        _ => return Err(bad_dtype()),
    };
    if kind != T::KIND || size != T::SIZE {
        return Err(bad_dtype());
    }
    if a.shape.len() != want.dims.len() {
        return Err(err(format!(
            "a {}-D array of shape {}, expected {}",
            a.shape.len(),
            shape_text(a.shape),
            want.shape
        )));
    }
    if a.strides.len() != a.shape.len() {
        return Err(err(format!(
            "{} strides for a {}-D array",
            a.strides.len(),
            a.shape.len()
        )));
    }
    if want
        .dims
        .iter()
        .zip(a.shape)
        .any(|(w, &n)| w.is_some_and(|w| w != n))
    {
        return Err(err(format!(
            "shape {}, expected {}",
            shape_text(a.shape),
            want.shape
        )));
    }
    let len = a
        .shape
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .filter(|&n| n.checked_mul(T::SIZE).is_some_and(|b| b <= a.buffer.len()))
        .ok_or_else(|| {
            err(format!(
                "shape {} claims more elements than its buffer of {} bytes holds ({} bytes each)",
                shape_text(a.shape),
                a.buffer.len(),
                T::SIZE
            ))
        })?;
    let contiguous = !big_endian
        && (len == 0 || {
            let mut step = T::SIZE as isize;
            let mut ok = true;
            for (&n, &s) in a.shape.iter().zip(a.strides).rev() {
                ok &= n == 1 || s == step;
                step = step.saturating_mul(n as isize);
            }
            ok
        });
    if len > 0 {
        // The lowest and highest byte any element starts at, in exact arithmetic.
        let (mut lo, mut hi) = (a.offset as i128, a.offset as i128);
        for (&n, &s) in a.shape.iter().zip(a.strides) {
            let reach = (n as i128 - 1) * s as i128;
            if reach < 0 {
                lo += reach;
            } else {
                hi += reach;
            }
        }
        if lo < 0 || hi + T::SIZE as i128 > a.buffer.len() as i128 {
            return Err(err(format!(
                "shape {} with byte strides {:?} from offset {} reaches bytes {lo} to {} of a buffer of {} bytes",
                shape_text(a.shape),
                a.strides,
                a.offset,
                hi + T::SIZE as i128 - 1,
                a.buffer.len()
            )));
        }
    }
    Ok(Layout {
        shape: a.shape.to_vec(),
        len,
        contiguous,
        big_endian,
    })
}

/// The elements of `a` in row-major order, after [`check`].
pub fn to_vec<T: ArrayElement>(
    a: &ArrayRef<'_>,
    want: &Expected<'_>,
) -> Result<(Vec<T>, Vec<usize>), ArrayError> {
    let layout = check::<T>(a, want)?;
    if layout.len == 0 {
        return Ok((Vec::new(), layout.shape));
    }
    let read = |at: usize| T::from_bytes(&a.buffer[at..at + T::SIZE], layout.big_endian);
    if layout.contiguous {
        let bytes = &a.buffer[a.offset..a.offset + layout.len * T::SIZE];
        return Ok((
            bytes.chunks_exact(T::SIZE).map(read_le).collect(),
            layout.shape,
        ));
    }
    let mut out = Vec::with_capacity(layout.len);
    // An odometer over the indices; `at` is the byte offset of the current element, which
    // `check` showed stays inside the buffer (so no step below overflows).
    let mut index = vec![0usize; a.shape.len()];
    let mut at = a.offset as isize;
    for _ in 0..layout.len {
        out.push(read(at as usize));
        for d in (0..index.len()).rev() {
            if index[d] + 1 < a.shape[d] {
                index[d] += 1;
                at += a.strides[d];
                break;
            }
            at -= a.strides[d] * (a.shape[d] as isize - 1);
            index[d] = 0;
        }
    }
    Ok((out, layout.shape))
}

fn read_le<T: ArrayElement>(b: &[u8]) -> T {
    T::from_bytes(b, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINTS: Expected<'static> = Expected {
        name: "points",
        dims: &[None, Some(3)],
        shape: "(N, 3) points x, y, z",
    };

    fn bytes_f32(v: &[f32]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn a_c_ordered_array_is_read_as_it_is() {
        let buf = bytes_f32(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let a = ArrayRef {
            dtype: "<f4",
            shape: &[2, 3],
            strides: &[12, 4],
            buffer: &buf,
            offset: 0,
        };
        let layout = check::<f32>(&a, &POINTS).unwrap();
        assert!(layout.contiguous);
        assert_eq!(layout.len, 6);
        let (v, shape) = to_vec::<f32>(&a, &POINTS).unwrap();
        assert_eq!(v, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(shape, [2, 3]);
    }

    #[test]
    fn strided_reversed_and_big_endian_arrays_are_gathered() {
        // Fortran order: the transpose of [[1, 2, 3], [4, 5, 6]] stored column by column.
        let buf = bytes_f32(&[1.0, 4.0, 2.0, 5.0, 3.0, 6.0]);
        let a = ArrayRef {
            dtype: "<f4",
            shape: &[2, 3],
            strides: &[4, 8],
            buffer: &buf,
            offset: 0,
        };
        assert!(!check::<f32>(&a, &POINTS).unwrap().contiguous);
        assert_eq!(
            to_vec::<f32>(&a, &POINTS).unwrap().0,
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        );
        // Rows reversed: a[::-1].
        let buf = bytes_f32(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let a = ArrayRef {
            dtype: "<f4",
            shape: &[2, 3],
            strides: &[-12, 4],
            buffer: &buf,
            offset: 12,
        };
        assert_eq!(
            to_vec::<f32>(&a, &POINTS).unwrap().0,
            [4.0, 5.0, 6.0, 1.0, 2.0, 3.0]
        );
        let buf: Vec<u8> = [1.5f64, -2.0]
            .iter()
            .flat_map(|x| x.to_be_bytes())
            .collect();
        let want = Expected {
            name: "y",
            dims: &[None],
            shape: "a 1-D array",
        };
        let a = ArrayRef {
            dtype: ">f8",
            shape: &[2],
            strides: &[8],
            buffer: &buf,
            offset: 0,
        };
        assert!(!check::<f64>(&a, &want).unwrap().contiguous);
        assert_eq!(to_vec::<f64>(&a, &want).unwrap().0, [1.5, -2.0]);
        let a = ArrayRef {
            dtype: "|i1",
            shape: &[2],
            strides: &[1],
            buffer: &[1, 255],
            offset: 0,
        };
        assert_eq!(to_vec::<i8>(&a, &want).unwrap().0, [1, -1]);
    }

    #[test]
    fn empty_arrays_need_no_bytes() {
        let a = ArrayRef {
            dtype: "<f4",
            shape: &[0, 3],
            strides: &[12, 4],
            buffer: &[],
            offset: 99,
        };
        assert_eq!(to_vec::<f32>(&a, &POINTS).unwrap(), (vec![], vec![0, 3]));
    }

    #[test]
    fn every_false_claim_is_refused_with_the_argument_named() {
        let buf = bytes_f32(&[0.0; 6]);
        let ok = ArrayRef {
            dtype: "<f4",
            shape: &[2, 3],
            strides: &[12, 4],
            buffer: &buf,
            offset: 0,
        };
        let message = |a: ArrayRef<'_>| check::<f32>(&a, &POINTS).unwrap_err().to_string();
        assert_eq!(
            message(ArrayRef { dtype: "<f8", ..ok }),
            "points: elements of dtype \"<f8\", expected float32 (<f4)"
        );
        for dtype in ["", "<", "<f", "<fx", "|f4", "!f4", "<i4", "<f4 "] {
            assert!(
                message(ArrayRef { dtype, ..ok }).contains("expected float32"),
                "{dtype:?}"
            );
        }
        assert_eq!(
            message(ArrayRef {
                shape: &[6],
                strides: &[4],
                ..ok
            }),
            "points: a 1-D array of shape (6,), expected (N, 3) points x, y, z"
        );
        assert_eq!(
            message(ArrayRef {
                shape: &[3, 2],
                strides: &[8, 4],
                ..ok
            }),
            "points: shape (3, 2), expected (N, 3) points x, y, z"
        );
        assert_eq!(
            message(ArrayRef {
                strides: &[12],
                ..ok
            }),
            "points: 1 strides for a 2-D array"
        );
        // A broadcast view claiming 2^62 rows of a buffer of 24 bytes.
        assert_eq!(
            message(ArrayRef {
                shape: &[1 << 62, 3],
                strides: &[0, 4],
                ..ok
            }),
            "points: shape (4611686018427387904, 3) claims more elements than its buffer of 24 bytes holds (4 bytes each)"
        );
        assert!(message(ArrayRef {
            shape: &[usize::MAX, 3],
            ..ok
        })
        .contains("claims more elements"));
        assert_eq!(
            message(ArrayRef {
                offset: 4,
                ..ok
            }),
            "points: shape (2, 3) with byte strides [12, 4] from offset 4 reaches bytes 4 to 27 of a buffer of 24 bytes"
        );
        assert!(message(ArrayRef {
            strides: &[-12, 4],
            ..ok
        })
        .contains("reaches bytes -12 to 11"));
        assert!(message(ArrayRef {
            strides: &[isize::MAX, 4],
            ..ok
        })
        .contains("reaches bytes"));
    }
}
