//! Height maps as RGB pictures (PNG) with a colour scale, so a person can look at a grid.
//!
//! Layout: a title line; the grid with row `i` going down and column `j` going right (cell
//! (0, 0) top left), one square of `cell_px` pixels per cell; a colour bar on the right
//! labelled with the highest and lowest height (cm) and the middle; a line under the map with
//! the grid size and resolution. Colours follow the perceptually uniform "viridis" ramp (dark
//! blue = low, yellow = high); NaN cells are grey. Text is drawn with the public-domain 8x8
//! bitmap font of the `font8x8` crate, so no system font is needed.

use std::io::Write;
use std::path::Path;

use font8x8::UnicodeFonts;

use crate::{GridError, HeightGrid, Result};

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

/// How to draw a height map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PictureOptions {
    /// The first line of text (e.g. the file name).
    pub title: String,
    /// Pixels per cell edge; `None` picks one so the map is about 448 pixels wide (at least 1).
    pub cell_px: Option<u32>,
}

const BACKGROUND: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [0, 0, 0];
/// The colour of NaN (no data) cells.
pub const NO_DATA: [u8; 3] = [160, 160, 160];
const MARGIN: u32 = 10;
const LINE: u32 = 12;
const BAR_W: u32 = 20;

/// Viridis at 0, 1/8, ..., 1 (from matplotlib's published table).
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The 8 x 8 bitmap of `ch` (row 0 on top; bit `k` of a row is column `k`), `?` for a
/// character the font lacks: the one text face of every picture topograsp draws.
pub fn glyph(ch: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(ch)
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// The colour of `t` in 0..=1 (clamped) on the viridis ramp.
pub fn colour(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * 8.0;
    let k = (x.floor() as usize).min(7);
    let f = x - k as f32;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |u: u8, v: u8| (u as f32 + (v as f32 - u as f32) * f).round() as u8;
    [mix(a[0], b[0]), mix(a[1], b[1]), mix(a[2], b[2])]
}

impl Picture {
    /// A white picture (other crates compose their figures from these primitives).
    pub fn new(width: u32, height: u32) -> Self {
        let mut rgb = Vec::with_capacity((width * height * 3) as usize);
        for _ in 0..width * height {
            rgb.extend_from_slice(&BACKGROUND);
        }
        Self { width, height, rgb }
    }

    /// The colour of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let k = ((y * self.width + x) * 3) as usize;
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// Sets pixel (x, y); pixels outside the picture are ignored.
    pub fn put(&mut self, x: u32, y: u32, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let k = ((y * self.width + x) * 3) as usize;
            self.rgb[k..k + 3].copy_from_slice(&c);
        }
    }

    /// Fills `w` x `h` pixels from (x, y) (clipped to the picture).
    pub fn fill_rect(&mut self, x: u32, y: u32, w: u32, h: u32, c: [u8; 3]) {
        for yy in y..y.saturating_add(h).min(self.height) {
            for xx in x..x.saturating_add(w).min(self.width) {
                self.put(xx, yy, c);
            }
        }
    }

    /// Writes `s` in black with its top-left corner at (x, y), 8 x 8 pixels a character.
    pub fn text(&mut self, x: u32, y: u32, s: &str) {
        for (n, ch) in s.chars().enumerate() {
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..8u32 {
                    if bits & (1 << col) != 0 {
                        self.put(x + n as u32 * 8 + col, y + row as u32, INK);
                    }
                }
            }
        }
    }

    /// A line from `a` to `b` (pixel coordinates, x right, y down) of half width `r` pixels:
    /// squares of side `2 r + 1` at every step of one pixel; parts outside are clipped.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), r: u32, c: [u8; 3]) {
        if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
            return;
        }
        // clip the segment to the picture grown by the half width (Liang-Barsky), so a
        // far-away end costs no more steps than the picture has pixels
        let pad = f64::from(r) + 1.0;
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 + pad),
            (dx, f64::from(self.width) + pad - a.0),
            (-dy, a.1 + pad),
            (dy, f64::from(self.height) + pad - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        if t0 > t1 {
            return;
        }
        let (a, b) = (
            (a.0 + dx * t0, a.1 + dy * t0),
            (a.0 + dx * t1, a.1 + dy * t1),
        );
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        let r = i64::from(r);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let x = (a.0 + (b.0 - a.0) * t).round() as i64;
            let y = (a.1 + (b.1 - a.1) * t).round() as i64;
            for dy in -r..=r {
                for dx in -r..=r {
                    let (px, py) = (x + dx, y + dy);
                    if px >= 0 && py >= 0 && px <= i64::from(u32::MAX) && py <= i64::from(u32::MAX)
                    {
                        self.put(px as u32, py as u32, c);
                    }
                }
            }
        }
    }

    /// Copies `other` with its top-left corner at (x, y) (clipped to the picture).
    pub fn paste(&mut self, other: &Picture, x: u32, y: u32) {
        for yy in 0..other.height {
            for xx in 0..other.width {
                self.put(
                    x.saturating_add(xx),
                    y.saturating_add(yy),
                    other.pixel(xx, yy),
                );
            }
        }
    }

    /// The picture as PNG bytes.
    pub fn encode_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.write_png_to(&mut out)
            .expect("writing a PNG into memory cannot fail");
        out
    }

    fn write_png_to<W: Write>(&self, w: W) -> std::io::Result<()> {
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(&self.rgb)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    }

    /// Writes the picture as a PNG file, atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        topograsp_io::write_atomic(path, |w| self.write_png_to(w)).map_err(|source| GridError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Lowest and highest finite height of `grid` (`None` when every cell is NaN or there is none).
pub fn height_range(grid: &HeightGrid) -> Option<(f32, f32)> {
    let mut it = grid.cells.iter().copied().filter(|v| v.is_finite());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
}

fn cm(v: f32) -> String {
    format!("{:.1} cm", v * 100.0)
}

/// Draws `grid` as a height map with a colour scale (see the module docs).
pub fn height_map(grid: &HeightGrid, opts: &PictureOptions) -> Picture {
    let side = grid.rows.max(grid.cols).max(1) as u32;
    let cell = opts.cell_px.unwrap_or((448 / side).max(1)).max(1);
    let map_w = grid.cols as u32 * cell;
    let map_h = grid.rows as u32 * cell;
    let range = height_range(grid);
    let (lo, hi) = range.unwrap_or((0.0, 0.0));
    let labels = [cm(hi), cm((lo + hi) / 2.0), cm(lo)];
    let label_w = labels.iter().map(|s| s.len() as u32 * 8).max().unwrap_or(0);
    let footer = format!(
        "{} x {} cells of {} cm; row i (x) down, column j (y) right",
        grid.rows,
        grid.cols,
        grid.resolution_m * 100.0
    );
    let title: String = opts.title.clone();
    let bar_x = MARGIN + map_w + MARGIN;
    let width = (bar_x + BAR_W + 4 + label_w + MARGIN)
        .max(MARGIN * 2 + footer.len() as u32 * 8)
        .max(MARGIN * 2 + title.chars().count() as u32 * 8);
    let map_y = MARGIN + LINE + 4;
    let map_h_shown = map_h.max(3 * LINE);
    let height = map_y + map_h_shown + 4 + LINE + MARGIN;
    let mut pic = Picture::new(width, height);
    pic.text(MARGIN, MARGIN, &title);
    let span = if hi > lo { hi - lo } else { 1.0 };
    for i in 0..grid.rows {
        for j in 0..grid.cols {
            let v = grid.get(i, j);
            let c = if v.is_finite() {
                colour((v - lo) / span)
            } else {
                NO_DATA
            };
            pic.fill_rect(
                MARGIN + j as u32 * cell,
                map_y + i as u32 * cell,
                cell,
                cell,
                c,
            );
        }
    }
    // Colour bar: top = highest, bottom = lowest.
    let bar_h = map_h_shown;
    for y in 0..bar_h {
        let t = 1.0 - y as f32 / (bar_h - 1).max(1) as f32;
        let c = if range.is_some() { colour(t) } else { NO_DATA };
        pic.fill_rect(bar_x, map_y + y, BAR_W, 1, c);
    }
    let lx = bar_x + BAR_W + 4;
    if range.is_some() {
        pic.text(lx, map_y, &labels[0]);
        pic.text(lx, map_y + bar_h / 2 - 4, &labels[1]);
        pic.text(lx, map_y + bar_h - 8, &labels[2]);
    } else {
        pic.text(lx, map_y, "no data");
    }
    pic.text(MARGIN, map_y + map_h_shown + 4, &footer);
    pic
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_coloured_by_height_and_nan_is_grey() {
        let mut g = HeightGrid::zeros(2, 3, 0.01);
        g.cells = vec![0.0, 0.05, 0.1, f32::NAN, 0.1, 0.0];
        let pic = height_map(
            &g,
            &PictureOptions {
                title: "t".into(),
                cell_px: Some(10),
            },
        );
        let y0 = MARGIN + LINE + 4;
        let at = |i: u32, j: u32| pic.pixel(MARGIN + j * 10 + 5, y0 + i * 10 + 5);
        assert_eq!(at(0, 0), VIRIDIS[0]);
        assert_eq!(at(0, 2), VIRIDIS[8]);
        assert_eq!(at(0, 1), VIRIDIS[4]);
        assert_eq!(at(1, 0), NO_DATA);
        assert_eq!(at(1, 1), VIRIDIS[8]);
        assert_eq!(pic.rgb.len() as u32, pic.width * pic.height * 3);
        // The title's first glyph puts ink in the top-left text box.
        assert!((0..8).any(|x| (0..8).any(|y| pic.pixel(MARGIN + x, MARGIN + y) == INK)));
        let png = pic.encode_png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(
            u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
            pic.width
        );
        assert_eq!(
            u32::from_be_bytes([png[20], png[21], png[22], png[23]]),
            pic.height
        );
    }

    #[test]
    fn lines_and_pastes_are_clipped() {
        let mut p = Picture::new(5, 4);
        p.line((0.0, 1.0), (9.0, 1.0), 0, INK);
        assert!((0..5).all(|x| p.pixel(x, 1) == INK));
        assert!((0..5).all(|x| p.pixel(x, 0) == BACKGROUND && p.pixel(x, 2) == BACKGROUND));
        p.line((2.0, -3.0), (2.0, 1e12), 1, NO_DATA);
        assert!((0..4).all(|y| p.pixel(1, y) == NO_DATA && p.pixel(3, y) == NO_DATA));
        assert_eq!(p.pixel(0, 3), BACKGROUND);
        p.line((f64::NAN, 0.0), (1.0, 1.0), 0, BACKGROUND);
        let mut small = Picture::new(2, 2);
        small.fill_rect(0, 0, 9, 9, VIRIDIS[8]);
        let mut q = Picture::new(3, 3);
        q.paste(&small, 2, 2);
        assert_eq!(q.pixel(2, 2), VIRIDIS[8]);
        assert_eq!(q.pixel(1, 2), BACKGROUND);
        q.paste(&small, u32::MAX, 0);
    }

    #[test]
    fn colour_ramp_ends_and_clamps() {
        assert_eq!(colour(0.0), VIRIDIS[0]);
        assert_eq!(colour(1.0), VIRIDIS[8]);
        assert_eq!(colour(2.0), VIRIDIS[8]);
        assert_eq!(colour(-1.0), VIRIDIS[0]);
        assert_eq!(colour(0.0625), [70, 23, 103]);
        assert_eq!(height_range(&HeightGrid::zeros(0, 0, 0.01)), None);
        let all_nan = HeightGrid {
            rows: 1,
            cols: 1,
            resolution_m: 0.01,
            cells: vec![f32::NAN],
        };
        assert_eq!(height_range(&all_nan), None);
        let pic = height_map(&all_nan, &PictureOptions::default());
        assert!(pic.width > 0 && pic.height > 0);
    }
}
