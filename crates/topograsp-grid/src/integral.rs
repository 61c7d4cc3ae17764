//! Summed-area table over a height grid, in `f64` so that sums of many `f32` heights stay exact
//! enough for feature values.

use crate::HeightGrid;

/// `s[(i + 1) * (cols + 1) + (j + 1)]` = sum of cells (0..=i, 0..=j); the first row and column are 0.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegralImage {
    /// Rows of the source grid.
    pub rows: usize,
    /// Columns of the source grid.
    pub cols: usize,
    /// `(rows + 1) * (cols + 1)` prefix sums.
    pub sums: Vec<f64>,
}

impl IntegralImage {
    /// Builds the table of `grid`.
    pub fn new(grid: &HeightGrid) -> Self {
        let mut ii = IntegralImage {
            rows: 0,
            cols: 0,
            sums: Vec::new(),
        };
        ii.rebuild(grid);
        ii
    }

    /// Rebuilds the table in place for `grid`, reusing the buffer.
    pub fn rebuild(&mut self, grid: &HeightGrid) {
        let (r, c) = (grid.rows, grid.cols);
        let w = c + 1;
        self.rows = r;
        self.cols = c;
        self.sums.clear();
        self.sums.resize((r + 1) * w, 0.0);
        for i in 0..r {
            let mut row_sum = 0.0f64;
            for j in 0..c {
                row_sum += grid.cells[i * c + j] as f64;
                self.sums[(i + 1) * w + j + 1] = self.sums[i * w + j + 1] + row_sum;
            }
        }
    }

    /// Sum of rows `x1..=x2`, columns `y1..=y2` (inclusive). Requires `x1 <= x2 < rows` and
    /// `y1 <= y2 < cols`.
    #[inline]
    pub fn rect_sum(&self, x1: usize, x2: usize, y1: usize, y2: usize) -> f64 {
        let w = self.cols + 1;
        let s = &self.sums;
        s[(x2 + 1) * w + y2 + 1] - s[x1 * w + y2 + 1] - s[(x2 + 1) * w + y1] + s[x1 * w + y1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_sums_match_plain_sums() {
        let mut g = HeightGrid::zeros(5, 7, 0.01);
        for (k, v) in g.cells.iter_mut().enumerate() {
            *v = ((k * 7919) % 13) as f32 * 0.25;
        }
        let ii = IntegralImage::new(&g);
        for x1 in 0..5 {
            for x2 in x1..5 {
                for y1 in 0..7 {
                    for y2 in y1..7 {
                        let mut plain = 0.0f64;
                        for i in x1..=x2 {
                            for j in y1..=y2 {
                                plain += g.get(i, j) as f64;
                            }
                        }
                        assert_eq!(ii.rect_sum(x1, x2, y1, y2), plain);
                    }
                }
            }
        }
    }
}
