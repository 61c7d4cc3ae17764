//! For robot integrators: plan grasps on a point cloud from your own code.
//!
//! `cargo run --release -p topograsp-planner --example plan_scene -- SCENE.pcd [CX,CY,CZ]`
//!
//! Without arguments it plans on a made-up scene (a 4 x 4 x 5 cm box on a table). Your robot
//! code would pass its own `&[[f32; 3]]` (table frame, z up) to `Planner::plan`; one planner
//! can be shared by several threads (`Planner: Send + Sync`).

use std::sync::Arc;

use topograsp_planner::{GraspModel, Planner, PlannerConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (points, centre) = match args.first() {
        Some(path) => {
            let cloud = topograsp_cloud::read_cloud(std::path::Path::new(path))?.cloud;
            let centre = match args.get(1) {
                Some(c) => {
                    let v: Vec<f64> = c
                        .split(',')
                        .map(|s| s.trim().parse())
                        .collect::<Result<_, _>>()?;
                    [v[0], v[1], v[2]]
                }
                None => {
                    let (lo, hi) = cloud.bounds().ok_or("the cloud has no finite point")?;
                    [
                        (lo[0] + hi[0]) as f64 / 2.0,
                        (lo[1] + hi[1]) as f64 / 2.0,
                        0.0,
                    ]
                }
            };
            (cloud.points, centre)
        }
        None => {
            let mut pts = Vec::new();
            for a in -60..=60 {
                for b in -60..=60 {
                    let (x, y) = (a as f32 * 0.004, b as f32 * 0.004);
                    let on_box = x.abs() < 0.02 && (y - 0.05).abs() < 0.02;
                    pts.push([x, y, if on_box { 0.05 } else { 0.0 }]);
                }
            }
            (pts, [0.0; 3])
        }
    };
    let config = PlannerConfig {
        centre_m: centre,
        top_n: 3,
        ..PlannerConfig::default()
    };
    let planner = Arc::new(Planner::new(GraspModel::builtin()?, config)?);
    // The same planner from two threads at once.
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let (p, pts) = (Arc::clone(&planner), points.clone());
            std::thread::spawn(move || p.plan(&pts))
        })
        .collect();
    let mut results = Vec::new();
    for h in handles {
        results.push(h.join().expect("planner thread")?);
    }
    assert_eq!(results[0], results[1], "same input, same answer");
    for (k, g) in results[0].grasps.iter().enumerate() {
        println!(
            "{}: score {:.3} centre ({:.3}, {:.3}, {:.3}) roll {:.0} deg, fingers {:?} / {:?}",
            k + 1,
            g.score,
            g.center[0],
            g.center[1],
            g.center[2],
            g.roll_deg,
            g.finger_points[0],
            g.finger_points[1]
        );
    }
    if results[0].grasps.is_empty() {
        println!("no grasp found");
    }
    Ok(())
}
