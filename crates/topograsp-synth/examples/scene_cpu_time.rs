//! CPU time per scene on one thread (draw + render + PCD encoding), read from
//! `/proc/thread-self/schedstat`, which a loaded machine disturbs much less than wall time.
//! Two cores give about twice the single-thread rate (scenes are independent).
//!
//! `cargo run --release -p topograsp-synth --example scene_cpu_time [N]`

use std::hint::black_box;

use topograsp_cloud::pcd::{try_encode_pcd, PcdEncoding};
use topograsp_cloud::Cloud;
use topograsp_synth::dataset::{scene_rng, targets};
use topograsp_synth::generate::generate_scene;
use topograsp_synth::SynthConfig;

/// Nanoseconds this thread has run on a CPU (Linux), or `None`.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(400, |s| s.parse().expect("N is a number"));
    let cfg = SynthConfig::default();
    let tg = targets(&cfg, 1, n);
    let (mut scene_ns, mut encode_ns, mut points) = (0u64, 0u64, 0usize);
    let wall = std::time::Instant::now();
    for (i, t) in tg.iter().enumerate() {
        let t0 = thread_cpu_ns().expect("/proc/thread-self/schedstat");
        let g = generate_scene(&mut scene_rng(cfg.seed, 1, i as u64), *t, &cfg);
        let t1 = thread_cpu_ns().unwrap();
        let cloud = Cloud::from_points(g.points_in_camera);
        black_box(try_encode_pcd(&cloud, PcdEncoding::BinaryCompressed).unwrap());
        let t2 = thread_cpu_ns().unwrap();
        scene_ns += t1 - t0;
        encode_ns += t2 - t1;
        points += cloud.len();
    }
    let per = |ns: u64| ns as f64 / n as f64 / 1e6;
    let total = per(scene_ns + encode_ns);
    println!(
        "{n} scenes, {:.0} points each: CPU per scene {:.2} ms (draw + render {:.2} ms, encode {:.2} ms) \
         = {:.0} scenes/s per core; wall {:.2} s",
        points as f64 / n as f64,
        total,
        per(scene_ns),
        per(encode_ns),
        1000.0 / total,
        wall.elapsed().as_secs_f64()
    );
}
