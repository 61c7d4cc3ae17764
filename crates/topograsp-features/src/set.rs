//! Feature sets: named attributes in order, built from a spec of built-ins and definition files,
//! and the extraction entry points.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use topograsp_data::Dataset;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::{HeightGrid, IntegralImage};

use crate::defs::{check_name, circle_family, NamedFeature};
use crate::extract::{LaneScratch, Program, Scratch, CELLS, LANES};
use crate::fischinger::{parse_fischinger, HAF_GRASPING_HAF_COUNT};
use crate::tomldefs::parse_toml_defs;
use crate::{Family, FeatureError, Result, WINDOW};

/// The built-in HAF definitions (302), selected by `topograsp features generate` (see
/// docs/features.md for the command).
pub const BUILTIN_HAF_TOML: &str = include_str!("../defs/haf.toml");
/// The built-in SHAF definitions (21 strips made by rule).
pub const BUILTIN_SHAF_TOML: &str = include_str!("../defs/shaf.toml");

/// The names a spec accepts besides files and folders.
pub const BUILTIN_NAMES: [&str; 6] = ["haf", "shaf", "cf", "dicf", "bcf", "all"];

/// Options for reading definitions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpecOptions {
    /// In Fischinger-format files, how many leading lines are HAF (the rest are SHAF).
    /// Default 302, as haf_grasping.
    pub haf_count: usize,
    /// Evaluate as haf_grasping's production code: a HAF's 4th region never counts, and a SHAF
    /// is -1 also when the middle equals a neighbour. Default off.
    pub haf_grasping_compat: bool,
}

impl Default for SpecOptions {
    fn default() -> Self {
        SpecOptions {
            haf_count: HAF_GRASPING_HAF_COUNT,
            haf_grasping_compat: false,
        }
    }
}

/// An ordered list of named features, compiled for fast extraction.
#[derive(Debug, Clone)]
pub struct FeatureSet {
    spec: String,
    features: Vec<NamedFeature>,
    names: Vec<String>,
    compat: bool,
    program: Program,
}

/// Features of every 14 x 14 window of a grid: row `top * n_left + left` of `data` holds the
/// window whose top-left cell is (`top`, `left`).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowFeatures {
    /// Number of window rows (`grid.rows - 13`).
    pub n_top: usize,
    /// Number of window columns (`grid.cols - 13`).
    pub n_left: usize,
    /// Number of features per window.
    pub n_features: usize,
    /// `n_top * n_left * n_features` values, row-major.
    pub data: Vec<f64>,
}

impl WindowFeatures {
    /// Features of the window at (`top`, `left`).
    pub fn window(&self, top: usize, left: usize) -> &[f64] {
        let k = top * self.n_left + left;
        &self.data[k * self.n_features..(k + 1) * self.n_features]
    }
}

/// Features of the windows a mask kept: row `k` of `data` is window `windows[k]`
/// (= `top * n_left + left`), in increasing order.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskedWindowFeatures {
    /// Number of window rows of the grid.
    pub n_top: usize,
    /// Number of window columns of the grid.
    pub n_left: usize,
    /// Number of features per window.
    pub n_features: usize,
    /// Kept windows (`top * n_left + left`), increasing.
    pub windows: Vec<usize>,
    /// `windows.len() * n_features` values, row-major.
    pub data: Vec<f64>,
}

impl FeatureSet {
    /// A set of checked features; `spec` is how it was asked for (kept in model files).
    /// Errors when a definition is invalid or an attribute name appears twice.
    pub fn new(spec: &str, features: Vec<NamedFeature>, haf_grasping_compat: bool) -> Result<Self> {
        if features.is_empty() {
            return Err(FeatureError::Spec {
                spec: spec.into(),
                message: "the set has no features".into(),
            });
        }
        let mut seen = HashSet::new();
        for f in &features {
            check_name(&f.name).map_err(|m| FeatureError::Spec {
                spec: spec.into(),
                message: m,
            })?;
            f.def.check().map_err(|m| FeatureError::Spec {
                spec: spec.into(),
                message: format!("{}: {m}", f.name),
            })?;
            if !seen.insert(f.name.as_str()) {
                return Err(FeatureError::Spec {
                    spec: spec.into(),
                    message: format!(
                        "attribute name {:?} appears twice (each part of a spec must name \
                         different attributes)",
                        f.name
                    ),
                });
            }
        }
        let names = features.iter().map(|f| f.name.clone()).collect();
        let program = Program::compile(&features, haf_grasping_compat);
        Ok(FeatureSet {
            spec: spec.into(),
            features,
            names,
            compat: haf_grasping_compat,
            program,
        })
    }

    /// The attribute names, in output order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of attributes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: a set has at least one feature.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The spec the set was made from.
    pub fn spec(&self) -> &str {
        &self.spec
    }

    /// The definitions, in output order.
    pub fn features(&self) -> &[NamedFeature] {
        &self.features
    }

    /// Whether haf_grasping compatibility mode is on.
    pub fn haf_grasping_compat(&self) -> bool {
        self.compat
    }

    /// How many features of each family the set holds, in family order.
    pub fn family_counts(&self) -> Vec<(Family, usize)> {
        let mut counts: Vec<(Family, usize)> = Vec::new();
        for f in &self.features {
            let fam = f.def.family();
            match counts.iter_mut().find(|(g, _)| *g == fam) {
                Some((_, n)) => *n += 1,
                None => counts.push((fam, 1)),
            }
        }
        counts.sort();
        counts
    }

    /// Features of the 14 x 14 window whose heights (row-major, `f64`) are `cells`.
    pub fn extract_cells(&self, cells: &[f64; CELLS], out: &mut [f64]) {
        let mut s = Scratch::new();
        s.cells[..CELLS].copy_from_slice(cells);
        self.program.eval(&mut s, out);
    }

    /// Features of the 14 x 14 window at (`top`, `left`) of the grid behind `ii`, into `out`
    /// (`out.len() == self.len()`). The heights are recovered from the table and rounded to
    /// `f32`, which gives back the grid's heights; when the grid is at hand,
    /// [`FeatureSet::extract_grid_window`] is faster. Panics when the window does not fit.
    pub fn extract_window(&self, ii: &IntegralImage, top: usize, left: usize, out: &mut [f64]) {
        assert!(
            top + WINDOW <= ii.rows && left + WINDOW <= ii.cols,
            "window at ({top}, {left}) does not fit a {} x {} grid",
            ii.rows,
            ii.cols
        );
        let mut s = Scratch::new();
        for a in 0..WINDOW {
            for b in 0..WINDOW {
                let h = ii.rect_sum(top + a, top + a, left + b, left + b);
                s.cells[a * WINDOW + b] = h as f32 as f64;
            }
        }
        self.program.eval(&mut s, out);
    }

    /// Features of the 14 x 14 window at (`top`, `left`) of `grid`, into `out`.
    pub fn extract_grid_window(
        &self,
        grid: &HeightGrid,
        top: usize,
        left: usize,
        out: &mut [f64],
    ) -> Result<()> {
        check_fits(grid.rows, grid.cols, top, left)?;
        let mut s = Scratch::new();
        self.program.load(&grid.cells, grid.cols, top, left, &mut s);
        self.program.eval(&mut s, out);
        Ok(())
    }

    /// Features of every 14 x 14 window of `grid` (parallel over window rows).
    pub fn extract_all_windows(&self, grid: &HeightGrid) -> Result<WindowFeatures> {
        let mut data = Vec::new();
        let (n_top, n_left) = self.extract_all_windows_into(grid, &mut data)?;
        Ok(WindowFeatures {
            n_top,
            n_left,
            n_features: self.len(),
            data,
        })
    }

    /// Like [`FeatureSet::extract_all_windows`], reusing `data` (resized); returns
    /// (`n_top`, `n_left`).
    pub fn extract_all_windows_into(
        &self,
        grid: &HeightGrid,
        data: &mut Vec<f64>,
    ) -> Result<(usize, usize)> {
        check_fits(grid.rows, grid.cols, 0, 0)?;
        check_cells(grid)?;
        let (n_top, n_left) = (grid.rows - WINDOW + 1, grid.cols - WINDOW + 1);
        let nf = self.len();
        data.clear();
        data.resize(n_top * n_left * nf, 0.0);
        data.par_chunks_mut(n_left * nf)
            .enumerate()
            .for_each(|(top, row)| {
                let origins: Vec<usize> = (0..n_left).map(|left| top * grid.cols + left).collect();
                self.eval_origins(&grid.cells, grid.cols, &origins, row);
            });
        Ok((n_top, n_left))
    }

    /// Features of the windows of `grid` where `keep[top * n_left + left]` is true (the planner
    /// skips windows whose neighbourhood is empty). `keep.len()` must be
    /// `(rows - 13) * (cols - 13)`.
    pub fn extract_windows_masked(
        &self,
        grid: &HeightGrid,
        keep: &[bool],
    ) -> Result<MaskedWindowFeatures> {
        check_fits(grid.rows, grid.cols, 0, 0)?;
        check_cells(grid)?;
        let (n_top, n_left) = (grid.rows - WINDOW + 1, grid.cols - WINDOW + 1);
        if keep.len() != n_top * n_left {
            return Err(FeatureError::Shape(format!(
                "the window mask has {} entries, expected {n_top} x {n_left} = {} for a {} x {} grid",
                keep.len(),
                n_top * n_left,
                grid.rows,
                grid.cols
            )));
        }
        let windows: Vec<usize> = (0..keep.len()).filter(|&k| keep[k]).collect();
        let nf = self.len();
        let mut data = vec![0.0; windows.len() * nf];
        const BLOCK: usize = 64;
        data.par_chunks_mut(BLOCK * nf)
            .zip(windows.par_chunks(BLOCK))
            .for_each(|(rows, ws)| {
                // Checked above: every window of the mask fits the grid.
                let origins: Vec<usize> = ws
                    .iter()
                    .map(|&w| (w / n_left) * grid.cols + w % n_left)
                    .collect();
                self.eval_origins(&grid.cells, grid.cols, &origins, rows);
            });
        Ok(MaskedWindowFeatures {
            n_top,
            n_left,
            n_features: nf,
            windows,
            data,
        })
    }

    /// Features of the windows `windows` (`top * n_left + left`, any order, repeats allowed) of
    /// `grid` into `out` (`windows.len()` rows of [`FeatureSet::len`] values, row-major), on the
    /// calling thread: the same values as [`FeatureSet::extract_windows_masked`], for a caller
    /// that splits the work itself and writes straight into its own matrix (the planner).
    pub fn extract_windows_into(
        &self,
        grid: &HeightGrid,
        windows: &[usize],
        out: &mut [f64],
    ) -> Result<()> {
        check_fits(grid.rows, grid.cols, 0, 0)?;
        check_cells(grid)?;
        let (n_top, n_left) = (grid.rows - WINDOW + 1, grid.cols - WINDOW + 1);
        if let Some(&w) = windows.iter().find(|&&w| w >= n_top * n_left) {
            return Err(FeatureError::Shape(format!(
                "window {w} is not one of the {n_top} x {n_left} = {} windows of a {} x {} grid",
                n_top * n_left,
                grid.rows,
                grid.cols
            )));
        }
        if out.len() != windows.len() * self.len() {
            return Err(FeatureError::Shape(format!(
                "the output holds {} values, expected {} windows x {} features = {}",
                out.len(),
                windows.len(),
                self.len(),
                windows.len() * self.len()
            )));
        }
        let origins: Vec<usize> = windows
            .iter()
            .map(|&w| (w / n_left) * grid.cols + w % n_left)
            .collect();
        self.eval_origins(&grid.cells, grid.cols, &origins, out);
        Ok(())
    }

    /// The windows whose top-left cells are `origins` (offsets into `cells`, a row-major
    /// layout with `cols` columns; every window fits) into `out` (one row each), eight at a time.
    fn eval_origins(&self, cells: &[f32], cols: usize, origins: &[usize], out: &mut [f64]) {
        let nf = self.len();
        let mut s = LaneScratch::new();
        for (os, rows) in origins.chunks(LANES).zip(out.chunks_mut(LANES * nf)) {
            self.program.eval_block(cells, cols, os, &mut s, rows);
        }
    }

    /// Features of the centred 14 x 14 window of each of `n = grids.len() / (rows * cols)`
    /// row-major `rows x cols` grids, parallel over grids: `n * self.len()` values, row-major.
    /// The centred window starts at row `(rows - 14) / 2`, column `(cols - 14) / 2`.
    pub fn extract_grids(&self, rows: usize, cols: usize, grids: &[f32]) -> Result<Vec<f64>> {
        check_fits(rows, cols, 0, 0)?;
        let per = rows * cols;
        if !grids.len().is_multiple_of(per) {
            return Err(FeatureError::Shape(format!(
                "{} heights do not form whole {rows} x {cols} grids",
                grids.len()
            )));
        }
        let n = grids.len() / per;
        let nf = self.len();
        let (top, left) = ((rows - WINDOW) / 2, (cols - WINDOW) / 2);
        let mut data = vec![0.0; n * nf];
        const BLOCK: usize = 32;
        data.par_chunks_mut(BLOCK * nf)
            .enumerate()
            .for_each(|(b, rows_out)| {
                // Grid g's window starts at g * per + top * cols + left of `grids`.
                let origins: Vec<usize> = (0..rows_out.len() / nf)
                    .map(|k| (b * BLOCK + k) * per + top * cols + left)
                    .collect();
                self.eval_origins(grids, cols, &origins, rows_out);
            });
        Ok(data)
    }

    /// Features of the centred window of every grid of a labelled grid dataset, with its labels,
    /// groups, chunks and these attribute names (parallel over grids). Pair it with `ds.sources` when
    /// writing a feature file.
    pub fn extract_dataset(&self, ds: &GridDataset) -> Result<Dataset> {
        let x = self.extract_grids(ds.rows, ds.cols, &ds.grids)?;
        let d = Dataset::new(x, self.len(), ds.labels.clone())?
            .with_groups(ds.groups.clone())?
            .with_chunks(ds.chunks.clone())?
            .with_feature_names(self.names.clone())?;
        Ok(d)
    }
}

fn check_fits(rows: usize, cols: usize, top: usize, left: usize) -> Result<()> {
    if top + WINDOW > rows || left + WINDOW > cols {
        return Err(FeatureError::Shape(format!(
            "a {WINDOW} x {WINDOW} window at row {top}, column {left} does not fit a {rows} x {cols} grid"
        )));
    }
    Ok(())
}

fn check_cells(grid: &HeightGrid) -> Result<()> {
    if grid.cells.len() != grid.rows * grid.cols {
        return Err(FeatureError::Shape(format!(
            "the grid has {} cells, expected {} x {} = {}",
            grid.cells.len(),
            grid.rows,
            grid.cols,
            grid.rows * grid.cols
        )));
    }
    Ok(())
}

/// The features of one built-in name (`haf`, `shaf`, `cf`, `dicf`, `bcf`; not `all`).
pub fn builtin(name: &str) -> Result<Vec<NamedFeature>> {
    Ok(match name {
        "haf" => parse_toml_defs(BUILTIN_HAF_TOML, "built-in haf.toml")?,
        "shaf" => parse_toml_defs(BUILTIN_SHAF_TOML, "built-in shaf.toml")?,
        "cf" => circle_family(Family::Cf),
        "dicf" => circle_family(Family::Dicf),
        "bcf" => circle_family(Family::Bcf),
        _ => {
            return Err(FeatureError::Spec {
                spec: name.into(),
                message: format!(
                    "no built-in set {name:?} (expected one of {})",
                    BUILTIN_NAMES.join(", ")
                ),
            })
        }
    })
}

/// Reads one definition file: `.toml` is the project's format, anything else Fischinger's.
pub fn read_definitions(path: &Path, opts: &SpecOptions) -> Result<Vec<NamedFeature>> {
    let text = std::fs::read_to_string(path).map_err(|e| FeatureError::io(path, e))?;
    let origin = path.display().to_string();
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        parse_toml_defs(&text, &origin)
    } else {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "defs".into());
        let stem: String = stem
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        parse_fischinger(
            &text,
            &origin,
            &stem,
            opts.haf_count,
            opts.haf_grasping_compat,
        )
    }
}

/// The definition files of a folder: `*.toml` and `*.txt`, sorted by name, hidden files skipped.
pub fn definition_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| FeatureError::io(dir, e))? {
        let entry = entry.map_err(|e| FeatureError::io(dir, e))?;
        let p = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let ext_ok = p
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml") || e.eq_ignore_ascii_case("txt"));
        if !name.starts_with('.') && p.is_file() && ext_ok {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

/// Parses a spec: a comma list of built-in names (`haf`, `shaf`, `cf`, `dicf`, `bcf`, `all` =
/// haf,shaf,cf,dicf,bcf), definition files and folders of definition files, concatenated in
/// order. A built-in name wins over a file of that name (write `./haf` for the file).
pub fn parse_spec(spec: &str, opts: &SpecOptions) -> Result<FeatureSet> {
    let mut features = Vec::new();
    let spec_err = |m: String| FeatureError::Spec {
        spec: spec.into(),
        message: m,
    };
    for part in spec.split(',').map(str::trim) {
        if part.is_empty() {
            return Err(spec_err(
                "an empty item (expected built-in names haf, shaf, cf, dicf, bcf, all, or \
                 definition files/folders, separated by commas)"
                    .into(),
            ));
        }
        match part {
            "all" => {
                for n in ["haf", "shaf", "cf", "dicf", "bcf"] {
                    features.extend(builtin(n)?);
                }
            }
            "haf" | "shaf" | "cf" | "dicf" | "bcf" => features.extend(builtin(part)?),
            _ => {
                let p = Path::new(part);
                if p.is_dir() {
                    let files = definition_files(p)?;
                    if files.is_empty() {
                        return Err(spec_err(format!(
                            "folder {part} holds no definition files (*.toml or *.txt)"
                        )));
                    }
                    for f in files {
                        features.extend(read_definitions(&f, opts)?);
                    }
                } else if p.is_file() {
                    features.extend(read_definitions(p, opts)?);
                } else {
                    return Err(spec_err(format!(
                        "{part:?} is neither a built-in set ({}) nor an existing file or folder",
                        BUILTIN_NAMES.join(", ")
                    )));
                }
            }
        }
    }
    FeatureSet::new(spec, features, opts.haf_grasping_compat)
}
