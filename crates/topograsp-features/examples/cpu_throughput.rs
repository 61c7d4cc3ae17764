//! Windows per second of extraction measured in CPU time as well as wall time, so that figures
//! taken on a machine shared with other work say what one core does.
//!
//! `cargo run --release -p topograsp-features --example cpu_throughput`
//!
//! Linux only for the CPU time (reads utime + stime of this process from /proc/self/stat).

use std::time::Instant;

use topograsp_features::{parse_spec, SpecOptions};
use topograsp_grid::HeightGrid;

fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name in parentheses; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let n = 142;
    let mut g = HeightGrid::zeros(n, n, 0.01);
    for i in 0..n {
        for j in 0..n {
            let box_h = if (i / 9 + j / 13) % 3 == 0 { 0.08 } else { 0.0 };
            g.set(i, j, box_h + ((i * 31 + j * 17) % 23) as f32 * 0.001);
        }
    }
    let windows = ((n - 13) * (n - 13)) as f64;
    println!("spec\tthreads\twindows/s (wall)\twindows/s (per CPU second)");
    for spec in ["haf", "shaf", "cf", "dicf", "bcf", "cf,dicf,bcf", "all"] {
        let set = parse_spec(spec, &SpecOptions::default()).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut buf = Vec::new();
            pool.install(|| set.extract_all_windows_into(&g, &mut buf).unwrap());
            let (t0, c0) = (Instant::now(), cpu_seconds());
            let mut reps = 0u64;
            while t0.elapsed().as_secs_f64() < 2.0 {
                pool.install(|| set.extract_all_windows_into(&g, &mut buf).unwrap());
                reps += 1;
            }
            let wall = t0.elapsed().as_secs_f64();
            let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a);
            let done = reps as f64 * windows;
            println!(
                "{spec} ({})\t{threads}\t{:.0}\t{}",
                set.len(),
                done / wall,
                cpu.map_or("n/a".into(), |c| format!("{:.0}", done / c))
            );
        }
    }
}
