//! CPU time of the planner per `bench` table on one thread, read from
//! `/proc/thread-self/schedstat`, which a loaded machine disturbs much less than wall time
//! (`topograsp bench grasps` reports wall time). The search parallelises over rolls, so two
//! idle cores take about half of it.
//!
//! `cargo run --release -p topograsp-benchmark --example plan_cpu_time [N]`

use topograsp_planner::{Evaluation, GraspModel, Planner, PlannerConfig};
use topograsp_synth::tables::{generate_table, table_rng, TableConfig};

/// Nanoseconds this thread has run on a CPU (Linux), or `None`.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn median(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let pos = p * (v.len() - 1) as f64;
        let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
    };
    (q(0.5), q(0.9))
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(60, |s| s.parse().expect("N is a number"));
    let cfg = TableConfig::bench();
    let base = PlannerConfig {
        area_m: cfg.table_size_m,
        max_opening_m: Some(0.10),
        finger_depth_m: 0.025,
        ..PlannerConfig::default()
    };
    let planners = [
        (
            "model",
            Planner::new(GraspModel::builtin().unwrap(), base.clone()).unwrap(),
        ),
        (
            "haf-votes",
            Planner::new(
                GraspModel::builtin_haf_shaf_svm().unwrap(),
                PlannerConfig {
                    evaluation: Evaluation::Votes,
                    ..base.clone()
                },
            )
            .unwrap(),
        ),
    ];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut ms = vec![Vec::new(); planners.len()];
    let mut points = 0;
    for i in 0..n {
        let g = generate_table(&mut table_rng(cfg.seed, i as u64), &cfg);
        let t = g.table_from_camera;
        let pts: Vec<[f32; 3]> = g.points_in_camera.iter().map(|p| t.apply_f32(*p)).collect();
        points += pts.len();
        for (k, (_, p)) in planners.iter().enumerate() {
            let ns = pool.install(|| {
                let t0 = thread_cpu_ns().expect("/proc/thread-self/schedstat");
                std::hint::black_box(p.plan(&pts).unwrap());
                thread_cpu_ns().unwrap() - t0
            });
            ms[k].push(ns as f64 / 1e6);
        }
    }
    println!(
        "{n} bench tables, {:.0} points each: planner CPU time per table on one thread",
        points as f64 / n as f64
    );
    for (k, (name, _)) in planners.iter().enumerate() {
        let (med, p90) = median(ms[k].clone());
        println!("  {name:<10} median {med:.1} ms, p90 {p90:.1} ms");
    }
}
