//! `topograsp._native`: the binding of topograsp's library crates for Python.
//!
//! This crate only converts: numpy arrays and Python values in, the library's calls with the
//! GIL released, numpy arrays, JSON texts (parsed into dataclasses by the pure-Python package
//! `topograsp`) and Python exceptions out. Every piece of logic lives in the library crates,
//! shared with the CLI and the web app. The public API is the `topograsp` package; this module
//! is its engine room.

mod arrays;
mod cloud;
mod errors;
mod features;
mod grid;
mod learn;
mod pipeline;
mod planner;
mod synth;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(cloud::read_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::write_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::points_table_from_camera, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::table_from_camera_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::points_in_grasp_frame, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::grasp_frame_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(cloud::approach_angles, m)?)?;
    m.add_function(wrap_pyfunction!(grid::height_grid, m)?)?;
    m.add_function(wrap_pyfunction!(grid::flip_grids, m)?)?;
    m.add_function(wrap_pyfunction!(grid::flip_points, m)?)?;
    m.add_function(wrap_pyfunction!(grid::read_grid_dataset, m)?)?;
    m.add_function(wrap_pyfunction!(grid::write_grid_dataset, m)?)?;
    m.add_class::<features::FeatureSet>()?;
    m.add_function(wrap_pyfunction!(features::generate_haf, m)?)?;
    m.add_class::<learn::Model>()?;
    m.add_function(wrap_pyfunction!(learn::learners_json, m)?)?;
    m.add_function(wrap_pyfunction!(learn::learner_has_proba, m)?)?;
    m.add_function(wrap_pyfunction!(learn::metrics_json, m)?)?;
    m.add_function(wrap_pyfunction!(learn::cross_validate_json, m)?)?;
    m.add_function(wrap_pyfunction!(learn::mcnemar, m)?)?;
    m.add_function(wrap_pyfunction!(learn::five_by_two_cv, m)?)?;
    m.add_class::<synth::SceneStream>()?;
    m.add_function(wrap_pyfunction!(pipeline::example_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::check_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::json_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::run_stage_shard, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::merge_experiment, m)?)?;
    m.add_class::<planner::Planner>()?;
    m.add_function(wrap_pyfunction!(planner::planner_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(debug_panic, m)?)?;
    Ok(())
}

/// Panics inside a detached call (the tests check that it becomes a RuntimeError).
#[pyfunction]
fn debug_panic(py: Python<'_>) -> PyResult<()> {
    errors::detached(py, || -> Result<(), errors::Failure> {
        panic!("debug_panic was called");
    })
}
