//! The pictures of docs/benchmark.md's rules: one hand-built scene per rule of the judge,
//! its verdict printed, drawn as the benchmark draws failures (top view, true outlines in
//! white, the grasp in red).
//!
//! `cargo run --release -p topograsp-benchmark --example judge_pictures -- docs/images`

use topograsp_benchmark::picture::draw_failure;
use topograsp_judge::{judge, Gripper, ParallelGrasp};
use topograsp_synth::scene::{ObjectKind, Scene, SceneObject, Shape};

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

/// The scene's exact top surface sampled every 2 mm over the picture's 24 x 16 cm.
fn top_view(scene: &Scene) -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for a in -60..=60 {
        for b in -40..=40 {
            let (x, y) = (a as f64 * 0.002, b as f64 * 0.002);
            pts.push([x as f32, y as f32, scene.height_at(x, y).0 as f32]);
        }
    }
    pts
}

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir).expect("output folder");
    let along_x = |x: f64, y: f64, o: f64, z: f64| ParallelGrasp::from_above([x, y], 0.0, o, z);
    let six = boxed((-0.03, 0.03), 0.0, 0.04, 0.1, 0.0);
    let cases: Vec<(&str, Vec<SceneObject>, ParallelGrasp)> = vec![
        ("success", vec![six], along_x(0.0, 0.0, 0.08, 0.06)),
        (
            "approach-collision",
            vec![six, boxed((0.045, 0.07), 0.0, 0.04, 0.08, 0.0)],
            along_x(0.0, 0.0, 0.08, 0.06),
        ),
        (
            "two-objects",
            vec![
                boxed((-0.035, -0.005), 0.0, 0.04, 0.08, 0.0),
                boxed((0.005, 0.035), 0.0, 0.04, 0.08, 0.0),
            ],
            along_x(0.0, 0.0, 0.08, 0.05),
        ),
        (
            "too-wide",
            vec![boxed((-0.055, 0.055), 0.0, 0.04, 0.08, 0.0)],
            along_x(0.0, 0.0, 0.13, 0.05),
        ),
        (
            "not-antipodal",
            vec![boxed((-0.02, 0.02), 0.0, 0.2, 0.08, 35.0)],
            along_x(0.0, 0.0, 0.09, 0.05),
        ),
        (
            "off-centre",
            vec![boxed((-0.03, 0.03), 0.03, 0.12, 0.08, 0.0)],
            along_x(0.0, 0.0, 0.08, 0.05),
        ),
        ("on-table", vec![six], along_x(0.0, -0.06, 0.08, 0.01)),
    ];
    let gripper = Gripper::default();
    for (name, objects, grasp) in cases {
        let scene = Scene { objects };
        let v = judge(&scene, &gripper, &grasp).expect("a grasp from above");
        println!("{name}: {} {v:?}", v.outcome);
        let pic = draw_failure(
            &top_view(&scene),
            &scene,
            &[grasp],
            &gripper,
            [0.24, 0.16],
            2500.0,
        );
        let path = dir.join(format!("judge-{name}.png"));
        std::fs::write(&path, pic.encode_png()).expect("writing the picture");
    }
}
