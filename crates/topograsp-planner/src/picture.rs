//! A picture of the search: the scene's height map at roll 0 with the grasps drawn on it.
//!
//! Layout: the roll-0 grid (row `i` = grasp-frame x going down, column `j` = y going right),
//! `cell_px` pixels per cell, coloured by height on the viridis ramp of
//! `topograsp_grid::picture::colour`; the search rectangle as a thin white frame; each grasp
//! as a line between its two finger points (the closing direction) with a square dot on each
//! finger point, outlined in black so it stands out on any height colour: red for the best
//! grasp, cyan for the others (drawn first, so the best is on top). Encoded as an 8-bit RGB
//! PNG by the caller through [`Picture`].

use topograsp_grid::picture::{colour, height_range};
use topograsp_grid::HeightGrid;

use crate::{Grasp, Planner};

/// An 8-bit RGB picture, row-major from the top-left pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes.
    pub rgb: Vec<u8>,
}

/// The best grasp's colour.
pub const BEST: [u8; 3] = [230, 20, 20];
/// The other grasps' colour.
pub const OTHER: [u8; 3] = [0, 230, 255];
/// The search rectangle's colour.
pub const FRAME: [u8; 3] = [255, 255, 255];
/// The outline around every grasp mark.
pub const OUTLINE: [u8; 3] = [0, 0, 0];

impl Picture {
    /// Sets pixel (x, y); pixels outside the picture are ignored.
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            let k = ((y as u32 * self.width + x as u32) * 3) as usize;
            self.rgb[k..k + 3].copy_from_slice(&c);
        }
    }

    /// The colour of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let k = ((y * self.width + x) * 3) as usize;
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// A square dot of half side `r` pixels at (x, y).
    pub fn dot(&mut self, x: f64, y: f64, r: i64, c: [u8; 3]) {
        let (x, y) = (x.round() as i64, y.round() as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                self.put(x + dx, y + dy, c);
            }
        }
    }

    /// A line of half width `r` pixels.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), r: i64, c: [u8; 3]) {
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.dot(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, r, c);
        }
    }

    /// The picture as PNG bytes.
    pub fn encode_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .expect("writing a PNG header into memory cannot fail");
            w.write_image_data(&self.rgb)
                .expect("writing PNG data into memory cannot fail");
        }
        out
    }
}

/// The pixel of a grasp-frame point `(x, y)` of grid `g` drawn with `cell_px` pixels per cell.
fn to_px(g: &HeightGrid, cell_px: u32, x: f64, y: f64) -> (f64, f64) {
    let res = g.resolution_m;
    let row = x / res + g.rows as f64 / 2.0;
    let col = y / res + g.cols as f64 / 2.0;
    (col * cell_px as f64, row * cell_px as f64)
}

/// Draws `grasps` (best first, as [`Planner::plan`] returns them) over the roll-0 height map
/// of `points`.
pub fn draw_grasps(
    planner: &Planner,
    points: &[[f32; 3]],
    grasps: &[Grasp],
    cell_px: u32,
) -> Picture {
    let cell_px = cell_px.max(1);
    let g = planner.roll_grid(points, 0.0);
    let (w, h) = (g.cols as u32 * cell_px, g.rows as u32 * cell_px);
    let mut pic = Picture {
        width: w,
        height: h,
        rgb: vec![0; (w * h * 3) as usize],
    };
    let (lo, hi) = height_range(&g).unwrap_or((0.0, 0.0));
    let span = if hi > lo { hi - lo } else { 1.0 };
    for i in 0..g.rows {
        for j in 0..g.cols {
            let v = g.get(i, j);
            let c = if v.is_finite() {
                colour((v - lo) / span)
            } else {
                [160, 160, 160]
            };
            for yy in 0..cell_px {
                for xx in 0..cell_px {
                    pic.put(
                        (j as u32 * cell_px + xx) as i64,
                        (i as u32 * cell_px + yy) as i64,
                        c,
                    );
                }
            }
        }
    }
    // The search rectangle.
    let [ax, ay] = planner.config().area_m;
    let corners = [
        (-ax / 2.0, -ay / 2.0),
        (ax / 2.0, -ay / 2.0),
        (ax / 2.0, ay / 2.0),
        (-ax / 2.0, ay / 2.0),
    ];
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let pa = to_px(&g, cell_px, a.0, a.1);
        let pb = to_px(&g, cell_px, b.0, b.1);
        let steps = ((pb.0 - pa.0).abs().max((pb.1 - pa.1).abs()).ceil() as usize).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            pic.put(
                (pa.0 + (pb.0 - pa.0) * t).round() as i64,
                (pa.1 + (pb.1 - pa.1) * t).round() as i64,
                FRAME,
            );
        }
    }
    let to_frame = planner.frame(0.0).grasp_from_input();
    let r = (cell_px as i64 / 2).max(2);
    for (k, grasp) in grasps.iter().enumerate().rev() {
        let c = if k == 0 { BEST } else { OTHER };
        let [f1, f2] = grasp.finger_points.map(|p| to_frame.apply(p));
        let p1 = to_px(&g, cell_px, f1[0], f1[1]);
        let p2 = to_px(&g, cell_px, f2[0], f2[1]);
        pic.line(p1, p2, 2, OUTLINE);
        pic.dot(p1.0, p1.1, r + 1, OUTLINE);
        pic.dot(p2.0, p2.1, r + 1, OUTLINE);
        pic.line(p1, p2, 1, c);
        pic.dot(p1.0, p1.1, r, c);
        pic.dot(p2.0, p2.1, r, c);
    }
    pic
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GraspModel, PlannerConfig};

    #[test]
    fn grasps_frame_and_heights_land_on_their_pixels() {
        // A flat table with one 2 x 2 cm, 5 cm high block at (0.05, -0.03).
        let mut pts = Vec::new();
        for a in -100..=100 {
            for b in -100..=100 {
                let (x, y) = (a as f32 * 0.0025, b as f32 * 0.0025);
                let on = (x - 0.05).abs() < 0.01 && (y + 0.03).abs() < 0.01;
                pts.push([x, y, if on { 0.05 } else { 0.0 }]);
            }
        }
        let planner =
            Planner::new(GraspModel::builtin().unwrap(), PlannerConfig::default()).unwrap();
        let g = planner.roll_grid(&pts, 0.0);
        assert_eq!((g.rows, g.cols), (56, 56));
        let grasp = |a: [f64; 3], b: [f64; 3]| Grasp {
            finger_points: [a, b],
            center: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, a[2]],
            approach: [0.0, 0.0, 1.0],
            roll_deg: 0.0,
            opening_m: 0.0,
            score: 1.0,
            cell: Default::default(),
        };
        // The best grasp across the block (along x), another one far from it.
        let best = grasp([0.03, -0.03, 0.04], [0.07, -0.03, 0.04]);
        let other = grasp([-0.10, 0.10, 0.0], [-0.10, 0.05, 0.0]);
        let pic = draw_grasps(&planner, &pts, &[best, other], 8);
        assert_eq!((pic.width, pic.height), (448, 448));
        // Finger (x, y) -> pixel (column, row) = ((y / 0.01 + 28) * 8, (x / 0.01 + 28) * 8).
        assert_eq!(pic.pixel(200, 248), BEST);
        assert_eq!(pic.pixel(200, 280), BEST);
        assert_eq!(pic.pixel(200, 264), BEST); // on the line between them
        assert_eq!(pic.pixel(264, 144), OTHER);
        assert_eq!(pic.pixel(304, 144), OTHER);
        // The outline just outside a finger dot (radius 4 px, outline 5 px).
        assert_eq!(pic.pixel(205, 248), OUTLINE);
        // The search rectangle's corner (-0.09, -0.15) m: pixel (104, 152).
        assert_eq!(pic.pixel(104, 152), FRAME);
        // Heights: the block's top is the top of the ramp, the table the bottom.
        assert_eq!(pic.pixel(8 * 25 + 4, 8 * 33 + 4), colour(1.0));
        assert_eq!(pic.pixel(4, 4), colour(0.0));
        // PNG bytes start with the signature.
        assert_eq!(&pic.encode_png()[..8], b"\x89PNG\r\n\x1a\n");
    }
}
