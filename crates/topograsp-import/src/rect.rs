//! Grasp rectangles in image pixels: their two readings of the corner order, and the two file
//! formats that hold them.
//!
//! * Cornell files (`pcdNNNNcpos.txt`, `pcdNNNNcneg.txt`): four lines of `x y` per rectangle
//!   (x = column, y = row, floats; a corner may be `NaN`, and such a rectangle is skipped).
//! * Jacquard-style files: one line `x;y;theta;opening;jaw` per grasp (centre pixel, angle in
//!   degrees, opening and jaw size in pixels); the closing direction is `(cos theta, sin theta)`
//!   in (x, y) pixel coordinates, as GG-CNN's Jacquard reader builds its rectangles.
//!
//! The corner order ([`Corners`]): with [`Corners::OpeningFirst`] (the default, how GG-CNN and
//! the other community readers take Cornell's files) the edge p0 -> p1 runs along the closing
//! direction (its length is the opening) and p1 -> p2 along a jaw; [`Corners::PlateFirst`] is
//! the dataset README's wording, p0 -> p1 along the gripper plate. A rectangle's closing
//! vector is the mean of its two edges in that direction, so a slightly skewed quadrilateral
//! gives its mean direction.

/// Why a rectangle gives no grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RectSkip {
    /// A corner (or value) is NaN, as some of the dataset's rectangles are.
    NotANumber,
    /// The file ends before its four corners.
    Incomplete,
    /// An edge of zero length.
    Degenerate,
    /// A corner lies outside the image.
    OutsideImage,
    /// Too few valid pixels under the rectangle (or its centre) to place it in 3D.
    MissingPixels,
}

impl RectSkip {
    /// Every reason, in report order.
    pub const ALL: [RectSkip; 5] = [
        RectSkip::NotANumber,
        RectSkip::Incomplete,
        RectSkip::Degenerate,
        RectSkip::OutsideImage,
        RectSkip::MissingPixels,
    ];

    /// How the report counts it ("2 with NaN corners").
    pub fn describe(self) -> &'static str {
        match self {
            RectSkip::NotANumber => "with NaN corners",
            RectSkip::Incomplete => "incomplete",
            RectSkip::Degenerate => "degenerate",
            RectSkip::OutsideImage => "outside the image",
            RectSkip::MissingPixels => "over missing pixels",
        }
    }
}

/// A quadrilateral in pixel coordinates: `[x, y]` = `[column, row]` per corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rectangle {
    /// p0, p1, p2, p3 as the file lists them.
    pub corners_px: [[f64; 2]; 4],
}

/// Which edge of a rectangle is the opening (the closing direction of the gripper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corners {
    /// p0 -> p1 is the opening, p1 -> p2 a jaw (GG-CNN and the community readers).
    #[default]
    OpeningFirst,
    /// p0 -> p1 is a jaw (the gripper plate), p1 -> p2 the opening (the dataset README's
    /// wording).
    PlateFirst,
}

impl Corners {
    /// The names on the command line.
    pub const NAMES: [&'static str; 2] = ["opening-first", "plate-first"];

    /// The name of this reading.
    pub fn name(self) -> &'static str {
        match self {
            Corners::OpeningFirst => "opening-first",
            Corners::PlateFirst => "plate-first",
        }
    }

    /// The reading called `name`.
    pub fn parse(name: &str) -> Result<Corners, String> {
        match name {
            "opening-first" => Ok(Corners::OpeningFirst),
            "plate-first" => Ok(Corners::PlateFirst),
            other => Err(format!(
                "corner order {other:?}: expected opening-first or plate-first"
            )),
        }
    }
}

/// A rectangle's centre and its two edge vectors, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectShape {
    /// The mean of the corners.
    pub centre_px: [f64; 2],
    /// Along the closing direction, as long as the opening.
    pub closing_px: [f64; 2],
    /// Along a jaw, as long as the jaw.
    pub plate_px: [f64; 2],
}

impl RectShape {
    /// `(s, t)` with `q = centre + s closing + t plate`: a pixel is inside the rectangle when
    /// `|s|, |t| <= 1/2`. `None` for a degenerate shape.
    pub fn coordinates(&self, q: [f64; 2]) -> Option<(f64, f64)> {
        let [a0, a1] = self.closing_px;
        let [b0, b1] = self.plate_px;
        let det = a0 * b1 - a1 * b0;
        if det.abs() < 1e-9 {
            return None;
        }
        let d0 = q[0] - self.centre_px[0];
        let d1 = q[1] - self.centre_px[1];
        Some(((d0 * b1 - d1 * b0) / det, (a0 * d1 - a1 * d0) / det))
    }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn mean2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

impl Rectangle {
    /// The centre and edges under `corners`.
    pub fn shape(&self, corners: Corners) -> RectShape {
        let [p0, p1, p2, p3] = self.corners_px;
        let first = mean2(sub(p1, p0), sub(p2, p3));
        let second = mean2(sub(p2, p1), sub(p3, p0));
        let centre_px = [
            (p0[0] + p1[0] + p2[0] + p3[0]) / 4.0,
            (p0[1] + p1[1] + p2[1] + p3[1]) / 4.0,
        ];
        let (closing_px, plate_px) = match corners {
            Corners::OpeningFirst => (first, second),
            Corners::PlateFirst => (second, first),
        };
        RectShape {
            centre_px,
            closing_px,
            plate_px,
        }
    }

    /// The opening-first rectangle of a grasp at `centre_px` whose closing direction is
    /// `(cos angle, sin angle)` in (x, y) pixels.
    pub fn from_grasp(centre_px: [f64; 2], angle_rad: f64, opening_px: f64, jaw_px: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        let a = [c * opening_px / 2.0, s * opening_px / 2.0];
        let b = [-s * jaw_px / 2.0, c * jaw_px / 2.0];
        let [x, y] = centre_px;
        Rectangle {
            corners_px: [
                [x - a[0] - b[0], y - a[1] - b[1]],
                [x + a[0] - b[0], y + a[1] - b[1]],
                [x + a[0] + b[0], y + a[1] + b[1]],
                [x - a[0] + b[0], y - a[1] + b[1]],
            ],
        }
    }
}

/// One rectangle of a file: its 1-based number, its first and last line, and the rectangle or
/// why it is skipped.
#[derive(Debug, Clone, PartialEq)]
pub struct RectEntry {
    /// 1-based number in the file.
    pub number: usize,
    /// First and last line (1-based) it takes.
    pub lines: (usize, usize),
    /// The rectangle, or why it cannot be used.
    pub rect: Result<Rectangle, (RectSkip, String)>,
}

/// The two rectangle file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RectFormat {
    /// Four `x y` lines per rectangle.
    Cornell,
    /// One `x;y;theta;opening;jaw` line per grasp.
    Jacquard,
}

impl RectFormat {
    /// Jacquard when the first line with text holds a `;`, else Cornell.
    pub fn detect(text: &str) -> RectFormat {
        match text.lines().find(|l| !l.trim().is_empty()) {
            Some(l) if l.contains(';') => RectFormat::Jacquard,
            _ => RectFormat::Cornell,
        }
    }

    /// Parses `text` (named `file` in errors) in this format.
    pub fn parse(self, text: &str, file: &str) -> Result<Vec<RectEntry>, String> {
        match self {
            RectFormat::Cornell => parse_cornell(text, file),
            RectFormat::Jacquard => parse_jacquard(text, file),
        }
    }
}

/// A number of a rectangle file: finite, or NaN (`NaN`, `nan`); anything else is an error.
fn number(token: &str) -> Option<f64> {
    let v: f64 = token.parse().ok()?;
    (v.is_finite() || v.is_nan()).then_some(v)
}

/// Shows a bad token in a message (at most 40 characters).
fn shown(token: &str) -> String {
    token.chars().take(40).collect()
}

/// A Cornell rectangle file: four lines of `x y` per rectangle (blank lines ignored). A
/// rectangle with a NaN corner, or the incomplete last one of a file whose corner count is
/// not a multiple of four, is an entry with its reason; a line that is not two numbers makes
/// the whole file an error naming the line.
pub fn parse_cornell(text: &str, file: &str) -> Result<Vec<RectEntry>, String> {
    let mut corners: Vec<(usize, [f64; 2])> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let tokens: Vec<&str> = line.split_ascii_whitespace().collect();
        if tokens.is_empty() {
            continue;
        }
        let n = i + 1;
        let (Some(x), Some(y)) = (
            tokens.first().and_then(|t| number(t)),
            tokens.get(1).and_then(|t| number(t)),
        ) else {
            return Err(format!(
                "{file}: line {n}: {:?}: expected a corner `x y` (two numbers, NaN allowed)",
                shown(line.trim())
            ));
        };
        if tokens.len() != 2 {
            return Err(format!(
                "{file}: line {n}: {} values: expected a corner `x y` (two numbers)",
                tokens.len()
            ));
        }
        corners.push((n, [x, y]));
    }
    let mut out = Vec::with_capacity(corners.len() / 4 + 1);
    for (k, chunk) in corners.chunks(4).enumerate() {
        let lines = (chunk[0].0, chunk[chunk.len() - 1].0);
        let rect = if chunk.len() < 4 {
            Err((
                RectSkip::Incomplete,
                format!(
                    "{} of 4 corners (the file ends): expected 4 lines per rectangle",
                    chunk.len()
                ),
            ))
        } else if chunk.iter().any(|(_, p)| p[0].is_nan() || p[1].is_nan()) {
            Err((RectSkip::NotANumber, "a corner is NaN".to_string()))
        } else {
            Ok(Rectangle {
                corners_px: [chunk[0].1, chunk[1].1, chunk[2].1, chunk[3].1],
            })
        };
        out.push(RectEntry {
            number: k + 1,
            lines,
            rect,
        });
    }
    Ok(out)
}

/// A Jacquard-style file: one `x;y;theta;opening;jaw` line per grasp (blank lines ignored;
/// theta in degrees). A NaN value makes that entry skipped; a line that is not five numbers
/// makes the whole file an error naming the line.
pub fn parse_jacquard(text: &str, file: &str) -> Result<Vec<RectEntry>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let n = i + 1;
        let parts: Vec<&str> = line.split(';').map(str::trim).collect();
        let values: Vec<Option<f64>> = parts.iter().map(|t| number(t)).collect();
        if parts.len() != 5 || values.iter().any(Option::is_none) {
            return Err(format!(
                "{file}: line {n}: {:?}: expected x;y;theta;opening;jaw (five numbers: centre \
                 pixel, angle in degrees, opening and jaw in pixels)",
                shown(line.trim())
            ));
        }
        let v: Vec<f64> = values.into_iter().flatten().collect();
        let rect = if v.iter().any(|x| x.is_nan()) {
            Err((RectSkip::NotANumber, "a value is NaN".to_string()))
        } else {
            Ok(Rectangle::from_grasp(
                [v[0], v[1]],
                v[2].to_radians(),
                v[3],
                v[4],
            ))
        };
        out.push(RectEntry {
            number: out.len() + 1,
            lines: (n, n),
            rect,
        });
    }
    Ok(out)
}

/// The negatives of a positives-only file ([`Negatives::Rotated`]): each positive turned by
/// 90 degrees about its centre (same opening and jaw: the gripper closing across the direction
/// that works), unless some positive's centre lies inside that turned rectangle with a
/// closing direction within 30 degrees of it (then the turned grasp is itself labelled good,
/// by the rectangle metric's angle rule). In file order; `None` where no negative is made.
pub fn rotated_negatives(positives: &[Rectangle]) -> Vec<Option<Rectangle>> {
    let shapes: Vec<RectShape> = positives
        .iter()
        .map(|r| r.shape(Corners::OpeningFirst))
        .collect();
    let angle = |v: [f64; 2]| v[1].atan2(v[0]);
    shapes
        .iter()
        .map(|s| {
            let opening = s.closing_px[0].hypot(s.closing_px[1]);
            let jaw = s.plate_px[0].hypot(s.plate_px[1]);
            let turned = Rectangle::from_grasp(
                s.centre_px,
                angle(s.closing_px) + std::f64::consts::FRAC_PI_2,
                opening,
                jaw,
            );
            let ts = turned.shape(Corners::OpeningFirst);
            let clash = shapes.iter().any(|p| {
                let inside = ts
                    .coordinates(p.centre_px)
                    .is_some_and(|(a, b)| a.abs() <= 0.5 && b.abs() <= 0.5);
                // undirected angle between the closing lines, in [0, 90] degrees
                let d =
                    (angle(p.closing_px) - angle(ts.closing_px)).rem_euclid(std::f64::consts::PI);
                let d = d.min(std::f64::consts::PI - d);
                inside && d <= 30f64.to_radians() + 1e-12
            });
            (!clash).then_some(turned)
        })
        .collect()
}

/// What the negatives of a positives-only (Jacquard-style) file are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Negatives {
    /// Each positive turned by 90 degrees ([`rotated_negatives`]). The default.
    #[default]
    Rotated,
    /// None: the file gives positives only (a dataset without negatives cannot be trained on
    /// alone).
    None,
}

impl Negatives {
    /// The names on the command line.
    pub const NAMES: [&'static str; 2] = ["rotated", "none"];

    /// The choice called `name`.
    pub fn parse(name: &str) -> Result<Negatives, String> {
        match name {
            "rotated" => Ok(Negatives::Rotated),
            "none" => Ok(Negatives::None),
            other => Err(format!("negatives {other:?}: expected rotated or none")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_corner_readings_of_one_rectangle() {
        // 40 px along x (p0 -> p1), 10 px along y (p1 -> p2)
        let r = Rectangle {
            corners_px: [[100.0, 50.0], [140.0, 50.0], [140.0, 60.0], [100.0, 60.0]],
        };
        let o = r.shape(Corners::OpeningFirst);
        assert_eq!(o.centre_px, [120.0, 55.0]);
        assert_eq!(o.closing_px, [40.0, 0.0]);
        assert_eq!(o.plate_px, [0.0, 10.0]);
        let p = r.shape(Corners::PlateFirst);
        assert_eq!(p.closing_px, [0.0, 10.0]);
        assert_eq!(p.plate_px, [40.0, 0.0]);
        assert_eq!(o.coordinates([140.0, 60.0]), Some((0.5, 0.5)));
        assert_eq!(o.coordinates([110.0, 55.0]), Some((-0.25, 0.0)));
    }

    #[test]
    fn cornell_files_with_nan_and_an_incomplete_rectangle() {
        let text = "283 286.999 \n284 315 \n313 314 \n312 285.999\nNaN NaN \n256 313 \n277 313 \nNaN NaN\n\n1 2\n3 4\n";
        let e = parse_cornell(text, "pcd0132cpos.txt").unwrap();
        assert_eq!(e.len(), 3);
        assert_eq!(e[0].lines, (1, 4));
        assert_eq!(e[0].rect.as_ref().unwrap().corners_px[1], [284.0, 315.0]);
        assert_eq!(e[1].lines, (5, 8));
        assert_eq!(e[1].rect.as_ref().unwrap_err().0, RectSkip::NotANumber);
        assert_eq!(e[2].lines, (10, 11));
        assert_eq!(
            e[2].rect.as_ref().unwrap_err().1,
            "2 of 4 corners (the file ends): expected 4 lines per rectangle"
        );
        let e = parse_cornell("1 2\n3 x\n", "f.txt").unwrap_err();
        assert_eq!(
            e,
            "f.txt: line 2: \"3 x\": expected a corner `x y` (two numbers, NaN allowed)"
        );
        let e = parse_cornell("1 2 3\n", "f.txt").unwrap_err();
        assert_eq!(
            e,
            "f.txt: line 1: 3 values: expected a corner `x y` (two numbers)"
        );
        assert!(parse_cornell("", "f.txt").unwrap().is_empty());
    }

    #[test]
    fn jacquard_lines_become_opening_first_rectangles() {
        let e = parse_jacquard("100;50;90;40;10\n\n1;2;nan;3;4\n", "g.txt").unwrap();
        let s = e[0].rect.as_ref().unwrap().shape(Corners::OpeningFirst);
        assert_eq!(s.centre_px, [100.0, 50.0]);
        assert!((s.closing_px[0]).abs() < 1e-12 && (s.closing_px[1] - 40.0).abs() < 1e-12);
        assert!((s.plate_px[0] + 10.0).abs() < 1e-12 && s.plate_px[1].abs() < 1e-12);
        assert_eq!(e[1].lines, (3, 3));
        assert_eq!(e[1].rect.as_ref().unwrap_err().0, RectSkip::NotANumber);
        let err = parse_jacquard("1;2;3;4\n", "g.txt").unwrap_err();
        assert!(
            err.starts_with("g.txt: line 1: \"1;2;3;4\": expected x;y;theta;opening;jaw"),
            "{err}"
        );
        assert_eq!(RectFormat::detect("\n1;2;3;4;5\n"), RectFormat::Jacquard);
        assert_eq!(RectFormat::detect("1 2\n"), RectFormat::Cornell);
    }

    #[test]
    fn rotated_negatives_turn_each_positive_unless_a_positive_covers_it() {
        let a = Rectangle::from_grasp([100.0, 100.0], 0.0, 40.0, 10.0);
        let far = Rectangle::from_grasp([300.0, 100.0], 0.0, 40.0, 10.0);
        // at the same place, turned by 80 degrees: within 30 degrees of a's turned grasp
        let b = Rectangle::from_grasp([100.0, 100.0], 80f64.to_radians(), 40.0, 10.0);
        let neg = rotated_negatives(&[a, far]);
        let s = neg[0].unwrap().shape(Corners::OpeningFirst);
        assert_eq!(s.centre_px, [100.0, 100.0]);
        assert!(s.closing_px[0].abs() < 1e-9 && (s.closing_px[1] - 40.0).abs() < 1e-9);
        assert!(neg[1].is_some());
        let neg = rotated_negatives(&[a, b]);
        assert_eq!(neg[0], None, "b covers a turned by 90 degrees");
        assert_eq!(
            neg[1], None,
            "a covers b turned by 90 degrees (170 = -10 degrees)"
        );
    }
}
