//! The search's parameters, with documented defaults, and the evaluation kernel.

use serde::{Deserialize, Serialize};

use crate::options::short_number;
use crate::{PlannerError, Result};

/// How per-window answers become an evaluation value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Evaluation {
    /// topograsp's default: the kernel-weighted mean of the neighbouring windows' decision
    /// values (a neighbour that was not scored counts as the lowest decision value seen in the
    /// search). The value is in the model's decision units, so a threshold of 0 means "the
    /// neighbourhood on average says graspable".
    Scores,
    /// haf_grasping's rule: each window votes +1 (decision > 0) or -1 (otherwise, and when it
    /// was not scored); the evaluation is the kernel-weighted sum of the votes (an integer,
    /// at most the sum of the kernel's weights, 123 for [`EvalKernel::haf_grasping`]).
    Votes,
}

/// Weights of neighbouring windows in the evaluation of a position: `(d_row, d_col, weight)`.
/// Rows run along the gripper's closing direction, columns along the fingers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalKernel {
    /// The taps; offsets are in windows (= cells).
    pub taps: Vec<(i32, i32, f64)>,
}

impl EvalKernel {
    /// haf_grasping's kernel (29 taps, weights summing to 123):
    ///
    /// ```text
    ///  d_row -2:            1  2  3  2  1
    ///  d_row -1:            2  3  4  3  2
    ///  d_row  0:   2  2  3  4 55  4  3  2  2      (d_col -4..=4)
    ///  d_row +1:            2  3  4  3  2
    ///  d_row +2:            1  2  3  2  1
    /// ```
    pub fn haf_grasping() -> Self {
        let mut taps = Vec::with_capacity(29);
        let outer = [1.0, 2.0, 3.0, 2.0, 1.0];
        let inner = [2.0, 3.0, 4.0, 3.0, 2.0];
        let centre = [2.0, 2.0, 3.0, 4.0, 55.0, 4.0, 3.0, 2.0, 2.0];
        for (dr, row) in [(-2, &outer), (-1, &inner), (1, &inner), (2, &outer)] {
            for (k, &w) in row.iter().enumerate() {
                taps.push((dr, k as i32 - 2, w));
            }
        }
        for (k, &w) in centre.iter().enumerate() {
            taps.push((0, k as i32 - 4, w));
        }
        taps.sort_by_key(|&(r, c, _)| (r, c));
        EvalKernel { taps }
    }

    /// Only the position itself (weight 1).
    pub fn single() -> Self {
        EvalKernel {
            taps: vec![(0, 0, 1.0)],
        }
    }

    /// Sum of the weights.
    pub fn weight_sum(&self) -> f64 {
        self.taps.iter().map(|t| t.2).sum()
    }

    /// Parses `d_row:d_col:weight` triples separated by commas, or the names `haf` / `single`.
    pub fn parse(text: &str) -> Result<Self> {
        match text.trim() {
            "haf" | "haf_grasping" => return Ok(Self::haf_grasping()),
            "single" => return Ok(Self::single()),
            _ => {}
        }
        let mut taps = Vec::new();
        for (n, part) in text.split(',').map(str::trim).enumerate() {
            let f: Vec<&str> = part.split(':').collect();
            let bad = || {
                PlannerError::Config(format!(
                    "kernel tap {} {part:?}: expected d_row:d_col:weight (e.g. 0:0:55), or the \
                     names haf / single",
                    n + 1
                ))
            };
            if f.len() != 3 {
                return Err(bad());
            }
            let dr: i32 = f[0].trim().parse().map_err(|_| bad())?;
            let dc: i32 = f[1].trim().parse().map_err(|_| bad())?;
            let w: f64 = f[2].trim().parse().map_err(|_| bad())?;
            taps.push((dr, dc, w));
        }
        let k = EvalKernel { taps };
        k.validate()?;
        Ok(k)
    }

    /// Checks: at least one tap, finite weights with a positive sum, a tap at (0, 0) with a
    /// positive weight, offsets within 20 windows, no offset twice.
    pub fn validate(&self) -> Result<()> {
        if self.taps.is_empty() {
            return Err(PlannerError::Config("the kernel has no taps".into()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for &(r, c, w) in &self.taps {
            if !w.is_finite() {
                return Err(PlannerError::Config(format!(
                    "kernel tap ({r}, {c}) has weight {w}: expected a finite number"
                )));
            }
            if r.abs() > 20 || c.abs() > 20 {
                return Err(PlannerError::Config(format!(
                    "kernel tap ({r}, {c}): offsets must be within -20..=20"
                )));
            }
            if !seen.insert((r, c)) {
                return Err(PlannerError::Config(format!(
                    "kernel tap ({r}, {c}) appears twice"
                )));
            }
        }
        if !self
            .taps
            .iter()
            .any(|&(r, c, w)| r == 0 && c == 0 && w > 0.0)
        {
            return Err(PlannerError::Config(
                "the kernel needs a tap at (0, 0) with a positive weight".into(),
            ));
        }
        if self.weight_sum() <= 0.0 {
            return Err(PlannerError::Config(
                "the kernel's weights must have a positive sum".into(),
            ));
        }
        Ok(())
    }
}

/// How to search a scene for grasps.
///
/// | field | default | range | meaning |
/// |---|---|---|---|
/// | `centre_m` | (0, 0, 0) | finite | search centre, input frame, metres |
/// | `area_m` | (0.18, 0.30) | 0 < a <= 2 | the rectangle (x by y of the approach frame at roll 0) in which grasp centres are searched |
/// | `approach` | (0, 0, 1) = straight down | finite, non-zero | approach vector (haf_grasping's convention, see `topograsp_cloud::GraspFrame`) |
/// | `roll_step_rad` | 15 degrees | [pi/180, pi] | rolls tested: 0, step, 2 step, ... below pi |
/// | `z_offset_m` | 0 | finite | lift added to heights in the grasp frame (haf_grasping: 0.15) |
/// | `resolution_m` | 0.01 | (0, 0.1] | cell edge |
/// | `grid_side` | `None` = derived | 14..=1024 | cells per side of the square grid of each roll |
/// | `kernel` | [`EvalKernel::haf_grasping`] | see [`EvalKernel::validate`] | neighbour weights |
/// | `evaluation` | [`Evaluation::Scores`] | | how window answers are combined |
/// | `empty_radius_cells` | 4 | 1..=7 | half side of the emptiness test square (8 x 8 cells) |
/// | `empty_min_sum_m` | 0.03 | >= 0 | a position is scored only when the heights of that square sum to more than this |
/// | `min_score` | 0 | finite | a grasp is returned only when its evaluation is above this |
/// | `top_n` | 5 | >= 1 | grasps returned at most |
/// | `nms_distance_m` | 0.02 | >= 0 | returned grasps' centres are at least this far apart |
/// | `opening_m` | `None` = fitted | > 0 | fixed distance between the finger points (haf_grasping: 0.06); `None` puts each finger half a cell beyond the object along the closing line (within 7 cells of the centre; an object running past the window's edge gives no grasp) |
/// | `object_min_height_m` | 0.01 | >= 0 | with a fitted opening: a cell belongs to the object when it is this much above the window's lowest cell |
/// | `max_opening_m` | `None` = no limit | > 0 | with a fitted opening: wider grasps are not returned (the gripper's stroke) |
/// | `finger_depth_m` | 0.01 | >= 0 | finger points sit this far below the highest cell near the centre |
/// | `centre_on_object` | true | | with a fitted opening: each returned grasp slides across the closing line to the middle of the object's extent there (at most 14 cells; see docs/planner.md) |
/// | `haf_grasping_quirks` | false | | haf_grasping's exact search (see below) |
/// | `haf_show_only_best_grasp` | false | needs `haf_grasping_quirks` and [`Evaluation::Votes`] | haf_grasping's `show_only_best_grasp`: the roll loop stops after the first roll whose best value is at least [`HAF_GRASPVAL_TOP`] (119) |
///
/// With `haf_grasping_quirks` the search is haf_grasping's, in its own arithmetic (see
/// docs/planner.md and `crate::compat`): its fixed 56 x 56 grid of 1 cm cells
/// (`resolution_m` must be 0.01 and `grid_side` `None` or 56), `f32` transform and binning,
/// `f32` integral image and feature sums, the features' text round trips, its search-area
/// test (`area_m` in whole centimetres: haf_grasping's box is the area plus 14 cm), its roll
/// angles (`roll_step_rad` in whole degrees; rolls `k * step` for `k < 190 / step`, as its
/// `ROLL_MAX_DEGREE / ROLL_STEPS_DEGREE`), a fixed opening (`opening_m` must be set) and its
/// finger-height window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    /// Search centre, input frame, metres.
    pub centre_m: [f64; 3],
    /// Search rectangle (x, y) for grasp centres, metres.
    pub area_m: [f64; 2],
    /// Approach vector, input frame.
    pub approach: [f64; 3],
    /// Roll step, radians.
    pub roll_step_rad: f64,
    /// Lift added to z in the grasp frame, metres.
    pub z_offset_m: f64,
    /// Cell edge, metres.
    pub resolution_m: f64,
    /// Cells per side of each roll's grid; `None` derives it from the area.
    pub grid_side: Option<usize>,
    /// Neighbour weights of the evaluation.
    pub kernel: EvalKernel,
    /// How window answers are combined.
    pub evaluation: Evaluation,
    /// Half side of the emptiness test square, cells.
    pub empty_radius_cells: usize,
    /// Height sum the emptiness square must exceed, metres.
    pub empty_min_sum_m: f64,
    /// Evaluation a grasp must exceed.
    pub min_score: f64,
    /// Grasps returned at most.
    pub top_n: usize,
    /// Smallest distance between returned grasp centres, metres.
    pub nms_distance_m: f64,
    /// Fixed distance between the finger points, metres; `None` fits it to the object.
    pub opening_m: Option<f64>,
    /// With a fitted opening: height above the window's lowest cell that makes a cell part
    /// of the object, metres.
    pub object_min_height_m: f64,
    /// With a fitted opening: the widest grasp returned, metres (`None`: no limit).
    #[serde(default)]
    pub max_opening_m: Option<f64>,
    /// Depth of the finger points below the local top, metres.
    pub finger_depth_m: f64,
    /// With a fitted opening: slide each returned grasp to the middle of the object across
    /// the closing line (the default: see docs/benchmark.md).
    #[serde(default = "centring_default")]
    pub centre_on_object: bool,
    /// haf_grasping's exact search, in its own arithmetic (see the table above).
    pub haf_grasping_quirks: bool,
    /// With `haf_grasping_quirks`: haf_grasping's `show_only_best_grasp`, whose roll loop stops
    /// once the best value so far is at least [`HAF_GRASPVAL_TOP`].
    #[serde(default)]
    pub haf_show_only_best_grasp: bool,
}

/// haf_grasping's `graspval_top`: with `show_only_best_grasp` its roll loop stops once the best
/// vote sum so far is at least this (123 is the most the kernel gives).
pub const HAF_GRASPVAL_TOP: f64 = 119.0;

/// haf_grasping's `ROLL_MAX_DEGREE`: it tests rolls `k * step` for `k < 190 / step`.
pub const HAF_ROLL_MAX_DEG: u32 = 190;

/// The default search centre of a scene (`topograsp grasp` without `--center`): the middle of
/// the x-y extent of its points with finite coordinates, at z = 0; the origin when there is none.
///
/// ```
/// let c = topograsp_planner::default_centre_m(&[[0.0, 1.0, 5.0], [0.5, -1.0, 0.0]]);
/// assert_eq!(c, [0.25, 0.0, 0.0]);
/// ```
pub fn default_centre_m(points: &[[f32; 3]]) -> [f64; 3] {
    let mut lo = [f32::INFINITY; 2];
    let mut hi = [f32::NEG_INFINITY; 2];
    for p in points.iter().filter(|p| p.iter().all(|v| v.is_finite())) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0] > hi[0] {
        return [0.0; 3];
    }
    [
        (lo[0] as f64 + hi[0] as f64) / 2.0,
        (lo[1] as f64 + hi[1] as f64) / 2.0,
        0.0,
    ]
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            centre_m: [0.0; 3],
            area_m: [0.18, 0.30],
            approach: [0.0, 0.0, 1.0],
            roll_step_rad: 15f64.to_radians(),
            z_offset_m: 0.0,
            resolution_m: 0.01,
            grid_side: None,
            kernel: EvalKernel::haf_grasping(),
            evaluation: Evaluation::Scores,
            empty_radius_cells: 4,
            empty_min_sum_m: 0.03,
            min_score: 0.0,
            top_n: 5,
            nms_distance_m: 0.02,
            opening_m: None,
            object_min_height_m: 0.01,
            max_opening_m: None,
            finger_depth_m: 0.01,
            centre_on_object: true,
            haf_grasping_quirks: false,
            haf_show_only_best_grasp: false,
        }
    }
}

impl PlannerConfig {
    /// haf_grasping's settings (its action server with `show_only_best_grasp` false): vote
    /// evaluation, 0.15 m lift, a fixed 6 cm opening, and its exact search
    /// (`haf_grasping_quirks`).
    pub fn haf_grasping() -> Self {
        Self {
            evaluation: Evaluation::Votes,
            z_offset_m: 0.15,
            opening_m: Some(0.06),
            haf_grasping_quirks: true,
            ..Self::default()
        }
    }

    /// The grasp frame of roll `roll_rad`: minus the search centre, the approach rotation,
    /// `z_offset_m`, then the roll.
    pub fn grasp_frame(&self, roll_rad: f64) -> topograsp_cloud::frames::GraspFrame {
        topograsp_cloud::frames::GraspFrame {
            centre_m: self.centre_m,
            approach: self.approach,
            z_offset_m: self.z_offset_m,
            roll_rad,
        }
    }

    /// Checks the ranges of the table above; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(PlannerError::Config(m));
        if !self.centre_m.iter().all(|v| v.is_finite()) {
            return bad(format!(
                "centre_m = {:?}: expected finite metres",
                self.centre_m
            ));
        }
        if !self
            .area_m
            .iter()
            .all(|&a| a.is_finite() && a > 0.0 && a <= 2.0)
        {
            return bad(format!(
                "area_m = {:?}: expected two sizes in (0, 2] metres",
                self.area_m
            ));
        }
        let a = self.approach;
        if !a.iter().all(|v| v.is_finite()) || a.iter().all(|&v| v == 0.0) {
            return bad(format!(
                "approach = {a:?}: expected a finite, non-zero vector"
            ));
        }
        if !(self.roll_step_rad.is_finite()
            && self.roll_step_rad >= MIN_ROLL_STEP_RAD - 1e-12
            && self.roll_step_rad <= std::f64::consts::PI + 1e-12)
        {
            return bad(format!(
                "roll_step_rad = {}: expected [pi/180, pi] (1 to 180 degrees; a finer step \
                 searches more rolls than memory holds)",
                short_number(self.roll_step_rad)
            ));
        }
        if !self.z_offset_m.is_finite() {
            return bad(format!(
                "z_offset_m = {}: expected finite",
                short_number(self.z_offset_m)
            ));
        }
        if !(self.resolution_m.is_finite() && self.resolution_m > 0.0 && self.resolution_m <= 0.1) {
            return bad(format!(
                "resolution_m = {}: expected (0, 0.1] metres",
                short_number(self.resolution_m)
            ));
        }
        if let Some(n) = self.grid_side {
            if !(14..=1024).contains(&n) {
                return bad(format!("grid_side = {n}: expected 14..=1024 cells"));
            }
        }
        if self.grid_side() > 1024 {
            return bad(format!(
                "the search area {:?} m at {} m cells needs a {} x {} grid; at most 1024",
                self.area_m,
                short_number(self.resolution_m),
                self.grid_side(),
                self.grid_side()
            ));
        }
        self.kernel.validate()?;
        if !(1..=7).contains(&self.empty_radius_cells) {
            return bad(format!(
                "empty_radius_cells = {}: expected 1..=7",
                self.empty_radius_cells
            ));
        }
        if !(self.empty_min_sum_m.is_finite() && self.empty_min_sum_m >= 0.0) {
            return bad(format!(
                "empty_min_sum_m = {}: expected >= 0",
                short_number(self.empty_min_sum_m)
            ));
        }
        if !self.min_score.is_finite() {
            return bad(format!(
                "min_score = {}: expected finite",
                short_number(self.min_score)
            ));
        }
        if self.top_n == 0 {
            return bad("top_n = 0: expected at least 1".into());
        }
        if !(self.nms_distance_m.is_finite() && self.nms_distance_m >= 0.0) {
            return bad(format!(
                "nms_distance_m = {}: expected >= 0",
                short_number(self.nms_distance_m)
            ));
        }
        if let Some(o) = self.opening_m {
            if !(o.is_finite() && o > 0.0) {
                return bad(format!(
                    "opening_m = {}: expected > 0 metres",
                    short_number(o)
                ));
            }
        }
        if let Some(o) = self.max_opening_m {
            if !(o.is_finite() && o > 0.0) {
                return bad(format!(
                    "max_opening_m = {}: expected > 0 metres",
                    short_number(o)
                ));
            }
        }
        if !(self.object_min_height_m.is_finite() && self.object_min_height_m >= 0.0) {
            return bad(format!(
                "object_min_height_m = {}: expected >= 0",
                short_number(self.object_min_height_m)
            ));
        }
        if !(self.finger_depth_m.is_finite() && self.finger_depth_m >= 0.0) {
            return bad(format!(
                "finger_depth_m = {}: expected >= 0",
                short_number(self.finger_depth_m)
            ));
        }
        if self.haf_show_only_best_grasp
            && !(self.haf_grasping_quirks && self.evaluation == Evaluation::Votes)
        {
            return bad(
                "haf_show_only_best_grasp is haf_grasping's setting: it needs \
                 haf_grasping_quirks and the votes evaluation"
                    .into(),
            );
        }
        if self.haf_grasping_quirks {
            self.check_haf_grasping()?;
        }
        Ok(())
    }

    /// What haf_grasping's exact search needs (see the table of [`PlannerConfig`]).
    fn check_haf_grasping(&self) -> Result<()> {
        let bad = |m: String| {
            Err(PlannerError::Config(format!(
                "haf_grasping compatibility: {m}"
            )))
        };
        if (self.resolution_m - 0.01).abs() > 1e-12 {
            return bad(format!(
                "resolution_m = {}: haf_grasping's cells are fixed at 0.01 m",
                short_number(self.resolution_m)
            ));
        }
        if self.grid_side.is_some_and(|n| n != 56) {
            return bad(format!(
                "grid_side = {:?}: haf_grasping's grid is fixed at 56 x 56 cells",
                self.grid_side
            ));
        }
        if self.haf_area_cm().is_none() {
            return bad(format!(
                "area_m = {:?}: haf_grasping takes the search area in whole centimetres",
                self.area_m
            ));
        }
        if self.haf_roll_step_deg().is_none() {
            return bad(format!(
                "roll_step_rad = {} ({} degrees): haf_grasping's roll step is a whole number of \
                 degrees (1 to 180)",
                short_number(self.roll_step_rad),
                short_number(self.roll_step_rad.to_degrees())
            ));
        }
        if self.opening_m.is_none() {
            return bad(
                "opening_m is not set: haf_grasping places the fingers at a fixed opening \
                 (0.06 m)"
                    .into(),
            );
        }
        Ok(())
    }

    /// The search area in whole centimetres, as haf_grasping takes it (`None` when either
    /// side is not a whole number of centimetres).
    pub fn haf_area_cm(&self) -> Option<[u32; 2]> {
        let cm = |a: f64| {
            let c = (a * 100.0).round();
            ((a * 100.0 - c).abs() < 1e-6 && c >= 1.0).then_some(c as u32)
        };
        Some([cm(self.area_m[0])?, cm(self.area_m[1])?])
    }

    /// The roll step in whole degrees, as haf_grasping's `ROLL_STEPS_DEGREE` (`None` when
    /// it is not a whole number of degrees in 1..=180).
    pub fn haf_roll_step_deg(&self) -> Option<u32> {
        let d = self.roll_step_rad.to_degrees();
        let r = d.round();
        ((d - r).abs() < 1e-9 && (1.0..=180.0).contains(&r)).then_some(r as u32)
    }

    /// The rolls tested, radians: 0, step, 2 step, ... below pi (12 for 15 degrees). With
    /// `haf_grasping_quirks`, haf_grasping's rolls: `k * step` for `k < 190 / step` (12 for 15
    /// degrees, 19 up to 180 degrees for 10).
    pub fn rolls_rad(&self) -> Vec<f64> {
        if self.haf_grasping_quirks {
            if let Some(step) = self.haf_roll_step_deg() {
                return (0..HAF_ROLL_MAX_DEG / step)
                    .map(|k| ((k * step) as f64).to_radians())
                    .collect();
            }
        }
        let n = ((std::f64::consts::PI / self.roll_step_rad) - 1e-9)
            .ceil()
            .max(1.0) as usize;
        (0..n).map(|k| k as f64 * self.roll_step_rad).collect()
    }

    /// Cells per side of each roll's grid: `grid_side`, or the next even number at or above
    /// the diagonal of the area plus a 14-cell window (56 for the default 18 x 30 cm area,
    /// as haf_grasping's 32 x 44 cm "box" gives).
    /// With `haf_grasping_quirks` it is haf_grasping's fixed 56.
    pub fn grid_side(&self) -> usize {
        if let Some(n) = self.grid_side {
            return n;
        }
        if self.haf_grasping_quirks {
            return 56;
        }
        let cells = |a: f64| (a / self.resolution_m - 1e-9).ceil() + 14.0;
        let (x, y) = (cells(self.area_m[0]), cells(self.area_m[1]));
        let d = (x * x + y * y).sqrt().ceil() as usize;
        d + d % 2
    }
}

/// The finest roll step, radians (1 degree: 180 rolls). Every roll holds a grid and its
/// windows' features, so a step of 1e-9 rad (3 billion rolls) would ask for terabytes.
pub const MIN_ROLL_STEP_RAD: f64 = std::f64::consts::PI / 180.0;

/// `centre_on_object`'s default when a configuration leaves it out.
fn centring_default() -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_roll_step_below_a_degree_is_refused_before_anything_is_allocated() {
        let with = |r: f64| PlannerConfig {
            roll_step_rad: r,
            ..PlannerConfig::default()
        };
        assert!(with(MIN_ROLL_STEP_RAD).validate().is_ok());
        assert!(with(std::f64::consts::PI).validate().is_ok());
        let e = with(1e-9).validate().unwrap_err().to_string();
        assert!(
            e.contains("roll_step_rad = 0.000000001: expected [pi/180, pi] (1 to 180 degrees"),
            "{e}"
        );
        assert!(with(0.9f64.to_radians()).validate().is_err());
    }

    #[test]
    fn huge_and_tiny_numbers_print_short_in_the_errors() {
        let err = |c: PlannerConfig| c.validate().unwrap_err().to_string();
        assert_eq!(
            err(PlannerConfig {
                roll_step_rad: 1e300,
                ..PlannerConfig::default()
            }),
            "bad planner configuration: roll_step_rad = 1e300: expected [pi/180, pi] (1 to 180 \
             degrees; a finer step searches more rolls than memory holds)"
        );
        assert_eq!(
            err(PlannerConfig {
                max_opening_m: Some(-5e-324),
                ..PlannerConfig::default()
            }),
            "bad planner configuration: max_opening_m = -5e-324: expected > 0 metres"
        );
        assert_eq!(
            err(PlannerConfig {
                area_m: [1e300, 0.3],
                ..PlannerConfig::default()
            }),
            "bad planner configuration: area_m = [1e300, 0.3]: expected two sizes in (0, 2] metres"
        );
    }

    #[test]
    fn haf_kernel_matches_haf_grasping() {
        let k = EvalKernel::haf_grasping();
        assert_eq!(k.taps.len(), 29);
        assert_eq!(k.weight_sum(), 123.0);
        let w = |r, c| k.taps.iter().find(|t| t.0 == r && t.1 == c).map(|t| t.2);
        assert_eq!(w(0, 0), Some(55.0));
        assert_eq!(w(0, 1), Some(4.0));
        assert_eq!(w(1, 0), Some(4.0));
        assert_eq!(w(-2, -2), Some(1.0));
        assert_eq!(w(0, -4), Some(2.0));
        assert_eq!(w(3, 0), None);
        assert!(k.validate().is_ok());
    }

    #[test]
    fn kernel_parses_and_rejects() {
        let k = EvalKernel::parse("0:0:2, 1:0:1").unwrap();
        assert_eq!(k.taps, vec![(0, 0, 2.0), (1, 0, 1.0)]);
        assert_eq!(
            EvalKernel::parse("haf").unwrap(),
            EvalKernel::haf_grasping()
        );
        let e = EvalKernel::parse("0:0").unwrap_err().to_string();
        assert!(
            e.contains("kernel tap 1 \"0:0\": expected d_row:d_col:weight"),
            "{e}"
        );
        let e = EvalKernel::parse("1:0:3").unwrap_err().to_string();
        assert!(e.contains("tap at (0, 0)"), "{e}");
        assert!(EvalKernel::parse("0:0:1,0:0:2").is_err());
    }

    #[test]
    fn defaults_give_haf_grasping_grid_and_rolls() {
        let c = PlannerConfig::default();
        c.validate().unwrap();
        assert_eq!(c.grid_side(), 56);
        let rolls = c.rolls_rad();
        assert_eq!(rolls.len(), 12);
        assert!((rolls[11].to_degrees() - 165.0).abs() < 1e-9);
        let c90 = PlannerConfig {
            roll_step_rad: 90f64.to_radians(),
            ..c.clone()
        };
        assert_eq!(c90.rolls_rad().len(), 2);
        let e = PlannerConfig {
            area_m: [0.0, 0.3],
            ..c.clone()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("area_m"), "{e}");
        assert!(PlannerConfig {
            top_n: 0,
            ..c.clone()
        }
        .validate()
        .is_err());
        assert!(PlannerConfig {
            approach: [0.0; 3],
            ..c
        }
        .validate()
        .is_err());
    }
    #[test]
    fn haf_grasping_settings_are_checked() {
        let haf = PlannerConfig::haf_grasping();
        haf.validate().unwrap();
        assert_eq!(haf.grid_side(), 56);
        assert_eq!(haf.haf_area_cm(), Some([18, 30]));
        assert_eq!(haf.haf_roll_step_deg(), Some(15));
        assert_eq!(haf.rolls_rad().len(), 12);
        // haf_grasping's roll count is 190 / step: for 10 degrees 19 rolls, 0..=180.
        let ten = PlannerConfig {
            roll_step_rad: 10f64.to_radians(),
            ..haf.clone()
        };
        assert_eq!(ten.rolls_rad().len(), 19);
        assert!((ten.rolls_rad()[18] - std::f64::consts::PI).abs() < 1e-12);
        // Its grid is 56 x 56 whatever the area.
        let big = PlannerConfig {
            area_m: [0.4, 0.4],
            ..haf.clone()
        };
        assert_eq!(big.grid_side(), 56);
        let err = |c: PlannerConfig| c.validate().unwrap_err().to_string();
        assert_eq!(
            err(PlannerConfig {
                area_m: [0.185, 0.3],
                ..haf.clone()
            }),
            "bad planner configuration: haf_grasping compatibility: area_m = [0.185, 0.3]: \
             haf_grasping takes the search \
             area in whole centimetres"
        );
        assert!(err(PlannerConfig {
            roll_step_rad: 7.5f64.to_radians(),
            ..haf.clone()
        })
        .contains("whole number of degrees"));
        assert!(err(PlannerConfig {
            opening_m: None,
            ..haf.clone()
        })
        .contains("fixed opening"));
        assert!(err(PlannerConfig {
            resolution_m: 0.005,
            ..haf.clone()
        })
        .contains("fixed at 0.01 m"));
        assert!(err(PlannerConfig {
            grid_side: Some(64),
            ..haf.clone()
        })
        .contains("fixed at 56 x 56"));
        // show_only_best_grasp is haf_grasping's setting: only with its votes search.
        let e = err(PlannerConfig {
            haf_show_only_best_grasp: true,
            ..PlannerConfig::default()
        });
        assert!(
            e.contains("needs haf_grasping_quirks and the votes evaluation"),
            "{e}"
        );
        assert!(err(PlannerConfig {
            haf_show_only_best_grasp: true,
            evaluation: Evaluation::Scores,
            ..haf.clone()
        })
        .contains("votes"));
        PlannerConfig {
            haf_show_only_best_grasp: true,
            ..haf
        }
        .validate()
        .unwrap();
    }
}
