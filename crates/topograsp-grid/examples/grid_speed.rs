//! The hot path's figure in wall time and in CPU time of the process (all threads; the latter
//! stays meaningful on a machine loaded by other work, Criterion measures wall time):
//! `cargo run --release -p topograsp-grid --example grid_speed`.

use std::hint::black_box;

use topograsp_cloud::frames::GraspFrame;
use topograsp_grid::{build_grid_into, GridConfig, HeightGrid};

/// CPU time of this process (user + system, all threads) in nanoseconds, from
/// `/proc/self/stat` (Linux, 10 ms ticks); 0 elsewhere.
fn cpu_ns() -> u64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0;
    };
    // Fields after the ")" that ends the command name: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<u64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|v| v.parse().ok())
        .collect();
    f.iter().sum::<u64>() * 10_000_000
}

fn main() {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let pts: Vec<[f32; 3]> = (0..100_000)
        .map(|_| [r() * 0.8 - 0.4, r() * 0.8 - 0.4, r() * 0.2])
        .collect();
    let t = GraspFrame {
        centre_m: [0.02, -0.01, 0.0],
        approach: [0.0, 0.0, 1.0],
        z_offset_m: 0.15,
        roll_rad: 15f64.to_radians(),
    }
    .grasp_from_input();
    let cfg = GridConfig::square(56, 0.01);
    let mut out = HeightGrid::zeros(56, 56, 0.01);
    let reps = 500;
    for (name, tr) in [("transformed", Some(&t)), ("grid frame", None)] {
        let wall = std::time::Instant::now();
        let c0 = cpu_ns();
        for _ in 0..reps {
            build_grid_into(black_box(&pts), tr, &cfg, &mut out);
            black_box(&out);
        }
        let cpu = (cpu_ns() - c0) as f64 / reps as f64 / 1e6;
        let w = wall.elapsed().as_secs_f64() / reps as f64 * 1e3;
        println!("56x56 grid from 100k points, {name}: {cpu:.3} ms CPU, {w:.3} ms wall per grid");
    }
}
