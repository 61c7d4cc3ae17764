//! Height grids: the topography of a patch of a point cloud.
//!
//! A [`HeightGrid`] has `rows x cols` cells of `resolution_m` metres, centred on the frame origin.
//! Row `i` comes from x, column `j` from y; a cell holds the highest z of its points.
//! [`IntegralImage`] answers rectangle sums in O(1), which is how every feature is computed.
//!
//! * [`GridConfig`] (size, resolution, [`Fill`] of empty cells) and [`build_grid`] /
//!   [`build_grid_transformed`] (the exact binning rule is in [`build`]);
//! * [`Flip`] mirrors of grids and clouds, and Fischinger's height "reproduction"
//!   ([`HeightGrid::heights_scaled`]);
//! * [`dataset`]: labelled grid datasets on disk (`grids.npy` + `index.csv` + `meta.json`) and
//!   the parallel batch that builds them from clouds;
//! * [`picture`]: height maps as PNG pictures with a colour scale;
//! * [`haf`]: haf_grasping's own 56 x 56 grid and `f32` integral image, for
//!   `--haf-grasping-compat`.
//!
//! ```
//! use topograsp_grid::{build_grid, Flip, GridConfig, HeightGrid, IntegralImage};
//! let cfg = GridConfig::default(); // 14 x 14 cells of 1 cm, empty cells = 0
//! cfg.validate().unwrap();
//! // x = 0.005 m is in row 7, y = -0.065 m in column 0.
//! let g = build_grid(&[[0.005, -0.065, 0.05], [0.005, -0.065, 0.02]], &cfg);
//! assert_eq!(g.get(7, 0), 0.05);
//! assert_eq!(g.flipped(Flip::MirrorJ).get(7, 13), 0.05);
//! let ii = IntegralImage::new(&g);
//! assert!((ii.rect_sum(0, 13, 0, 13) - 0.05).abs() < 1e-7);
//! let mut h = HeightGrid::zeros(14, 14, 0.01);
//! h.set(7, 0, 0.05);
//! assert_eq!(g, h);
//! ```

pub mod batch;
pub mod build;
pub mod config;
pub mod dataset;
mod error;
pub mod file;
pub mod flip;
pub mod haf;
pub mod integral;
pub mod picture;
pub mod turned;

pub use build::{build_grid, build_grid_into, build_grid_transformed, build_grid_turned_into};
pub use config::{Fill, GridConfig};
pub use error::{GridError, Result};
pub use flip::{reproductions, Flip};
pub use integral::IntegralImage;
pub use turned::{build_grid_turned_columns_into, TurnablePoints};

use serde::{Deserialize, Serialize};

/// A grid of heights (metres), row-major: `cells[i * cols + j]` is row `i` (from x), column `j`
/// (from y).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeightGrid {
    /// Number of rows (cells along x).
    pub rows: usize,
    /// Number of columns (cells along y).
    pub cols: usize,
    /// Cell edge length, metres.
    pub resolution_m: f64,
    /// Heights, row-major, `rows * cols` values.
    pub cells: Vec<f32>,
}

impl HeightGrid {
    /// A grid of zeros.
    pub fn zeros(rows: usize, cols: usize, resolution_m: f64) -> Self {
        Self {
            rows,
            cols,
            resolution_m,
            cells: vec![0.0; rows * cols],
        }
    }

    /// The height of cell (i, j).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f32 {
        self.cells[i * self.cols + j]
    }

    /// Sets the height of cell (i, j).
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, h: f32) {
        self.cells[i * self.cols + j] = h;
    }

    /// Row `i` as a slice.
    pub fn row(&self, i: usize) -> &[f32] {
        &self.cells[i * self.cols..(i + 1) * self.cols]
    }

    /// The `size_rows x size_cols` sub-grid whose top-left cell is (`top`, `left`), or `None`
    /// when it does not fit.
    pub fn window(
        &self,
        top: usize,
        left: usize,
        size_rows: usize,
        size_cols: usize,
    ) -> Option<HeightGrid> {
        if top + size_rows > self.rows || left + size_cols > self.cols {
            return None;
        }
        let mut out = HeightGrid::zeros(size_rows, size_cols, self.resolution_m);
        for i in 0..size_rows {
            let src =
                &self.cells[(top + i) * self.cols + left..(top + i) * self.cols + left + size_cols];
            out.cells[i * size_cols..(i + 1) * size_cols].copy_from_slice(src);
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_copies_the_right_cells() {
        let mut g = HeightGrid::zeros(4, 5, 0.01);
        for i in 0..4 {
            for j in 0..5 {
                g.set(i, j, (i * 10 + j) as f32);
            }
        }
        let w = g.window(1, 2, 2, 3).unwrap();
        assert_eq!(w.cells, vec![12.0, 13.0, 14.0, 22.0, 23.0, 24.0]);
        assert!(g.window(3, 0, 2, 1).is_none());
        assert_eq!(g.row(2), &[20.0, 21.0, 22.0, 23.0, 24.0]);
    }
}
