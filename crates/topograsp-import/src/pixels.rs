//! Point clouds whose points know their image pixel: the link between rectangles drawn on an
//! image and the 3D points under them.
//!
//! Three ways a cloud says where its points are in the image ([`PixelMapping`]):
//! * an index field (the Cornell dataset's `index` column): pixel = row * width + column, only
//!   valid pixels present;
//! * an organised cloud (PCD `WIDTH` x `HEIGHT` = image columns x rows): point k is pixel k, a
//!   NaN point is a missing pixel;
//! * pinhole intrinsics: points in the camera's optical frame (z forward, x right, y down) are
//!   projected, column = round(fx x / z + cx), row = round(fy y / z + cy); the nearest point
//!   keeps a pixel.
//!
//! Pixel coordinates are continuous with the centre of pixel (row r, column c) at (x = c,
//! y = r), as the community readers round them; the image spans -0.5 <= x < width - 0.5.

use std::path::Path;

use topograsp_cloud::pcd::{parse_pcd_full, PcdCloud};

use crate::files::{read_limited, MAX_CLOUD_BYTES};

/// Sentinel of a pixel without a point.
const NONE: u32 = u32::MAX;

/// An image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageSize {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// The Cornell dataset's images: 640 columns, 480 rows.
pub const CORNELL_IMAGE: ImageSize = ImageSize {
    width: 640,
    height: 480,
};

impl ImageSize {
    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// Parses `WIDTHxHEIGHT` (e.g. `640x480`), each 1..=16384.
    pub fn parse(text: &str) -> Result<ImageSize, String> {
        let bad = || format!("image size {text:?}: expected WIDTHxHEIGHT in pixels, e.g. 640x480");
        let (w, h) = text.trim().split_once(['x', 'X']).ok_or_else(bad)?;
        let w: usize = w.trim().parse().map_err(|_| bad())?;
        let h: usize = h.trim().parse().map_err(|_| bad())?;
        if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
            return Err(format!(
                "image size {w}x{h}: expected 1..=16384 pixels per side"
            ));
        }
        Ok(ImageSize {
            width: w,
            height: h,
        })
    }
}

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length along columns.
    pub fx: f64,
    /// Focal length along rows.
    pub fy: f64,
    /// Principal point, column.
    pub cx: f64,
    /// Principal point, row.
    pub cy: f64,
}

/// How a cloud's points map to pixels.
#[derive(Debug, Clone, PartialEq)]
pub enum PixelMapping {
    /// Field `field` holds each point's pixel, `row * width + column` (the Cornell dataset:
    /// `index`, 640 x 480).
    IndexField {
        /// The field's name.
        field: String,
        /// The image size.
        size: ImageSize,
    },
    /// An organised cloud: `WIDTH` x `HEIGHT` points, point k is pixel k.
    Organised,
    /// Points in the camera's optical frame, projected with pinhole intrinsics.
    Intrinsics {
        /// The camera.
        intrinsics: Intrinsics,
        /// The image size.
        size: ImageSize,
    },
}

impl PixelMapping {
    /// The Cornell dataset's mapping: field `index`, 640 x 480.
    pub fn cornell() -> Self {
        PixelMapping::IndexField {
            field: "index".into(),
            size: CORNELL_IMAGE,
        }
    }
}

/// A cloud in metres with a pixel -> point map.
#[derive(Debug, Clone, PartialEq)]
pub struct PixelCloud {
    /// The image size.
    pub size: ImageSize,
    /// The points with finite coordinates, metres, in the cloud's own frame.
    pub points_m: Vec<[f32; 3]>,
    /// Per pixel (row-major), the index of its point in `points_m`, or [`NONE`].
    pixels: Vec<u32>,
    /// Oddities accepted (each naming the file): reader warnings, a pixel given twice.
    pub warnings: Vec<String>,
}

impl PixelCloud {
    /// A cloud from points already in metres and their pixels (`row * width + column`); a
    /// pixel given twice keeps its first point. Points with a non-finite coordinate or a
    /// pixel outside the image are left out.
    pub fn from_pixels(size: ImageSize, points_m: &[[f32; 3]], pixel_of_point: &[usize]) -> Self {
        let mut cloud = PixelCloud {
            size,
            points_m: Vec::with_capacity(points_m.len()),
            pixels: vec![NONE; size.pixels()],
            warnings: Vec::new(),
        };
        for (p, &px) in points_m.iter().zip(pixel_of_point) {
            if px < cloud.pixels.len()
                && cloud.pixels[px] == NONE
                && p.iter().all(|v| v.is_finite())
            {
                cloud.pixels[px] = cloud.points_m.len() as u32;
                cloud.points_m.push(*p);
            }
        }
        cloud
    }

    /// The point seen at pixel (`row`, `col`), if any.
    #[inline]
    pub fn point_at(&self, row: usize, col: usize) -> Option<[f32; 3]> {
        if row >= self.size.height || col >= self.size.width {
            return None;
        }
        match self.pixels[row * self.size.width + col] {
            NONE => None,
            k => Some(self.points_m[k as usize]),
        }
    }

    /// Number of pixels with a point.
    pub fn valid_pixels(&self) -> usize {
        self.points_m.len()
    }
}

/// Reads the PCD-like cloud at `path` (any extension: Cornell's are `.txt`) with `mapping`;
/// coordinates are multiplied by `metres_per_unit` (0.001 for millimetres). The error names
/// the file and what was wrong: an unreadable file, a header the PCD reader refuses, a missing
/// index field, an index outside the image, a cloud that is not organised.
pub fn read_pixel_cloud(
    path: &Path,
    mapping: &PixelMapping,
    metres_per_unit: f64,
) -> Result<PixelCloud, String> {
    let bytes = read_limited(path, MAX_CLOUD_BYTES, "a point cloud")?;
    let file = path.display().to_string();
    let (pcd, warnings) = parse_pcd_full(&bytes, &file).map_err(|e| e.to_string())?;
    drop(bytes);
    let mut cloud = pixel_cloud_of(&pcd, mapping, metres_per_unit, &file)?;
    cloud.warnings.splice(0..0, warnings);
    Ok(cloud)
}

/// The values of `name` for every point (the header parser guarantees x, y and z).
fn field(pcd: &PcdCloud, name: &str, file: &str) -> Result<Vec<f64>, String> {
    pcd.field_values(name, 0).ok_or_else(|| {
        let names: Vec<&str> = pcd.header.fields.iter().map(|f| f.name.as_str()).collect();
        format!(
            "{file}: FIELDS {}: no field {name:?}: expected a cloud whose {name:?} field gives each \
             point's pixel (the Cornell dataset's clouds have FIELDS x y z rgb index)",
            names.join(" ")
        )
    })
}

/// The pixel cloud of a parsed PCD file (see [`read_pixel_cloud`]).
pub fn pixel_cloud_of(
    pcd: &PcdCloud,
    mapping: &PixelMapping,
    metres_per_unit: f64,
    file: &str,
) -> Result<PixelCloud, String> {
    let h = &pcd.header;
    let xs = field(pcd, "x", file)?;
    let ys = field(pcd, "y", file)?;
    let zs = field(pcd, "z", file)?;
    let n = xs.len();
    let scaled = |k: usize| {
        [
            (xs[k] * metres_per_unit) as f32,
            (ys[k] * metres_per_unit) as f32,
            (zs[k] * metres_per_unit) as f32,
        ]
    };
    let finite = |k: usize| xs[k].is_finite() && ys[k].is_finite() && zs[k].is_finite();
    match mapping {
        PixelMapping::IndexField { field: name, size } => {
            let index = field(pcd, name, file)?;
            let max = size.pixels() - 1;
            let mut points = Vec::with_capacity(n);
            let mut pixel_of = Vec::with_capacity(n);
            for (k, &v) in index.iter().enumerate() {
                if !(v.fract() == 0.0 && v >= 0.0 && v <= max as f64) {
                    return Err(format!(
                        "{file}: point {} (data line {} of the points): {name} {v}: expected a \
                         whole number 0..={max}, row * {} + column of a {} x {} image",
                        k + 1,
                        k + 1,
                        size.width,
                        size.width,
                        size.height
                    ));
                }
                if finite(k) {
                    points.push(scaled(k));
                    pixel_of.push(v as usize);
                }
            }
            let mut cloud = PixelCloud::from_pixels(*size, &points, &pixel_of);
            let twice = points.len() - cloud.points_m.len();
            if twice > 0 {
                cloud.warnings.push(format!(
                    "{file}: {twice} points name a pixel another point already has; the first \
                     point of each pixel is kept"
                ));
            }
            Ok(cloud)
        }
        PixelMapping::Organised => {
            if h.height <= 1 || h.width.checked_mul(h.height) != Some(h.points) {
                return Err(format!(
                    "{file}: WIDTH {} HEIGHT {} POINTS {}: not an organised cloud (expected \
                     WIDTH = image columns, HEIGHT = image rows > 1, POINTS = WIDTH x HEIGHT); \
                     give pinhole intrinsics or an index field instead",
                    h.width, h.height, h.points
                ));
            }
            let size = ImageSize {
                width: h.width,
                height: h.height,
            };
            let points: Vec<[f32; 3]> = (0..n).map(scaled).collect();
            Ok(PixelCloud::from_pixels(
                size,
                &points,
                &(0..n).collect::<Vec<_>>(),
            ))
        }
        PixelMapping::Intrinsics {
            intrinsics: c,
            size,
        } => {
            // z-buffer: the nearest point keeps its pixel
            let mut best: Vec<(f64, u32)> = vec![(f64::INFINITY, NONE); size.pixels()];
            let mut behind = 0usize;
            let mut outside = 0usize;
            for k in 0..n {
                if !finite(k) {
                    continue;
                }
                let (x, y, z) = (xs[k], ys[k], zs[k]);
                if z <= 0.0 {
                    behind += 1;
                    continue;
                }
                let col = (c.fx * x / z + c.cx).round();
                let row = (c.fy * y / z + c.cy).round();
                if !(col >= 0.0
                    && row >= 0.0
                    && col < size.width as f64
                    && row < size.height as f64)
                {
                    outside += 1;
                    continue;
                }
                let px = row as usize * size.width + col as usize;
                if z < best[px].0 {
                    best[px] = (z, k as u32);
                }
            }
            let mut points = Vec::new();
            let mut pixel_of = Vec::new();
            for (px, &(_, k)) in best.iter().enumerate() {
                if k != NONE {
                    points.push(scaled(k as usize));
                    pixel_of.push(px);
                }
            }
            let mut cloud = PixelCloud::from_pixels(*size, &points, &pixel_of);
            if behind + outside > 0 {
                cloud.warnings.push(format!(
                    "{file}: {behind} points at z <= 0 and {outside} points outside the {} x {} \
                     image left out (the intrinsics project points of the camera's optical \
                     frame: z forward)",
                    size.width, size.height
                ));
            }
            Ok(cloud)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use topograsp_cloud::pcd::parse_pcd_full;

    const CORNELL_HEADER: &str =
        "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\n\
        SIZE 4 4 4 4 4\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n\
        VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";

    fn parse(text: &str) -> PcdCloud {
        parse_pcd_full(text.as_bytes(), "t.txt").unwrap().0
    }

    #[test]
    fn cornell_index_maps_rows_and_columns_in_millimetres() {
        // index 25547 = row 39, column 587 (the first point of the dataset's pcd0100.txt)
        let text = format!(
            "{CORNELL_HEADER}1924.064 -647.111 -119.4176 0 25547\n1000 0 -5 0 0\n1 2 3 4.2108e+06 307199\n"
        );
        let c = pixel_cloud_of(&parse(&text), &PixelMapping::cornell(), 0.001, "t.txt").unwrap();
        assert_eq!(c.valid_pixels(), 3);
        let mm = |v: f32| (v as f64 * 0.001) as f32;
        assert_eq!(
            c.point_at(39, 587),
            Some([mm(1924.064), mm(-647.111), mm(-119.4176)])
        );
        assert_eq!(c.point_at(0, 0), Some([1.0, 0.0, mm(-5.0)]));
        assert_eq!(c.point_at(479, 639), Some([mm(1.0), mm(2.0), mm(3.0)]));
        assert_eq!(c.point_at(39, 586), None);
        assert_eq!(c.point_at(480, 0), None);
    }

    #[test]
    fn a_bad_index_or_a_missing_field_names_the_file_and_point() {
        let text = format!("{CORNELL_HEADER}1 2 3 0 5\n1 2 3 0 307200\n1 2 3 0 7\n");
        let e =
            pixel_cloud_of(&parse(&text), &PixelMapping::cornell(), 0.001, "t.txt").unwrap_err();
        assert_eq!(
            e,
            "t.txt: point 2 (data line 2 of the points): index 307200: expected a whole number \
             0..=307199, row * 640 + column of a 640 x 480 image"
        );
        let text = "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nPOINTS 1\nDATA ascii\n1 2 3 0\n";
        let e = pixel_cloud_of(&parse(text), &PixelMapping::cornell(), 0.001, "t.txt").unwrap_err();
        assert!(
            e.starts_with("t.txt: FIELDS x y z rgb: no field \"index\": expected"),
            "{e}"
        );
    }

    #[test]
    fn organised_and_projected_clouds() {
        let text = "FIELDS x y z\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n\
                    0 0 1\nnan nan nan\n0.5 0.5 2\n1 1 1\n";
        let c = pixel_cloud_of(&parse(text), &PixelMapping::Organised, 1.0, "o.pcd").unwrap();
        assert_eq!(
            c.size,
            ImageSize {
                width: 2,
                height: 2
            }
        );
        assert_eq!(c.point_at(0, 0), Some([0.0, 0.0, 1.0]));
        assert_eq!(c.point_at(0, 1), None);
        assert_eq!(c.point_at(1, 0), Some([0.5, 0.5, 2.0]));
        let flat = "FIELDS x y z\nPOINTS 1\nDATA ascii\n0 0 1\n";
        let e = pixel_cloud_of(&parse(flat), &PixelMapping::Organised, 1.0, "o.pcd").unwrap_err();
        assert!(e.contains("not an organised cloud"), "{e}");
        // fx = fy = 10, principal point (2, 1): (0.1, 0, 1) -> column 3, row 1; the nearer of
        // two points on one pixel wins; a point behind the camera is left out
        let mapping = PixelMapping::Intrinsics {
            intrinsics: Intrinsics {
                fx: 10.0,
                fy: 10.0,
                cx: 2.0,
                cy: 1.0,
            },
            size: ImageSize {
                width: 4,
                height: 3,
            },
        };
        let text = "FIELDS x y z\nPOINTS 4\nDATA ascii\n0.1 0 1\n0.2 0 2\n0 0.1 1\n0 0 -1\n";
        let c = pixel_cloud_of(&parse(text), &mapping, 1.0, "i.pcd").unwrap();
        assert_eq!(c.point_at(1, 3), Some([0.1, 0.0, 1.0]));
        assert_eq!(c.point_at(2, 2), Some([0.0, 0.1, 1.0]));
        assert_eq!(c.valid_pixels(), 2);
        assert_eq!(
            c.warnings,
            vec![
                "i.pcd: 1 points at z <= 0 and 0 points outside the 4 x 3 image left out (the \
                  intrinsics project points of the camera's optical frame: z forward)"
            ]
        );
    }

    #[test]
    fn image_sizes_parse() {
        assert_eq!(ImageSize::parse("640x480").unwrap(), CORNELL_IMAGE);
        assert!(ImageSize::parse("640")
            .unwrap_err()
            .contains("expected WIDTHxHEIGHT"));
        assert!(ImageSize::parse("0x5").unwrap_err().contains("1..=16384"));
    }
}
