//! The batch figure of issue 2: N clouds of 3,000 points (PCD files) -> grid dataset on disk
//! (target: 10,000 clouds in < 15 s on 2 cores). The files are written to a temporary folder
//! before the clock starts; the timed part is reading, transforming, binning, flipping and
//! writing the dataset.
//!
//! `cargo run --release -p topograsp-grid --example batch_bench -- [N] [binary|binary_compressed|ascii]`

use std::path::PathBuf;

use topograsp_cloud::frames::table_from_camera;
use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
use topograsp_cloud::Cloud;
use topograsp_grid::batch::{build_dataset, SceneItem};
use topograsp_grid::GridConfig;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let encoding = match args.get(2).map(String::as_str) {
        Some("ascii") => PcdEncoding::Ascii,
        Some("binary") => PcdEncoding::Binary,
        _ => PcdEncoding::BinaryCompressed,
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let camera = table_from_camera([0.0, 0.0, 0.8], 0.05, -0.03, 0.2);
    let camera_from_table = camera.inverse();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut items = Vec::with_capacity(n);
    let t0 = std::time::Instant::now();
    for k in 0..n {
        // A table-top patch of 20 x 20 cm with a box in the middle, seen from the camera.
        let pts: Vec<[f32; 3]> = (0..3_000)
            .map(|_| {
                let (x, y) = (r() * 0.2 - 0.1, r() * 0.2 - 0.1);
                let z = if x.abs() < 0.03 && y.abs() < 0.04 {
                    0.06
                } else {
                    0.0
                };
                camera_from_table.apply_f32([x, y, z + r() * 0.002])
            })
            .collect();
        let path: PathBuf = dir.path().join(format!("c{k:05}.pcd"));
        write_pcd(&path, &Cloud::from_points(pts), encoding).expect("write pcd");
        items.push(SceneItem {
            path,
            label: if k % 3 == 0 { 1 } else { -1 },
            group: k as u64,
            chunk: None,
            table_from_camera: camera,
        });
    }
    eprintln!(
        "wrote {n} clouds of 3,000 points ({encoding:?}) in {:.1} s (not timed)",
        t0.elapsed().as_secs_f64()
    );
    let out = dir.path().join("dataset");
    let t = std::time::Instant::now();
    let (ds, skipped) = build_dataset(&items, &GridConfig::default(), true, &|| {});
    let built = t.elapsed().as_secs_f64();
    ds.write(&out).expect("write dataset");
    let total = t.elapsed().as_secs_f64();
    assert!(skipped.is_empty(), "{skipped:?}");
    println!(
        "{n} clouds -> {} grids of 14x14 (with flips): {built:.2} s to build, {total:.2} s with writing ({} threads)",
        ds.len(),
        rayon::current_num_threads()
    );
}
