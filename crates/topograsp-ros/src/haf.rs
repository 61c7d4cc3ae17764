//! haf_grasping's action, answered by topograsp's planner: a goal's fields become a
//! [`PlannerConfig`], the planner's best grasp becomes haf_grasping's `GraspOutput`, and any bad
//! input becomes an aborted goal whose status text says what was wrong. No ROS transport here:
//! [`HafServer::execute`] maps a goal message to a result message, so the ROS 1 node
//! (`crate::ros1`) and the unit tests (an in-process backend) share it.
//!
//! Frames: no tf. The search runs in the cloud's frame (`input_pc.header.frame_id`), the search
//! centre is read in that frame and the answer's header names it. A `goal_frame_id` naming
//! another frame is refused (the caller would get points in a frame it did not ask for) unless
//! the node runs with `--ignore-goal-frame`; empty or equal is fine.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use topograsp_cloud::frames::HAF_PI;
use topograsp_planner::{short_number, GraspModel, Planner, PlannerConfig};

use crate::msgs::{
    CalcGraspPointsServerActionGoal, CalcGraspPointsServerActionResult,
    CalcGraspPointsServerResult, GoalStatus, GraspInput, GraspOutput, Header, Point, Time, Vector3,
};
use crate::pointcloud::{decode_xyz, CloudMsgError};

/// haf_grasping's answer when no window was good enough: its best value starts at -1000 and
/// `eval` is that minus 20.
pub const EVAL_NONE: i32 = -1020;

/// The search box haf_grasping adds to the search area, centimetres (a 14-cell window).
pub const HAF_BOX_MARGIN_CM: f64 = 14.0;

/// Why a goal was not answered with a grasp.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GoalError {
    /// The cloud cannot be read.
    #[error("graspinput.input_pc: {0}")]
    Cloud(#[from] CloudMsgError),
    /// A goal field is out of range or not supported.
    #[error("graspinput.{field}: {message}")]
    Field {
        /// The goal field.
        field: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The planner refused the settings or the cloud.
    #[error("planner: {0}")]
    Planner(String),
    /// The search found nothing above the evaluation threshold.
    #[error("no grasp: {0}")]
    NoGrasp(String),
    /// The search did not finish within `max_calculation_time`.
    #[error(
        "graspinput.max_calculation_time: the search took longer than {limit_s} s ({points} \
         points); topograsp's search has no best-so-far answer (its rolls are searched \
         together), so the goal is aborted: raise max_calculation_time (0: the node's setting, \
         set_grasp_calculation_time_max, default 50 s)"
    )]
    TimedOut {
        /// The limit, seconds.
        limit_s: f64,
        /// Points in the search.
        points: usize,
    },
}

/// The values haf_grasping's `set_*` services change. A goal whose search box is 0 x 0 takes
/// the search centre and area set here; a zero approach vector or opening width takes the
/// ones set here.
#[derive(Debug, Clone, PartialEq)]
pub struct HafDefaults {
    /// `set_grasp_center`, metres in the cloud's frame.
    pub centre_m: [f64; 3],
    /// `set_grasp_search_area_size`: the search area, centimetres (18 x 30).
    pub area_cm: [f64; 2],
    /// `set_grasp_calculation_time_max`, seconds.
    pub max_calculation_s: f64,
    /// `set_approach_vector`.
    pub approach: [f64; 3],
    /// `set_show_only_best_grasp`: used when the goal's own flag is false.
    pub show_only_best_grasp: bool,
    /// `set_gripper_opening_width`.
    pub gripper_opening_width: i32,
}

impl Default for HafDefaults {
    fn default() -> Self {
        Self {
            centre_m: [0.0; 3],
            area_cm: [18.0, 30.0],
            max_calculation_s: 50.0,
            approach: [0.0, 0.0, 1.0],
            show_only_best_grasp: false,
            gripper_opening_width: 1,
        }
    }
}

/// What a goal was answered with, and how long it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// haf_grasping's result.
    pub output: GraspOutput,
    /// Finite points searched.
    pub points: usize,
    /// Points dropped for a non-finite coordinate.
    pub dropped_non_finite: usize,
    /// Seconds in `Planner::plan`.
    pub planner_seconds: f64,
    /// Seconds from the goal to the answer (decoding, planner construction, search).
    pub total_seconds: f64,
}

/// The action's logic: a model, the base planner settings and the `set_*` defaults.
#[derive(Debug, Clone)]
pub struct HafServer {
    model: GraspModel,
    base: PlannerConfig,
    defaults: Arc<Mutex<HafDefaults>>,
    ignore_goal_frame: bool,
}

impl HafServer {
    /// topograsp's own planner (`PlannerConfig::default()`) or, with `haf_grasping_compat`,
    /// haf_grasping's search (`PlannerConfig::haf_grasping()`), with `model`.
    pub fn new(model: GraspModel, haf_grasping_compat: bool, ignore_goal_frame: bool) -> Self {
        let base = if haf_grasping_compat {
            PlannerConfig::haf_grasping()
        } else {
            PlannerConfig::default()
        };
        Self {
            model,
            base,
            defaults: Arc::new(Mutex::new(HafDefaults::default())),
            ignore_goal_frame,
        }
    }

    /// The `set_*` services' values, shared with the service handlers.
    pub fn defaults(&self) -> Arc<Mutex<HafDefaults>> {
        self.defaults.clone()
    }

    /// Whether this is haf_grasping's exact search.
    pub fn haf_grasping_compat(&self) -> bool {
        self.base.haf_grasping_quirks
    }

    /// The planner settings for `input`, the goal fields checked.
    pub fn config_for(&self, input: &GraspInput) -> Result<PlannerConfig, GoalError> {
        let defaults = self.defaults.lock().map(|d| d.clone()).unwrap_or_default();
        let field = |field: &'static str, message: String| GoalError::Field { field, message };
        let mut cfg = self.base.clone();
        let c = input.grasp_area_center;
        if ![c.x, c.y, c.z].iter().all(|v| v.is_finite()) {
            return Err(field(
                "grasp_area_center",
                format!(
                    "({}, {}, {}): expected finite metres",
                    short_number(c.x),
                    short_number(c.y),
                    short_number(c.z)
                ),
            ));
        }
        cfg.centre_m = [c.x, c.y, c.z];
        let (lx, ly) = (input.grasp_area_length_x, input.grasp_area_length_y);
        cfg.area_m = if lx == 0.0 && ly == 0.0 {
            cfg.centre_m = defaults.centre_m;
            [defaults.area_cm[0] / 100.0, defaults.area_cm[1] / 100.0]
        } else {
            let mut out = [0.0; 2];
            for (k, (name, len)) in [("grasp_area_length_x", lx), ("grasp_area_length_y", ly)]
                .into_iter()
                .enumerate()
            {
                let area = len as f64 - HAF_BOX_MARGIN_CM;
                if !(area.is_finite() && area > 0.0) {
                    return Err(field(
                        name,
                        format!(
                            "{}: expected the search box in centimetres, more than 14 (the \
                             search area plus 14, as haf_grasping: 32 x 44 for 18 x 30 cm)",
                            short_number(len)
                        ),
                    ));
                }
                out[k] = area / 100.0;
            }
            out
        };
        let a = input.approach_vector;
        cfg.approach = if a.x == 0.0 && a.y == 0.0 && a.z == 0.0 {
            defaults.approach
        } else {
            [a.x, a.y, a.z]
        };
        let width = match input.gripper_opening_width {
            0 => defaults.gripper_opening_width,
            w => w,
        };
        if width != 1 {
            return Err(field(
                "gripper_opening_width",
                format!("{width}: only 1 is supported (haf_grasping's default, no scaling)"),
            ));
        }
        if self.base.haf_grasping_quirks {
            cfg.haf_show_only_best_grasp =
                input.show_only_best_grasp || defaults.show_only_best_grasp;
        }
        cfg.validate()
            .map_err(|e| GoalError::Planner(e.to_string()))?;
        Ok(cfg)
    }

    /// The goal's `max_calculation_time` in seconds: 0 means the node's
    /// (`set_grasp_calculation_time_max`, default 50 s); negative or absurd values are refused.
    pub fn calculation_limit_s(&self, input: &GraspInput) -> Result<f64, GoalError> {
        let d = input.max_calculation_time;
        let s = d.seconds();
        if d.secs == 0 && d.nsecs == 0 {
            return Ok(self
                .defaults
                .lock()
                .map(|d| d.max_calculation_s)
                .unwrap_or(HafDefaults::default().max_calculation_s));
        }
        if s <= 0.0 {
            return Err(GoalError::Field {
                field: "max_calculation_time",
                message: format!(
                    "{} s {} ns: expected a positive duration (or 0 for the node's setting)",
                    d.secs, d.nsecs
                ),
            });
        }
        Ok(s)
    }

    /// Searches `input`'s cloud and returns haf_grasping's `GraspOutput` for the best grasp.
    pub fn answer(&self, input: &GraspInput) -> Result<Answer, GoalError> {
        let start = Instant::now();
        let frame = &input.input_pc.header.frame_id;
        if !self.ignore_goal_frame
            && !input.goal_frame_id.is_empty()
            && &input.goal_frame_id != frame
        {
            return Err(GoalError::Field {
                field: "goal_frame_id",
                message: format!(
                    "{:?} differs from the cloud's frame {frame:?}: this node does not use tf; \
                     send the cloud in the goal frame, leave goal_frame_id empty, or start the \
                     node with --ignore-goal-frame (answers are then in the cloud's frame)",
                    input.goal_frame_id
                ),
            });
        }
        let cloud = decode_xyz(&input.input_pc)?;
        let cfg = self.config_for(input)?;
        let limit_s = self.calculation_limit_s(input)?;
        let compat = cfg.haf_grasping_quirks;
        let min_score = cfg.min_score;
        let planner =
            Planner::new(self.model.clone(), cfg).map_err(|e| GoalError::Planner(e.to_string()))?;
        let n_points = cloud.points.len();
        let t = Instant::now();
        // The search on a thread of its own, waited for at most the limit: past it the goal is
        // answered (aborted) and the search's late answer is dropped when it comes.
        let (tx, rx) = std::sync::mpsc::channel();
        let points = cloud.points;
        std::thread::spawn(move || {
            let _ = tx.send(planner.plan(&points));
        });
        let found = match rx.recv_timeout(std::time::Duration::from_secs_f64(limit_s)) {
            Ok(r) => r.map_err(|e| GoalError::Planner(e.to_string()))?,
            Err(_) => {
                return Err(GoalError::TimedOut {
                    limit_s,
                    points: n_points,
                })
            }
        };
        let planner_seconds = t.elapsed().as_secs_f64();
        let Some(g) = found.grasps.first() else {
            return Err(GoalError::NoGrasp(format!(
                "no grasp above the threshold {} in {n_points} points",
                short_number(min_score)
            )));
        };
        let eval = eval_of(g.score, compat);
        if eval < input.threshold_grasp_evaluation {
            return Err(GoalError::NoGrasp(format!(
                "the best grasp's eval {eval} is below threshold_grasp_evaluation {}",
                input.threshold_grasp_evaluation
            )));
        }
        let point = |p: [f64; 3]| Point {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        let roll = if compat {
            (g.roll_deg * HAF_PI / 180.0) as f32
        } else {
            g.roll_deg.to_radians() as f32
        };
        let output = GraspOutput {
            header: Header {
                seq: 0,
                stamp: input.input_pc.header.stamp,
                frame_id: frame.clone(),
            },
            eval,
            graspPoint1: point(g.finger_points[0]),
            graspPoint2: point(g.finger_points[1]),
            averagedGraspPoint: point(g.center),
            approachVector: Vector3 {
                x: g.approach[0],
                y: g.approach[1],
                z: g.approach[2],
            },
            roll,
        };
        Ok(Answer {
            output,
            points: n_points,
            dropped_non_finite: cloud.dropped_non_finite,
            planner_seconds,
            total_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// The action's result message for a goal message: SUCCEEDED with the grasp, or ABORTED
    /// with the reason in the status text and `eval` = [`EVAL_NONE`].
    pub fn execute(
        &self,
        goal: &CalcGraspPointsServerActionGoal,
    ) -> (CalcGraspPointsServerActionResult, Result<Answer, GoalError>) {
        let answer = self.answer(&goal.goal.graspinput);
        let (status, text, output) = match &answer {
            Ok(a) => (
                GoalStatus::SUCCEEDED,
                format!(
                    "eval {} from {} points in {:.1} ms",
                    a.output.eval,
                    a.points,
                    a.total_seconds * 1e3
                ),
                a.output.clone(),
            ),
            Err(e) => (
                GoalStatus::ABORTED,
                e.to_string(),
                GraspOutput {
                    header: Header {
                        frame_id: goal.goal.graspinput.input_pc.header.frame_id.clone(),
                        stamp: goal.goal.graspinput.input_pc.header.stamp,
                        seq: 0,
                    },
                    eval: EVAL_NONE,
                    ..GraspOutput::default()
                },
            ),
        };
        let result = CalcGraspPointsServerActionResult {
            header: Header {
                seq: 0,
                stamp: Time::now(),
                frame_id: String::new(),
            },
            status: GoalStatus {
                goal_id: goal.goal_id.clone(),
                status,
                text,
            },
            result: CalcGraspPointsServerResult {
                graspOutput: output,
            },
        };
        (result, answer)
    }
}

/// haf_grasping's `eval` of a planner score: in compat mode the score is the vote sum and eval
/// is that minus 20 (haf_grasping's own scale, at most 103); otherwise the planner's score (a
/// weighted mean of decision values) times 100, rounded.
pub fn eval_of(score: f64, haf_grasping_compat: bool) -> i32 {
    let v = if haf_grasping_compat {
        score - 20.0
    } else {
        score * 100.0
    };
    v.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
}

#[cfg(test)]
mod tests;
