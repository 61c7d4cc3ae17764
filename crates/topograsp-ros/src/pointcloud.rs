//! `sensor_msgs/PointCloud2` in and out: the x, y, z of any field layout (any order, padding,
//! extra channels, any of ROS's eight numeric types, either endianness, organised or not), with
//! the file readers' rules: every size the message claims is checked against the bytes it
//! holds before anything is allocated, non-finite points are dropped and counted, and an error
//! names the field and what was expected.

use crate::msgs::{Header, PointCloud2, PointField};

/// What is wrong with a `PointCloud2`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CloudMsgError {
    /// A field (channel) the search needs is missing.
    #[error("PointCloud2.fields has no {name:?} field (fields: {found}): expected x, y and z")]
    MissingField {
        /// `x`, `y` or `z`.
        name: &'static str,
        /// The names it has, comma-separated.
        found: String,
    },
    /// A field's datatype or count is not usable.
    #[error("PointCloud2.fields[{index}] ({name:?}): {message}")]
    BadField {
        /// Position in `fields`.
        index: usize,
        /// The field's name.
        name: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The sizes in the header disagree with each other or with `data`.
    #[error("PointCloud2.{field}: {message}")]
    BadLayout {
        /// `point_step`, `row_step`, `width`, `data`, ...
        field: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The cloud has no points at all, or none with finite coordinates.
    #[error("PointCloud2 has no usable point: {0}")]
    Empty(String),
}

/// A decoded cloud: its finite points in the message's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedCloud {
    /// The finite points (x, y, z in metres), in data order.
    pub points: Vec<[f32; 3]>,
    /// Points skipped for a NaN or infinite coordinate.
    pub dropped_non_finite: usize,
}

/// Bytes of one value of a ROS `PointField` datatype (1 = INT8 .. 8 = FLOAT64).
fn datatype_size(datatype: u8) -> Option<usize> {
    match datatype {
        PointField::INT8 | PointField::UINT8 => Some(1),
        PointField::INT16 | PointField::UINT16 => Some(2),
        PointField::INT32 | PointField::UINT32 | PointField::FLOAT32 => Some(4),
        PointField::FLOAT64 => Some(8),
        _ => None,
    }
}

/// Where and how to read one coordinate.
#[derive(Debug, Clone, Copy)]
struct Channel {
    offset: usize,
    datatype: u8,
}

impl Channel {
    /// The value at the channel's offset of `point` (which holds at least `offset + size` bytes).
    fn read(&self, point: &[u8], big_endian: bool) -> f64 {
        let b = &point[self.offset..];
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if big_endian {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self.datatype {
            PointField::INT8 => b[0] as i8 as f64,
            PointField::UINT8 => b[0] as f64,
            PointField::INT16 => num!(i16, 2),
            PointField::UINT16 => num!(u16, 2),
            PointField::INT32 => num!(i32, 4),
            PointField::UINT32 => num!(u32, 4),
            PointField::FLOAT32 => num!(f32, 4),
            _ => num!(f64, 8),
        }
    }
}

/// The parts of a `sensor_msgs/PointCloud2` that describe and hold its points: the same in
/// ROS 1 and ROS 2 (only the header differs), so one decoder serves both.
#[derive(Debug, Clone, Copy)]
pub struct CloudLayout<'a> {
    /// Rows (1 for an unorganised cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The channels of a point.
    pub fields: &'a [PointField],
    /// Whether multi-byte values are big-endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: &'a [u8],
}

impl PointCloud2 {
    /// The layout [`decode_layout`] reads.
    pub fn layout(&self) -> CloudLayout<'_> {
        CloudLayout {
            height: self.height,
            width: self.width,
            fields: &self.fields,
            is_bigendian: self.is_bigendian,
            point_step: self.point_step,
            row_step: self.row_step,
            data: &self.data,
        }
    }
}

fn channel(msg: &CloudLayout<'_>, name: &'static str) -> Result<Channel, CloudMsgError> {
    let Some(index) = msg.fields.iter().position(|f| f.name == name) else {
        let found: Vec<&str> = msg.fields.iter().map(|f| f.name.as_str()).collect();
        return Err(CloudMsgError::MissingField {
            name,
            found: if found.is_empty() {
                "none".into()
            } else {
                found.join(", ")
            },
        });
    };
    let f = &msg.fields[index];
    let bad = |message: String| CloudMsgError::BadField {
        index,
        name: f.name.clone(),
        message,
    };
    let size = datatype_size(f.datatype).ok_or_else(|| {
        bad(format!(
            "datatype {}: expected 1..=8 (INT8, UINT8, INT16, UINT16, INT32, UINT32, FLOAT32, FLOAT64)",
            f.datatype
        ))
    })?;
    if f.count == 0 {
        return Err(bad("count 0: expected at least 1 value".into()));
    }
    let end = f.offset as u64 + size as u64;
    if end > msg.point_step as u64 {
        return Err(bad(format!(
            "offset {} + {size} bytes runs past point_step {}",
            f.offset, msg.point_step
        )));
    }
    Ok(Channel {
        offset: f.offset as usize,
        datatype: f.datatype,
    })
}

/// The x, y, z of every finite point of `msg`, row by row.
///
/// Checks before allocating: `x`, `y` and `z` exist with a ROS datatype and fit in
/// `point_step`; `row_step >= width * point_step`; `data` holds `row_step * height` bytes
/// (more is tolerated, as ROS does). The allocation is at most one point per `point_step` bytes
/// of `data`. `is_dense` is not trusted: NaN points are dropped (and counted) either way.
pub fn decode_xyz(msg: &PointCloud2) -> Result<DecodedCloud, CloudMsgError> {
    decode_layout(&msg.layout())
}

/// [`decode_xyz`] of any cloud's layout (ROS 1's or ROS 2's `PointCloud2`).
pub fn decode_layout(msg: &CloudLayout<'_>) -> Result<DecodedCloud, CloudMsgError> {
    let layout = |field: &'static str, message: String| CloudMsgError::BadLayout { field, message };
    let n = msg.width as u64 * msg.height as u64;
    if n == 0 {
        return Err(CloudMsgError::Empty(format!(
            "width {} x height {} = 0 points",
            msg.width, msg.height
        )));
    }
    if msg.point_step == 0 {
        return Err(layout(
            "point_step",
            "0: expected the bytes of one point".into(),
        ));
    }
    let [x, y, z] = [channel(msg, "x")?, channel(msg, "y")?, channel(msg, "z")?];
    let point_step = msg.point_step as u64;
    let row_bytes = msg.width as u64 * point_step;
    if (msg.row_step as u64) < row_bytes {
        return Err(layout(
            "row_step",
            format!(
                "{} is less than width {} x point_step {} = {row_bytes}",
                msg.row_step, msg.width, msg.point_step
            ),
        ));
    }
    let need = msg.row_step as u64 * msg.height as u64;
    if (msg.data.len() as u64) < need {
        return Err(layout(
            "data",
            format!(
                "{} bytes, but row_step {} x height {} = {need} are claimed (truncated cloud)",
                msg.data.len(),
                msg.row_step,
                msg.height
            ),
        ));
    }
    // n <= data.len() / point_step here, so this allocation is bounded by the message itself.
    let mut points = Vec::with_capacity(n as usize);
    let mut dropped = 0;
    let (row_step, width, step) = (
        msg.row_step as usize,
        msg.width as usize,
        point_step as usize,
    );
    for row in msg.data.chunks(row_step).take(msg.height as usize) {
        for point in row[..width * step].chunks_exact(step) {
            let p = [
                x.read(point, msg.is_bigendian) as f32,
                y.read(point, msg.is_bigendian) as f32,
                z.read(point, msg.is_bigendian) as f32,
            ];
            if p.iter().all(|v| v.is_finite()) {
                points.push(p);
            } else {
                dropped += 1;
            }
        }
    }
    if points.is_empty() {
        return Err(CloudMsgError::Empty(format!(
            "all {n} points have a NaN or infinite coordinate"
        )));
    }
    Ok(DecodedCloud {
        points,
        dropped_non_finite: dropped,
    })
}

/// An unorganised little-endian cloud of `points` with float32 x, y, z (12 bytes a point), as
/// PCL's `toROSMsg` and `sensor_msgs.point_cloud2.create_cloud_xyz32` build it.
pub fn encode_xyz(points: &[[f32; 3]], header: Header) -> PointCloud2 {
    let fields = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, name)| PointField {
            name: name.to_string(),
            offset: 4 * k as u32,
            datatype: PointField::FLOAT32,
            count: 1,
        })
        .collect();
    let mut data = Vec::with_capacity(points.len() * 12);
    for p in points {
        for v in p {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    PointCloud2 {
        header,
        height: 1,
        width: points.len() as u32,
        fields,
        is_bigendian: false,
        point_step: 12,
        row_step: 12 * points.len() as u32,
        data,
        is_dense: points.iter().all(|p| p.iter().all(|v| v.is_finite())),
    }
}

#[cfg(test)]
mod tests;
