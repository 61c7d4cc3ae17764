//! The judge: does a two-finger parallel grasp from above hold the object, and if not, the
//! first reason, from the exact geometry of the scene's primitives (never from a cloud).
//!
//! # The grasp
//! A [`ParallelGrasp`] is two finger points and an approach. The finger points are where the
//! fingers' inner faces cross the closing line, at the fingertips' height: the gripper comes
//! down until its fingertips reach that height, with its fingers open to the distance between
//! the points (the grasp's opening). The closing axis is the horizontal line through them.
//! Only approaches straight from above are modelled (the planner's and the baselines'); any
//! other approach is an error, not a verdict.
//!
//! # The rules, in the order they are checked (the first that fails is the reason)
//! In the grasp frame (origin between the finger points, x along the closing axis from the
//! first finger to the second, y across, z up; `o` the opening, `t`, `w`, `L` the finger's
//! thickness, width and length):
//! 1. **Approach.** Each finger is the box `t x w` beside its finger point, outside the
//!    opening, from the fingertip up; the palm is `palm_length x palm_width` (at least as long
//!    as both fingers and the opening), from `L` above the fingertips up. Swept from above down
//!    to their places, they hit an object when some object rises above their bottom anywhere
//!    over their footprint ([`Outcome::ApproachCollision`], naming the object and the part),
//!    and the table when the fingertips are below it ([`Outcome::TableCollision`]).
//! 2. **Closing.** Each finger's inner face (`w x L`) moves towards the other finger, up to
//!    the other's starting place; its first touch is the nearest object surface along its
//!    rays (a lattice over the face). Neither touching anything is [`Outcome::OnTable`] when
//!    no object stands under the closing region, else [`Outcome::OnNothing`] (the fingers
//!    close in the air above an object). First touches on different objects are
//!    [`Outcome::TwoObjects`]. The object's extent between the two touches must be at most the
//!    stroke ([`Outcome::TooWide`]), and the fingers must overlap it along the approach by at
//!    least `min_depth_m`: `min(object top, fingertip + L) - max(object bottom, fingertip)`,
//!    the top taken over the closing region ([`Outcome::Shallow`]).
//! 3. **Stability.** A finger's contact is the object surface within `contact_tolerance_m` of
//!    its first touch (a pad that gives a little); its normal is the mean of the primitive's
//!    exact outward normals there. The grasp is antipodal when each finger's closing force
//!    lies inside its contact's friction cone: the angle between the force and the inward
//!    normal is at most `atan(mu)` ([`Outcome::NotAntipodal`]). The object's centre of mass
//!    must lie within `com_tolerance_m` of the closing line across it (along the fingers'
//!    width; [`Outcome::OffCentre`]).
//!
//! Comparisons allow [`TOLERANCE_M`] of rounding, so a box exactly as wide as the stroke fits.

use serde::{Deserialize, Serialize};
use topograsp_synth::scene::{Scene, Shape};

use crate::error::{JudgeError, Result};
use crate::gripper::Gripper;

/// Rounding allowed in every comparison with a threshold, metres (or radians).
pub const TOLERANCE_M: f64 = 1e-9;

/// A two-finger grasp from above, in the table frame (metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParallelGrasp {
    /// Where the fingers' inner faces cross the closing line, at the fingertips' height.
    pub finger_points: [[f64; 3]; 2],
    /// The approach vector (haf_grasping's convention: `(0, 0, 1)` comes straight down).
    pub approach: [f64; 3],
}

impl ParallelGrasp {
    /// A grasp from straight above centred at (x, y), closing along the direction `roll_rad`
    /// from the table's x axis, opened to `opening_m`, fingertips at height `z_m`.
    pub fn from_above(centre_m: [f64; 2], roll_rad: f64, opening_m: f64, z_m: f64) -> Self {
        let (s, c) = roll_rad.sin_cos();
        let h = opening_m / 2.0;
        ParallelGrasp {
            finger_points: [
                [centre_m[0] - c * h, centre_m[1] - s * h, z_m],
                [centre_m[0] + c * h, centre_m[1] + s * h, z_m],
            ],
            approach: [0.0, 0.0, 1.0],
        }
    }

    /// The distance between the finger points, metres.
    pub fn opening_m(&self) -> f64 {
        let [a, b] = self.finger_points;
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
    }
}

/// The judge's verdict: success, or the first rule that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The grasp holds.
    Success,
    /// A finger or the palm hits an object on the way down.
    ApproachCollision,
    /// The fingertips reach below the table.
    TableCollision,
    /// The fingers close on nothing, over the bare table.
    OnTable,
    /// The fingers close on nothing, in the air above an object.
    OnNothing,
    /// The fingers first touch two different objects.
    TwoObjects,
    /// The object between the fingers is wider than the stroke.
    TooWide,
    /// The fingers overlap the object along the approach by less than the minimum depth.
    Shallow,
    /// A finger's closing force lies outside its contact's friction cone.
    NotAntipodal,
    /// The object's centre of mass is too far from the closing line.
    OffCentre,
}

impl Outcome {
    /// Every outcome: success first, then the failures in the order they are checked.
    pub const ALL: [Outcome; 10] = [
        Outcome::Success,
        Outcome::ApproachCollision,
        Outcome::TableCollision,
        Outcome::OnTable,
        Outcome::OnNothing,
        Outcome::TwoObjects,
        Outcome::TooWide,
        Outcome::Shallow,
        Outcome::NotAntipodal,
        Outcome::OffCentre,
    ];

    /// The name in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::ApproachCollision => "approach_collision",
            Outcome::TableCollision => "table_collision",
            Outcome::OnTable => "on_table",
            Outcome::OnNothing => "on_nothing",
            Outcome::TwoObjects => "two_objects",
            Outcome::TooWide => "too_wide",
            Outcome::Shallow => "shallow",
            Outcome::NotAntipodal => "not_antipodal",
            Outcome::OffCentre => "off_centre",
        }
    }

    /// The stage of the rule: `approach`, `closing` or `stability` (`success` for success).
    pub fn stage(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::ApproachCollision | Outcome::TableCollision => "approach",
            Outcome::NotAntipodal | Outcome::OffCentre => "stability",
            _ => "closing",
        }
    }

    /// The outcome by name.
    pub fn from_name(name: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.as_str() == name)
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which part of the gripper hit something on the way down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The finger at the first finger point.
    Finger1,
    /// The finger at the second finger point.
    Finger2,
    /// The palm.
    Palm,
}

/// One finger's contact, table frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// The mean point of the contact patch, metres.
    pub point_m: [f64; 3],
    /// The mean outward surface normal there (unit length).
    pub normal: [f64; 3],
    /// The angle between the finger's closing force and the inward normal, radians.
    pub angle_rad: f64,
}

/// What the judge found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Success, or the first failed rule.
    pub outcome: Outcome,
    /// The grasped object (or, for a collision, the one hit; for `on_nothing` the one below).
    pub object: Option<usize>,
    /// For [`Outcome::TwoObjects`]: the object the second finger touched first.
    pub other_object: Option<usize>,
    /// For [`Outcome::ApproachCollision`]: the part that hit.
    pub part: Option<Part>,
    /// Both fingers' contacts, once the fingers closed on one object.
    pub contacts: Option<[Contact; 2]>,
    /// The object's extent between the two first touches, metres.
    pub width_m: Option<f64>,
    /// The fingers' overlap with the object along the approach, metres.
    pub depth_m: Option<f64>,
    /// Distance of the object's centre of mass from the closing line, across it, metres.
    pub com_offset_m: Option<f64>,
}

impl Verdict {
    fn failed(outcome: Outcome) -> Self {
        Verdict {
            outcome,
            object: None,
            other_object: None,
            part: None,
            contacts: None,
            width_m: None,
            depth_m: None,
            com_offset_m: None,
        }
    }

    /// True for [`Outcome::Success`].
    pub fn success(&self) -> bool {
        self.outcome == Outcome::Success
    }
}

/// The grasp frame: origin between the finger points (at z = 0), x along the closing axis.
struct Frame {
    centre: [f64; 2],
    cos: f64,
    sin: f64,
}

impl Frame {
    fn shape(&self, s: &Shape) -> Shape {
        s.moved([-self.centre[0], -self.centre[1], 0.0])
            .turned(-self.sin.atan2(self.cos))
    }

    fn vector_to_table(&self, v: [f64; 3]) -> [f64; 3] {
        [
            self.cos * v[0] - self.sin * v[1],
            self.sin * v[0] + self.cos * v[1],
            v[2],
        ]
    }

    fn point_to_table(&self, p: [f64; 3]) -> [f64; 3] {
        let v = self.vector_to_table(p);
        [v[0] + self.centre[0], v[1] + self.centre[1], v[2]]
    }
}

/// `n >= 1` intervals from `lo` to `hi` at most `step` long: the `n + 1` samples.
fn samples(lo: f64, hi: f64, step: f64) -> impl Iterator<Item = f64> {
    let n = (((hi - lo) / step).ceil() as usize).max(1);
    (0..=n).map(move |k| lo + (hi - lo) * k as f64 / n as f64)
}

/// An axis-aligned rectangle of the grasp frame's x-y plane.
#[derive(Debug, Clone, Copy)]
struct Rect {
    x: (f64, f64),
    y: (f64, f64),
}

impl Rect {
    /// True when the circle around (cx, cy) of radius r may meet the rectangle.
    fn near(&self, (cx, cy): (f64, f64), r: f64) -> bool {
        let dx = (self.x.0 - cx).max(cx - self.x.1).max(0.0);
        let dy = (self.y.0 - cy).max(cy - self.y.1).max(0.0);
        dx * dx + dy * dy <= r * r
    }

    /// The highest top of `shape` over the rectangle (on a lattice of `step`), if it covers
    /// any of it.
    fn max_top(&self, shape: &Shape, step: f64) -> Option<f64> {
        if !self.near(shape.footprint_centre(), shape.footprint_radius()) {
            return None;
        }
        let mut best: Option<f64> = None;
        for x in samples(self.x.0, self.x.1, step) {
            for y in samples(self.y.0, self.y.1, step) {
                if let Some(z) = shape.top_at(x, y) {
                    best = Some(best.map_or(z, |b| b.max(z)));
                }
            }
        }
        best
    }
}

/// One ray's nearest hit: its distance, object, point and outward normal (grasp frame).
#[derive(Debug, Clone, Copy)]
struct RayHit {
    t: f64,
    object: usize,
    point: [f64; 3],
    normal: [f64; 3],
}

/// The first hits of one finger's face moving along `dir` (+1 or -1 along x) from `x0`, over
/// at most `reach` metres.
fn sweep(
    shapes: &[Shape],
    candidates: &[usize],
    x0: f64,
    dir: f64,
    reach: f64,
    (w_half, z0, z1): (f64, f64, f64),
    step: f64,
) -> Vec<RayHit> {
    let d = [dir, 0.0, 0.0];
    let mut hits = Vec::new();
    for y in samples(-w_half, w_half, step / 2.0) {
        for z in samples(z0, z1, step) {
            let o = [x0, y, z];
            let mut best: Option<RayHit> = None;
            for &k in candidates {
                if let Some(h) = shapes[k].intersect(o, d) {
                    if h.t <= reach + TOLERANCE_M && best.is_none_or(|b| h.t < b.t) {
                        // the first hit of a ray from outside is an entry: the outward normal
                        // faces the ray
                        let n = h.normal;
                        let n = if n[0] * d[0] > 0.0 {
                            [-n[0], -n[1], -n[2]]
                        } else {
                            n
                        };
                        best = Some(RayHit {
                            t: h.t,
                            object: k,
                            point: [x0 + dir * h.t, y, z],
                            normal: n,
                        });
                    }
                }
            }
            hits.extend(best);
        }
    }
    hits
}

/// The contact patch of `object` in `hits` within `tol` of its first touch `t_first`: mean
/// point and mean unit normal (grasp frame).
fn patch(hits: &[RayHit], object: usize, t_first: f64, tol: f64) -> ([f64; 3], [f64; 3]) {
    let mut p = [0.0; 3];
    let mut n = [0.0; 3];
    let mut count = 0.0;
    for h in hits
        .iter()
        .filter(|h| h.object == object && h.t <= t_first + tol)
    {
        for k in 0..3 {
            p[k] += h.point[k];
            n[k] += h.normal[k];
        }
        count += 1.0;
    }
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    (
        [p[0] / count, p[1] / count, p[2] / count],
        [n[0] / len, n[1] / len, n[2] / len],
    )
}

fn first(hits: &[RayHit]) -> Option<RayHit> {
    hits.iter()
        .copied()
        .reduce(|a, b| if b.t < a.t { b } else { a })
}

/// Judges `grasp` on `scene` with `gripper` (see the module docs for the rules).
///
/// Errors: a gripper parameter out of range, non-finite finger points, finger points less
/// than 1 um apart or at different heights, or an approach that is not straight from above.
pub fn judge(scene: &Scene, gripper: &Gripper, grasp: &ParallelGrasp) -> Result<Verdict> {
    gripper.validate()?;
    let [f1, f2] = grasp.finger_points;
    let a = grasp.approach;
    if !(f1.iter().chain(&f2).chain(&a).all(|v| v.is_finite())) {
        return Err(JudgeError::Grasp(format!(
            "finger points {:?} and approach {a:?} must be finite",
            grasp.finger_points
        )));
    }
    let a_len = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if a_len == 0.0 || a[0].abs() + a[1].abs() > 1e-6 * a_len {
        return Err(JudgeError::Grasp(format!(
            "approach {a:?}: only grasps from straight above ((0, 0, 1)) are modelled"
        )));
    }
    if (f1[2] - f2[2]).abs() > 1e-6 {
        return Err(JudgeError::Grasp(format!(
            "finger points at heights {} and {}: the closing line must be horizontal",
            f1[2], f2[2]
        )));
    }
    let (dx, dy) = (f2[0] - f1[0], f2[1] - f1[1]);
    let opening = dx.hypot(dy);
    if opening < 1e-6 {
        return Err(JudgeError::Grasp(format!(
            "finger points {:?} are {opening} m apart: expected an opening",
            grasp.finger_points
        )));
    }
    let frame = Frame {
        centre: [(f1[0] + f2[0]) / 2.0, (f1[1] + f2[1]) / 2.0],
        cos: dx / opening,
        sin: dy / opening,
    };
    let z_tip = (f1[2] + f2[2]) / 2.0;
    let g = gripper;
    let step = g.sample_step_m;
    let shapes: Vec<Shape> = scene
        .objects
        .iter()
        .map(|o| frame.shape(&o.shape))
        .collect();
    let (h, t, w) = (opening / 2.0, g.finger_thickness_m, g.finger_width_m);

    // 1. approach
    let finger_1 = Rect {
        x: (-h - t, -h),
        y: (-w / 2.0, w / 2.0),
    };
    let finger_2 = Rect {
        x: (h, h + t),
        y: (-w / 2.0, w / 2.0),
    };
    let palm_half = (g.palm_length() / 2.0).max(h + t);
    let palm = Rect {
        x: (-palm_half, palm_half),
        y: (-g.palm_width_m / 2.0, g.palm_width_m / 2.0),
    };
    let z_palm = z_tip + g.finger_length_m;
    for (k, s) in shapes.iter().enumerate() {
        for (part, rect, z) in [
            (Part::Finger1, finger_1, z_tip),
            (Part::Finger2, finger_2, z_tip),
            (Part::Palm, palm, z_palm),
        ] {
            if rect
                .max_top(s, step)
                .is_some_and(|top| top > z + TOLERANCE_M)
            {
                return Ok(Verdict {
                    object: Some(k),
                    part: Some(part),
                    ..Verdict::failed(Outcome::ApproachCollision)
                });
            }
        }
    }
    if z_tip < -TOLERANCE_M {
        return Ok(Verdict::failed(Outcome::TableCollision));
    }

    // 2. closing
    let between = Rect {
        x: (-h, h),
        y: (-w / 2.0, w / 2.0),
    };
    let z_top = z_tip + g.finger_length_m;
    let candidates: Vec<usize> = (0..shapes.len())
        .filter(|&k| {
            let s = &shapes[k];
            between.near(s.footprint_centre(), s.footprint_radius())
                && s.top_m() >= z_tip - TOLERANCE_M
                && s.bottom_m() <= z_top + TOLERANCE_M
        })
        .collect();
    let face = (w / 2.0, z_tip, z_top);
    let hits_1 = sweep(&shapes, &candidates, -h, 1.0, opening, face, step);
    let hits_2 = sweep(&shapes, &candidates, h, -1.0, opening, face, step);
    let (Some(c1), Some(c2)) = (first(&hits_1), first(&hits_2)) else {
        let below = (0..shapes.len()).find(|&k| between.max_top(&shapes[k], step).is_some());
        return Ok(match below {
            Some(k) => Verdict {
                object: Some(k),
                ..Verdict::failed(Outcome::OnNothing)
            },
            None => Verdict::failed(Outcome::OnTable),
        });
    };
    if c1.object != c2.object {
        return Ok(Verdict {
            object: Some(c1.object),
            other_object: Some(c2.object),
            ..Verdict::failed(Outcome::TwoObjects)
        });
    }
    let k = c1.object;
    let mut v = Verdict {
        object: Some(k),
        ..Verdict::failed(Outcome::TooWide)
    };
    let width = opening - c1.t - c2.t;
    v.width_m = Some(width);
    if width > g.stroke_m + TOLERANCE_M {
        return Ok(v);
    }
    let s = &shapes[k];
    let top = between.max_top(s, step).unwrap_or(s.top_m());
    let depth = top.min(z_top) - s.bottom_m().max(z_tip);
    v.depth_m = Some(depth);
    if depth < g.min_depth_m - TOLERANCE_M {
        v.outcome = Outcome::Shallow;
        return Ok(v);
    }

    // 3. stability
    let tol = g.contact_tolerance_m;
    let (p1, n1) = patch(&hits_1, k, c1.t, tol);
    let (p2, n2) = patch(&hits_2, k, c2.t, tol);
    // finger 1 pushes along +x, finger 2 along -x; the inward normal is -n
    let angle_1 = (-n1[0]).clamp(-1.0, 1.0).acos();
    let angle_2 = n2[0].clamp(-1.0, 1.0).acos();
    let contact = |p, n, angle_rad| Contact {
        point_m: frame.point_to_table(p),
        normal: frame.vector_to_table(n),
        angle_rad,
    };
    v.contacts = Some([contact(p1, n1, angle_1), contact(p2, n2, angle_2)]);
    let com = s.centre_of_mass();
    v.com_offset_m = Some(com[1].abs());
    let cone = g.friction_cone_rad();
    v.outcome = if angle_1 > cone + TOLERANCE_M || angle_2 > cone + TOLERANCE_M {
        Outcome::NotAntipodal
    } else if com[1].abs() > g.com_tolerance_m + TOLERANCE_M {
        Outcome::OffCentre
    } else {
        Outcome::Success
    };
    Ok(v)
}
