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
