//! The labelling rule (thesis chapter 4, "Extending Sample Database"), from exact geometry.

use serde::{Deserialize, Serialize};

/// The rule's verdict on a scene: graspable, or why not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// A successful grasp.
    Graspable,
    /// Nothing lies under the scene centre (the table is there).
    NothingAtCentre,
    /// The centre is within `edge_margin_m` of the object's side along the closing axis.
    CentreOnEdge,
    /// The object is wider than `max_width_m` along the closing axis.
    TooWide,
    /// A finger position falls outside the 14 x 14 cm scene.
    FingerOutsideScene,
    /// The object stands less than `min_depth_m` above its support.
    TooFlat,
    /// Another object stands where a finger must go.
    FingerBlocked,
}

impl Cause {
    /// Every failure cause, in a fixed order (that of [`crate::config::CauseShares::as_array`]).
    pub const FAILURES: [Cause; 6] = [
        Cause::NothingAtCentre,
        Cause::CentreOnEdge,
        Cause::TooWide,
        Cause::FingerOutsideScene,
        Cause::TooFlat,
        Cause::FingerBlocked,
    ];

    /// Every verdict: graspable first, then the failures.
    pub const ALL: [Cause; 7] = [
        Cause::Graspable,
        Cause::NothingAtCentre,
        Cause::CentreOnEdge,
        Cause::TooWide,
        Cause::FingerOutsideScene,
        Cause::TooFlat,
        Cause::FingerBlocked,
    ];

    /// The name written to manifests.
    pub fn as_str(self) -> &'static str {
        match self {
            Cause::Graspable => "graspable",
            Cause::NothingAtCentre => "nothing_at_centre",
            Cause::CentreOnEdge => "centre_on_edge",
            Cause::TooWide => "too_wide",
            Cause::FingerOutsideScene => "finger_outside_scene",
            Cause::TooFlat => "too_flat",
            Cause::FingerBlocked => "finger_blocked",
        }
    }

    /// The verdict by its manifest name.
    pub fn from_name(name: &str) -> Option<Cause> {
        Cause::ALL.into_iter().find(|c| c.as_str() == name)
    }

    /// +1 for [`Cause::Graspable`], else -1.
    pub fn label(self) -> i8 {
        if self == Cause::Graspable {
            1
        } else {
            -1
        }
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

use crate::config::GraspRule;
use crate::scene::Scene;

/// Comparisons with the rule's constants allow this much rounding, metres (so a box exactly
/// 10 cm wide counts as 10 cm).
pub const TOLERANCE_M: f64 = 1e-9;

/// Sampling step for maxima over finger footprints and the object's top, metres. The shapes'
/// tops are evaluated exactly at each sample; flat tops are therefore exact.
pub const SAMPLE_STEP_M: f64 = 0.001;

/// The rule's verdict on a scene and what it measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Graspable, or the first failed condition.
    pub cause: Cause,
    /// The object under the scene centre (the highest surface there), if any.
    pub centre_object: Option<usize>,
    /// That object's extent along table x within the fingers' band, metres.
    pub width_m: Option<f64>,
    /// The smaller finger depth (object top minus the highest surface under a finger), metres.
    pub depth_m: Option<f64>,
}

impl Verdict {
    /// +1 when graspable, else -1.
    pub fn label(&self) -> i8 {
        self.cause.label()
    }
}

/// `n >= 2` evenly spaced samples from `lo` to `hi` inclusive, at most `SAMPLE_STEP_M` apart.
fn samples(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    let n = (((hi - lo) / SAMPLE_STEP_M).ceil() as usize).max(1);
    (0..=n).map(move |k| lo + (hi - lo) * k as f64 / n as f64)
}

/// Applies the labelling rule to the exact geometry of `scene`.
///
/// The conditions, checked in this order (the first that fails is the cause):
/// 1. an object covers the centre (0, 0) (else [`Cause::NothingAtCentre`]); with a heap, the
///    highest object there is the one to grasp;
/// 2. its extent `[x_lo, x_hi]` along x within the band `|y| <= finger_half_width_m` is at most
///    `max_width_m` ([`Cause::TooWide`]);
/// 3. the centre is at least `edge_margin_m` inside it: `-x_lo` and `x_hi` both
///    `>= edge_margin_m` ([`Cause::CentreOnEdge`]);
/// 4. the fingers, centred at `x_lo - finger_clearance_m` and `x_hi + finger_clearance_m`, lie
///    inside the scene, `|x| <= scene_half_m` ([`Cause::FingerOutsideScene`]);
/// 5. under each finger's footprint the highest surface is at least `min_depth_m` below the
///    object's top (its highest point within the band between the fingers). When it is not,
///    the cause is [`Cause::FingerBlocked`] if another object (not the table and not what the
///    object rests on) is under that finger, else [`Cause::TooFlat`].
pub fn judge(scene: &Scene, rule: &GraspRule) -> Verdict {
    let mut v = Verdict {
        cause: Cause::NothingAtCentre,
        centre_object: None,
        width_m: None,
        depth_m: None,
    };
    let (_, Some(k)) = scene.height_at(0.0, 0.0) else {
        return v;
    };
    v.centre_object = Some(k);
    let shape = &scene.objects[k].shape;
    let b = rule.finger_half_width_m;
    let Some((x_lo, x_hi)) = shape.x_extent_in_band(b) else {
        // cannot happen for a footprint that covers (0, 0); treat it as nothing there
        v.centre_object = None;
        return v;
    };
    let width = x_hi - x_lo;
    v.width_m = Some(width);
    if width > rule.max_width_m + TOLERANCE_M {
        v.cause = Cause::TooWide;
        return v;
    }
    if -x_lo < rule.edge_margin_m - TOLERANCE_M || x_hi < rule.edge_margin_m - TOLERANCE_M {
        v.cause = Cause::CentreOnEdge;
        return v;
    }
    let fingers = [
        x_lo - rule.finger_clearance_m,
        x_hi + rule.finger_clearance_m,
    ];
    if fingers
        .iter()
        .any(|x| x.abs() > rule.scene_half_m + TOLERANCE_M)
    {
        v.cause = Cause::FingerOutsideScene;
        return v;
    }
    // the object's top between the fingers
    let mut top = f64::NEG_INFINITY;
    for x in samples(x_lo, x_hi) {
        for y in samples(-b, b) {
            if let Some(z) = shape.top_at(x, y) {
                top = top.max(z);
            }
        }
    }
    // what the object rests on, all the way down
    let mut supports = Vec::new();
    let mut cur = scene.objects[k].resting_on;
    while let Some(s) = cur {
        if supports.contains(&s) || s >= scene.objects.len() {
            break;
        }
        supports.push(s);
        cur = scene.objects[s].resting_on;
    }
    let mut depth = f64::INFINITY;
    let mut blocked = false;
    for xf in fingers {
        let l = rule.finger_half_length_m;
        let mut surface = (f64::NEG_INFINITY, None);
        for x in samples(xf - l, xf + l) {
            for y in samples(-b, b) {
                let h = scene.height_at(x, y);
                if h.0 > surface.0 {
                    surface = h;
                }
            }
        }
        let d = top - surface.0;
        depth = depth.min(d);
        if d < rule.min_depth_m - TOLERANCE_M {
            if let Some(o) = surface.1 {
                if o != k && !supports.contains(&o) {
                    blocked = true;
                }
            }
        }
    }
    v.depth_m = Some(depth);
    v.cause = if depth >= rule.min_depth_m - TOLERANCE_M {
        Cause::Graspable
    } else if blocked {
        Cause::FingerBlocked
    } else {
        Cause::TooFlat
    };
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectKind, SceneObject, Shape};

    fn boxed(x0: f64, x1: f64, y_half: f64, z0: f64, height: f64) -> SceneObject {
        SceneObject {
            kind: ObjectKind::Box,
            shape: Shape::Box {
                centre_m: [(x0 + x1) / 2.0, 0.0, z0 + height / 2.0],
                size_m: [x1 - x0, 2.0 * y_half, height],
                yaw_rad: 0.0,
            },
            resting_on: None,
        }
    }

    fn judge_objects(objects: Vec<SceneObject>) -> Verdict {
        judge(&Scene { objects }, &GraspRule::default())
    }

    #[test]
    fn a_narrow_tall_box_at_the_centre_is_graspable() {
        let v = judge_objects(vec![boxed(-0.03, 0.03, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::Graspable);
        assert_eq!(v.centre_object, Some(0));
        assert!((v.width_m.unwrap() - 0.06).abs() < 1e-12);
        assert!((v.depth_m.unwrap() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn width_exactly_10_cm_is_graspable_and_a_bit_more_is_too_wide() {
        let v = judge_objects(vec![boxed(-0.05, 0.05, 0.02, 0.0, 0.1)]);
        assert_eq!(v.width_m, Some(0.1));
        assert_eq!(v.cause, Cause::Graspable);
        let v = judge_objects(vec![boxed(-0.0501, 0.0501, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::TooWide);
    }

    #[test]
    fn depth_exactly_4_cm_is_graspable_and_a_bit_less_is_too_flat() {
        let v = judge_objects(vec![boxed(-0.03, 0.03, 0.02, 0.0, 0.04)]);
        assert_eq!(v.cause, Cause::Graspable);
        assert!((v.depth_m.unwrap() - 0.04).abs() < 1e-12);
        let v = judge_objects(vec![boxed(-0.03, 0.03, 0.02, 0.0, 0.0399)]);
        assert_eq!(v.cause, Cause::TooFlat);
    }

    #[test]
    fn nothing_at_the_centre() {
        let v = judge_objects(vec![boxed(0.01, 0.05, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::NothingAtCentre);
        assert_eq!(v.centre_object, None);
        assert_eq!(judge_objects(Vec::new()).cause, Cause::NothingAtCentre);
    }

    #[test]
    fn centre_on_the_edge() {
        let v = judge_objects(vec![boxed(-0.005, 0.055, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::CentreOnEdge);
        // exactly at the margin is fine
        let v = judge_objects(vec![boxed(-0.01, 0.05, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::Graspable);
    }

    #[test]
    fn finger_outside_the_scene() {
        // x_hi + clearance = 0.065 + 0.008 > 0.07
        let v = judge_objects(vec![boxed(-0.015, 0.065, 0.02, 0.0, 0.1)]);
        assert_eq!(v.cause, Cause::FingerOutsideScene);
    }

    #[test]
    fn a_flat_book_is_too_flat() {
        let v = judge_objects(vec![boxed(-0.04, 0.04, 0.06, 0.0, 0.02)]);
        assert_eq!(v.cause, Cause::TooFlat);
        assert!((v.depth_m.unwrap() - 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_neighbour_where_a_finger_goes_blocks_it() {
        let v = judge_objects(vec![
            boxed(-0.03, 0.03, 0.02, 0.0, 0.1),
            boxed(0.035, 0.07, 0.03, 0.0, 0.08),
        ]);
        assert_eq!(v.cause, Cause::FingerBlocked);
        assert!((v.depth_m.unwrap() - 0.02).abs() < 1e-12);
        // a low neighbour leaves enough depth
        let v = judge_objects(vec![
            boxed(-0.03, 0.03, 0.02, 0.0, 0.1),
            boxed(0.035, 0.07, 0.03, 0.0, 0.06),
        ]);
        assert_eq!(v.cause, Cause::Graspable);
    }

    #[test]
    fn on_a_heap_the_top_object_is_judged_against_its_support() {
        let base = boxed(-0.1, 0.1, 0.1, 0.0, 0.02);
        let mut top = boxed(-0.03, 0.03, 0.02, 0.02, 0.05);
        top.resting_on = Some(0);
        let v = judge_objects(vec![base, top]);
        assert_eq!(v.cause, Cause::Graspable);
        assert_eq!(v.centre_object, Some(1));
        assert!((v.depth_m.unwrap() - 0.05).abs() < 1e-12);
        let mut low = boxed(-0.03, 0.03, 0.02, 0.02, 0.03);
        low.resting_on = Some(0);
        let v = judge_objects(vec![base, low]);
        // 5 cm above the table, but only 3 cm above the book it lies on
        assert_eq!(v.cause, Cause::TooFlat);
    }

    #[test]
    fn rule_constants_are_parameters() {
        let wide = Scene {
            objects: vec![boxed(-0.05, 0.05, 0.02, 0.0, 0.1)],
        };
        let strict = GraspRule {
            max_width_m: 0.08,
            ..GraspRule::default()
        };
        assert_eq!(judge(&wide, &strict).cause, Cause::TooWide);
        let deep = GraspRule {
            min_depth_m: 0.12,
            ..GraspRule::default()
        };
        assert_eq!(judge(&wide, &deep).cause, Cause::TooFlat);
    }

    #[test]
    fn cause_names_round_trip() {
        for c in Cause::ALL {
            assert_eq!(Cause::from_name(c.as_str()), Some(c));
            assert_eq!(c.label(), if c == Cause::Graspable { 1 } else { -1 });
        }
        assert_eq!(Cause::from_name("nope"), None);
    }
}
