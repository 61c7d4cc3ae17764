//! A picture of one rectangle's import, so a person can check the mapping from image pixels
//! to the grid a learner sees. Three panels side by side, one height colour scale (the
//! grid's, on the viridis ramp of `topograsp_grid::picture`):
//!
//! 1. **image**: the pixels around the rectangle (a square window 3.5 times its longer edge,
//!    at least 60 pixels), each valid pixel coloured by its point's height above the fitted
//!    table, missing pixels grey; the rectangle drawn with its two finger plates (the edges
//!    across the closing direction) in red and the other two edges in white.
//! 2. **patch**: the cloud's points in the grasp frame seen from above, over the grid's extent
//!    (row = x down, column = y right, as the grid): the points whose pixels lie in the
//!    rectangle bright, the others faded; the rectangle's opening x jaw on the table outlined
//!    (plates red).
//! 3. **grid**: the height grid built from those points (`topograsp_grid::picture::height_map`,
//!    with its colour bar, which is the legend of all three panels).

use topograsp_cloud::RigidTransform;
use topograsp_grid::picture::{colour, height_map, height_range, Picture, PictureOptions, NO_DATA};
use topograsp_grid::HeightGrid;

use crate::geometry::GraspGeometry;
use crate::pixels::PixelCloud;
use crate::rect::RectShape;

/// Pixels of the image and patch panels (square), and per grid cell in the grid panel for a
/// 14 x 14 grid.
pub const PANEL_PX: u32 = 224;
const MARGIN: u32 = 10;
const LINE: u32 = 12;
const GAP: u32 = 16;
const PLATE: [u8; 3] = [230, 20, 20];
const EDGE: [u8; 3] = [255, 255, 255];

/// Blends `c` halfway to white (a faded point).
fn faded(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| ((v as u16 + 2 * 255) / 3) as u8)
}

/// The image side of the window shown around a rectangle, pixels.
pub fn window_px(shape: &RectShape) -> f64 {
    let len = |v: [f64; 2]| v[0].hypot(v[1]);
    (3.5 * len(shape.closing_px).max(len(shape.plate_px)))
        .clamp(60.0, 480.0)
        .round()
}

/// Draws the three panels (see the module docs) of one rectangle: its `shape` (with the
/// corner order already applied), its `geometry`, its cloud with `table_from_cloud` (the table
/// frame the import fitted) and its `grid`; `title` is the first line.
pub fn rectangle_picture(
    cloud: &PixelCloud,
    table_from_cloud: &RigidTransform,
    shape: &RectShape,
    geometry: &GraspGeometry,
    grid: &HeightGrid,
    title: &str,
) -> Picture {
    let (lo, hi) = height_range(grid).unwrap_or((0.0, 0.0));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let shade = |h: f32| colour((h - lo) / span);
    let p = PANEL_PX;
    let cell = (p / grid.rows.max(grid.cols).max(1) as u32).max(1);
    let grid_pic = height_map(
        grid,
        &PictureOptions {
            title: format!("grid {} x {}", grid.rows, grid.cols),
            cell_px: Some(cell),
        },
    );
    let panel_y = MARGIN + LINE + 4;
    let top = MARGIN + LINE + 4;
    let width = MARGIN + p + GAP + p + GAP + grid_pic.width;
    let height = (top + panel_y + p + 4 + 2 * LINE + MARGIN).max(top + grid_pic.height);
    let mut pic = Picture::new(width, height);
    pic.text(MARGIN, MARGIN, title);

    // 1. the image window
    let s = window_px(shape);
    let [cx, cy] = shape.centre_px;
    let (x0, y0) = (cx - s / 2.0, cy - s / 2.0);
    let scale = f64::from(p) / s;
    let ax = MARGIN;
    let ay = top + panel_y;
    for v in 0..p {
        for u in 0..p {
            let col = (x0 + (f64::from(u) + 0.5) / scale).round();
            let row = (y0 + (f64::from(v) + 0.5) / scale).round();
            let c = if col >= 0.0 && row >= 0.0 {
                cloud
                    .point_at(row as usize, col as usize)
                    .map_or(NO_DATA, |q| shade(table_from_cloud.apply_f32(q)[2]))
            } else {
                NO_DATA
            };
            pic.put(ax + u, ay + v, c);
        }
    }
    let corner = |a: f64, b: f64| {
        let x = cx + a * shape.closing_px[0] + b * shape.plate_px[0];
        let y = cy + a * shape.closing_px[1] + b * shape.plate_px[1];
        (
            f64::from(ax) + (x - x0) * scale,
            f64::from(ay) + (y - y0) * scale,
        )
    };
    for b in [-0.5, 0.5] {
        pic.line(corner(-0.5, b), corner(0.5, b), 0, EDGE);
    }
    for a in [-0.5, 0.5] {
        pic.line(corner(a, -0.5), corner(a, 0.5), 1, PLATE);
    }
    pic.text(ax, top + MARGIN, &format!("image: {s} px around it"));
    pic.text(ax, ay + p + 4, "red: the finger plates");
    pic.text(ax, ay + p + 4 + LINE, "grey: no point");

    // 2. the patch in the grasp frame
    let bx = MARGIN + p + GAP;
    let res = grid.resolution_m;
    let (half_x, half_y) = (grid.rows as f64 * res / 2.0, grid.cols as f64 * res / 2.0);
    let px_per_m = f64::from(cell) / res;
    let map_w = grid.cols as u32 * cell;
    let map_h = grid.rows as u32 * cell;
    pic.fill_rect(bx, ay, map_w, map_h, [250, 250, 250]);
    let mut dots: Vec<(bool, f32, u32, u32)> = Vec::new();
    for row in 0..cloud.size.height {
        for col in 0..cloud.size.width {
            let Some(q) = cloud.point_at(row, col) else {
                continue;
            };
            let g = geometry.grid_from_cloud.apply_f32(q);
            let (x, y) = (f64::from(g[0]), f64::from(g[1]));
            if x.abs() >= half_x || y.abs() >= half_y || !g[2].is_finite() {
                continue;
            }
            let inside = shape
                .coordinates([col as f64, row as f64])
                .is_some_and(|(a, b)| a.abs() <= 0.5 && b.abs() <= 0.5);
            let u = ((y + half_y) * px_per_m) as u32;
            let v = ((x + half_x) * px_per_m) as u32;
            dots.push((inside, g[2], u.min(map_w - 1), v.min(map_h - 1)));
        }
    }
    // faded first, then bright; low before high, so the top of each place shows. A dot as
    // wide as one image pixel on the table (the opening's metres per pixel), at least 2.
    dots.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let closing_len = shape.closing_px[0].hypot(shape.closing_px[1]);
    let dot = (geometry.opening_m / closing_len.max(1e-9) * px_per_m)
        .ceil()
        .clamp(2.0, 16.0) as u32;
    for (inside, h, u, v) in dots {
        let c = if inside { shade(h) } else { faded(shade(h)) };
        let (u0, v0) = (u.saturating_sub(dot / 2), v.saturating_sub(dot / 2));
        let (w, hh) = ((u0 + dot).min(map_w) - u0, (v0 + dot).min(map_h) - v0);
        pic.fill_rect(bx + u0, ay + v0, w, hh, c);
    }
    let at = |x: f64, y: f64| {
        (
            f64::from(bx) + (y + half_y) * px_per_m,
            f64::from(ay) + (x + half_x) * px_per_m,
        )
    };
    let (o, j) = (geometry.opening_m / 2.0, geometry.jaw_m / 2.0);
    for y in [-j, j] {
        pic.line(at(-o, y), at(o, y), 0, [0, 0, 0]);
    }
    for x in [-o, o] {
        pic.line(at(x, -j), at(x, j), 1, PLATE);
    }
    pic.text(bx, top + MARGIN, "patch: grasp frame");
    pic.text(bx, ay + map_h + 4, "bright: in the rectangle");
    pic.text(bx, ay + map_h + 4 + LINE, "rows: x, the closing line");

    // 3. the grid, its map level with the other two
    pic.paste(&grid_pic, bx + p + GAP - MARGIN, top);
    pic
}

/// The file name of a rectangle's picture: its source with `/` and `#` as `_`, `.png`.
pub fn picture_name(source: &str) -> String {
    let safe: String = source
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{safe}.png")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picture_names_are_flat_and_safe() {
        assert_eq!(
            picture_name("01/pcd0100cpos.txt#2"),
            "01_pcd0100cpos.txt_2.png"
        );
        assert_eq!(picture_name("../x y#3-turned"), ".._x_y_3-turned.png");
    }

    #[test]
    fn the_window_is_two_and_a_half_edges_within_bounds() {
        let shape = |a: f64, b: f64| RectShape {
            centre_px: [0.0, 0.0],
            closing_px: [a, 0.0],
            plate_px: [0.0, b],
        };
        assert_eq!(window_px(&shape(40.0, 10.0)), 140.0);
        assert_eq!(window_px(&shape(4.0, 10.0)), 60.0);
        assert_eq!(window_px(&shape(400.0, 10.0)), 480.0);
    }
}
