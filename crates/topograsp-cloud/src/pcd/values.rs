//! Reading and writing one typed value of a point record, and gathering x, y, z.

use super::header::{FieldKind, PcdHeader};

/// Where one coordinate lives: value `i` starts at `base + i * stride`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub base: usize,
    pub stride: usize,
    pub kind: FieldKind,
    pub size: usize,
}

impl Axis {
    /// The x, y, z axes of packed records (row-major data).
    pub fn records(header: &PcdHeader) -> [Axis; 3] {
        Self::make(header, |offset, _| (offset, header.point_size()))
    }

    /// The x, y, z axes of field-major data (binary_compressed after decompression).
    pub fn field_major(header: &PcdHeader) -> [Axis; 3] {
        let n = header.points;
        Self::make(header, |offset, size| (offset * n, size))
    }

    fn make(header: &PcdHeader, place: impl Fn(usize, usize) -> (usize, usize)) -> [Axis; 3] {
        let offsets = header.offsets();
        ["x", "y", "z"].map(|name| {
            // The header parser guarantees x, y and z exist.
            let k = header.field_index(name).unwrap_or(0);
            let f = &header.fields[k];
            let (base, stride) = place(offsets[k], f.size);
            Axis {
                base,
                stride,
                kind: f.kind,
                size: f.size,
            }
        })
    }

    fn is_f32(&self) -> bool {
        self.kind == FieldKind::Float && self.size == 4
    }
}

/// One value of the given type from the start of `b` (little-endian), as `f64`.
#[inline]
pub(crate) fn read_value(b: &[u8], kind: FieldKind, size: usize) -> f64 {
    macro_rules! le {
        ($t:ty, $n:expr) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            <$t>::from_le_bytes(a) as f64
        }};
    }
    match (kind, size) {
        (FieldKind::Float, 4) => le!(f32, 4),
        (FieldKind::Float, 8) => le!(f64, 8),
        (FieldKind::Signed, 1) => le!(i8, 1),
        (FieldKind::Signed, 2) => le!(i16, 2),
        (FieldKind::Signed, 4) => le!(i32, 4),
        (FieldKind::Signed, 8) => le!(i64, 8),
        (FieldKind::Unsigned, 1) => le!(u8, 1),
        (FieldKind::Unsigned, 2) => le!(u16, 2),
        (FieldKind::Unsigned, 4) => le!(u32, 4),
        (FieldKind::Unsigned, 8) => le!(u64, 8),
        // Not a size a parsed header can have.
        _ => f64::NAN,
    }
}

#[inline]
fn f32_at(data: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]])
}

/// The x, y, z of `n` points, dropping those with a NaN or infinite coordinate.
/// Returns the points and how many were dropped. `data` must hold every addressed value.
pub(crate) fn gather_xyz(data: &[u8], n: usize, axes: &[Axis; 3]) -> (Vec<[f32; 3]>, usize) {
    let mut points = Vec::with_capacity(n);
    let mut dropped = 0usize;
    if axes.iter().all(Axis::is_f32) {
        let [ax, ay, az] = *axes;
        for i in 0..n {
            let p = [
                f32_at(data, ax.base + i * ax.stride),
                f32_at(data, ay.base + i * ay.stride),
                f32_at(data, az.base + i * az.stride),
            ];
            if p[0].is_finite() && p[1].is_finite() && p[2].is_finite() {
                points.push(p);
            } else {
                dropped += 1;
            }
        }
    } else {
        for i in 0..n {
            let p = axes.map(|a| read_value(&data[a.base + i * a.stride..], a.kind, a.size) as f32);
            if p.iter().all(|v| v.is_finite()) {
                points.push(p);
            } else {
                dropped += 1;
            }
        }
    }
    (points, dropped)
}
