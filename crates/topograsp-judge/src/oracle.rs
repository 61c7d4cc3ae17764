//! Is anything on a table graspable at all? A search over simple grasps of every object,
//! each judged by [`crate::judge`]: the benchmark's answer to "should a planner have found a
//! grasp here?".
//!
//! For every object and every closing direction (0, 15, ..., 165 degrees) the grasp closes
//! through the object's centre of mass across its footprint: the opening is the footprint's
//! extent on that line within the fingers' band plus [`CLEARANCE_M`] a side (skipped when
//! wider than the stroke), centred on that extent, with the fingertips 4, 3 or 2 cm below the
//! object's top or just above its bottom (never below the table). The first success is
//! returned. A table where none succeeds may still hold a grasp the search does not try,
//! so "no grasp found" is a lower bound on what is graspable.

use topograsp_synth::scene::Scene;

use crate::gripper::Gripper;
use crate::judge::{judge, ParallelGrasp, Verdict};
use crate::Result;

/// Gap between the object's extent and each finger in the oracle's grasps, metres.
pub const CLEARANCE_M: f64 = 0.005;

/// The oracle's first successful grasp and its verdict, or `None` when none of its grasps
/// succeeds.
pub fn find_grasp(scene: &Scene, gripper: &Gripper) -> Result<Option<(ParallelGrasp, Verdict)>> {
    gripper.validate()?;
    for o in &scene.objects {
        let com = o.shape.centre_of_mass();
        let (bottom, top) = (o.shape.bottom_m(), o.shape.top_m());
        for r in 0..12 {
            let roll = r as f64 * 15f64.to_radians();
            // the object in a frame at its centre of mass, x along the closing direction
            let local = o.shape.moved([-com[0], -com[1], 0.0]).turned(-roll);
            let Some((lo, hi)) = local.x_extent_in_band(gripper.finger_width_m / 2.0) else {
                continue;
            };
            let opening = hi - lo + 2.0 * CLEARANCE_M;
            if opening > gripper.stroke_m {
                continue;
            }
            let mid = (lo + hi) / 2.0;
            let (s, c) = roll.sin_cos();
            let centre = [com[0] + c * mid, com[1] + s * mid];
            let heights = [top - 0.04, top - 0.03, top - 0.02, bottom + 0.002];
            for z in heights {
                if z < bottom || z < 0.0 {
                    continue;
                }
                let g = ParallelGrasp::from_above(centre, roll, opening, z);
                let v = judge(scene, gripper, &g)?;
                if v.success() {
                    return Ok(Some((g, v)));
                }
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use topograsp_synth::scene::{ObjectKind, SceneObject, Shape};

    fn boxed(size_m: [f64; 3], yaw_deg: f64) -> Scene {
        Scene {
            objects: vec![SceneObject {
                kind: ObjectKind::Box,
                shape: Shape::Box {
                    centre_m: [0.05, -0.02, size_m[2] / 2.0],
                    size_m,
                    yaw_rad: yaw_deg.to_radians(),
                },
                resting_on: None,
            }],
        }
    }

    #[test]
    fn a_narrow_box_has_a_grasp_a_wide_or_flat_one_has_none() {
        let g = Gripper::default();
        // 6 x 20 cm, 10 cm high, turned by 30 degrees: closing along 0 degrees fits (the band
        // crosses the box over 6 / cos 30 + 2 tan 30 cm) but its faces are 30 degrees off, out
        // of the friction cone; 15 degrees holds, fingertips 4 cm below the top
        let (grasp, v) = find_grasp(&boxed([0.06, 0.2, 0.1], 30.0), &g)
            .unwrap()
            .unwrap();
        assert!(v.success());
        let t = 15f64.to_radians();
        let opening = 0.06 / t.cos() + 0.02 * t.tan() + 2.0 * CLEARANCE_M;
        assert!((grasp.opening_m() - opening).abs() < 1e-9, "{grasp:?}");
        assert!((grasp.finger_points[0][2] - 0.06).abs() < 1e-12);
        let [a, b] = grasp.finger_points;
        let angle = (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees();
        assert!((angle - 15.0).abs() < 1e-9, "{angle}");
        // 12 x 12 cm: too wide every way; 1 cm high: never 1.5 cm of depth
        assert!(find_grasp(&boxed([0.12, 0.12, 0.1], 10.0), &g)
            .unwrap()
            .is_none());
        assert!(find_grasp(&boxed([0.06, 0.06, 0.01], 0.0), &g)
            .unwrap()
            .is_none());
        // 2 cm high: fingertips 2 cm below the top, on the table; 1.8 cm high: that would be
        // below the table, 2 mm above it gives 1.6 cm
        let (grasp, _) = find_grasp(&boxed([0.06, 0.06, 0.02], 0.0), &g)
            .unwrap()
            .unwrap();
        assert_eq!(grasp.finger_points[0][2], 0.0);
        let (grasp, _) = find_grasp(&boxed([0.06, 0.06, 0.018], 0.0), &g)
            .unwrap()
            .unwrap();
        assert!((grasp.finger_points[0][2] - 0.002).abs() < 1e-12);
        assert!(find_grasp(&Scene::default(), &g).unwrap().is_none());
    }
}
