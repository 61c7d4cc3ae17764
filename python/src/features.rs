//! Feature sets (HAF, SHAF, CF, DICF, BCF) on numpy grids, and HAF generation.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use topograsp_features::generate::{generate_hafs, GenerateConfig};
use topograsp_features::tomldefs::to_toml;
use topograsp_features::{parse_spec, FeatureSet as Set, SpecOptions, WINDOW};
use topograsp_grid::HeightGrid;

use crate::arrays::{check_len, cube, matrix, out1, out2, out3, vector};
use crate::errors::{detached, value_err, Failure, OrFailure};

/// A feature set: named attributes of a 14 x 14 window, compiled for fast extraction.
#[pyclass(frozen, module = "topograsp._native", name = "FeatureSet")]
pub struct FeatureSet {
    pub set: Arc<Set>,
    haf_count: usize,
}

/// The first cell that is not a finite height, as the CLI's message.
fn check_cells(cells: &[f32], rows: usize, cols: usize, what: &str) -> Result<(), Failure> {
    if let Some(k) = cells.iter().position(|v| !v.is_finite()) {
        let per = (rows * cols).max(1);
        let (g, c) = (k / per, k % per);
        return Err(Failure::value(format!(
            "{what} {g}: cell row {}, column {} is {}; features need a finite height in every \
             cell (make the grids with fill \"zero\", \"min\" or a height)",
            c / cols.max(1),
            c % cols.max(1),
            cells[k]
        )));
    }
    Ok(())
}

fn check_window(rows: usize, cols: usize) -> PyResult<()> {
    if rows < WINDOW || cols < WINDOW {
        return Err(value_err(format!(
            "a {rows} x {cols} grid is smaller than the {WINDOW} x {WINDOW} window"
        )));
    }
    Ok(())
}

#[pymethods]
impl FeatureSet {
    /// A set from a spec: a comma list of built-in sets (haf, shaf, cf, dicf, bcf, all) and
    /// definition files (*.toml, or Fischinger's Features.txt format) or folders of them.
    #[new]
    #[pyo3(signature = (spec, haf_count=302, haf_grasping_compat=false))]
    fn new(spec: &str, haf_count: usize, haf_grasping_compat: bool) -> PyResult<Self> {
        let opts = SpecOptions {
            haf_count,
            haf_grasping_compat,
        };
        let set = parse_spec(spec, &opts).map_err(crate::errors::py_err)?;
        Ok(FeatureSet {
            set: Arc::new(set),
            haf_count,
        })
    }

    /// The attribute names, in column order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.set.names().to_vec()
    }

    /// The spec the set was made from.
    #[getter]
    fn spec(&self) -> String {
        self.set.spec().to_string()
    }

    /// How many leading lines of a Fischinger file are HAF.
    #[getter]
    fn haf_count(&self) -> usize {
        self.haf_count
    }

    /// Whether haf_grasping's arithmetic is on.
    #[getter]
    fn haf_grasping_compat(&self) -> bool {
        self.set.haf_grasping_compat()
    }

    /// Attributes per family, in family order: `[("haf", 302), ...]`.
    #[getter]
    fn families(&self) -> Vec<(String, usize)> {
        self.set
            .family_counts()
            .into_iter()
            .map(|(f, n)| (f.name().to_string(), n))
            .collect()
    }

    fn __len__(&self) -> usize {
        self.set.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "FeatureSet({:?}, {} features)",
            self.set.spec(),
            self.set.len()
        )
    }

    /// Features of the centred 14 x 14 window of each of `(n, rows, cols)` grids: `(n, d)`.
    fn extract<'py>(
        &self,
        py: Python<'py>,
        grids: PyReadonlyArray3<'_, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (cells, [n, rows, cols]) = cube(&grids, "grids")?;
        check_window(rows, cols)?;
        let set = self.set.clone();
        let x = detached(py, || {
            check_cells(&cells, rows, cols, "grid")?;
            set.extract_grids(rows, cols, &cells).or_failure()
        })?;
        out2(py, x, n, set.len())
    }

    /// Features of every 14 x 14 window of one grid: `(rows - 13, cols - 13, d)`; entry
    /// `[t, l]` is the window whose top-left cell is (t, l).
    fn extract_windows<'py>(
        &self,
        py: Python<'py>,
        grid: PyReadonlyArray2<'_, f32>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (cells, rows, cols) = matrix(&grid, "grid")?;
        check_window(rows, cols)?;
        let set = self.set.clone();
        let w = detached(py, || {
            check_cells(&cells, rows, cols, "grid")?;
            let g = HeightGrid {
                rows,
                cols,
                resolution_m: 0.01,
                cells,
            };
            set.extract_all_windows(&g).or_failure()
        })?;
        out3(py, w.data, [w.n_top, w.n_left, w.n_features])
    }

    /// Features of the 14 x 14 window at top-left cell (`top`, `left`) of one grid: `(d,)`.
    fn extract_at<'py>(
        &self,
        py: Python<'py>,
        grid: PyReadonlyArray2<'_, f32>,
        top: usize,
        left: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (cells, rows, cols) = matrix(&grid, "grid")?;
        if top + WINDOW > rows || left + WINDOW > cols {
            return Err(value_err(format!(
                "window at ({top}, {left}): the 14 x 14 window does not fit the {rows} x {cols} \
                 grid (expected top <= {}, left <= {})",
                rows.saturating_sub(WINDOW),
                cols.saturating_sub(WINDOW)
            )));
        }
        check_cells(&cells, rows, cols, "grid").map_err(PyErr::from)?;
        let g = HeightGrid {
            rows,
            cols,
            resolution_m: 0.01,
            cells,
        };
        let mut out = vec![0.0; self.set.len()];
        self.set
            .extract_grid_window(&g, top, left, &mut out)
            .map_err(crate::errors::py_err)?;
        Ok(out1(py, out))
    }

    /// The definitions in topograsp's TOML format (readable back as a spec file).
    #[pyo3(signature = (description="feature definitions written by the topograsp Python package"))]
    fn to_toml(&self, description: &str) -> String {
        to_toml(self.set.features(), description)
    }
}

/// HAF generation (`topograsp features generate`): the best `count` of ~70,000 symmetric HAF
/// candidates by F-score on the centred windows of labelled grids, without near-duplicates.
/// Returns the set, the F-scores, the number of candidates and of near-duplicates skipped.
#[pyfunction]
pub fn generate_haf<'py>(
    py: Python<'py>,
    grids: PyReadonlyArray3<'_, f32>,
    labels: PyReadonlyArray1<'_, i8>,
    count: usize,
    max_corr: f64,
) -> PyResult<(FeatureSet, Bound<'py, PyArray1<f64>>, usize, usize)> {
    let (cells, [n, rows, cols]) = cube(&grids, "grids")?;
    let labels = vector(&labels, "labels")?;
    check_len(labels.len(), n, "labels")?;
    if !(max_corr > 0.0 && max_corr <= 1.0) {
        return Err(value_err(format!(
            "max_corr = {max_corr}: expected a number in (0, 1]"
        )));
    }
    let cfg = GenerateConfig {
        count,
        max_abs_corr: max_corr,
        ..GenerateConfig::default()
    };
    let g = detached(py, || {
        check_cells(&cells, rows, cols, "grid")?;
        generate_hafs(rows, cols, &cells, &labels, &cfg).or_failure()
    })?;
    let set = Set::new("generated", g.features, false).map_err(crate::errors::py_err)?;
    Ok((
        FeatureSet {
            set: Arc::new(set),
            haf_count: 302,
        },
        out1(py, g.fscores),
        g.n_candidates,
        g.n_skipped_correlated,
    ))
}
