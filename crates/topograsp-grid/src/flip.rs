//! Data augmentation: mirrored grids and clouds (the thesis's section 3.2) and Fischinger's
//! "reproduction" by scaling heights (the thesis's Table 4.4 experiment).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use topograsp_cloud::Cloud;

use crate::{GridError, HeightGrid};

/// A mirror of a grid (or of a cloud about the frame origin).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(into = "String", try_from = "String")]
pub enum Flip {
    /// Unchanged.
    #[default]
    None,
    /// Column `j` -> `cols - 1 - j`; for a cloud, `y -> -y`.
    MirrorJ,
    /// Row `i` -> `rows - 1 - i`; for a cloud, `x -> -x`.
    MirrorI,
    /// Both mirrors (a half turn); for a cloud, `(x, y) -> (-x, -y)`.
    Both,
}

impl Flip {
    /// All four, in the order datasets store them: none, mirror j, mirror i, both.
    pub const ALL: [Flip; 4] = [Flip::None, Flip::MirrorJ, Flip::MirrorI, Flip::Both];

    /// The name used in `index.csv`: `none`, `mirror_j`, `mirror_i`, `both`.
    pub fn name(self) -> &'static str {
        match self {
            Flip::None => "none",
            Flip::MirrorJ => "mirror_j",
            Flip::MirrorI => "mirror_i",
            Flip::Both => "both",
        }
    }

    fn mirrors(self) -> (bool, bool) {
        match self {
            Flip::None => (false, false),
            Flip::MirrorJ => (false, true),
            Flip::MirrorI => (true, false),
            Flip::Both => (true, true),
        }
    }

    /// The point mirrored about the frame origin (x for [`Flip::MirrorI`], y for
    /// [`Flip::MirrorJ`]); z is unchanged.
    #[inline]
    pub fn apply_point(self, p: [f32; 3]) -> [f32; 3] {
        let (mi, mj) = self.mirrors();
        [
            if mi { -p[0] } else { p[0] },
            if mj { -p[1] } else { p[1] },
            p[2],
        ]
    }

    /// The cloud mirrored about the frame origin (the scene centre of a table-frame cloud).
    /// Its grid equals the mirrored grid of the original, except for points exactly on an
    /// inner cell border (those go to the higher cell both times).
    pub fn apply_cloud(self, cloud: &Cloud) -> Cloud {
        Cloud::from_points(cloud.points.iter().map(|&p| self.apply_point(p)).collect())
    }
}

impl fmt::Display for Flip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Flip {
    type Err = GridError;
    fn from_str(s: &str) -> Result<Self, GridError> {
        Flip::ALL
            .into_iter()
            .find(|f| f.name() == s.trim())
            .ok_or_else(|| {
                GridError::Parse(format!(
                    "flip {s:?}: expected none, mirror_j, mirror_i or both"
                ))
            })
    }
}

impl From<Flip> for String {
    fn from(f: Flip) -> String {
        f.name().to_string()
    }
}

impl TryFrom<String> for Flip {
    type Error = GridError;
    fn try_from(s: String) -> Result<Self, GridError> {
        s.parse()
    }
}

impl HeightGrid {
    /// The grid mirrored: [`Flip::MirrorJ`] maps column `j` to `cols - 1 - j`,
    /// [`Flip::MirrorI`] row `i` to `rows - 1 - i`.
    pub fn flipped(&self, flip: Flip) -> HeightGrid {
        let mut out = self.clone();
        flip_cells(&self.cells, self.rows, self.cols, flip, &mut out.cells);
        out
    }

    /// Fischinger's reproduction: every height above `table_m` is moved to
    /// `table_m + factor * (h - table_m)`; cells at or below the table (and NaN cells) are kept.
    /// `factor` 1 gives the grid unchanged.
    pub fn heights_scaled(&self, table_m: f32, factor: f32) -> HeightGrid {
        let mut out = self.clone();
        for h in &mut out.cells {
            if *h > table_m {
                *h = table_m + factor * (*h - table_m);
            }
        }
        out
    }
}

/// Writes the mirrored `rows x cols` cells of `src` into `dst` (same length).
pub fn flip_cells(src: &[f32], rows: usize, cols: usize, flip: Flip, dst: &mut [f32]) {
    let (mi, mj) = flip.mirrors();
    for i in 0..rows {
        let si = if mi { rows - 1 - i } else { i };
        let s = &src[si * cols..(si + 1) * cols];
        let d = &mut dst[i * cols..(i + 1) * cols];
        if mj {
            for (dv, sv) in d.iter_mut().zip(s.iter().rev()) {
                *dv = *sv;
            }
        } else {
            d.copy_from_slice(s);
        }
    }
}

/// The grid and its reproductions, one per factor (see [`HeightGrid::heights_scaled`]).
pub fn reproductions(grid: &HeightGrid, table_m: f32, factors: &[f32]) -> Vec<HeightGrid> {
    factors
        .iter()
        .map(|&f| grid.heights_scaled(table_m, f))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{build_grid, GridConfig};

    fn numbered(rows: usize, cols: usize) -> HeightGrid {
        let mut g = HeightGrid::zeros(rows, cols, 0.01);
        for i in 0..rows {
            for j in 0..cols {
                g.set(i, j, (10 * i + j) as f32);
            }
        }
        g
    }

    #[test]
    fn grid_flips_by_hand() {
        let g = numbered(2, 3);
        assert_eq!(g.flipped(Flip::None).cells, vec![0., 1., 2., 10., 11., 12.]);
        assert_eq!(
            g.flipped(Flip::MirrorJ).cells,
            vec![2., 1., 0., 12., 11., 10.]
        );
        assert_eq!(
            g.flipped(Flip::MirrorI).cells,
            vec![10., 11., 12., 0., 1., 2.]
        );
        assert_eq!(g.flipped(Flip::Both).cells, vec![12., 11., 10., 2., 1., 0.]);
        for f in Flip::ALL {
            assert_eq!(g.flipped(f).flipped(f), g);
        }
        assert_eq!(
            g.flipped(Flip::MirrorI).flipped(Flip::MirrorJ),
            g.flipped(Flip::Both)
        );
    }

    #[test]
    fn flipped_cloud_gives_flipped_grid_off_borders() {
        // Points at cell centres and random-ish offsets, none on a border (0.25 m cells).
        let cfg = GridConfig::square(6, 0.25);
        let mut pts = Vec::new();
        for k in 0..200u32 {
            let x = ((k * 37) % 149) as f32 / 149.0 * 1.4 - 0.7;
            let y = ((k * 91) % 151) as f32 / 151.0 * 1.4 - 0.7;
            pts.push([x + 0.0013, y - 0.0021, (k % 17) as f32 * 0.01]);
        }
        let cloud = Cloud::from_points(pts);
        let g = build_grid(&cloud.points, &cfg);
        for f in Flip::ALL {
            let from_cloud = build_grid(&f.apply_cloud(&cloud).points, &cfg);
            assert_eq!(from_cloud, g.flipped(f), "{f}");
        }
    }

    #[test]
    fn points_on_borders_are_the_documented_exception() {
        // y = 0.25 is the border of columns 2|3 of a 4-column grid: the point goes to column 3;
        // mirrored (y = -0.25) it goes to column 1 (the higher cell again), not to column 0.
        let cfg = GridConfig::square(4, 0.25);
        let cloud = Cloud::from_points(vec![[0.1, 0.25, 1.0]]);
        let g = build_grid(&cloud.points, &cfg);
        assert_eq!(g.get(2, 3), 1.0);
        let m = build_grid(&Flip::MirrorJ.apply_cloud(&cloud).points, &cfg);
        assert_eq!(m.get(2, 1), 1.0);
        assert_eq!(g.flipped(Flip::MirrorJ).get(2, 0), 1.0);
    }

    #[test]
    fn names_round_trip() {
        for f in Flip::ALL {
            assert_eq!(f.name().parse::<Flip>().unwrap(), f);
        }
        let e = "left".parse::<Flip>().unwrap_err().to_string();
        assert!(
            e.contains("expected none, mirror_j, mirror_i or both"),
            "{e}"
        );
        assert_eq!(Flip::Both.apply_point([1.0, -2.0, 3.0]), [-1.0, 2.0, 3.0]);
    }

    #[test]
    fn reproduction_scales_only_heights_above_the_table() {
        let mut g = HeightGrid::zeros(1, 4, 0.01);
        g.cells = vec![0.0, 0.1, -0.05, f32::NAN];
        let r = g.heights_scaled(0.0, 1.5);
        assert_eq!(r.cells[..3], [0.0, 0.15, -0.05]);
        assert!(r.cells[3].is_nan());
        // Relative to a table at 0.15 m (haf_grasping's z offset): 0.25 -> 0.15 + 0.5 * 0.1.
        let mut g = HeightGrid::zeros(1, 2, 0.01);
        g.cells = vec![0.25, 0.1];
        let r = reproductions(&g, 0.15, &[0.5, 1.0]);
        assert!((r[0].cells[0] - 0.2).abs() < 1e-7);
        assert_eq!(r[0].cells[1], 0.1);
        assert_eq!(r[1], g);
    }
}
