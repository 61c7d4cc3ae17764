//! The Python binding's array checks (`topograsp_io::array`), on any dtype string, shape,
//! byte strides, offset and buffer. The input: byte 0 picks the element type and the number of
//! dimensions, byte 1 the length of the dtype string that follows, then per dimension a length
//! and a stride (4 bytes each, little-endian, the stride signed), then a 2-byte offset; the rest
//! is the buffer. Besides "no crash": an accepted array has as many elements as its shape says,
//! no more than its buffer holds, and each is the element an independent, index-by-index
//! reading of the buffer finds (i128 arithmetic, no odometer).
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_io::array::{check, to_vec, ArrayElement, ArrayRef, Expected};

fn take<'a>(data: &mut &'a [u8], n: usize) -> Option<&'a [u8]> {
    if data.len() < n {
        return None;
    }
    let (head, rest) = data.split_at(n);
    *data = rest;
    Some(head)
}

fn run<T: ArrayElement + PartialEq + std::fmt::Debug>(a: &ArrayRef<'_>, fixed: &[Option<usize>]) {
    let want = Expected {
        name: "fuzz",
        dims: fixed,
        shape: "the fuzzed shape",
    };
    let checked = check::<T>(a, &want);
    let Ok((values, shape)) = to_vec::<T>(a, &want) else {
        assert!(checked.is_err(), "check accepted what to_vec refused");
        return;
    };
    let layout = checked.expect("to_vec accepted what check refused");
    assert_eq!(shape, a.shape);
    let n: usize = shape.iter().product();
    assert_eq!(values.len(), n);
    assert_eq!(layout.len, n);
    assert!(n * T::SIZE <= a.buffer.len());
    let big = a.dtype.starts_with('>') || (a.dtype.starts_with('=') && cfg!(target_endian = "big"));
    for (k, v) in values.iter().enumerate() {
        // The multi-index of element k in row-major order, then its byte offset.
        let mut rest = k;
        let mut at = a.offset as i128;
        for d in (0..shape.len()).rev() {
            at += (rest % shape[d]) as i128 * a.strides[d] as i128;
            rest /= shape[d];
        }
        let at = usize::try_from(at).expect("an element before the buffer");
        let expected = T::from_bytes(&a.buffer[at..at + T::SIZE], big);
        // NaN is unequal to itself: a NaN must be read as a NaN.
        #[allow(clippy::eq_op)]
        let both_nan = v != v && expected != expected;
        assert!(
            both_nan || *v == expected,
            "element {k}: {v:?}, expected {expected:?}"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let mut data = data;
    let Some(&[pick, dtype_len]) = take(&mut data, 2).map(|b| [b[0], b[1]]).as_ref() else {
        return;
    };
    let Some(dtype) = take(&mut data, (dtype_len % 8) as usize) else {
        return;
    };
    let Ok(dtype) = std::str::from_utf8(dtype) else {
        return;
    };
    let ndim = (pick >> 4) as usize % 5;
    let mut shape = Vec::with_capacity(ndim);
    let mut strides = Vec::with_capacity(ndim);
    for _ in 0..ndim {
        let Some(b) = take(&mut data, 8) else {
            return;
        };
        // Lengths up to 2^32 - 1 (huge claims); strides as i32, widened.
        shape.push(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
        strides.push(i32::from_le_bytes([b[4], b[5], b[6], b[7]]) as isize);
    }
    let Some(o) = take(&mut data, 2) else {
        return;
    };
    let offset = u16::from_le_bytes([o[0], o[1]]) as usize;
    let a = ArrayRef {
        dtype,
        shape: &shape,
        strides: &strides,
        buffer: data,
        offset,
    };
    // Expect the shape's own dimensions half of the time, one fixed length of 3 otherwise.
    let mut fixed: Vec<Option<usize>> = vec![None; ndim];
    if pick & 8 != 0 && ndim > 0 {
        fixed[ndim - 1] = Some(3);
    }
    match pick % 5 {
        0 => run::<f32>(&a, &fixed),
        1 => run::<f64>(&a, &fixed),
        2 => run::<i8>(&a, &fixed),
        3 => run::<u8>(&a, &fixed),
        _ => run::<u64>(&a, &fixed),
    }
});
