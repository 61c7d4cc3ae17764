//! Every rule of the judge on hand-built scenes, on both sides of its threshold.

use topograsp_judge::{judge, Gripper, JudgeError, Outcome, ParallelGrasp, Part, Verdict};
use topograsp_synth::scene::{ObjectKind, Scene, SceneObject, Shape};

/// A box from `x0` to `x1` along x, centred on `y` with `y_size`, `height` tall on `z0`,
/// turned by `yaw_deg` about its centre.
fn boxed(x: (f64, f64), y: f64, y_size: f64, height: f64, yaw_deg: f64) -> SceneObject {
    SceneObject {
        kind: ObjectKind::Box,
        shape: Shape::Box {
            centre_m: [(x.0 + x.1) / 2.0, y, height / 2.0],
            size_m: [x.1 - x.0, y_size, height],
            yaw_rad: yaw_deg.to_radians(),
        },
        resting_on: None,
    }
}

fn verdict(objects: Vec<SceneObject>, grasp: ParallelGrasp) -> Verdict {
    judge(&Scene { objects }, &Gripper::default(), &grasp).unwrap()
}

/// Closing along x through (x, y), opened `opening`, fingertips at `z`.
fn along_x(x: f64, y: f64, opening: f64, z: f64) -> ParallelGrasp {
    ParallelGrasp::from_above([x, y], 0.0, opening, z)
}

/// The 6 cm wide (x), 4 cm deep, 10 cm high box at the origin.
fn six_cm_box() -> SceneObject {
    boxed((-0.03, 0.03), 0.0, 0.04, 0.1, 0.0)
}

#[test]
fn a_clear_grasp_across_a_box_succeeds_with_its_measurements() {
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.06));
    assert_eq!(v.outcome, Outcome::Success);
    assert_eq!(v.object, Some(0));
    assert!((v.width_m.unwrap() - 0.06).abs() < 1e-12);
    assert!((v.depth_m.unwrap() - 0.04).abs() < 1e-12);
    assert_eq!(v.com_offset_m, Some(0.0));
    let [c1, c2] = v.contacts.unwrap();
    assert!((c1.point_m[0] + 0.03).abs() < 1e-12 && (c2.point_m[0] - 0.03).abs() < 1e-12);
    assert_eq!(c1.normal, [-1.0, 0.0, 0.0]);
    assert_eq!(c2.normal, [1.0, 0.0, 0.0]);
    assert_eq!((c1.angle_rad, c2.angle_rad), (0.0, 0.0));
    // the same grasp turned by 90 degrees closes across the 4 cm side
    let turned = ParallelGrasp::from_above([0.0, 0.0], 90f64.to_radians(), 0.06, 0.06);
    let v = verdict(vec![six_cm_box()], turned);
    assert_eq!(v.outcome, Outcome::Success);
    assert!((v.width_m.unwrap() - 0.04).abs() < 1e-12);
}

#[test]
fn approach_collision_with_a_neighbour_under_a_finger() {
    // Finger 2 covers x 0.04..0.05; a neighbour from 0.045 to 0.07 reaching exactly the
    // fingertips' height (6 cm) is not hit, one 0.1 mm taller is.
    let grasp = along_x(0.0, 0.0, 0.08, 0.06);
    let level = boxed((0.045, 0.07), 0.0, 0.04, 0.06, 0.0);
    let v = verdict(vec![six_cm_box(), level], grasp);
    assert_eq!(v.outcome, Outcome::Success);
    let taller = boxed((0.045, 0.07), 0.0, 0.04, 0.0601, 0.0);
    let v = verdict(vec![six_cm_box(), taller], grasp);
    assert_eq!(v.outcome, Outcome::ApproachCollision);
    assert_eq!((v.object, v.part), (Some(1), Some(Part::Finger2)));
    // the fingers' own object under a finger: a grasp too narrow for the box
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.05, 0.06));
    assert_eq!(
        (v.outcome, v.part),
        (Outcome::ApproachCollision, Some(Part::Finger1))
    );
}

#[test]
fn approach_collision_with_the_palm() {
    // The palm (12 x 2 cm) starts 5 cm above the fingertips: 11 cm. A thin post beside
    // finger 2, under the palm's end, as tall as that is fine; taller is hit.
    let grasp = along_x(0.0, 0.0, 0.08, 0.06);
    let post = |h| boxed((0.052, 0.058), 0.0, 0.01, h, 0.0);
    assert_eq!(
        verdict(vec![six_cm_box(), post(0.11)], grasp).outcome,
        Outcome::Success
    );
    let v = verdict(vec![six_cm_box(), post(0.1101)], grasp);
    assert_eq!(
        (v.outcome, v.part),
        (Outcome::ApproachCollision, Some(Part::Palm))
    );
    // and the grasped object itself: fingertips 5.01 cm below a 10 cm top
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.0499));
    assert_eq!(
        (v.outcome, v.part),
        (Outcome::ApproachCollision, Some(Part::Palm))
    );
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.05));
    assert_eq!(v.outcome, Outcome::Success);
}

#[test]
fn table_collision_below_the_table_only() {
    let low = boxed((-0.03, 0.03), 0.0, 0.04, 0.03, 0.0);
    let v = verdict(vec![low], along_x(0.0, 0.0, 0.08, 0.0));
    assert_eq!(v.outcome, Outcome::Success);
    assert!((v.depth_m.unwrap() - 0.03).abs() < 1e-12);
    let v = verdict(vec![low], along_x(0.0, 0.0, 0.08, -0.0001));
    assert_eq!(v.outcome, Outcome::TableCollision);
}

#[test]
fn closing_on_nothing_over_the_table_or_above_an_object() {
    let v = verdict(vec![six_cm_box()], along_x(0.2, 0.1, 0.08, 0.01));
    assert_eq!((v.outcome, v.object), (Outcome::OnTable, None));
    // fingertips 5 mm above the box's top: the fingers close in the air above it
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.105));
    assert_eq!((v.outcome, v.object), (Outcome::OnNothing, Some(0)));
    // an empty table
    let v = verdict(Vec::new(), along_x(0.0, 0.0, 0.08, 0.01));
    assert_eq!(v.outcome, Outcome::OnTable);
}

#[test]
fn two_objects_between_the_fingers() {
    let a = boxed((-0.035, -0.005), 0.0, 0.04, 0.08, 0.0);
    let b = boxed((0.005, 0.035), 0.0, 0.04, 0.08, 0.0);
    let v = verdict(vec![a, b], along_x(0.0, 0.0, 0.08, 0.05));
    assert_eq!(v.outcome, Outcome::TwoObjects);
    assert_eq!((v.object, v.other_object), (Some(0), Some(1)));
    // one of them alone is fine
    let v = verdict(vec![a], along_x(-0.02, 0.0, 0.05, 0.05));
    assert_eq!(v.outcome, Outcome::Success);
}

#[test]
fn too_wide_just_above_the_stroke() {
    // 12 cm between the fingers around a box exactly as wide as the 10 cm stroke: fine;
    // 0.1 mm wider: too wide.
    let exact = boxed((-0.05, 0.05), 0.0, 0.04, 0.08, 0.0);
    let v = verdict(vec![exact], along_x(0.0, 0.0, 0.12, 0.05));
    assert_eq!(v.outcome, Outcome::Success, "{v:?}");
    let wider = boxed((-0.05005, 0.05005), 0.0, 0.04, 0.08, 0.0);
    let v = verdict(vec![wider], along_x(0.0, 0.0, 0.12, 0.05));
    assert_eq!(v.outcome, Outcome::TooWide);
    assert!((v.width_m.unwrap() - 0.1001).abs() < 1e-12);
}

#[test]
fn shallow_below_the_minimum_depth() {
    // 1.5 cm of overlap is enough, 1.49 cm is not
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.085));
    assert_eq!(v.outcome, Outcome::Success);
    let v = verdict(vec![six_cm_box()], along_x(0.0, 0.0, 0.08, 0.0851));
    assert_eq!(v.outcome, Outcome::Shallow);
    assert!((v.depth_m.unwrap() - 0.0149).abs() < 1e-12);
    // a gripper asking for less accepts it
    let g = Gripper {
        min_depth_m: 0.01,
        ..Gripper::default()
    };
    let v = judge(
        &Scene {
            objects: vec![six_cm_box()],
        },
        &g,
        &along_x(0.0, 0.0, 0.08, 0.0851),
    )
    .unwrap();
    assert_eq!(v.outcome, Outcome::Success);
}

#[test]
fn friction_cone_on_a_turned_slab() {
    // A 4 cm thick, 20 cm long slab turned so its long faces' normals make the angle phi
    // with the closing axis: within atan(0.5) = 26.565 degrees it holds, beyond it slips.
    let slab = |phi: f64| boxed((-0.02, 0.02), 0.0, 0.2, 0.08, phi);
    let v = verdict(vec![slab(26.5)], along_x(0.0, 0.0, 0.09, 0.05));
    assert_eq!(v.outcome, Outcome::Success, "{v:?}");
    let [c1, c2] = v.contacts.unwrap();
    assert!((c1.angle_rad.to_degrees() - 26.5).abs() < 1e-9, "{c1:?}");
    assert!((c2.angle_rad.to_degrees() - 26.5).abs() < 1e-9, "{c2:?}");
    let v = verdict(vec![slab(26.7)], along_x(0.0, 0.0, 0.09, 0.05));
    assert_eq!(v.outcome, Outcome::NotAntipodal);
    // more friction holds it
    let g = Gripper {
        friction: 0.6,
        ..Gripper::default()
    };
    let scene = Scene {
        objects: vec![slab(26.7)],
    };
    let v = judge(&scene, &g, &along_x(0.0, 0.0, 0.09, 0.05)).unwrap();
    assert_eq!(v.outcome, Outcome::Success);
}

#[test]
fn a_roll_grasped_above_its_axis_slips() {
    // A roll of radius 3 cm lying across the closing axis: fingertips below its axis (3 cm
    // up) touch it where the normal is horizontal; 1.4 cm above the axis the normal tilts by
    // asin(1.4/3) = 27.8 degrees (more on the patch) and the grasp slips out.
    let roll = SceneObject {
        kind: ObjectKind::Roll,
        shape: Shape::LyingCylinder {
            centre_m: [0.0, 0.0, 0.03],
            radius_m: 0.03,
            length_m: 0.2,
            yaw_rad: 90f64.to_radians(),
        },
        resting_on: None,
    };
    let v = verdict(vec![roll], along_x(0.0, 0.0, 0.08, 0.02));
    assert_eq!(v.outcome, Outcome::Success, "{v:?}");
    let v = verdict(vec![roll], along_x(0.0, 0.0, 0.08, 0.05));
    assert_eq!(v.outcome, Outcome::Shallow);
    let v = verdict(vec![roll], along_x(0.0, 0.0, 0.08, 0.044));
    assert_eq!(v.outcome, Outcome::NotAntipodal, "{v:?}");
    assert!(v.contacts.unwrap()[0].angle_rad > (0.014f64 / 0.03).asin());
}

#[test]
fn centre_of_mass_off_the_closing_line() {
    // A 6 cm wide, 20 cm long box whose centre is 1 cm across from the closing line: held;
    // 1.01 cm: off centre.
    let long = |y| boxed((-0.03, 0.03), y, 0.2, 0.08, 0.0);
    let v = verdict(vec![long(0.01)], along_x(0.0, 0.0, 0.08, 0.05));
    assert_eq!(v.outcome, Outcome::Success);
    assert!((v.com_offset_m.unwrap() - 0.01).abs() < 1e-12);
    let v = verdict(vec![long(0.0101)], along_x(0.0, 0.0, 0.08, 0.05));
    assert_eq!(v.outcome, Outcome::OffCentre);
}

#[test]
fn a_cup_wall_can_be_pinched_with_a_finger_inside() {
    let cup = SceneObject {
        kind: ObjectKind::Cup,
        shape: Shape::Cup {
            base_m: [0.0; 3],
            radius_m: 0.04,
            height_m: 0.1,
            wall_m: 0.005,
            bottom_m: 0.006,
        },
        resting_on: None,
    };
    // inner faces at x = 0.03 (in the cavity, above its floor) and 0.05 (outside): the
    // wall 0.035..0.04 between them, its centre of mass on the closing line
    let pinch = ParallelGrasp::from_above([0.04, 0.0], 0.0, 0.02, 0.07);
    let v = verdict(vec![cup], pinch);
    assert_eq!(v.outcome, Outcome::Success, "{v:?}");
    // the inner wall is nearest at the band's edge (y = 1 cm), the outer one on the line
    let width = 0.04 - (0.035f64.powi(2) - 0.01f64.powi(2)).sqrt();
    assert!((v.width_m.unwrap() - width).abs() < 1e-9, "{v:?}");
    let [c1, c2] = v.contacts.unwrap();
    // the inner wall's outward normal points to the cup's axis
    assert!(c1.normal[0] < -0.99 && c2.normal[0] > 0.99, "{c1:?} {c2:?}");
    // a finger inside lower than the floor hits it
    let v = verdict(
        vec![cup],
        ParallelGrasp::from_above([0.04, 0.0], 0.0, 0.02, 0.005),
    );
    assert_eq!(
        (v.outcome, v.part),
        (Outcome::ApproachCollision, Some(Part::Finger1))
    );
}

#[test]
fn grasps_the_judge_cannot_model_are_errors() {
    let scene = Scene {
        objects: vec![six_cm_box()],
    };
    let g = Gripper::default();
    let mut tilted = along_x(0.0, 0.0, 0.08, 0.06);
    tilted.approach = [0.1, 0.0, 1.0];
    let e = judge(&scene, &g, &tilted).unwrap_err();
    assert!(
        matches!(e, JudgeError::Grasp(ref m) if m.contains("straight above")),
        "{e}"
    );
    let mut slanted = along_x(0.0, 0.0, 0.08, 0.06);
    slanted.finger_points[1][2] = 0.07;
    assert!(judge(&scene, &g, &slanted)
        .unwrap_err()
        .to_string()
        .contains("closing line must be horizontal"));
    let point = ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.0, 0.06);
    assert!(judge(&scene, &g, &point)
        .unwrap_err()
        .to_string()
        .contains("expected an opening"));
    let bad = Gripper {
        friction: -1.0,
        ..g
    };
    assert_eq!(
        judge(&scene, &bad, &along_x(0.0, 0.0, 0.08, 0.06))
            .unwrap_err()
            .to_string(),
        "invalid gripper parameter friction: -1: expected a number >= 0"
    );
}

#[test]
fn outcome_names_round_trip() {
    for o in Outcome::ALL {
        assert_eq!(Outcome::from_name(o.as_str()), Some(o));
    }
    assert_eq!(Outcome::ApproachCollision.stage(), "approach");
    assert_eq!(Outcome::TooWide.stage(), "closing");
    assert_eq!(Outcome::OffCentre.stage(), "stability");
}
