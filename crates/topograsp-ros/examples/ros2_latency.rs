//! The planner's own time for the ROS 2 latency bench (bench/ros2-latency.sh, docs/ros.md):
//!
//! `cargo run -p topograsp-ros --example ros2_latency -- SCENE.pcd CALLS OUT.pcd`
//!
//! It reads SCENE with topograsp's reader, writes its finite points to OUT as an ASCII PCD (so
//! the Python DDS peer, which reads only ASCII scenes, sends exactly these points), and runs
//! `Planner::plan` CALLS times on them with the node's default settings (the middle of the
//! cloud as the centre), printing min / median / max in milliseconds.
//!
//! The client side of the bench is the Cyclone DDS peer (tests/ros2/dds_peer.py), not a
//! ros2-client client: RustDDS 0.15.1's writer panics sending a sample of this size (an
//! assertion in `Message::write_to_vec_fast` while fragmenting, 65409 != 65408), which stops
//! its participant; the node receives such clouds from Cyclone and answers (small) responses.

use std::fmt::Write as _;
use std::time::Instant;

use topograsp_planner::{default_centre_m, GraspModel, Planner, PlannerConfig};

fn stats(mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    format!(
        "min {:.1} / median {:.1} / max {:.1} ms",
        ms[0],
        ms[ms.len() / 2],
        ms[ms.len() - 1]
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: ros2_latency SCENE.pcd CALLS OUT.pcd";
    let scene = args.get(1).ok_or(usage)?;
    let calls: usize = args.get(2).ok_or(usage)?.parse()?;
    let out = args.get(3).ok_or(usage)?;
    let points: Vec<[f32; 3]> = topograsp_cloud::read_cloud(std::path::Path::new(scene))?
        .cloud
        .points
        .into_iter()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    let mut text = format!(
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\n\
         VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n",
        n = points.len()
    );
    for p in &points {
        // Rust's shortest round-trip formatting: Python's float() and struct.pack("<f") give
        // back these exact float32 values.
        writeln!(text, "{} {} {}", p[0], p[1], p[2])?;
    }
    topograsp_io::write_atomic(std::path::Path::new(out), |w| {
        std::io::Write::write_all(w, text.as_bytes())
    })?;
    let planner = Planner::new(
        GraspModel::builtin()?,
        PlannerConfig {
            centre_m: default_centre_m(&points),
            ..PlannerConfig::default()
        },
    )?;
    let mut plan = Vec::new();
    for _ in 0..calls {
        let t = Instant::now();
        let found = planner.plan(&points)?;
        plan.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(!found.grasps.is_empty());
    }
    println!("{scene}: {} finite points, {calls} calls", points.len());
    println!("  Planner::plan alone, in this process:    {}", stats(plan));
    Ok(())
}
