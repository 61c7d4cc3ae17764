//! Height grids of `(N, 3)` points, their mirrors, and grid datasets on disk (`grids.npy`,
//! `index.csv`, `meta.json`) as arrays.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::flip::flip_cells;
use topograsp_grid::{build_grid_transformed, Fill, Flip, GridConfig};

use crate::arrays::{check_len, cube, out1, out2, out3, points, vector};
use crate::cloud::grasp_frame;
use crate::errors::{detached, py_err, value_err, Failure, OrFailure};

/// The checked grid configuration.
pub fn grid_config(
    rows: usize,
    cols: usize,
    resolution_m: f64,
    fill: &str,
) -> PyResult<GridConfig> {
    let fill: Fill = fill.parse().map_err(py_err)?;
    let cfg = GridConfig {
        rows,
        cols,
        resolution_m,
        fill,
    };
    cfg.validate().map_err(py_err)?;
    Ok(cfg)
}

/// The height grid of `points` in haf_grasping's grasp frame (minus the centre, the approach
/// rotation, the lift, the roll), as `topograsp grid` builds it; points with a NaN or infinite
/// coordinate are left out, as the file readers leave them out.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn height_grid<'py>(
    py: Python<'py>,
    points_xyz: PyReadonlyArray2<'_, f32>,
    rows: usize,
    cols: usize,
    resolution_m: f64,
    fill: &str,
    centre_m: [f64; 3],
    approach: [f64; 3],
    z_offset_m: f64,
    roll_rad: f64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let cfg = grid_config(rows, cols, resolution_m, fill)?;
    let frame = grasp_frame(centre_m, approach, z_offset_m, roll_rad)?;
    let mut p = points(&points_xyz, "points")?;
    let g = detached(py, || {
        p.retain(|q| q.iter().all(|v| v.is_finite()));
        Ok::<_, Failure>(build_grid_transformed(&p, &frame.grasp_from_input(), &cfg))
    })?;
    out2(py, g.cells, g.rows, g.cols)
}

fn flip_of(name: &str) -> PyResult<Flip> {
    name.parse().map_err(py_err)
}

/// Mirrors of `(n, rows, cols)` grids: `mirror_j` maps column j to cols - 1 - j, `mirror_i`
/// row i to rows - 1 - i, `both` does both, `none` nothing.
#[pyfunction]
pub fn flip_grids<'py>(
    py: Python<'py>,
    grids: PyReadonlyArray3<'_, f32>,
    flip: &str,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let f = flip_of(flip)?;
    let (src, shape) = cube(&grids, "grids")?;
    let per = shape[1] * shape[2];
    let mut dst = vec![0.0; src.len()];
    if per > 0 {
        for (s, d) in src.chunks_exact(per).zip(dst.chunks_exact_mut(per)) {
            flip_cells(s, shape[1], shape[2], f, d);
        }
    }
    out3(py, dst, shape)
}

/// Points mirrored about the frame origin (`mirror_i`: x -> -x, `mirror_j`: y -> -y).
#[pyfunction]
pub fn flip_points<'py>(
    py: Python<'py>,
    points_xyz: PyReadonlyArray2<'_, f32>,
    flip: &str,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let f = flip_of(flip)?;
    let p = points(&points_xyz, "points")?;
    crate::arrays::out_points(py, p.into_iter().map(|q| f.apply_point(q)).collect())
}

/// What `read_grid_dataset` returns.
type DatasetParts<'py> = (
    Bound<'py, PyArray3<f32>>,
    f64,
    Bound<'py, PyArray1<i8>>,
    Bound<'py, PyArray1<u64>>,
    Option<Bound<'py, PyArray1<u8>>>,
    Vec<String>,
    Vec<String>,
    Option<String>,
);

/// Reads a grid dataset folder: grids `(n, rows, cols)`, resolution, labels, groups, chunks
/// (or `None`), sources, flips and the fill recorded in `meta.json` (or `None`).
#[pyfunction]
pub fn read_grid_dataset(py: Python<'_>, dir: PathBuf) -> PyResult<DatasetParts<'_>> {
    let (ds, fill) = detached(py, || {
        let meta = GridDataset::read_meta(&dir).or_failure()?;
        let ds = GridDataset::read(&dir).or_failure()?;
        Ok((ds, meta.fill.map(|f| f.to_string())))
    })?;
    let shape = [ds.len(), ds.rows, ds.cols];
    Ok((
        out3(py, ds.grids, shape)?,
        ds.resolution_m,
        out1(py, ds.labels),
        out1(py, ds.groups),
        ds.chunks.map(|c| out1(py, c)),
        ds.sources,
        ds.flips.iter().map(|f| f.name().to_string()).collect(),
        fill,
    ))
}

/// Writes a grid dataset folder (format 2), each file atomically, `meta.json` last.
#[pyfunction]
#[pyo3(signature = (dir, grids, resolution_m, labels, groups, chunks, sources, flips, fill=None))]
#[allow(clippy::too_many_arguments)]
pub fn write_grid_dataset(
    py: Python<'_>,
    dir: PathBuf,
    grids: PyReadonlyArray3<'_, f32>,
    resolution_m: f64,
    labels: PyReadonlyArray1<'_, i8>,
    groups: PyReadonlyArray1<'_, u64>,
    chunks: Option<PyReadonlyArray1<'_, u8>>,
    sources: Vec<String>,
    flips: Vec<String>,
    fill: Option<&str>,
) -> PyResult<()> {
    let (cells, shape) = cube(&grids, "grids")?;
    let n = shape[0];
    let labels = vector(&labels, "labels")?;
    check_len(labels.len(), n, "labels")?;
    let groups = vector(&groups, "groups")?;
    check_len(groups.len(), n, "groups")?;
    let chunks = chunks.map(|c| vector(&c, "chunks")).transpose()?;
    if let Some(c) = &chunks {
        check_len(c.len(), n, "chunks")?;
    }
    check_len(sources.len(), n, "sources")?;
    check_len(flips.len(), n, "flips")?;
    let flips = flips
        .iter()
        .map(|f| flip_of(f))
        .collect::<PyResult<Vec<_>>>()?;
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(value_err(format!(
            "resolution_m = {resolution_m}: expected a finite number of metres > 0"
        )));
    }
    let fill = fill
        .map(|f| f.parse::<Fill>().map_err(py_err))
        .transpose()?;
    let ds = GridDataset {
        rows: shape[1],
        cols: shape[2],
        resolution_m,
        grids: cells,
        labels,
        groups,
        chunks,
        sources,
        flips,
    };
    detached(py, || ds.write_with_fill(&dir, fill).or_failure())
}
