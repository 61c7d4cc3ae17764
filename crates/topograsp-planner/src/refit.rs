//! The refit of a chosen grasp (`PlannerConfig::centre_on_object`): slide it across the
//! closing line to the middle of the object's extent there.
//!
//! A patch classifier says whether the centre of a 14 x 14 cm window is a good place to close,
//! not where along a long object to close: on a 25 cm box every window along it looks alike,
//! and the best-scored one is often near an end, where the closing line passes far from the
//! centre of mass and the object turns out of the fingers. The refit is model-agnostic and
//! cheap (it runs for the few grasps the search returns, not per window): on the roll's grid,
//! the columns (across the closing line) whose cells between the fingers stand on the object
//! form a run through the centre (ending where the column's top jumps by more than
//! [`RUN_STEP_M`], the seam between touching objects); the window is moved to the run's middle (at most
//! [`MAX_SHIFT_CELLS`] = 14 cells away) and the fingers are fitted there again. When the
//! moved window gives no grasp (the object is not bounded there along the closing line, or
//! too wide) the grasp stays where the search found it.

use std::ops::Range;

use topograsp_features::WINDOW;
use topograsp_grid::HeightGrid;

/// The farthest the refit moves a window, cells (a window's side).
pub const MAX_SHIFT_CELLS: usize = WINDOW;

/// The largest jump, metres, between the tops of neighbouring columns of one object run: where
/// two objects touch, their tops differ, and a run through both would put the middle on the
/// seam. Chosen on validation tables (`bench grasps --seed 1001`, not the reported preset):
/// 3, 5, 7.5, 10 and 15 mm gave success@1 72.5, 72.3, 71.4, 71.2 and 70.7 %; 5 mm is the
/// largest step within noise of the best, about the simulated Kinect's depth noise at 1 m.
pub const RUN_STEP_M: f32 = 0.005;

/// The column corner the window centred on corner (`i`, `j`) should move to: the middle of
/// the object's run across the closing line, or `None` when that is `j` itself, no object run
/// is found, or the moved window would leave the grid. The fingers stand in rows `lo` and
/// `hi` (the object between them) and `base` is the window's lowest height, as the finger
/// fitting found them; `min_height_m` is the fitted opening's object threshold.
pub(crate) fn centred_column(
    g: &HeightGrid,
    j: usize,
    fit: (usize, usize, f32),
    min_height_m: f64,
) -> Option<usize> {
    centred_run(g, j, fit, min_height_m).0
}

/// [`centred_column`], and the columns it read (only in the rows between the fingers): the
/// answer depends on the cells of those columns alone, so the search may take it from a grid
/// that is right there only (`crate::fingers::chosen_grasp`).
pub(crate) fn centred_run(
    g: &HeightGrid,
    j: usize,
    (lo, hi, base): (usize, usize, f32),
    min_height_m: f64,
) -> (Option<usize>, Range<usize>) {
    let half = WINDOW / 2;
    // a column is on the object when a cell of it between the fingers is
    let object = |b: usize| -> bool {
        (lo + 1..hi).any(|a| (g.get(a, b) as f64) > base as f64 + min_height_m)
    };
    // the column's top between the fingers: the run stops where it jumps, since touching
    // objects of different heights meet there
    let top = |b: usize| -> f32 {
        (lo + 1..hi)
            .map(|a| g.get(a, b))
            .fold(f32::NEG_INFINITY, f32::max)
    };
    let same = |b: usize, next: usize| object(next) && (top(next) - top(b)).abs() <= RUN_STEP_M;
    let Some(start) = [j - 1, j].into_iter().find(|&b| object(b)) else {
        return (None, j - 1..j + 1);
    };
    let mut first = start;
    while first > 0 && same(first, first - 1) {
        first -= 1;
    }
    let mut last = start;
    while last + 1 < g.cols && same(last, last + 1) {
        last += 1;
    }
    // each walk read one column beyond the run (unless at the grid's edge)
    let read = first.saturating_sub(1).min(j - 1)..(last + 2).min(g.cols).max(j + 1);
    // the run's middle as a cell corner: columns first..=last span corners first..last + 1
    let mid2 = first + last + 1; // twice the middle corner
    let target = mid2 / 2 + (mid2 % 2) * usize::from(j > mid2 / 2); // round towards j
    let target = target.clamp(j.saturating_sub(MAX_SHIFT_CELLS), j + MAX_SHIFT_CELLS);
    if target == j || target < half || target + half > g.cols {
        return (None, read);
    }
    (Some(target), read)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 x 40 grid with a box of height 0.05 on rows `rows`, columns `cols` (inclusive).
    fn grid(rows: (usize, usize), cols: (usize, usize)) -> HeightGrid {
        let mut g = HeightGrid::zeros(40, 40, 0.01);
        for a in rows.0..=rows.1 {
            for b in cols.0..=cols.1 {
                g.set(a, b, 0.05);
            }
        }
        g
    }

    /// The refit of the window centred on corner column `j`, the fingers in rows 15 and 22
    /// (around the boxes' rows 16..=21) over a table at height 0.
    fn centred(g: &HeightGrid, j: usize) -> Option<usize> {
        centred_column(g, j, (15, 22, 0.0), 0.01)
    }

    #[test]
    fn a_long_box_is_grasped_in_its_middle() {
        // 6 cm along the closing line (rows 16..=21), 24 cm across it (columns 8..=31)
        let g = grid((16, 21), (8, 31));
        // centred on corner column 12 (near the left end): the middle corner is 20
        assert_eq!(centred(&g, 12), Some(20));
        // corners 8 + 32 = 40: the middle is corner 20; from 26 it moves 6 left
        assert_eq!(centred(&g, 26), Some(20));
        // already in the middle: nothing to do
        assert_eq!(centred(&g, 20), None);
    }

    #[test]
    fn odd_runs_round_towards_the_start_and_shifts_are_bounded() {
        // columns 10..=20: corners 10..21, middle 15.5, rounded towards the start
        let g = grid((16, 21), (10, 20));
        assert_eq!(centred(&g, 12), Some(15));
        assert_eq!(centred(&g, 19), Some(16));
        // a 38-cell box: from corner 7 the middle (20) is 13 away, within the bound
        let g = grid((16, 21), (1, 38));
        assert_eq!(centred(&g, 7), Some(20));
        // on a 40-column grid full of box the middle (20) is 13 away from 7; from 21 it is 1
        let g = grid((16, 21), (0, 39));
        assert_eq!(centred(&g, 21), Some(20));
    }

    #[test]
    fn the_run_stops_where_a_touching_object_is_taller() {
        // a 5 cm box on columns 8..=19 touching an 8 cm box on columns 20..=31
        let mut g = grid((16, 21), (8, 31));
        for a in 16..=21 {
            for b in 20..=31 {
                g.set(a, b, 0.08);
            }
        }
        // from corner 12 the run is columns 8..=19 (corners 8..20): its middle is corner 14
        assert_eq!(centred(&g, 12), Some(14));
        // from corner 28, columns 20..=31: the middle is corner 26
        assert_eq!(centred(&g, 28), Some(26));
        // a jump of 5 mm is still one object (e.g. a sloped top); 6 mm is not
        let mut g = grid((16, 21), (8, 31));
        for a in 16..=21 {
            for b in 20..=31 {
                g.set(a, b, 0.055);
            }
        }
        assert_eq!(centred(&g, 12), Some(20));
        for a in 16..=21 {
            for b in 20..=31 {
                g.set(a, b, 0.056);
            }
        }
        assert_eq!(centred(&g, 12), Some(14));
    }

    #[test]
    fn the_run_reports_the_columns_it_read() {
        // the long box, columns 8..=31: both walks read one column beyond it
        let g = grid((16, 21), (8, 31));
        assert_eq!(centred_run(&g, 12, (15, 22, 0.0), 0.01), (Some(20), 7..33));
        // a box up to the grid's left edge: nothing read left of column 0
        let g = grid((16, 21), (0, 7));
        assert_eq!(centred_run(&g, 7, (15, 22, 0.0), 0.01), (None, 0..9));
        // up to the right edge (columns 30..=39), from corner 33: the middle is corner 35
        let g = grid((16, 21), (30, 39));
        assert_eq!(centred_run(&g, 33, (15, 22, 0.0), 0.01), (None, 29..40));
        // no object at the centre: only the two centre columns were read
        assert_eq!(centred_run(&g, 12, (15, 22, 0.0), 0.01), (None, 11..13));
    }

    #[test]
    fn nothing_under_the_centre_or_no_room_gives_none() {
        let g = grid((16, 21), (8, 31));
        // nothing between the fingers' rows: no run
        assert_eq!(centred_column(&g, 12, (25, 32, 0.0), 0.01), None);
        // already in the middle: nothing to do
        assert_eq!(centred(&g, 20), None);
        // a box at the grid's left edge: its middle window would leave the grid
        let g = grid((16, 21), (0, 7));
        assert_eq!(centred(&g, 7), None);
    }
}

#[cfg(test)]
mod planner_tests {
    use crate::{GraspModel, Planner, PlannerConfig};

    /// A 6 x 24 cm box, 5 cm high, long along y, centred on (0.02, -0.03); points every 5 mm.
    fn long_box() -> Vec<[f32; 3]> {
        let mut points = Vec::new();
        for a in -40..=40 {
            for b in -60..=60 {
                let (x, y) = (a as f32 * 0.005, b as f32 * 0.005);
                let on = (x - 0.02).abs() < 0.03 && (y + 0.03).abs() < 0.12;
                points.push([x, y, if on { 0.05 } else { 0.0 }]);
            }
        }
        points
    }

    #[test]
    fn the_best_grasp_closes_across_the_middle_of_a_long_box() {
        let plan = |centre_on_object| {
            let cfg = PlannerConfig {
                area_m: [0.3, 0.4],
                centre_on_object,
                ..PlannerConfig::default()
            };
            let planner = Planner::new(GraspModel::builtin().unwrap(), cfg).unwrap();
            planner.plan(&long_box()).unwrap().grasps[0].clone()
        };
        let g = plan(true);
        // closing across the 6 cm (along x), through the box's middle along y
        let d = [
            g.finger_points[1][0] - g.finger_points[0][0],
            g.finger_points[1][1] - g.finger_points[0][1],
        ];
        assert!(d[1].abs() < 1e-9 && (d[0] - 0.065).abs() < 0.006, "{g:?}");
        assert!((g.center[1] + 0.03).abs() <= 0.005 + 1e-9, "{g:?}");
        assert!((g.center[0] - 0.02).abs() <= 0.005 + 1e-9, "{g:?}");
        // the search alone picks the same window but does not centre it
        let plain = plan(false);
        assert_eq!(plain.score, g.score);
        assert!((plain.center[1] + 0.03).abs() > 0.02, "{plain:?}");
    }
}
