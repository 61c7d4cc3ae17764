//! The import itself, for any source: images (a cloud and its rectangle files) in, a grid
//! dataset out. Images run in parallel (one cloud per thread in memory); the output is in
//! input order whatever the thread count; a bad file or rectangle is reported and left out.
//!
//! Per image: read the rectangle files, read the cloud with its pixel mapping, fit the table
//! ([`crate::table`]), orient it so that the points under the rectangles that are off the
//! table lie mostly above it (objects stand on tables; a tie falls back to the `up` hint),
//! then per rectangle place the grasp ([`crate::geometry`]) and bin the cloud with
//! `topograsp_grid::build_grid_transformed` in that grasp's frame, as `topograsp grid` does,
//! followed by its three mirrors when asked. Group = the image; chunk = the image's object's
//! fold ([`object_folds`]), so leave-one-chunk-out never has an object on both sides.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::flip::flip_cells;
use topograsp_grid::picture::Picture;
use topograsp_grid::{build_grid_transformed, Fill, Flip, GridConfig, HeightGrid};

use crate::error::{ImportError, Result};
use crate::files::{read_text, MAX_TEXT_BYTES};
use crate::geometry::{grasp_geometry, pixels_under, GraspGeometry};
use crate::picture::{picture_name, rectangle_picture};
use crate::pixels::{read_pixel_cloud, PixelMapping};
use crate::rect::{rotated_negatives, Corners, Negatives, RectEntry, RectFormat, RectSkip};
use crate::report::{write_rectangles, Problem, RectRecord, Report};
use crate::table::{fit_table, TableOptions};

/// One rectangle file of an image.
#[derive(Debug, Clone, PartialEq)]
pub struct RectFile {
    /// The file.
    pub path: PathBuf,
    /// Its name in `index.csv` and messages (relative to the dataset folder).
    pub source: String,
    /// +1 (its rectangles are good grasps) or -1.
    pub label: i8,
    /// Its format, `None` to detect it ([`RectFormat::detect`]).
    pub format: Option<RectFormat>,
}

/// One image: its cloud, its rectangle files, its object.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageJob {
    /// The image id: the dataset's group.
    pub image: u64,
    /// The object it shows (`None`: the image is its own object).
    pub object: Option<u64>,
    /// The point cloud.
    pub cloud: PathBuf,
    /// The cloud's name in messages.
    pub cloud_name: String,
    /// Its rectangle files.
    pub files: Vec<RectFile>,
}

/// How rectangles become grids.
///
/// | field | default | meaning |
/// |---|---|---|
/// | `grid` | 14 x 14 cells of 1 cm, empty = 0 | the grid, as `topograsp grid --size --resolution --fill` |
/// | `flips` | false | add each grid's three mirrors (same group and chunk) |
/// | `corners` | [`Corners::OpeningFirst`] | which edge of a rectangle is the opening |
/// | `mapping` | Cornell's `index` field, 640 x 480 | how points map to pixels |
/// | `metres_per_unit` | 0.001 (millimetres) | the clouds' unit |
/// | `table` | [`TableOptions::default`] | the table fit |
/// | `up` | `0,0,1` | the table normal's side when the points under the rectangles do not tell |
/// | `negatives` | [`Negatives::Rotated`] | the negatives of positives-only (Jacquard) files |
/// | `chunks` | 5 (the thesis's) | folds of objects, 1..=255 |
/// | `pictures` | none | the sources (`01/pcd0100cpos.txt#2`) to draw ([`crate::picture`]) |
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// The grid.
    pub grid: GridConfig,
    /// Add mirrored grids.
    pub flips: bool,
    /// The corner order.
    pub corners: Corners,
    /// Points -> pixels.
    pub mapping: PixelMapping,
    /// Metres per cloud unit.
    pub metres_per_unit: f64,
    /// The table fit.
    pub table: TableOptions,
    /// Up, in the cloud's frame, when the rectangles do not tell.
    pub up: [f64; 3],
    /// Negatives of positives-only files.
    pub negatives: Negatives,
    /// Folds of objects.
    pub chunks: usize,
    /// The rectangles to draw, by source name (as `index.csv` names them).
    pub pictures: Vec<String>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            grid: GridConfig::default(),
            flips: false,
            corners: Corners::OpeningFirst,
            mapping: PixelMapping::cornell(),
            metres_per_unit: 0.001,
            table: TableOptions::default(),
            up: [0.0, 0.0, 1.0],
            negatives: Negatives::Rotated,
            chunks: 5,
            pictures: Vec::new(),
        }
    }
}

impl ImportOptions {
    /// Checks every option; the error names it and its range.
    pub fn validate(&self) -> Result<()> {
        self.grid.validate()?;
        self.table.validate().map_err(ImportError::Options)?;
        if !(self.metres_per_unit.is_finite() && self.metres_per_unit > 0.0) {
            return Err(ImportError::Options(format!(
                "metres per unit {}: expected a number > 0 (0.001 for millimetres)",
                self.metres_per_unit
            )));
        }
        if !(1..=255).contains(&self.chunks) {
            return Err(ImportError::Options(format!(
                "{} chunks: expected 1..=255 folds of objects",
                self.chunks
            )));
        }
        if !self.up.iter().all(|v| v.is_finite()) || self.up.iter().all(|v| *v == 0.0) {
            return Err(ImportError::Options(format!(
                "up {:?}: expected a direction (e.g. 0,0,1)",
                self.up
            )));
        }
        Ok(())
    }
}

/// The result of an import.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The grids: group = image, chunk = object fold, source = `FILE#N`.
    pub dataset: GridDataset,
    /// The geometry of each rectangle that became grids, in dataset order.
    pub rectangles: Vec<RectRecord>,
    /// What was read, used and left out.
    pub report: Report,
    /// The fill of empty cells (recorded in `meta.json`).
    pub fill: Fill,
    /// The pictures asked for ([`ImportOptions::pictures`]), by source, in dataset order.
    pub pictures: Vec<(String, Picture)>,
}

impl Imported {
    /// Writes the grid dataset (`grids.npy`, `index.csv`, `meta.json`) and `rectangles.csv`
    /// into `dir`, and the pictures as `dir/pictures/NAME.png` ([`picture_name`]), each file
    /// atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        self.dataset.write_with_fill(dir, Some(self.fill))?;
        let p = dir.join("rectangles.csv");
        write_rectangles(&p, &self.rectangles).map_err(|e| ImportError::io(p, e))?;
        if !self.pictures.is_empty() {
            let d = dir.join("pictures");
            std::fs::create_dir_all(&d).map_err(|e| ImportError::io(&d, e))?;
            for (source, pic) in &self.pictures {
                pic.write_png(&d.join(picture_name(source)))?;
            }
        }
        Ok(())
    }
}

/// One rectangle that became grids.
struct Done {
    label: i8,
    source: String,
    geometry: GraspGeometry,
    /// The original's cells, then its mirrors' when flipping.
    cells: Vec<f32>,
    /// Its picture, when asked for.
    picture: Option<Picture>,
}

#[derive(Default)]
struct Outcome {
    done: Vec<Done>,
    rectangles: usize,
    skipped_files: Vec<Problem>,
    skipped: Vec<(RectSkip, Problem)>,
    warnings: Vec<String>,
}

fn where_(e: &RectEntry) -> String {
    if e.lines.0 == e.lines.1 {
        format!("rectangle {} (line {})", e.number, e.lines.0)
    } else {
        format!("rectangle {} (lines {}-{})", e.number, e.lines.0, e.lines.1)
    }
}

/// A rectangle to place: its label, source name, file name and where it is.
struct Todo {
    label: i8,
    source: String,
    file: String,
    at: String,
    rect: crate::rect::Rectangle,
}

fn read_rectangles(job: &ImageJob, opts: &ImportOptions, out: &mut Outcome) -> Vec<Todo> {
    let mut todo = Vec::new();
    for f in &job.files {
        let entries = read_text(&f.path, MAX_TEXT_BYTES, "a rectangle file").and_then(|text| {
            f.format
                .unwrap_or_else(|| RectFormat::detect(&text))
                .parse(&text, &f.path.display().to_string())
                .map(|e| (RectFormat::detect(&text), e))
        });
        let (format, entries) = match entries {
            Ok(x) => x,
            Err(message) => {
                out.skipped_files.push(Problem {
                    file: f.source.clone(),
                    message,
                });
                continue;
            }
        };
        let mut valid = Vec::new();
        for e in &entries {
            out.rectangles += 1;
            match e.rect {
                Ok(rect) => {
                    valid.push((e, rect));
                    todo.push(Todo {
                        label: f.label,
                        source: format!("{}#{}", f.source, e.number),
                        file: f.source.clone(),
                        at: where_(e),
                        rect,
                    });
                }
                Err((reason, ref why)) => out.skipped.push((
                    reason,
                    Problem {
                        file: f.source.clone(),
                        message: format!("{}: {why}", where_(e)),
                    },
                )),
            }
        }
        let positives_only = f.format.unwrap_or(format) == RectFormat::Jacquard && f.label > 0;
        if positives_only && opts.negatives == Negatives::Rotated {
            let rects: Vec<_> = valid.iter().map(|(_, r)| *r).collect();
            for ((e, _), neg) in valid.iter().zip(rotated_negatives(&rects)) {
                if let Some(rect) = neg {
                    out.rectangles += 1;
                    todo.push(Todo {
                        label: -1,
                        source: format!("{}#{}-turned", f.source, e.number),
                        file: f.source.clone(),
                        at: format!("the turned negative of {}", where_(e)),
                        rect,
                    });
                }
            }
        }
    }
    todo
}

fn process(job: &ImageJob, opts: &ImportOptions) -> Outcome {
    let mut out = Outcome::default();
    let todo = read_rectangles(job, opts, &mut out);
    if todo.is_empty() {
        return out;
    }
    let left_out = |n: usize| {
        format!(
            " ({} left out)",
            if n == 1 {
                "its rectangle".to_string()
            } else {
                format!("its {n} rectangles")
            }
        )
    };
    let cloud = match read_pixel_cloud(&job.cloud, &opts.mapping, opts.metres_per_unit) {
        Ok(c) => c,
        Err(e) => {
            out.skipped_files.push(Problem {
                file: job.cloud_name.clone(),
                message: format!("{e}{}", left_out(todo.len())),
            });
            return out;
        }
    };
    out.warnings.append(&mut cloud.warnings.clone());
    let plane = match fit_table(&cloud.points_m, &opts.table) {
        Ok(p) => p,
        Err(e) => {
            out.skipped_files.push(Problem {
                file: job.cloud_name.clone(),
                message: format!("{e}{}", left_out(todo.len())),
            });
            return out;
        }
    };
    let mut placed = Vec::new();
    for t in todo {
        let shape = t.rect.shape(opts.corners);
        match pixels_under(&t.rect, &shape, &cloud) {
            Ok(under) => placed.push((t, shape, under)),
            Err((reason, why)) => out.skipped.push((
                reason,
                Problem {
                    file: t.file,
                    message: format!("{}: {why}", t.at),
                },
            )),
        }
    }
    let tol = opts.table.tolerance_m;
    let votes: i64 = placed
        .iter()
        .flat_map(|(_, _, under)| under.iter())
        .map(|u| {
            let h = plane.height_m(u.point);
            (h > tol) as i64 - (h < -tol) as i64
        })
        .sum();
    let plane = plane.oriented(votes, opts.up);
    let table_from_cloud = plane.table_from_cloud();
    let n = opts.grid.rows * opts.grid.cols;
    for (t, shape, under) in placed {
        match grasp_geometry(&shape, &under, &table_from_cloud) {
            Ok(geometry) => {
                let g =
                    build_grid_transformed(&cloud.points_m, &geometry.grid_from_cloud, &opts.grid);
                let picture = opts.pictures.contains(&t.source).then(|| {
                    let title = format!(
                        "{}: label {:+}, roll {:.1} deg, opening {:.1} cm, height {:.1} cm",
                        t.source,
                        t.label,
                        geometry.roll_rad.to_degrees(),
                        geometry.opening_m * 100.0,
                        geometry.height_m * 100.0
                    );
                    rectangle_picture(&cloud, &table_from_cloud, &shape, &geometry, &g, &title)
                });
                let cells = if opts.flips {
                    let mut all = vec![0f32; 4 * n];
                    for (k, f) in Flip::ALL.into_iter().enumerate() {
                        flip_cells(&g.cells, g.rows, g.cols, f, &mut all[k * n..(k + 1) * n]);
                    }
                    all
                } else {
                    g.cells
                };
                out.done.push(Done {
                    label: t.label,
                    source: t.source,
                    geometry,
                    cells,
                    picture,
                });
            }
            Err((reason, why)) => out.skipped.push((
                reason,
                Problem {
                    file: t.file,
                    message: format!("{}: {why}", t.at),
                },
            )),
        }
    }
    out
}

/// Folds of objects: each object (with its count of grids) goes to the chunk with the fewest
/// grids so far, the objects taken from the most grids to the fewest (ties: smaller key
/// first; chunk ties: lower chunk). Chunk ids are `1..=min(k, objects)`. Deterministic.
pub fn object_folds<K: Ord + Clone>(counts: &BTreeMap<K, usize>, k: usize) -> BTreeMap<K, u8> {
    let k = k.clamp(1, 255).min(counts.len().max(1));
    let mut order: Vec<(&K, usize)> = counts.iter().map(|(o, c)| (o, *c)).collect();
    order.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(b.0)));
    let mut load = vec![0usize; k];
    let mut out = BTreeMap::new();
    for (o, c) in order {
        let (i, _) = load
            .iter()
            .enumerate()
            .min_by_key(|(i, l)| (**l, *i))
            .expect("k >= 1");
        load[i] += c;
        out.insert(o.clone(), i as u8 + 1);
    }
    out
}

/// Imports `jobs` (see the module docs); `progress` is called once per image. Only bad
/// options are an error; bad files and rectangles are in the report.
pub fn import_images(
    jobs: &[ImageJob],
    opts: &ImportOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Imported> {
    opts.validate()?;
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|j| {
            let o = process(j, opts);
            progress();
            o
        })
        .collect();
    // an object key: the mapping's object, or the image itself
    let key = |j: &ImageJob| j.object.map_or((1u8, j.image), |o| (0u8, o));
    let mut counts: BTreeMap<(u8, u64), usize> = BTreeMap::new();
    for (j, o) in jobs.iter().zip(&outcomes) {
        if !o.done.is_empty() {
            *counts.entry(key(j)).or_default() += o.done.len();
        }
    }
    let folds = object_folds(&counts, opts.chunks);
    let cfg = &opts.grid;
    let mut ds = GridDataset::new(cfg.rows, cfg.cols, cfg.resolution_m);
    ds.chunks = Some(Vec::new());
    let mut report = Report {
        images: jobs.len(),
        ..Report::default()
    };
    let mut rectangles = Vec::new();
    let mut pictures = Vec::new();
    let flips: &[Flip] = if opts.flips {
        &Flip::ALL
    } else {
        &Flip::ALL[..1]
    };
    let n = cfg.rows * cfg.cols;
    for (j, o) in jobs.iter().zip(outcomes) {
        report.rectangles += o.rectangles;
        report.skipped_files.extend(o.skipped_files);
        report.skipped_rectangles.extend(o.skipped);
        report.warnings.extend(o.warnings);
        if o.done.is_empty() {
            continue;
        }
        report.images_used += 1;
        let chunk = folds[&key(j)];
        for d in o.done {
            let row = ds.len();
            for (k, &f) in flips.iter().enumerate() {
                let grid = HeightGrid {
                    rows: cfg.rows,
                    cols: cfg.cols,
                    resolution_m: cfg.resolution_m,
                    cells: d.cells[k * n..(k + 1) * n].to_vec(),
                };
                ds.push_in_chunk(&grid, d.label, j.image, Some(chunk), &d.source, f)?;
            }
            report.used += 1;
            if let Some(p) = d.picture {
                pictures.push((d.source.clone(), p));
            }
            rectangles.push(RectRecord {
                row,
                image: j.image,
                object: j.object,
                chunk,
                label: d.label,
                source: d.source,
                geometry: d.geometry,
            });
        }
    }
    if ds.is_empty() {
        ds.chunks = None;
    }
    for want in &opts.pictures {
        if !pictures.iter().any(|(s, _)| s == want) {
            report.warnings.push(format!(
                "no picture of {want}: no rectangle of that name became a grid (names are \
                 index.csv's sources, e.g. 01/pcd0100cpos.txt#1)"
            ));
        }
    }
    Ok(Imported {
        dataset: ds,
        rectangles,
        report,
        fill: cfg.fill,
        pictures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_folds_balance_grids_and_are_deterministic() {
        let counts: BTreeMap<u64, usize> = [(7, 10), (3, 4), (9, 4), (1, 3), (2, 2), (5, 1)]
            .into_iter()
            .collect();
        let f = object_folds(&counts, 3);
        // 7 (10) -> 1; 3 (4) -> 2; 9 (4) -> 3; 1 (3) -> 2 (load 4 vs 4: lower); 2 (2) -> 3;
        // 5 (1) -> 3 (loads 10, 7, 6)
        let expected: BTreeMap<u64, u8> = [(7, 1), (3, 2), (9, 3), (1, 2), (2, 3), (5, 3)]
            .into_iter()
            .collect();
        assert_eq!(f, expected);
        // fewer objects than chunks: one chunk each
        let two: BTreeMap<u64, usize> = [(1, 5), (2, 5)].into_iter().collect();
        assert_eq!(
            object_folds(&two, 5).values().copied().collect::<Vec<_>>(),
            vec![1, 2]
        );
    }

    #[test]
    fn options_are_checked() {
        assert!(ImportOptions::default().validate().is_ok());
        let e = ImportOptions {
            chunks: 0,
            ..ImportOptions::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "bad import option: 0 chunks: expected 1..=255 folds of objects"
        );
        let e = ImportOptions {
            up: [0.0; 3],
            ..ImportOptions::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("expected a direction"), "{e}");
    }
}
