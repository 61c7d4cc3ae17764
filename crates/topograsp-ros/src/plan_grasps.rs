//! The ROS 2 node's logic without a transport: a `topograsp_msgs/PlanGrasps` request becomes a
//! [`PlannerConfig`] (zero fields take `topograsp grasp`'s defaults), the planner's grasps
//! become a `GraspArray`, and they are drawn as RViz markers. Bad input becomes a response
//! with `success` false and a message naming the field, never a panic. [`crate::ros2`] drives
//! it over DDS; the unit tests drive it directly.
//!
//! Frames: no tf. The search runs in the cloud's frame and the answer's header is the cloud's.

use std::time::Instant;

use topograsp_planner::{default_centre_m, short_number, GraspModel, Planner, PlannerConfig};

use crate::pointcloud::{decode_layout, CloudMsgError};
use crate::ros2_msgs::{
    ColorRGBA, Grasp, GraspArray, Marker, MarkerArray, PlanGraspsRequest, PlanGraspsResponse,
    Point, Pose, Vector3,
};

/// Why a request was not searched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequestError {
    /// The cloud cannot be read.
    #[error("cloud: {0}")]
    Cloud(#[from] CloudMsgError),
    /// A request field is out of range.
    #[error("{field}: {message}")]
    Field {
        /// The request field.
        field: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The planner refused the settings or the cloud.
    #[error("planner: {0}")]
    Planner(String),
}

/// A searched request: the grasps and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The grasps, best first, in the cloud's frame.
    pub grasps: GraspArray,
    /// Finite points searched.
    pub points: usize,
    /// Points dropped for a non-finite coordinate.
    pub dropped_non_finite: usize,
    /// Seconds in `Planner::plan`.
    pub planner_seconds: f64,
    /// Seconds from the request to the answer (decoding, planner construction, search).
    pub total_seconds: f64,
}

/// The smallest roll step a request may ask for: the planner's own bound (1 degree, 180 rolls).
pub use topograsp_planner::MIN_ROLL_STEP_RAD;

/// The `plan_grasps` service's logic: a model and the planner's base settings.
#[derive(Debug, Clone)]
pub struct GraspService {
    model: GraspModel,
    base: PlannerConfig,
}

impl GraspService {
    /// Answers with `model` and topograsp's planner settings (`PlannerConfig::default()`).
    pub fn new(model: GraspModel) -> Self {
        Self {
            model,
            base: PlannerConfig::default(),
        }
    }

    /// The planner settings for `req`, its fields checked; `points` give the default centre.
    pub fn config_for(
        &self,
        req: &PlanGraspsRequest,
        points: &[[f32; 3]],
    ) -> Result<PlannerConfig, RequestError> {
        let field = |field: &'static str, message: String| RequestError::Field { field, message };
        let mut cfg = self.base.clone();
        let c = req.search_centre;
        if req.use_search_centre {
            if ![c.x, c.y, c.z].iter().all(|v| v.is_finite()) {
                return Err(field(
                    "search_centre",
                    format!(
                        "({}, {}, {}): expected finite metres",
                        short_number(c.x),
                        short_number(c.y),
                        short_number(c.z)
                    ),
                ));
            }
            cfg.centre_m = [c.x, c.y, c.z];
        } else {
            cfg.centre_m = default_centre_m(points);
        }
        for (k, name, v) in [
            (0, "search_area_x_m", req.search_area_x_m),
            (1, "search_area_y_m", req.search_area_y_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field(
                    name,
                    format!(
                        "{}: expected metres > 0 (or 0 for the default)",
                        short_number(v)
                    ),
                ));
            }
            if v > 0.0 {
                cfg.area_m[k] = v;
            }
        }
        let a = req.approach;
        if ![a.x, a.y, a.z].iter().all(|v| v.is_finite()) {
            return Err(field(
                "approach",
                format!(
                    "({}, {}, {}): expected a finite vector",
                    short_number(a.x),
                    short_number(a.y),
                    short_number(a.z)
                ),
            ));
        }
        if (a.x, a.y, a.z) != (0.0, 0.0, 0.0) {
            cfg.approach = [a.x, a.y, a.z];
        }
        let r = req.roll_step_rad;
        if !(r.is_finite() && (r == 0.0 || (MIN_ROLL_STEP_RAD..=std::f64::consts::PI).contains(&r)))
        {
            return Err(field(
                "roll_step_rad",
                format!(
                    "{}: expected radians in [{MIN_ROLL_STEP_RAD:.6}, pi] (1 to 180 degrees; 0 \
                     for 15 degrees)",
                    short_number(r)
                ),
            ));
        }
        if r > 0.0 {
            cfg.roll_step_rad = r;
        }
        if req.max_grasps > 0 {
            cfg.top_n = req.max_grasps as usize;
        }
        if !req.min_score.is_finite() {
            return Err(field(
                "min_score",
                format!("{}: expected a finite score", short_number(req.min_score)),
            ));
        }
        cfg.min_score = req.min_score;
        for (name, v) in [
            ("opening_m", req.opening_m),
            ("max_opening_m", req.max_opening_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(field(
                    name,
                    format!(
                        "{}: expected metres > 0 (or 0 for the default)",
                        short_number(v)
                    ),
                ));
            }
        }
        cfg.opening_m = (req.opening_m > 0.0).then_some(req.opening_m);
        cfg.max_opening_m = (req.max_opening_m > 0.0).then_some(req.max_opening_m);
        cfg.validate()
            .map_err(|e| RequestError::Planner(e.to_string()))?;
        Ok(cfg)
    }

    /// Searches `req`'s cloud.
    pub fn plan(&self, req: &PlanGraspsRequest) -> Result<Planned, RequestError> {
        let start = Instant::now();
        let cloud = decode_layout(&req.cloud.layout())?;
        let cfg = self.config_for(req, &cloud.points)?;
        let planner = Planner::new(self.model.clone(), cfg)
            .map_err(|e| RequestError::Planner(e.to_string()))?;
        let t = Instant::now();
        let found = planner
            .plan(&cloud.points)
            .map_err(|e| RequestError::Planner(e.to_string()))?;
        let planner_seconds = t.elapsed().as_secs_f64();
        let point = |p: [f64; 3]| Point {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        let grasps = found
            .grasps
            .iter()
            .map(|g| Grasp {
                finger1: point(g.finger_points[0]),
                finger2: point(g.finger_points[1]),
                centre: point(g.center),
                approach: Vector3 {
                    x: g.approach[0],
                    y: g.approach[1],
                    z: g.approach[2],
                },
                roll_rad: g.roll_deg.to_radians(),
                opening_m: g.opening_m,
                score: g.score,
            })
            .collect();
        Ok(Planned {
            grasps: GraspArray {
                header: req.cloud.header.clone(),
                grasps,
            },
            points: cloud.points.len(),
            dropped_non_finite: cloud.dropped_non_finite,
            planner_seconds,
            total_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// The service's response to `req`: the grasps, or `success` false and the reason.
    pub fn respond(
        &self,
        req: &PlanGraspsRequest,
    ) -> (PlanGraspsResponse, Result<Planned, RequestError>) {
        let out = self.plan(req);
        let response = match &out {
            Ok(p) => PlanGraspsResponse {
                success: true,
                message: if p.grasps.grasps.is_empty() {
                    format!(
                        "no grasp scored above min_score {} in {} points",
                        req.min_score, p.points
                    )
                } else {
                    String::new()
                },
                grasps: p.grasps.clone(),
                points: p.points.min(u32::MAX as usize) as u32,
                planner_time_s: p.planner_seconds,
            },
            Err(e) => PlanGraspsResponse {
                success: false,
                message: e.to_string(),
                grasps: GraspArray {
                    header: req.cloud.header.clone(),
                    grasps: Vec::new(),
                },
                points: 0,
                planner_time_s: 0.0,
            },
        };
        (response, out)
    }
}

/// The namespace of the finger markers (one `SPHERE_LIST` of two points a grasp).
pub const MARKER_NS_FINGERS: &str = "topograsp_fingers";
/// The namespace of the closing lines (one `LINE_LIST` finger to finger a grasp).
pub const MARKER_NS_CLOSING: &str = "topograsp_closing_lines";
/// Diameter of a finger sphere, metres.
pub const FINGER_DIAMETER_M: f64 = 0.012;
/// Width of a closing line, metres.
pub const CLOSING_LINE_WIDTH_M: f64 = 0.003;

/// RViz markers of `grasps`: first a `DELETEALL` (so the grasps of an earlier cloud vanish),
/// then for grasp `k` (id `k`) its finger points as spheres and its closing line; the best
/// grasp is green, the others fade from yellow to red by rank.
pub fn grasp_markers(grasps: &GraspArray) -> MarkerArray {
    let n = grasps.grasps.len();
    let mut markers = vec![Marker {
        header: grasps.header.clone(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for (k, g) in grasps.grasps.iter().enumerate() {
        let color = if k == 0 {
            ColorRGBA {
                r: 0.1,
                g: 0.9,
                b: 0.1,
                a: 1.0,
            }
        } else {
            let t = k as f32 / n.max(2) as f32;
            ColorRGBA {
                r: 1.0,
                g: 0.9 * (1.0 - t),
                b: 0.0,
                a: 0.8,
            }
        };
        let base = Marker {
            header: grasps.header.clone(),
            id: k as i32,
            action: Marker::ADD,
            pose: Pose::default(),
            color,
            points: vec![g.finger1, g.finger2],
            ..Marker::default()
        };
        markers.push(Marker {
            ns: MARKER_NS_FINGERS.into(),
            marker_type: Marker::SPHERE_LIST,
            scale: Vector3 {
                x: FINGER_DIAMETER_M,
                y: FINGER_DIAMETER_M,
                z: FINGER_DIAMETER_M,
            },
            ..base.clone()
        });
        markers.push(Marker {
            ns: MARKER_NS_CLOSING.into(),
            marker_type: Marker::LINE_LIST,
            scale: Vector3 {
                x: CLOSING_LINE_WIDTH_M,
                y: 0.0,
                z: 0.0,
            },
            ..base
        });
    }
    MarkerArray { markers }
}

#[cfg(test)]
mod tests;
