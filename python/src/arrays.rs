//! numpy arrays in and out. The Python layer (`topograsp/_arrays.py`) converts dtypes and
//! memory order and names the argument in its errors; these checks are the last line, so that a
//! direct call into `_native` with a wrong array is refused with a message, never misread. The
//! checks themselves are `topograsp_io::array` (dtype, shape, strides and buffer, fuzzed without
//! Python); this file only hands numpy's description of an array to it.

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{
    Element, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDescrMethods, PyArrayMethods,
};
use numpy::{PyReadonlyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use numpy::{PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use topograsp_io::array::{self, ArrayElement, ArrayRef, Expected};

use crate::errors::value_err;

/// The elements of `a` (C-contiguous, as the Python layer passes them) after
/// `topograsp_io::array::check` has accepted its dtype, shape and strides against `want`.
fn checked<'a, T, D>(a: &'a PyReadonlyArray<'_, T, D>, want: &Expected<'_>) -> PyResult<&'a [T]>
where
    T: Element + ArrayElement + bytemuck::Pod,
    D: numpy::ndarray::Dimension,
{
    let values = a.as_slice().map_err(|_| {
        value_err(format!(
            "{}: the array is not C-contiguous (pass numpy.ascontiguousarray(...))",
            want.name
        ))
    })?;
    let untyped: &Bound<'_, PyUntypedArray> = a.as_untyped();
    let descr = untyped.dtype();
    let dtype = format!(
        "{}{}{}",
        descr.byteorder() as char,
        descr.kind() as char,
        descr.itemsize()
    );
    let view = ArrayRef {
        dtype: &dtype,
        shape: untyped.shape(),
        strides: untyped.strides(),
        buffer: bytemuck::cast_slice(values),
        offset: 0,
    };
    array::check::<T>(&view, want).map_err(|e| value_err(e.to_string()))?;
    Ok(values)
}

/// An `(N, 3)` float32 array as points.
pub fn points(a: &PyReadonlyArray2<'_, f32>, what: &str) -> PyResult<Vec<[f32; 3]>> {
    let want = Expected {
        name: what,
        dims: &[None, Some(3)],
        shape: "(N, 3) points x, y, z",
    };
    let flat = checked(a, &want)?;
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The expectation of a 2-D array of any shape.
fn two_d(what: &str) -> Expected<'_> {
    Expected {
        name: what,
        dims: &[None, None],
        shape: "a 2-D array",
    }
}

/// A 2-D array as a row-major copy and its column count.
pub fn matrix<T: Element + ArrayElement + bytemuck::Pod>(
    a: &PyReadonlyArray2<'_, T>,
    what: &str,
) -> PyResult<(Vec<T>, usize, usize)> {
    let shape = a.shape();
    Ok((checked(a, &two_d(what))?.to_vec(), shape[0], shape[1]))
}

/// A 2-D array's row-major values, borrowed (no copy), and its column count. The values are
/// read in place while the GIL is released: like numpy's own GIL-free functions, the call
/// expects no other thread to write to the array meanwhile.
pub fn rows<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<(&'a [f64], usize)> {
    Ok((checked(a, &two_d(what))?, a.shape()[1]))
}

/// A 3-D array as a row-major copy and its shape.
pub fn cube<T: Element + ArrayElement + bytemuck::Pod>(
    a: &PyReadonlyArray3<'_, T>,
    what: &str,
) -> PyResult<(Vec<T>, [usize; 3])> {
    let want = Expected {
        name: what,
        dims: &[None, None, None],
        shape: "a 3-D array",
    };
    let s = a.shape();
    Ok((checked(a, &want)?.to_vec(), [s[0], s[1], s[2]]))
}

/// A 1-D array as a copy.
pub fn vector<T: Element + ArrayElement + bytemuck::Pod>(
    a: &PyReadonlyArray1<'_, T>,
    what: &str,
) -> PyResult<Vec<T>> {
    let want = Expected {
        name: what,
        dims: &[None],
        shape: "a 1-D array",
    };
    Ok(checked(a, &want)?.to_vec())
}

/// Checks that a per-row list has `n` entries.
pub fn check_len(len: usize, n: usize, what: &str) -> PyResult<()> {
    if len != n {
        return Err(value_err(format!(
            "{what}: {len} entries for {n} rows (expected one per row)"
        )));
    }
    Ok(())
}

/// A 1-D array.
pub fn out1<T: Element>(py: Python<'_>, v: Vec<T>) -> Bound<'_, PyArray1<T>> {
    Array1::from_vec(v).into_pyarray(py)
}

/// A 2-D array of `rows x cols` from row-major values.
pub fn out2<T: Element>(
    py: Python<'_>,
    v: Vec<T>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    Array2::from_shape_vec((rows, cols), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| value_err(format!("internal shape error: {e}")))
}

/// A 3-D array from row-major values.
pub fn out3<T: Element>(
    py: Python<'_>,
    v: Vec<T>,
    shape: [usize; 3],
) -> PyResult<Bound<'_, PyArray3<T>>> {
    Array3::from_shape_vec((shape[0], shape[1], shape[2]), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| value_err(format!("internal shape error: {e}")))
}

/// Points as an `(N, 3)` float32 array.
pub fn out_points(py: Python<'_>, p: Vec<[f32; 3]>) -> PyResult<Bound<'_, PyArray2<f32>>> {
    let n = p.len();
    out2(py, p.into_iter().flatten().collect(), n, 3)
}
