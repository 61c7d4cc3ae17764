//! A picture of the search: the scene's height map around the search area with the grasps on
//! it, readable on its own.
//!
//! Two steps, so that every front end draws the same thing: [`GraspView::new`] describes what
//! to show (a crop of the roll-0 height grid around the search rectangle, heights in cm, the
//! colour ramp, the search rectangle and each grasp's finger points, centre and rank, all in
//! fractional cells of the crop) and is serialisable, so the web page's canvas draws it from
//! JSON; [`render`] turns it into an RGB [`Picture`] for `topograsp grasp --picture`.
//!
//! Layout of the PNG: a title line; the map (row `i` = grasp-frame x going down, column `j` =
//! y going right), about 720 pixels wide, coloured by height on the viridis ramp of
//! `topograsp_grid::picture::colour` (grey = no points); the search rectangle as a white
//! frame; each grasp as the closing line between its finger points with a square dot on each
//! finger and its rank in a white box beside its centre, red for the best, cyan for the others
//! (drawn first, so the best is on top), every mark outlined in black; a colour bar in cm on the
//! right with five ticks; a 5 cm scale bar and a legend under the map.

use serde::Serialize;
use topograsp_grid::picture::{colour, glyph};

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
/// The outline around every grasp mark, and the text colour.
pub const OUTLINE: [u8; 3] = [0, 0, 0];
/// The colour of cells without points.
pub const NO_DATA: [u8; 3] = [160, 160, 160];
/// The picture's background.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];

/// Cells shown around the search rectangle on each side.
pub const MARGIN_CELLS: usize = 3;
/// About how wide the map is drawn, pixels.
pub const MAP_WIDTH_PX: u32 = 720;
/// Stops of the colour ramp in [`GraspView::palette`] (t = k / (stops - 1)).
pub const PALETTE_STOPS: usize = 33;

impl Picture {
    /// A picture of `width` x `height` pixels filled with `c`.
    pub fn filled(width: u32, height: u32, c: [u8; 3]) -> Picture {
        let mut rgb = Vec::with_capacity((width * height * 3) as usize);
        for _ in 0..width * height {
            rgb.extend_from_slice(&c);
        }
        Picture { width, height, rgb }
    }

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

    /// A filled rectangle with its top-left corner at (x, y).
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: [u8; 3]) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.put(xx, yy, c);
            }
        }
    }

    /// A square dot of half side `r` pixels at (x, y).
    pub fn dot(&mut self, x: f64, y: f64, r: i64, c: [u8; 3]) {
        let (x, y) = (x.round() as i64, y.round() as i64);
        self.fill_rect(x - r, y - r, 2 * r + 1, 2 * r + 1, c);
    }

    /// A line of half width `r` pixels.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), r: i64, c: [u8; 3]) {
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.dot(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, r, c);
        }
    }

    /// Text in the 8 x 8 bitmap font, each font pixel drawn as `scale` x `scale` pixels, with
    /// its top-left corner at (x, y).
    pub fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: [u8; 3]) {
        for (n, ch) in s.chars().enumerate() {
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..8i64 {
                    if bits & (1 << col) != 0 {
                        self.fill_rect(
                            x + (n as i64 * 8 + col) * scale,
                            y + row as i64 * scale,
                            scale,
                            scale,
                            c,
                        );
                    }
                }
            }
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

/// A grasp as drawn: positions in fractional cells of the crop (`[row, col]`; cell `(i, j)`
/// covers rows `i..i+1`, columns `j..j+1`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspMark {
    /// 1 = the best.
    pub rank: usize,
    /// The two finger points.
    pub fingers: [[f64; 2]; 2],
    /// Their midpoint.
    pub centre: [f64; 2],
    /// The grasp's evaluation.
    pub score: f64,
    /// Its opening, cm.
    pub opening_cm: f64,
    /// Its roll, degrees.
    pub roll_deg: f64,
}

/// What a picture of a search shows, independent of how it is drawn (PNG or the web page's
/// canvas); see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspView {
    /// Cells down (grasp-frame x).
    pub rows: usize,
    /// Cells across (grasp-frame y).
    pub cols: usize,
    /// Cell edge, cm.
    pub cell_cm: f64,
    /// Grasp-frame (x, y) of the crop's top-left corner, cm (the frame's origin is the search
    /// centre).
    pub origin_cm: [f64; 2],
    /// The search centre in the cloud's frame, metres.
    pub centre_m: [f64; 3],
    /// Row-major heights, cm; `None` for a cell without points.
    pub heights_cm: Vec<Option<f64>>,
    /// Lowest and highest height shown, cm (the ends of the colour bar).
    pub range_cm: [f64; 2],
    /// The search rectangle: top-left and bottom-right corners, `[row, col]`.
    pub search: [[f64; 2]; 2],
    /// The search area, cm (x, y).
    pub search_cm: [f64; 2],
    /// The grasps, best first.
    pub grasps: Vec<GraspMark>,
    /// The colour ramp: [`PALETTE_STOPS`] colours from low to high.
    pub palette: Vec<[u8; 3]>,
    /// The colour of cells without points.
    pub no_data: [u8; 3],
    /// Where a map position is in the cloud's frame: the point at `[row, col]` (grasp-frame
    /// height 0) is `a + row * b + col * c` for `[a, b, c]`, metres (a click on the map becomes
    /// a search centre this way).
    pub cell_to_input_m: [[f64; 3]; 3],
}

impl GraspView {
    /// Describes the roll-0 height map of `points` around `planner`'s search rectangle (plus
    /// [`MARGIN_CELLS`] on each side, within the grid) with `grasps` (best first, as
    /// [`Planner::plan`] returns them) on it.
    pub fn new(planner: &Planner, points: &[[f32; 3]], grasps: &[Grasp]) -> GraspView {
        let g = planner.roll_grid(points, 0.0);
        let res = g.resolution_m;
        let [ax, ay] = planner.config().area_m;
        // Full-grid fractional cells of the search rectangle.
        let full_row = |x: f64| x / res + g.rows as f64 / 2.0;
        let full_col = |y: f64| y / res + g.cols as f64 / 2.0;
        let span = |lo: f64, hi: f64, n: usize| {
            let a = (lo.floor() as i64 - MARGIN_CELLS as i64).max(0) as usize;
            let b = ((hi.ceil() as i64 + MARGIN_CELLS as i64).max(0) as usize).min(n);
            (a.min(b), b)
        };
        let (r0, r1) = span(full_row(-ax / 2.0), full_row(ax / 2.0), g.rows);
        let (c0, c1) = span(full_col(-ay / 2.0), full_col(ay / 2.0), g.cols);
        let (rows, cols) = (r1 - r0, c1 - c0);
        let mut heights_cm = Vec::with_capacity(rows * cols);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in r0..r1 {
            for j in c0..c1 {
                let v = g.get(i, j) as f64;
                if v.is_finite() {
                    let cm = v * 100.0;
                    lo = lo.min(cm);
                    hi = hi.max(cm);
                    heights_cm.push(Some(cm));
                } else {
                    heights_cm.push(None);
                }
            }
        }
        if lo > hi {
            (lo, hi) = (0.0, 0.0);
        }
        let at = |x: f64, y: f64| [full_row(x) - r0 as f64, full_col(y) - c0 as f64];
        let to_frame = planner.frame(0.0).grasp_from_input();
        let marks = grasps
            .iter()
            .enumerate()
            .map(|(k, grasp)| {
                let [f1, f2] = grasp.finger_points.map(|p| to_frame.apply(p));
                let c = to_frame.apply(grasp.center);
                GraspMark {
                    rank: k + 1,
                    fingers: [at(f1[0], f1[1]), at(f2[0], f2[1])],
                    centre: at(c[0], c[1]),
                    score: grasp.score,
                    opening_cm: grasp.opening_m * 100.0,
                    roll_deg: grasp.roll_deg,
                }
            })
            .collect();
        let to_input = planner.frame(0.0).input_from_grasp();
        let o = [
            (r0 as f64 - g.rows as f64 / 2.0) * res,
            (c0 as f64 - g.cols as f64 / 2.0) * res,
        ];
        let a = to_input.apply([o[0], o[1], 0.0]);
        let b = to_input.apply([o[0] + res, o[1], 0.0]);
        let c = to_input.apply([o[0], o[1] + res, 0.0]);
        let cell_to_input_m = [
            a,
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        ];
        GraspView {
            cell_to_input_m,
            rows,
            cols,
            cell_cm: res * 100.0,
            origin_cm: [
                (r0 as f64 - g.rows as f64 / 2.0) * res * 100.0,
                (c0 as f64 - g.cols as f64 / 2.0) * res * 100.0,
            ],
            centre_m: planner.config().centre_m,
            heights_cm,
            range_cm: [lo, hi],
            search: [at(-ax / 2.0, -ay / 2.0), at(ax / 2.0, ay / 2.0)],
            search_cm: [ax * 100.0, ay * 100.0],
            grasps: marks,
            palette: (0..PALETTE_STOPS)
                .map(|k| colour(k as f32 / (PALETTE_STOPS - 1) as f32))
                .collect(),
            no_data: NO_DATA,
        }
    }

    /// The colour of a height, cm, on the view's colour bar.
    pub fn colour_of(&self, height_cm: f64) -> [u8; 3] {
        let [lo, hi] = self.range_cm;
        let t = if hi > lo {
            (height_cm - lo) / (hi - lo)
        } else {
            0.0
        };
        colour(t as f32)
    }

    /// The cloud-frame point, metres, at map position `[row, col]` (see
    /// [`GraspView::cell_to_input_m`]).
    pub fn input_at(&self, row: f64, col: f64) -> [f64; 3] {
        let [a, b, c] = self.cell_to_input_m;
        [0, 1, 2].map(|k| a[k] + row * b[k] + col * c[k])
    }

    /// Pixels per cell so the map is about [`MAP_WIDTH_PX`] wide (8 to 32).
    pub fn cell_px(&self) -> u32 {
        (MAP_WIDTH_PX / self.cols.max(1) as u32).clamp(8, 32)
    }
}

/// Pixel layout of [`render`]: where the map starts.
pub const PAD_PX: u32 = 12;
/// Height of the title band above the map, pixels.
pub const TITLE_PX: u32 = 28;

/// Five tick values from `lo` to `hi`.
fn ticks(lo: f64, hi: f64) -> [f64; 5] {
    [0.0, 0.25, 0.5, 0.75, 1.0].map(|t| lo + (hi - lo) * t)
}

/// Draws `view` (see the module docs for the layout); `title` goes on the first line.
pub fn render(view: &GraspView, title: &str) -> Picture {
    let cell = view.cell_px() as i64;
    let (map_w, map_h) = (view.cols as i64 * cell, view.rows as i64 * cell);
    let (x0, y0) = (PAD_PX as i64, (PAD_PX + TITLE_PX) as i64);
    let bar_x = x0 + map_w + 16;
    let bar_w = 22;
    let labels: Vec<String> = ticks(view.range_cm[0], view.range_cm[1])
        .iter()
        .map(|v| format!("{v:.1} cm"))
        .collect();
    let label_w = labels.iter().map(|s| s.len() as i64 * 8).max().unwrap_or(0);
    let legend = "red = best grasp, cyan = others, number = rank; white frame = search area";
    let footer = format!(
        "rows = x (down), columns = y (right), 1 cell = {} cm; centre ({:.3}, {:.3}, {:.3}) m, search {} x {} cm",
        view.cell_cm,
        view.centre_m[0],
        view.centre_m[1],
        view.centre_m[2],
        view.search_cm[0],
        view.search_cm[1]
    );
    let text_w = (footer.len().max(legend.len()) as i64) * 8;
    let width = (bar_x + bar_w + 6 + label_w + PAD_PX as i64).max(x0 + text_w + PAD_PX as i64);
    let below = 16 + 22 + 14 + 14;
    let height = y0 + map_h.max(120) + below + PAD_PX as i64;
    let mut pic = Picture::filled(width as u32, height as u32, BACKGROUND);
    pic.text(x0, PAD_PX as i64, title, 2, OUTLINE);

    for i in 0..view.rows {
        for j in 0..view.cols {
            let c = match view.heights_cm[i * view.cols + j] {
                Some(h) => view.colour_of(h),
                None => view.no_data,
            };
            pic.fill_rect(x0 + j as i64 * cell, y0 + i as i64 * cell, cell, cell, c);
        }
    }
    let to_px = |p: [f64; 2]| {
        (
            x0 as f64 + p[1] * cell as f64,
            y0 as f64 + p[0] * cell as f64,
        )
    };
    // The search rectangle, 2 pixels wide, outlined.
    let [a, b] = view.search;
    let corners = [to_px(a), to_px([a[0], b[1]]), to_px(b), to_px([b[0], a[1]])];
    for k in 0..4 {
        pic.line(corners[k], corners[(k + 1) % 4], 1, FRAME);
    }
    // Grasps, the best last (on top).
    let r = (cell / 3).max(3);
    for m in view.grasps.iter().rev() {
        let c = if m.rank == 1 { BEST } else { OTHER };
        let (p1, p2) = (to_px(m.fingers[0]), to_px(m.fingers[1]));
        pic.line(p1, p2, 2, OUTLINE);
        pic.dot(p1.0, p1.1, r + 1, OUTLINE);
        pic.dot(p2.0, p2.1, r + 1, OUTLINE);
        pic.line(p1, p2, 1, c);
        pic.dot(p1.0, p1.1, r, c);
        pic.dot(p2.0, p2.1, r, c);
    }
    for m in view.grasps.iter().rev() {
        // The rank in a white box right of the centre, clear of the closing line's middle.
        let label = m.rank.to_string();
        let (cx, cy) = to_px(m.centre);
        let (lx, ly) = (cx.round() as i64 + r + 4, cy.round() as i64 - 9);
        let w = label.len() as i64 * 16 + 4;
        pic.fill_rect(lx - 1, ly - 1, w + 2, 20, OUTLINE);
        pic.fill_rect(lx, ly, w, 18, BACKGROUND);
        pic.text(lx + 2, ly + 1, &label, 2, OUTLINE);
    }
    // Colour bar: top = highest.
    let bar_h = map_h.max(120);
    for y in 0..bar_h {
        let t = 1.0 - y as f64 / (bar_h - 1).max(1) as f64;
        let h = view.range_cm[0] + (view.range_cm[1] - view.range_cm[0]) * t;
        pic.fill_rect(bar_x, y0 + y, bar_w, 1, view.colour_of(h));
    }
    for (k, l) in labels.iter().enumerate() {
        // Tick k is at fraction k/4 from the bottom.
        let y = y0 + bar_h - 1 - (bar_h - 1) * k as i64 / 4;
        pic.fill_rect(bar_x + bar_w, y, 4, 1, OUTLINE);
        pic.text(
            bar_x + bar_w + 6,
            (y - 4).clamp(y0, y0 + bar_h - 8),
            l,
            1,
            OUTLINE,
        );
    }
    // Scale bar: 5 cm.
    let sy = y0 + map_h.max(120) + 16;
    let five = (5.0 / view.cell_cm * cell as f64).round() as i64;
    pic.fill_rect(x0, sy, five, 6, OUTLINE);
    pic.fill_rect(x0, sy - 4, 2, 14, OUTLINE);
    pic.fill_rect(x0 + five - 2, sy - 4, 2, 14, OUTLINE);
    pic.text(x0 + five + 8, sy - 1, "5 cm", 1, OUTLINE);
    pic.text(x0, sy + 22, legend, 1, OUTLINE);
    pic.text(x0, sy + 36, &footer, 1, OUTLINE);
    pic
}

/// Draws `grasps` (best first, as [`Planner::plan`] returns them) over the height map of
/// `points` around the search area: [`GraspView::new`], then [`render`].
pub fn draw_grasps(
    planner: &Planner,
    points: &[[f32; 3]],
    grasps: &[Grasp],
    title: &str,
) -> Picture {
    render(&GraspView::new(planner, points, grasps), title)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GraspModel, PlannerConfig};

    fn block_scene() -> Vec<[f32; 3]> {
        // A flat table with one 2 x 2 cm, 5 cm high block at (0.05, -0.03).
        let mut pts = Vec::new();
        for a in -100..=100 {
            for b in -100..=100 {
                let (x, y) = (a as f32 * 0.0025, b as f32 * 0.0025);
                let on = (x - 0.05).abs() < 0.01 && (y + 0.03).abs() < 0.01;
                pts.push([x, y, if on { 0.05 } else { 0.0 }]);
            }
        }
        pts
    }

    fn grasp(a: [f64; 3], b: [f64; 3]) -> Grasp {
        Grasp {
            finger_points: [a, b],
            center: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, a[2]],
            approach: [0.0, 0.0, 1.0],
            roll_deg: 0.0,
            opening_m: 0.04,
            score: 1.0,
            cell: Default::default(),
        }
    }

    #[test]
    fn the_view_crops_the_search_area_and_places_grasps_in_cells() {
        let pts = block_scene();
        let planner =
            Planner::new(GraspModel::builtin().unwrap(), PlannerConfig::default()).unwrap();
        let best = grasp([0.03, -0.03, 0.04], [0.07, -0.03, 0.04]);
        let v = GraspView::new(&planner, &pts, &[best]);
        // The 56 x 56 grid spans +-28 cm; the 18 x 30 cm area +-9 x +-15 cm; 3 cells more.
        assert_eq!((v.rows, v.cols), (24, 36));
        assert_eq!(v.origin_cm, [-12.0, -18.0]);
        assert_eq!(v.search, [[3.0, 3.0], [21.0, 33.0]]);
        assert_eq!(v.search_cm, [18.0, 30.0]);
        // Finger (x, y) cm -> [row, col] = [x + 12, y + 18].
        let m = &v.grasps[0];
        assert_eq!(m.rank, 1);
        for (got, want) in m.fingers.iter().flatten().zip([15.0, 15.0, 19.0, 15.0]) {
            assert!((got - want).abs() < 1e-9, "{:?}", m.fingers);
        }
        assert!((m.centre[0] - 17.0).abs() < 1e-9 && (m.centre[1] - 15.0).abs() < 1e-9);
        assert!((m.opening_cm - 4.0).abs() < 1e-12);
        // The block's cells (x 4..6 cm, y -4..-2 cm) are 5 cm high, the table 0.
        assert_eq!(v.range_cm[0], 0.0);
        assert!((v.range_cm[1] - 5.0).abs() < 1e-6);
        let h = |i: usize, j: usize| v.heights_cm[i * v.cols + j].unwrap();
        assert!((h(16, 14) - 5.0).abs() < 1e-6);
        assert_eq!(h(0, 0), 0.0);
        assert_eq!(v.palette.len(), PALETTE_STOPS);
        assert_eq!(v.palette[0], colour(0.0));
        assert_eq!(v.palette[PALETTE_STOPS - 1], colour(1.0));
        assert_eq!(v.colour_of(5.0), v.palette[PALETTE_STOPS - 1]);
        // The map's corner is (-0.12, -0.18) m in the cloud (the frame is the cloud's, moved
        // to the centre 0); the best grasp's centre cell maps back to its centre.
        let corner = v.input_at(0.0, 0.0);
        assert!((corner[0] + 0.12).abs() < 1e-12 && (corner[1] + 0.18).abs() < 1e-12);
        let c = v.input_at(m.centre[0], m.centre[1]);
        assert!(
            (c[0] - 0.05).abs() < 1e-9 && (c[1] + 0.03).abs() < 1e-9,
            "{c:?}"
        );
    }

    #[test]
    fn the_png_shows_the_map_frame_grasps_ranks_colour_bar_and_scale() {
        let pts = block_scene();
        let planner =
            Planner::new(GraspModel::builtin().unwrap(), PlannerConfig::default()).unwrap();
        let best = grasp([0.03, -0.03, 0.04], [0.07, -0.03, 0.04]);
        let other = grasp([-0.05, 0.10, 0.0], [-0.05, 0.05, 0.0]);
        let v = GraspView::new(&planner, &pts, &[best, other]);
        assert_eq!(v.cell_px(), 20); // 720 / 36
        let pic = render(&v, "scene");
        let (x0, y0) = (PAD_PX, PAD_PX + TITLE_PX);
        let px = |row: f64, col: f64| {
            pic.pixel(
                (x0 as f64 + col * 20.0).round() as u32,
                (y0 as f64 + row * 20.0).round() as u32,
            )
        };
        // Best grasp: fingers at cells [15, 15] and [19, 15], the line between them.
        assert_eq!(px(15.0, 15.0), BEST);
        assert_eq!(px(19.0, 15.0), BEST);
        assert_eq!(px(17.5, 15.0), BEST);
        // Other grasp: fingers at [7, 28] and [7, 23].
        assert_eq!(px(7.0, 28.0), OTHER);
        assert_eq!(px(7.0, 25.5), OTHER);
        // The search frame's top-left corner and a point on its left edge.
        assert_eq!(px(3.0, 3.0), FRAME);
        assert_eq!(px(12.0, 3.0), FRAME);
        // Heights: the block's top is the top of the ramp, the table the bottom.
        assert_eq!(px(16.5, 14.5), colour(1.0));
        assert_eq!(px(0.5, 0.5), colour(0.0));
        // The rank label box of the best grasp: white inside a black border, right of its
        // centre (r = 6 px; box from x + 10).
        let (cx, cy) = (x0 + 15 * 20, y0 + 17 * 20);
        assert_eq!(pic.pixel(cx + 6 + 4 - 1, cy), OUTLINE);
        assert_eq!(pic.pixel(cx + 6 + 4 + 1, cy - 8), BACKGROUND);
        // The colour bar: top = highest, bottom = lowest.
        let bar_x = x0 + 36 * 20 + 16;
        assert_eq!(pic.pixel(bar_x + 5, y0), colour(1.0));
        assert_eq!(pic.pixel(bar_x + 5, y0 + 24 * 20 - 1), colour(0.0));
        // The 5 cm scale bar is 100 pixels long (5 cells of 20 px).
        let sy = y0 + 24 * 20 + 16 + 3;
        assert_eq!(pic.pixel(x0 + 50, sy), OUTLINE);
        assert_eq!(pic.pixel(x0 + 99, sy), OUTLINE);
        assert_eq!(pic.pixel(x0 + 103, sy), BACKGROUND);
        assert_eq!(&pic.encode_png()[..8], b"\x89PNG\r\n\x1a\n");
    }
}
