//! Quick look at a generated dataset: timing, counts, and crude height grids for a
//! learnability check outside Rust.
//!
//! `cargo run --release -p topograsp-synth --example synth_check -- OUT_DIR [TRAIN] [TEST] [SEED]`
//! writes the dataset to OUT_DIR and `OUT_DIR/{train,test}_grids.npy` (n x 14 x 14, max height
//! per 1 cm cell in the table frame, empty cells 0) with `*_labels.npy`.

use std::path::PathBuf;
use std::time::Instant;

use topograsp_cloud::read_cloud;
use topograsp_synth::{dataset, Manifest, SynthConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = PathBuf::from(args.get(1).expect("OUT_DIR"));
    let train: usize = args.get(2).map_or(300, |s| s.parse().unwrap());
    let test: usize = args.get(3).map_or(100, |s| s.parse().unwrap());
    let seed: u64 = args.get(4).map_or(1, |s| s.parse().unwrap());
    let cfg = SynthConfig {
        seed,
        train_scenes: train,
        test_scenes: test,
        ..SynthConfig::default()
    };
    let t = Instant::now();
    let summary = dataset::generate(&cfg, &out, &|| {}).unwrap();
    let secs = t.elapsed().as_secs_f64();
    let n: usize = summary.splits.iter().map(|s| s.scenes).sum();
    eprintln!(
        "{n} scenes in {secs:.2} s = {:.0} scenes/s, threads {}",
        n as f64 / secs,
        rayon::current_num_threads()
    );
    for s in &summary.splits {
        eprintln!(
            "{}: {} pos {} neg, off-target {}, mean points {:.0}",
            s.name,
            s.positives,
            s.negatives,
            s.off_target,
            s.points as f64 / s.scenes as f64
        );
        for (c, k) in &s.by_cause {
            eprintln!("  {c}: {k}");
        }
        let m = Manifest::read(&s.dir).unwrap();
        let mut grids = Vec::new();
        let mut labels = Vec::new();
        for r in &m.scenes {
            let cloud = read_cloud(&s.dir.join(&r.file)).unwrap().cloud;
            let t = r.camera.table_from_camera();
            let mut g = vec![0f32; 196];
            for p in &cloud.points {
                let q = t.apply_f32(*p);
                let i = ((q[0] + 0.07) / 0.01).floor();
                let j = ((q[1] + 0.07) / 0.01).floor();
                if (0.0..14.0).contains(&i) && (0.0..14.0).contains(&j) {
                    let k = i as usize * 14 + j as usize;
                    g[k] = g[k].max(q[2]);
                }
            }
            grids.extend(g);
            labels.push(r.label as f32);
        }
        let n = labels.len();
        topograsp_io::npy::write(
            &out.join(format!("{}_grids.npy", s.name)),
            &[n, 14, 14],
            &grids,
        )
        .unwrap();
        topograsp_io::npy::write(&out.join(format!("{}_labels.npy", s.name)), &[n], &labels)
            .unwrap();
    }
}
