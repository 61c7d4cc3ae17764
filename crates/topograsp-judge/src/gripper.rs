//! The two-finger parallel gripper the judge simulates, with documented defaults.
//!
//! | field | default | range | meaning |
//! |---|---|---|---|
//! | `finger_thickness_m` | 0.01 | > 0 | a finger's size along the closing axis |
//! | `finger_width_m` | 0.02 | > 0 | a finger's size across the closing axis (the contact band) |
//! | `finger_length_m` | 0.05 | > 0 | a finger's length along the approach, fingertip to palm |
//! | `palm_width_m` | 0.02 | > 0 | the palm's size across the closing axis |
//! | `palm_length_m` | `None` = stroke + 2 finger thicknesses | > 0 | the palm's size along the closing axis |
//! | `stroke_m` | 0.10 | > 0 | the widest the fingers open (inner faces) |
//! | `min_depth_m` | 0.015 | >= 0 | the least overlap of fingers and object along the approach |
//! | `friction` | 0.5 | >= 0 | Coulomb coefficient mu of the friction cones |
//! | `com_tolerance_m` | 0.01 | >= 0 | the largest distance of the object's centre of mass from the closing line, across it |
//! | `contact_tolerance_m` | 0.001 | > 0 | how far a finger pad gives: object surface within this of the first touch is in contact |
//! | `sample_step_m` | 0.001 | 0.0001..=0.005 | lattice step of the collision and contact sampling (contact rays at half of it across) |

use serde::{Deserialize, Serialize};

use crate::error::{JudgeError, Result};

/// A two-finger parallel gripper approaching from above: two box fingers hanging from a box
/// palm, closing along one horizontal axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// A finger's size along the closing axis, metres.
    pub finger_thickness_m: f64,
    /// A finger's size across the closing axis, metres.
    pub finger_width_m: f64,
    /// A finger's length along the approach, metres.
    pub finger_length_m: f64,
    /// The palm's size across the closing axis, metres.
    pub palm_width_m: f64,
    /// The palm's size along the closing axis, metres (`None`: the stroke plus both fingers).
    pub palm_length_m: Option<f64>,
    /// The widest opening between the fingers' inner faces, metres.
    pub stroke_m: f64,
    /// The least finger overlap with the object along the approach, metres.
    pub min_depth_m: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// The largest distance of the centre of mass from the closing line, across it, metres.
    pub com_tolerance_m: f64,
    /// Object surface within this distance of a finger's first touch is in contact, metres.
    pub contact_tolerance_m: f64,
    /// Sampling step, metres.
    pub sample_step_m: f64,
}

impl Default for Gripper {
    fn default() -> Self {
        Self {
            finger_thickness_m: 0.01,
            finger_width_m: 0.02,
            finger_length_m: 0.05,
            palm_width_m: 0.02,
            palm_length_m: None,
            stroke_m: 0.10,
            min_depth_m: 0.015,
            friction: 0.5,
            com_tolerance_m: 0.01,
            contact_tolerance_m: 0.001,
            sample_step_m: 0.001,
        }
    }
}

fn bad(name: &'static str, message: String) -> JudgeError {
    JudgeError::Gripper { name, message }
}

fn positive(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(
            name,
            format!("{v}: expected a positive number of metres"),
        ))
    }
}

fn non_negative(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(name, format!("{v}: expected a number >= 0")))
    }
}

impl Gripper {
    /// The palm's size along the closing axis, metres.
    pub fn palm_length(&self) -> f64 {
        self.palm_length_m
            .unwrap_or(self.stroke_m + 2.0 * self.finger_thickness_m)
    }

    /// Half the opening angle of the friction cone, radians (`atan(mu)`).
    pub fn friction_cone_rad(&self) -> f64 {
        self.friction.atan()
    }

    /// Checks every field's range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        positive("finger_thickness_m", self.finger_thickness_m)?;
        positive("finger_width_m", self.finger_width_m)?;
        positive("finger_length_m", self.finger_length_m)?;
        positive("palm_width_m", self.palm_width_m)?;
        if let Some(p) = self.palm_length_m {
            positive("palm_length_m", p)?;
        }
        positive("stroke_m", self.stroke_m)?;
        non_negative("min_depth_m", self.min_depth_m)?;
        if self.min_depth_m > self.finger_length_m {
            return Err(bad(
                "min_depth_m",
                format!(
                    "{} is more than the finger length {}: no grasp could pass",
                    self.min_depth_m, self.finger_length_m
                ),
            ));
        }
        non_negative("friction", self.friction)?;
        non_negative("com_tolerance_m", self.com_tolerance_m)?;
        positive("contact_tolerance_m", self.contact_tolerance_m)?;
        if !(self.sample_step_m.is_finite() && (0.0001..=0.005).contains(&self.sample_step_m)) {
            return Err(bad(
                "sample_step_m",
                format!("{}: expected 0.0001..=0.005 metres", self.sample_step_m),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_errors_name_the_field() {
        let g = Gripper::default();
        g.validate().unwrap();
        assert!((g.palm_length() - 0.12).abs() < 1e-12);
        assert!((g.friction_cone_rad().to_degrees() - 26.565_051_177).abs() < 1e-6);
        let e = Gripper { stroke_m: 0.0, ..g }
            .validate()
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "invalid gripper parameter stroke_m: 0: expected a positive number of metres"
        );
        let e = Gripper {
            min_depth_m: 0.06,
            ..g
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("more than the finger length"), "{e}");
    }
}
