//! What an import did: per file, what was skipped and why; the counts and the one summary
//! line; and `rectangles.csv`, the geometry of every rectangle that became a grid.

use std::io::Write;
use std::path::Path;

use crate::geometry::GraspGeometry;
use crate::rect::RectSkip;

/// One problem of one file: the file as the user named it and what was wrong (with lines).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The file.
    pub file: String,
    /// What was wrong, where and what was expected.
    pub message: String,
}

/// What an import read, used and left out.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Images (clouds) found.
    pub images: usize,
    /// Images at least one of whose rectangles became a grid.
    pub images_used: usize,
    /// Rectangles read (every entry of every rectangle file read, derived negatives included).
    pub rectangles: usize,
    /// Rectangles that became grids.
    pub used: usize,
    /// Files left out whole (a missing or unreadable cloud, a malformed rectangle file): the
    /// batch's exit status is 1 when there is one.
    pub skipped_files: Vec<Problem>,
    /// Rectangles left out, with their reason.
    pub skipped_rectangles: Vec<(RectSkip, Problem)>,
    /// Oddities accepted (reader warnings, pixels given twice), each naming its file.
    pub warnings: Vec<String>,
}

/// `1 image`, `2 images`: a count with its noun (for messages about imports).
pub fn plural(k: usize, one: &str, many: &str) -> String {
    if k == 1 {
        format!("{k} {one}")
    } else {
        format!("{k} {many}")
    }
}

impl Report {
    /// How many rectangles were left out for `reason`.
    pub fn count(&self, reason: RectSkip) -> usize {
        self.skipped_rectangles
            .iter()
            .filter(|(r, _)| *r == reason)
            .count()
    }

    /// The closing line: `of 3 images (9 rectangles): 6 rectangles used; skipped 1 with NaN
    /// corners, 1 over missing pixels; 1 file skipped`.
    pub fn summary(&self) -> String {
        let reasons: Vec<String> = RectSkip::ALL
            .iter()
            .filter(|r| self.count(**r) > 0)
            .map(|r| format!("{} {}", self.count(*r), r.describe()))
            .collect();
        format!(
            "of {} ({}): {} used; {}; {} skipped",
            plural(self.images, "image", "images"),
            plural(self.rectangles, "rectangle", "rectangles"),
            plural(self.used, "rectangle", "rectangles"),
            if reasons.is_empty() {
                "no rectangle skipped".to_string()
            } else {
                format!("rectangles skipped: {}", reasons.join(", "))
            },
            plural(self.skipped_files.len(), "file", "files"),
        )
    }

    /// Every problem as a stderr line, files first: `skipped FILE: why`, then
    /// `skipped FILE: rectangle 3 (lines 9-12): why`, then the warnings.
    pub fn lines(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .skipped_files
            .iter()
            .map(|p| format!("skipped {}: {}", p.file, p.message))
            .collect();
        out.extend(
            self.skipped_rectangles
                .iter()
                .map(|(_, p)| format!("skipped {}: {}", p.file, p.message)),
        );
        out.extend(self.warnings.iter().map(|w| format!("warning: {w}")));
        out
    }
}

/// The geometry of one rectangle that became grids (one row of `rectangles.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct RectRecord {
    /// Row of its original grid in the dataset (its flips follow).
    pub row: usize,
    /// The image (the dataset's group).
    pub image: u64,
    /// The object, as the mapping gives it (`None`: the image is its own object).
    pub object: Option<u64>,
    /// The object's fold (the dataset's chunk).
    pub chunk: u8,
    /// +1 or -1.
    pub label: i8,
    /// `FILE#N`: the rectangle file (relative to the dataset folder) and the rectangle's number.
    pub source: String,
    /// Where it is.
    pub geometry: GraspGeometry,
}

/// The header of `rectangles.csv`.
pub const RECTANGLES_HEADER: &str = "index,image,object,chunk,label,source,centre_x_m,centre_y_m,centre_z_m,table_x_m,table_y_m,height_m,roll_deg,opening_m,jaw_m,points";

/// Writes `rectangles.csv` (atomically): [`RECTANGLES_HEADER`], then one line per record.
pub fn write_rectangles(path: &Path, records: &[RectRecord]) -> std::io::Result<()> {
    topograsp_io::write_atomic(path, |w| {
        writeln!(w, "{RECTANGLES_HEADER}")?;
        for r in records {
            let g = &r.geometry;
            let source = if r.source.contains([',', '"', '\n']) {
                format!("\"{}\"", r.source.replace('"', "\"\""))
            } else {
                r.source.clone()
            };
            writeln!(
                w,
                "{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3},{:.6},{:.6},{}",
                r.row,
                r.image,
                r.object.map(|o| o.to_string()).unwrap_or_default(),
                r.chunk,
                r.label,
                source,
                g.centre_m[0],
                g.centre_m[1],
                g.centre_m[2],
                g.centre_table_m[0],
                g.centre_table_m[1],
                g.height_m,
                g.roll_rad.to_degrees(),
                g.opening_m,
                g.jaw_m,
                g.points
            )?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_counts_each_reason() {
        let p = |f: &str, m: &str| Problem {
            file: f.into(),
            message: m.into(),
        };
        let mut r = Report {
            images: 3,
            images_used: 2,
            rectangles: 9,
            used: 6,
            ..Report::default()
        };
        assert_eq!(
            r.summary(),
            "of 3 images (9 rectangles): 6 rectangles used; no rectangle skipped; 0 files skipped"
        );
        r.skipped_files.push(p("02/pcd0200.txt", "cannot read"));
        r.skipped_rectangles.push((
            RectSkip::NotANumber,
            p("a.txt", "rectangle 2 (lines 5-8): a corner is NaN"),
        ));
        r.skipped_rectangles
            .push((RectSkip::MissingPixels, p("a.txt", "rectangle 3")));
        assert_eq!(
            r.summary(),
            "of 3 images (9 rectangles): 6 rectangles used; rectangles skipped: 1 with NaN \
             corners, 1 over missing pixels; 1 file skipped"
        );
        assert_eq!(
            r.lines()[..2],
            [
                "skipped 02/pcd0200.txt: cannot read".to_string(),
                "skipped a.txt: rectangle 2 (lines 5-8): a corner is NaN".to_string()
            ]
        );
    }
}
