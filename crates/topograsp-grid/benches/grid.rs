//! Grid benchmarks: the planner's hot path (a 56 x 56 grid from 100k points, target < 1 ms) and
//! the batch builder's per-cloud work. The whole-batch figure (10,000 PCD files of 3,000 points
//! -> grid dataset, target < 15 s) is measured by `examples/batch_bench.rs`, because it needs
//! files on disk and is too slow for Criterion's repetitions.
//!
//! Run: `cargo bench -p topograsp-grid --bench grid -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use topograsp_cloud::frames::GraspFrame;
use topograsp_grid::turned::{build_grid_turned_columns_into, TurnablePoints};
use topograsp_grid::{build_grid_into, build_grid_transformed, GridConfig, HeightGrid};

/// A deterministic table-top scene: `n` points over 0.8 x 0.8 m, heights 0..0.2 m.
fn scene(n: usize) -> Vec<[f32; 3]> {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n)
        .map(|_| [r() * 0.8 - 0.4, r() * 0.8 - 0.4, r() * 0.2])
        .collect()
}

fn bench_grid(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid_56x56");
    {
        let n = 100_000usize;
        let pts = scene(n);
        let t = GraspFrame {
            centre_m: [0.02, -0.01, 0.0],
            approach: [0.0, 0.0, 1.0],
            z_offset_m: 0.15,
            roll_rad: 15f64.to_radians(),
        }
        .grasp_from_input();
        let cfg = GridConfig::square(56, 0.01);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("transformed_alloc", n), &pts, |b, pts| {
            b.iter(|| build_grid_transformed(pts, &t, &cfg))
        });
        let mut out = HeightGrid::zeros(56, 56, 0.01);
        g.bench_with_input(BenchmarkId::new("transformed_reuse", n), &pts, |b, pts| {
            b.iter(|| build_grid_into(pts, Some(&t), &cfg, &mut out))
        });
        g.bench_with_input(BenchmarkId::new("grid_frame", n), &pts, |b, pts| {
            b.iter(|| build_grid_into(pts, None, &cfg, &mut out))
        });
        // the planner's per-roll grid: the points as columns, turned by the roll
        let columns = TurnablePoints::new(&pts);
        g.bench_with_input(
            BenchmarkId::new("turned_columns", n),
            &columns,
            |b, columns| {
                b.iter(|| {
                    build_grid_turned_columns_into(columns, 15f64.to_radians(), &cfg, &mut out)
                })
            },
        );
    }
    g.finish();
    let mut g = c.benchmark_group("grid_14x14");
    let pts = scene(3_000);
    let t = topograsp_cloud::frames::table_from_camera([0.0, 0.0, 1.0], 0.1, -0.05, 0.3);
    let cfg = GridConfig::default();
    g.throughput(Throughput::Elements(3_000));
    g.bench_with_input(
        BenchmarkId::new("transformed_alloc", 3_000),
        &pts,
        |b, pts| b.iter(|| build_grid_transformed(pts, &t, &cfg)),
    );
    g.finish();
}

criterion_group!(benches, bench_grid);
criterion_main!(benches);
