//! The generator's parameters, with documented defaults, and the presets.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `train_scenes` | 2,869 | >= 0 | scenes in `train/` |
//! | `test_scenes` | 560 | >= 0 | scenes in `test/` |
//! | `positive_fraction` | 0.36 | 0..=1 | share of graspable scenes (the thesis's test set has about 64 % failures) |
//! | `cause_shares` | see [`CauseShares`] | >= 0, sum > 0 | relative share of each failure cause among the negatives |
//! | `clutter` | 1.5 | 0..=10 | mean number of extra objects around the centre |
//! | `heap_fraction` | 0.25 | 0..=1 | share of scenes whose centre object rests on another object |
//! | `hard_fraction` | 0.35 | 0..=1 | share of scenes drawn close to a rule boundary (width near 10 cm, depth near 4 cm) |
//! | `camera_distance_m` | 0.5..1.0 | > 0.1 | distance from the camera to the scene centre |
//! | `camera_elevation_rad` | 30..70 degrees | (0, 90) degrees | camera's downward viewing angle from horizontal |
//! | `sensor` | see [`SensorConfig`] | | the depth camera |
//! | `rule` | see [`GraspRule`] | | the labelling rule |

use serde::{Deserialize, Serialize};

use crate::error::{Result, SynthError};

/// The thesis's labelling rule (chapter 4, "Extending Sample Database"), with its constants.
///
/// A scene is graspable iff an object lies under the scene centre, the centre is at least
/// `edge_margin_m` inside that object along the closing axis (table x), the object's extent
/// along x (within the fingers' band `|y| <= finger_half_width_m`) is at most `max_width_m`,
/// both finger positions (`finger_clearance_m` outside the object along x) lie inside the scene
/// (`|x| <= scene_half_m`), and at both the surface is at least `min_depth_m` below the object's
/// top.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspRule {
    /// Largest graspable extent along the closing axis, metres (thesis: 10 cm).
    pub max_width_m: f64,
    /// Smallest finger depth, metres (thesis: 4 cm).
    pub min_depth_m: f64,
    /// Half the side of the scene square, metres (thesis: 14 cm square, so 7 cm).
    pub scene_half_m: f64,
    /// Gap between the object's side and a finger's centre, metres.
    pub finger_clearance_m: f64,
    /// Half the finger's size along the closing axis, metres (the finger's footprint is
    /// `2 * finger_half_length_m` along x by `2 * finger_half_width_m` along y).
    pub finger_half_length_m: f64,
    /// Half the finger's width across the closing axis (along y), metres.
    pub finger_half_width_m: f64,
    /// The centre must be at least this far inside the object along x, metres, or the grasp
    /// is "on the edge".
    pub edge_margin_m: f64,
}

impl Default for GraspRule {
    fn default() -> Self {
        Self {
            max_width_m: 0.10,
            min_depth_m: 0.04,
            scene_half_m: 0.07,
            finger_clearance_m: 0.008,
            finger_half_length_m: 0.005,
            finger_half_width_m: 0.01,
            edge_margin_m: 0.01,
        }
    }
}

/// The depth camera (a Kinect-like structured-light sensor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Focal length along x, pixels.
    pub fx_px: f64,
    /// Focal length along y, pixels.
    pub fy_px: f64,
    /// Principal point x, pixels.
    pub cx_px: f64,
    /// Principal point y, pixels.
    pub cy_px: f64,
    /// Only points within this margin around the 14 x 14 cm scene square are kept, metres.
    pub margin_m: f64,
    /// Factor on the axial noise `sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2` m (Nguyen et al. 2012);
    /// 0 turns noise off.
    pub noise_scale: f64,
    /// Disparity step of the structured-light quantisation, as the depth step at 1 m, metres
    /// (the step grows with `z^2`); 0 turns quantisation off.
    pub quantisation_at_1m_m: f64,
    /// Incidence angle (between the ray and the surface normal) where dropouts begin, radians.
    pub grazing_start_rad: f64,
    /// Incidence angle at which every point drops out, radians.
    pub grazing_full_rad: f64,
    /// Probability that any pixel is missing.
    pub missing_rate: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            width_px: 640,
            height_px: 480,
            fx_px: 525.0,
            fy_px: 525.0,
            cx_px: 319.5,
            cy_px: 239.5,
            margin_m: 0.02,
            noise_scale: 1.0,
            quantisation_at_1m_m: 0.0029,
            grazing_start_rad: 72f64.to_radians(),
            grazing_full_rad: 86f64.to_radians(),
            missing_rate: 0.01,
        }
    }
}

/// Relative shares of the failure causes among the negative scenes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CauseShares {
    /// Nothing under the centre.
    pub nothing_at_centre: f64,
    /// The centre is on the object's side, within `edge_margin_m`.
    pub centre_on_edge: f64,
    /// The object is wider than `max_width_m` along the closing axis.
    pub too_wide: f64,
    /// A finger position falls outside the scene.
    pub finger_outside_scene: f64,
    /// The object is too low for the fingers (less than `min_depth_m` above its support).
    pub too_flat: f64,
    /// A neighbour stands where a finger must go.
    pub finger_blocked: f64,
}

impl Default for CauseShares {
    fn default() -> Self {
        Self {
            nothing_at_centre: 0.2,
            centre_on_edge: 0.12,
            too_wide: 0.22,
            finger_outside_scene: 0.06,
            too_flat: 0.2,
            finger_blocked: 0.2,
        }
    }
}

impl CauseShares {
    /// The shares in the order of [`crate::label::Cause::FAILURES`].
    pub fn as_array(&self) -> [f64; 6] {
        [
            self.nothing_at_centre,
            self.centre_on_edge,
            self.too_wide,
            self.finger_outside_scene,
            self.too_flat,
            self.finger_blocked,
        ]
    }
}

/// Every parameter of the generator (see the table in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthConfig {
    /// Seed of every random choice.
    pub seed: u64,
    /// Scenes in `train/`.
    pub train_scenes: usize,
    /// Scenes in `test/`.
    pub test_scenes: usize,
    /// Share of graspable scenes.
    pub positive_fraction: f64,
    /// Relative shares of the failure causes.
    pub cause_shares: CauseShares,
    /// Mean number of clutter objects around the centre.
    pub clutter: f64,
    /// Share of scenes whose centre object rests on another object (a heap).
    pub heap_fraction: f64,
    /// Share of scenes drawn close to a rule boundary.
    pub hard_fraction: f64,
    /// Camera distance range to the scene centre, metres.
    pub camera_distance_m: [f64; 2],
    /// Camera elevation range (downward angle from horizontal), radians.
    pub camera_elevation_rad: [f64; 2],
    /// The depth camera.
    pub sensor: SensorConfig,
    /// The labelling rule.
    pub rule: GraspRule,
}

impl Default for SynthConfig {
    /// The `thesis` preset.
    fn default() -> Self {
        Self {
            seed: 0,
            train_scenes: 2869,
            test_scenes: 560,
            positive_fraction: 0.36,
            cause_shares: CauseShares::default(),
            clutter: 1.5,
            heap_fraction: 0.25,
            hard_fraction: 0.35,
            camera_distance_m: [0.5, 1.0],
            camera_elevation_rad: [30f64.to_radians(), 70f64.to_radians()],
            sensor: SensorConfig::default(),
            rule: GraspRule::default(),
        }
    }
}

/// A named starting point for [`SynthConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Like the thesis's data: 2,869 training scenes (11,476 instances once flipped four ways)
    /// and an independent test set of 560 scenes (2,240 instances), about 64 % failures.
    Thesis,
    /// A few hundred scenes for quick runs and tests: 300 training and 100 test scenes.
    Small,
}

impl Preset {
    /// The preset's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Thesis => "thesis",
            Preset::Small => "small",
        }
    }

    /// The preset by name.
    pub fn from_name(name: &str) -> Option<Preset> {
        match name {
            "thesis" => Some(Preset::Thesis),
            "small" => Some(Preset::Small),
            _ => None,
        }
    }

    /// The preset's parameters.
    pub fn config(self) -> SynthConfig {
        match self {
            Preset::Thesis => SynthConfig::default(),
            Preset::Small => SynthConfig {
                train_scenes: 300,
                test_scenes: 100,
                ..SynthConfig::default()
            },
        }
    }
}

pub(crate) fn bad(name: &'static str, message: String) -> SynthError {
    SynthError::Config { name, message }
}

pub(crate) fn check_fraction(name: &'static str, v: f64) -> Result<()> {
    if !(0.0..=1.0).contains(&v) {
        return Err(bad(name, format!("{v} is not in 0..=1")));
    }
    Ok(())
}

pub(crate) fn check_positive(name: &'static str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(bad(name, format!("{v} must be a positive number")));
    }
    Ok(())
}

/// Checks a camera distance range (metres) and elevation range (radians); errors name
/// `camera_distance_m` and `camera_elevation_rad`.
pub(crate) fn check_camera(distance_m: [f64; 2], elevation_rad: [f64; 2]) -> Result<()> {
    let [d0, d1] = distance_m;
    if !(d0.is_finite() && d1.is_finite() && d0 >= 0.1 && d0 <= d1) {
        return Err(bad(
            "camera_distance_m",
            format!("{d0}..{d1}: expected 0.1 <= min <= max (metres)"),
        ));
    }
    let [e0, e1] = elevation_rad;
    let e_max = 89f64.to_radians();
    if !(e0 > 0.0 && e0 <= e1 && e1 <= e_max) {
        return Err(bad(
            "camera_elevation_rad",
            format!(
                "{:.3}..{:.3} degrees: expected 0 < min <= max <= 89 degrees",
                e0.to_degrees(),
                e1.to_degrees()
            ),
        ));
    }
    Ok(())
}

impl SensorConfig {
    /// Checks every field's range; the error names the field (`sensor.NAME`).
    pub fn validate(&self) -> Result<()> {
        let s = self;
        if s.width_px == 0 || s.height_px == 0 {
            return Err(bad("sensor.width_px", "image size must be > 0".into()));
        }
        check_positive("sensor.fx_px", s.fx_px)?;
        check_positive("sensor.fy_px", s.fy_px)?;
        if !(s.margin_m.is_finite() && s.margin_m >= 0.0) {
            return Err(bad(
                "sensor.margin_m",
                format!("{} must be >= 0", s.margin_m),
            ));
        }
        if !(s.noise_scale.is_finite() && s.noise_scale >= 0.0) {
            return Err(bad(
                "sensor.noise_scale",
                format!("{} must be >= 0", s.noise_scale),
            ));
        }
        if !(s.quantisation_at_1m_m.is_finite() && s.quantisation_at_1m_m >= 0.0) {
            return Err(bad(
                "sensor.quantisation_at_1m_m",
                format!("{} must be >= 0", s.quantisation_at_1m_m),
            ));
        }
        if s.grazing_start_rad.partial_cmp(&s.grazing_full_rad) != Some(std::cmp::Ordering::Less) {
            return Err(bad(
                "sensor.grazing_start_rad",
                "must be below sensor.grazing_full_rad".into(),
            ));
        }
        check_fraction("sensor.missing_rate", s.missing_rate)?;
        Ok(())
    }
}

impl SynthConfig {
    /// Checks every parameter's range; the error names the parameter.
    pub fn validate(&self) -> Result<()> {
        check_fraction("positive_fraction", self.positive_fraction)?;
        check_fraction("heap_fraction", self.heap_fraction)?;
        check_fraction("hard_fraction", self.hard_fraction)?;
        if !(0.0..=10.0).contains(&self.clutter) {
            return Err(bad("clutter", format!("{} is not in 0..=10", self.clutter)));
        }
        let shares = self.cause_shares.as_array();
        if shares.iter().any(|s| !(s.is_finite() && *s >= 0.0)) || shares.iter().sum::<f64>() <= 0.0
        {
            return Err(bad(
                "cause_shares",
                format!("{shares:?}: shares must be >= 0 with a positive sum"),
            ));
        }
        check_camera(self.camera_distance_m, self.camera_elevation_rad)?;
        self.sensor.validate()?;
        let r = &self.rule;
        check_positive("rule.max_width_m", r.max_width_m)?;
        check_positive("rule.min_depth_m", r.min_depth_m)?;
        check_positive("rule.scene_half_m", r.scene_half_m)?;
        check_positive("rule.finger_half_length_m", r.finger_half_length_m)?;
        check_positive("rule.finger_half_width_m", r.finger_half_width_m)?;
        if !(r.finger_clearance_m.is_finite() && r.finger_clearance_m > r.finger_half_length_m) {
            return Err(bad(
                "rule.finger_clearance_m",
                format!(
                    "{} must exceed rule.finger_half_length_m ({}) so a finger never stands on the object itself",
                    r.finger_clearance_m, r.finger_half_length_m
                ),
            ));
        }
        if !(r.edge_margin_m.is_finite() && r.edge_margin_m >= 0.0) {
            return Err(bad("rule.edge_margin_m", "must be >= 0".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_named() {
        for p in [Preset::Thesis, Preset::Small] {
            p.config().validate().unwrap();
            assert_eq!(Preset::from_name(p.name()), Some(p));
        }
        assert_eq!(Preset::Thesis.config().train_scenes * 4, 11_476);
        assert_eq!(Preset::Thesis.config().test_scenes * 4, 2_240);
    }

    #[test]
    fn out_of_range_parameters_are_named() {
        let c = SynthConfig {
            positive_fraction: 1.5,
            ..SynthConfig::default()
        };
        assert_eq!(
            c.validate().unwrap_err().to_string(),
            "invalid synth parameter positive_fraction: 1.5 is not in 0..=1"
        );
        let c = SynthConfig {
            camera_distance_m: [1.0, 0.5],
            ..SynthConfig::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("invalid synth parameter camera_distance_m"));
    }
}
