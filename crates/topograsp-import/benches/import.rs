//! Import speed on one Cornell-sized image: a 600 x 440 pixel cloud (264,000 points, about
//! 10 MB of millimetre ascii with the `index` column, as the dataset's ~250k-point clouds) with
//! 9 rectangles (the dataset's mean: 8,019 rectangles over 885 images). Side by side in one
//! run: the stages of the import (reading the cloud with its pixel map, the table fit, the
//! whole image) and, as a peer, what `topograsp grid` does with the same file (the cloud
//! crate's reader and one grid). The whole dataset's import time is 885 times the image's over
//! the cores (images run in parallel).
//!
//! Run: `cargo bench -p topograsp-import --bench import -- --warm-up-time 1 --measurement-time 5`

use std::fmt::Write as _;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use topograsp_cloud::frames::GraspFrame;
use topograsp_grid::{build_grid_transformed, GridConfig};
use topograsp_import::pixels::read_pixel_cloud;
use topograsp_import::table::{fit_table, TableOptions};
use topograsp_import::{import_images, ImageJob, ImportOptions, PixelMapping, RectFile};

/// Writes the image's cloud and rectangle file; returns the import job.
fn write_image(dir: &Path) -> ImageJob {
    // an orthographic view of a table 0.7 m below the robot base, 1.5 mm a pixel; a box of
    // 6 x 12 x 5 cm in the middle; tiny ripples so the numbers have their real digit counts
    let mut data = String::new();
    let mut n = 0usize;
    for row in 20..460usize {
        for col in 20..620usize {
            let (u, v) = ((col as f64 - 320.0) * 1.5, (row as f64 - 240.0) * 1.5);
            let on_box = u.abs() <= 30.0 && v.abs() <= 60.0;
            let h = if on_box { 50.0 } else { 0.0 } + 0.3 * ((u * 0.07).sin() * (v * 0.05).cos());
            let (x, y, z) = (1000.0 + v, -u, -700.0 + h);
            writeln!(data, "{x:.4} {y:.4} {z:.4} 0 {}", row * 640 + col).unwrap();
            n += 1;
        }
    }
    let header = format!(
        "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\n\
         TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n\
         POINTS {n}\nDATA ascii\n"
    );
    let cloud = dir.join("pcd0100.txt");
    std::fs::write(&cloud, header + &data).unwrap();
    // 9 rectangles of 50 x 20 px around the box, at 9 angles
    let mut rects = String::new();
    for k in 0..9 {
        let a = (k as f64 * 20.0).to_radians();
        let (c, s) = (a.cos(), a.sin());
        let (cx, cy) = (320.0 + 6.0 * k as f64 - 24.0, 240.0);
        for (p, q) in [(-25.0, -10.0), (25.0, -10.0), (25.0, 10.0), (-25.0, 10.0)] {
            writeln!(rects, "{:.3} {:.3}", cx + p * c - q * s, cy + p * s + q * c).unwrap();
        }
    }
    let pos = dir.join("pcd0100cpos.txt");
    std::fs::write(&pos, rects).unwrap();
    ImageJob {
        image: 100,
        object: Some(1),
        cloud_name: "pcd0100.txt".into(),
        cloud,
        files: vec![RectFile {
            source: "pcd0100cpos.txt".into(),
            path: pos,
            label: 1,
            format: None,
        }],
    }
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let job = write_image(dir.path());
    let bytes = std::fs::metadata(&job.cloud).unwrap().len();
    let opts = ImportOptions::default();
    let mapping = PixelMapping::cornell();
    let cloud = read_pixel_cloud(&job.cloud, &mapping, 0.001).unwrap();
    assert_eq!(cloud.valid_pixels(), 264_000);
    let out = import_images(std::slice::from_ref(&job), &opts, &|| {}).unwrap();
    assert_eq!(out.dataset.len(), 9, "{}", out.report.summary());

    let mut g = c.benchmark_group("cornell_image_264k_points_9_rectangles");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(bytes));
    g.bench_function("read_pixel_cloud", |b| {
        b.iter(|| read_pixel_cloud(&job.cloud, &mapping, 0.001).unwrap())
    });
    g.bench_function("fit_table", |b| {
        b.iter(|| fit_table(&cloud.points_m, &TableOptions::default()).unwrap())
    });
    g.bench_function("import_one_image", |b| {
        b.iter(|| import_images(std::slice::from_ref(&job), &opts, &|| {}).unwrap())
    });
    // the peer: `topograsp grid` on the same bytes (as .pcd: read + one grid; the points stay
    // in millimetres, which changes where they land, not what a point costs)
    let peer = dir.path().join("pcd0100.pcd");
    std::fs::copy(&job.cloud, &peer).unwrap();
    let frame = GraspFrame {
        centre_m: [1000.0, 0.0, -650.0],
        approach: [0.0, 0.0, 1.0],
        z_offset_m: 0.0,
        roll_rad: 0.0,
    }
    .grasp_from_input();
    g.bench_function("peer_topograsp_grid_read_cloud_and_one_grid", |b| {
        b.iter(|| {
            let l = topograsp_cloud::read_cloud(&peer).unwrap();
            build_grid_transformed(&l.cloud.points, &frame, &GridConfig::default())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
