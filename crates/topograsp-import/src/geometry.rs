//! A rectangle in the image -> a grasp on the table: its centre's 3D point, its closing
//! direction on the table, the roll that turns that direction onto the grid's rows, and the
//! transform into the grid frame `topograsp grid` uses.
//!
//! * Centre: the per-coordinate median of the valid points whose pixels lie in the rectangle's
//!   central part (the middle half along both edges), robust to missing pixels and to a few
//!   points of the background.
//! * Closing direction: the table-frame (x, y) of the valid points under the rectangle fitted
//!   as an affine function of their pixel (least squares); its Jacobian maps the rectangle's
//!   closing edge (and jaw edge) to table metres: the direction, the opening and the jaw.
//! * Grid frame: `topograsp grid`'s [`GraspFrame`] in the table frame (z up, table at z = 0)
//!   with the centre's foot on the table (`z = 0`, so heights are heights above the table),
//!   approach `0,0,1` (from above: the gripper moves along minus the table normal) and roll
//!   `-atan2(dy, dx)` in [0, pi), which puts the closing direction along the grid's rows (x)
//!   as haf_grasping's grids and the features have it.

use topograsp_cloud::frames::GraspFrame;
use topograsp_cloud::RigidTransform;

use crate::pixels::PixelCloud;
use crate::rect::{RectShape, RectSkip, Rectangle};

/// Least valid points in a rectangle's central part, and under the whole rectangle.
pub const MIN_CENTRE_POINTS: usize = 3;
/// See [`MIN_CENTRE_POINTS`].
pub const MIN_POINTS: usize = 6;

/// Where a rectangle's grasp is, in metres and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspGeometry {
    /// The centre's 3D point in the cloud's frame.
    pub centre_m: [f64; 3],
    /// The centre's foot on the table, table frame (x, y).
    pub centre_table_m: [f64; 2],
    /// How high the centre's point is above the table.
    pub height_m: f64,
    /// The grid roll (about the table normal), in [0, pi).
    pub roll_rad: f64,
    /// The rectangle's opening on the table.
    pub opening_m: f64,
    /// Its jaw size on the table.
    pub jaw_m: f64,
    /// Valid points under the rectangle.
    pub points: usize,
    /// Cloud frame -> grid frame: the transform [`topograsp_grid::build_grid_transformed`]
    /// takes.
    pub grid_from_cloud: RigidTransform,
}

/// A valid pixel under a rectangle: its pixel, its point, whether it is in the central part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Under {
    /// Column and row.
    pub px: [f64; 2],
    /// The point, metres, cloud frame.
    pub point: [f32; 3],
    /// In the middle half along both edges.
    pub central: bool,
}

/// Checks that every corner is in the image and no edge is degenerate, then lists the valid
/// pixels under the rectangle. Errors are a reason and a text saying what was found.
pub fn pixels_under(
    rect: &Rectangle,
    shape: &RectShape,
    cloud: &PixelCloud,
) -> Result<Vec<Under>, (RectSkip, String)> {
    let (w, h) = (cloud.size.width as f64, cloud.size.height as f64);
    for (k, c) in rect.corners_px.iter().enumerate() {
        if !(c[0] >= -0.5 && c[0] < w - 0.5 && c[1] >= -0.5 && c[1] < h - 0.5) {
            return Err((
                RectSkip::OutsideImage,
                format!(
                    "corner {} ({}, {}) is outside the {} x {} image",
                    k + 1,
                    c[0],
                    c[1],
                    cloud.size.width,
                    cloud.size.height
                ),
            ));
        }
    }
    let len = |v: [f64; 2]| v[0].hypot(v[1]);
    if len(shape.closing_px) < 1e-6
        || len(shape.plate_px) < 1e-6
        || shape.coordinates(shape.centre_px).is_none()
    {
        return Err((
            RectSkip::Degenerate,
            "an edge of zero length (or both edges parallel)".into(),
        ));
    }
    let xs = rect.corners_px.map(|c| c[0]);
    let ys = rect.corners_px.map(|c| c[1]);
    let lo = |v: [f64; 4]| {
        v.iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .ceil()
            .max(0.0) as usize
    };
    let hi = |v: [f64; 4]| {
        v.iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            .floor()
            .max(0.0) as usize
    };
    let mut out = Vec::new();
    for row in lo(ys)..=hi(ys).min(cloud.size.height - 1) {
        for col in lo(xs)..=hi(xs).min(cloud.size.width - 1) {
            let Some(point) = cloud.point_at(row, col) else {
                continue;
            };
            let px = [col as f64, row as f64];
            let Some((s, t)) = shape.coordinates(px) else {
                continue;
            };
            const EPS: f64 = 1e-9;
            if s.abs() <= 0.5 + EPS && t.abs() <= 0.5 + EPS {
                out.push(Under {
                    px,
                    point,
                    central: s.abs() <= 0.25 + EPS && t.abs() <= 0.25 + EPS,
                });
            }
        }
    }
    Ok(out)
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

/// The grasp of a rectangle (see the module docs) from the valid pixels under it and the
/// table frame of its cloud. Too few points, or points on one line, is
/// [`RectSkip::MissingPixels`].
pub fn grasp_geometry(
    shape: &RectShape,
    under: &[Under],
    table_from_cloud: &RigidTransform,
) -> Result<GraspGeometry, (RectSkip, String)> {
    let central: Vec<&Under> = under.iter().filter(|u| u.central).collect();
    if central.len() < MIN_CENTRE_POINTS || under.len() < MIN_POINTS {
        return Err((
            RectSkip::MissingPixels,
            format!(
                "{} valid pixels under it, {} in its central part (expected at least \
                 {MIN_POINTS} and {MIN_CENTRE_POINTS})",
                under.len(),
                central.len()
            ),
        ));
    }
    let centre_m = [0, 1, 2].map(|k| {
        let mut v: Vec<f64> = central.iter().map(|u| u.point[k] as f64).collect();
        median(&mut v)
    });
    // table-frame (x, y) as an affine function of the pixel, least squares
    let table: Vec<[f64; 3]> = under
        .iter()
        .map(|u| table_from_cloud.apply(u.point.map(|v| v as f64)))
        .collect();
    let m = under.len() as f64;
    let mean = |f: &dyn Fn(usize) -> f64| (0..under.len()).map(f).sum::<f64>() / m;
    let (mu, mv) = (mean(&|i| under[i].px[0]), mean(&|i| under[i].px[1]));
    let (mx, my) = (mean(&|i| table[i][0]), mean(&|i| table[i][1]));
    let (mut suu, mut suv, mut svv) = (0.0, 0.0, 0.0);
    let (mut sux, mut svx, mut suy, mut svy) = (0.0, 0.0, 0.0, 0.0);
    for (u, t) in under.iter().zip(&table) {
        let (du, dv) = (u.px[0] - mu, u.px[1] - mv);
        let (dx, dy) = (t[0] - mx, t[1] - my);
        suu += du * du;
        suv += du * dv;
        svv += dv * dv;
        sux += du * dx;
        svx += dv * dx;
        suy += du * dy;
        svy += dv * dy;
    }
    let det = suu * svv - suv * suv;
    if det.is_nan() || det <= 1e-9 * suu * svv {
        return Err((
            RectSkip::MissingPixels,
            format!("its {} valid pixels lie on one line", under.len()),
        ));
    }
    // J = [[dx/du, dx/dv], [dy/du, dy/dv]]
    let jx = [(sux * svv - svx * suv) / det, (svx * suu - sux * suv) / det];
    let jy = [(suy * svv - svy * suv) / det, (svy * suu - suy * suv) / det];
    let on_table = |v: [f64; 2]| [jx[0] * v[0] + jx[1] * v[1], jy[0] * v[0] + jy[1] * v[1]];
    let closing = on_table(shape.closing_px);
    let plate = on_table(shape.plate_px);
    let opening_m = closing[0].hypot(closing[1]);
    if opening_m < 1e-9 {
        return Err((
            RectSkip::Degenerate,
            "its opening maps to zero length on the table".into(),
        ));
    }
    let roll_rad = (-closing[1].atan2(closing[0])).rem_euclid(std::f64::consts::PI);
    let c = table_from_cloud.apply(centre_m);
    let frame = GraspFrame {
        centre_m: [c[0], c[1], 0.0],
        approach: [0.0, 0.0, 1.0],
        z_offset_m: 0.0,
        roll_rad,
    };
    Ok(GraspGeometry {
        centre_m,
        centre_table_m: [c[0], c[1]],
        height_m: c[2],
        roll_rad,
        opening_m,
        jaw_m: plate[0].hypot(plate[1]),
        points: under.len(),
        grid_from_cloud: frame.grasp_from_input().after(table_from_cloud),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pixels::ImageSize;
    use crate::rect::Corners;

    /// An orthographic view of the plane z = 0: pixel (row, col) sees (col, row) cm, with a
    /// 3 cm high block at columns 10..=14.
    fn cloud() -> PixelCloud {
        let size = ImageSize {
            width: 40,
            height: 30,
        };
        let mut pts = Vec::new();
        let mut px = Vec::new();
        for r in 0..30 {
            for c in 0..40 {
                if r == 12 && c == 12 {
                    continue; // a missing pixel at the centre
                }
                let z = if (10..=14).contains(&c) { 0.03 } else { 0.0 };
                pts.push([c as f32 * 0.01, r as f32 * 0.01, z]);
                px.push(r * 40 + c);
            }
        }
        PixelCloud::from_pixels(size, &pts, &px)
    }

    #[test]
    fn a_rectangle_along_the_rows_of_the_image() {
        let cloud = cloud();
        // opening along the image's y axis (rows), 8 px; jaw 4 px; centre (12, 12)
        let rect = Rectangle::from_grasp([12.0, 12.0], std::f64::consts::FRAC_PI_2, 8.0, 4.0);
        let shape = rect.shape(Corners::OpeningFirst);
        let under = pixels_under(&rect, &shape, &cloud).unwrap();
        // 9 rows x 5 columns inside, one missing
        assert_eq!(under.len(), 44);
        assert_eq!(under.iter().filter(|u| u.central).count(), 3 * 5 - 1);
        let g = grasp_geometry(&shape, &under, &RigidTransform::identity()).unwrap();
        let cm = |c: f32| (c * 0.01) as f64;
        assert_eq!(g.centre_m, [cm(12.0), cm(12.0), 0.03f32 as f64]);
        assert_eq!(g.centre_table_m, [cm(12.0), cm(12.0)]);
        // the closing direction is the table's y: roll -90 degrees = 90 degrees mod 180
        assert!(
            (g.roll_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "{}",
            g.roll_rad
        );
        assert!(
            (g.opening_m - 0.08).abs() < 1e-7 && (g.jaw_m - 0.04).abs() < 1e-7,
            "{g:?}"
        );
        // a point 2 cm from the centre along the table's y lands on the grid's closing axis
        // (its rows, x), 2 cm from the origin
        let p = g.grid_from_cloud.apply([cm(12.0), cm(12.0) + 0.02, 0.0]);
        assert!(
            p[1].abs() < 1e-12 && (p[0].abs() - 0.02).abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn bad_rectangles_give_their_reason() {
        let cloud = cloud();
        let out = Rectangle::from_grasp([39.0, 12.0], 0.0, 8.0, 4.0);
        let e = pixels_under(&out, &out.shape(Corners::OpeningFirst), &cloud).unwrap_err();
        assert_eq!(e.0, RectSkip::OutsideImage);
        assert_eq!(e.1, "corner 2 (43, 10) is outside the 40 x 30 image");
        let flat = Rectangle {
            corners_px: [[5.0, 5.0]; 4],
        };
        let e = pixels_under(&flat, &flat.shape(Corners::OpeningFirst), &cloud).unwrap_err();
        assert_eq!(e.0, RectSkip::Degenerate);
        // a rectangle over the missing pixel only: too few points
        let tiny = Rectangle::from_grasp([12.0, 12.0], 0.0, 1.0, 1.0);
        let shape = tiny.shape(Corners::OpeningFirst);
        let under = pixels_under(&tiny, &shape, &cloud).unwrap();
        assert!(under.is_empty());
        let e = grasp_geometry(&shape, &under, &RigidTransform::identity()).unwrap_err();
        assert_eq!(e.0, RectSkip::MissingPixels);
        assert_eq!(
            e.1,
            "0 valid pixels under it, 0 in its central part (expected at least 6 and 3)"
        );
    }
}
