//! Clouds and frames: reading and writing PCD/PLY files, `table_from_camera` (thesis eq. 4.1)
//! and haf_grasping's grasp frame, on `(N, 3)` float32 arrays.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use topograsp_cloud::frames::{table_from_camera, GraspFrame};
use topograsp_cloud::pcd::{read_pcd_full, write_pcd, PcdEncoding};
use topograsp_cloud::ply::{write_ply, PlyFormat};
use topograsp_cloud::{read_cloud as read_any, Cloud, RigidTransform};

use crate::arrays::{out1, out2, out_points, points};
use crate::errors::{detached, value_err, Failure, OrFailure};

/// What `read_cloud` returns: points, points dropped, warnings, extra fields.
type Loaded<'py> = (
    Bound<'py, PyArray2<f32>>,
    usize,
    Vec<String>,
    Vec<(String, Bound<'py, PyArray2<f64>>)>,
);

fn is_pcd(path: &std::path::Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pcd"))
}

/// Reads a PCD or PLY file: its finite points, how many were dropped for a NaN or infinite
/// coordinate, the reader's warnings and (with `fields`, PCD only) every other field of the
/// kept points as an `(N, count)` float64 array.
#[pyfunction]
#[pyo3(signature = (path, fields=false))]
pub fn read_cloud(py: Python<'_>, path: PathBuf, fields: bool) -> PyResult<Loaded<'_>> {
    let with_fields = fields && is_pcd(&path);
    let (pts, dropped, warnings, extra) = detached(py, || {
        if with_fields {
            let (pcd, warnings) = read_pcd_full(&path).or_failure()?;
            let (cloud, dropped) = pcd.cloud();
            Ok((cloud.points, dropped, warnings, pcd.extra_fields()))
        } else {
            let l = read_any(&path).or_failure()?;
            Ok((l.cloud.points, l.dropped_non_finite, l.warnings, Vec::new()))
        }
    })?;
    let n = pts.len();
    let extra = extra
        .into_iter()
        .map(|(name, count, values)| Ok((name, out2(py, values, n, count)?)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((out_points(py, pts)?, dropped, warnings, extra))
}

/// Writes points as a PCD (`ascii`, `binary`, `binary_compressed`) or PLY (`ascii`,
/// `binary_little_endian`, `binary_big_endian`) file, by the extension, atomically.
#[pyfunction]
pub fn write_cloud(
    py: Python<'_>,
    path: PathBuf,
    points_xyz: PyReadonlyArray2<'_, f32>,
    encoding: &str,
) -> PyResult<()> {
    let cloud = Cloud::from_points(points(&points_xyz, "points")?);
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "pcd" => {
            let enc = PcdEncoding::ALL
                .into_iter()
                .find(|e| e.keyword() == encoding)
                .ok_or_else(|| {
                    value_err(format!(
                        "encoding {encoding:?}: a PCD file is ascii, binary or binary_compressed"
                    ))
                })?;
            detached(py, || write_pcd(&path, &cloud, enc).or_failure())
        }
        "ply" => {
            let fmt = PlyFormat::ALL
                .into_iter()
                .find(|f| f.keyword() == encoding)
                .ok_or_else(|| {
                    value_err(format!(
                        "encoding {encoding:?}: a PLY file is ascii, binary_little_endian or \
                         binary_big_endian"
                    ))
                })?;
            detached(py, || write_ply(&path, &cloud, fmt).or_failure())
        }
        other => Err(value_err(format!(
            "{}: unknown point cloud extension {other:?}: expected .pcd or .ply",
            path.display()
        ))),
    }
}

/// The 4 x 4 matrix of a rigid transform.
fn matrix4(t: &RigidTransform) -> Vec<f64> {
    let mut m = vec![0.0; 16];
    for i in 0..3 {
        for j in 0..3 {
            m[i * 4 + j] = t.rotation[i][j];
        }
        m[i * 4 + 3] = t.translation[i];
    }
    m[15] = 1.0;
    m
}

fn check_finite(values: &[f64], what: &str) -> PyResult<()> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(value_err(format!(
            "{what} = {values:?}: expected finite numbers"
        )));
    }
    Ok(())
}

/// The grasp frame of haf_grasping (see `topograsp_cloud::frames::GraspFrame`), checked.
pub fn grasp_frame(
    centre_m: [f64; 3],
    approach: [f64; 3],
    z_offset_m: f64,
    roll_rad: f64,
) -> PyResult<GraspFrame> {
    check_finite(&centre_m, "center")?;
    check_finite(&approach, "approach")?;
    check_finite(&[z_offset_m, roll_rad], "z_offset_m, roll")?;
    if approach.iter().all(|v| *v == 0.0) {
        return Err(value_err(
            "approach (0, 0, 0) has no direction (expected e.g. (0, 0, 1))",
        ));
    }
    Ok(GraspFrame {
        centre_m,
        approach,
        z_offset_m,
        roll_rad,
    })
}

fn camera(
    translation_m: [f64; 3],
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
) -> PyResult<RigidTransform> {
    check_finite(&translation_m, "translation_m")?;
    check_finite(
        &[roll_rad, pitch_rad, yaw_rad],
        "roll_rad, pitch_rad, yaw_rad",
    )?;
    Ok(table_from_camera(
        translation_m,
        roll_rad,
        pitch_rad,
        yaw_rad,
    ))
}

fn transformed<'py>(
    py: Python<'py>,
    pts: &PyReadonlyArray2<'_, f32>,
    t: RigidTransform,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let p = points(pts, "points")?;
    let moved = detached(py, || {
        Ok::<_, Failure>(Cloud::from_points(p).transformed(&t).points)
    })?;
    out_points(py, moved)
}

/// `p_table = Rz(yaw) Ry(pitch) Rx(roll) (p - d)` of every point (thesis eq. 4.1), computed in
/// float64 and rounded to float32 as the CLI's `grids --camera` does.
#[pyfunction]
pub fn points_table_from_camera<'py>(
    py: Python<'py>,
    points_xyz: PyReadonlyArray2<'_, f32>,
    translation_m: [f64; 3],
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let t = camera(translation_m, roll_rad, pitch_rad, yaw_rad)?;
    transformed(py, &points_xyz, t)
}

/// The 4 x 4 matrix of `table_from_camera`.
#[pyfunction]
pub fn table_from_camera_matrix(
    py: Python<'_>,
    translation_m: [f64; 3],
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let t = camera(translation_m, roll_rad, pitch_rad, yaw_rad)?;
    out2(py, matrix4(&t), 4, 4)
}

/// Every point in haf_grasping's grasp frame (minus the centre, the approach rotation, the lift,
/// the roll).
#[pyfunction]
pub fn points_in_grasp_frame<'py>(
    py: Python<'py>,
    points_xyz: PyReadonlyArray2<'_, f32>,
    centre_m: [f64; 3],
    approach: [f64; 3],
    z_offset_m: f64,
    roll_rad: f64,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let f = grasp_frame(centre_m, approach, z_offset_m, roll_rad)?;
    transformed(py, &points_xyz, f.grasp_from_input())
}

/// The 4 x 4 matrix from the input frame to the grasp frame.
#[pyfunction]
pub fn grasp_frame_matrix(
    py: Python<'_>,
    centre_m: [f64; 3],
    approach: [f64; 3],
    z_offset_m: f64,
    roll_rad: f64,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let f = grasp_frame(centre_m, approach, z_offset_m, roll_rad)?;
    out2(py, matrix4(&f.grasp_from_input()), 4, 4)
}

/// The approach angles (a about x, b about z), radians, of haf_grasping's grasp frame.
#[pyfunction]
pub fn approach_angles(py: Python<'_>, approach: [f64; 3]) -> PyResult<Bound<'_, PyArray1<f64>>> {
    let f = grasp_frame([0.0; 3], approach, 0.0, 0.0)?;
    let (a, b) = f.approach_angles_rad();
    Ok(out1(py, vec![a, b]))
}
