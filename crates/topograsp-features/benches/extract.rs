//! Windows per second of feature extraction, per family and for `all`, on 1 and 2 threads.
//!
//! `cargo bench -p topograsp-features --bench extract -- --warm-up-time 1 --measurement-time 3`
//! Targets (2 cores): `all` (343 attributes) >= 250,000 windows/s; `cf,dicf,bcf` >= 2,000,000.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use topograsp_features::{parse_spec, SpecOptions};
use topograsp_grid::HeightGrid;

/// A 142 x 142 grid (129 x 129 = 16,641 windows) of scene-like heights.
fn grid() -> HeightGrid {
    let n = 142;
    let mut g = HeightGrid::zeros(n, n, 0.01);
    for i in 0..n {
        for j in 0..n {
            let box_h = if (i / 9 + j / 13) % 3 == 0 { 0.08 } else { 0.0 };
            let ripple = ((i * 31 + j * 17) % 23) as f32 * 0.001;
            g.set(i, j, box_h + ripple);
        }
    }
    g
}

fn bench(c: &mut Criterion) {
    let g = grid();
    let windows = ((g.rows - 13) * (g.cols - 13)) as u64;
    let mut group = c.benchmark_group("windows_142x142");
    group.throughput(Throughput::Elements(windows));
    for spec in ["haf", "shaf", "cf", "dicf", "bcf", "cf,dicf,bcf", "all"] {
        let set = parse_spec(spec, &SpecOptions::default()).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut buf = Vec::new();
            let id = BenchmarkId::new(format!("{spec}({})", set.len()), format!("{threads}t"));
            group.bench_function(id, |b| {
                b.iter(|| pool.install(|| set.extract_all_windows_into(&g, &mut buf).unwrap()))
            });
        }
    }
    group.finish();

    // A grid dataset: the centred window of each of 4,096 14 x 14 grids.
    let mut grids = Vec::with_capacity(4096 * 196);
    for k in 0..4096usize {
        grids.extend((0..196usize).map(|c| ((c * 7 + k * 13) % 29) as f32 * 0.003));
    }
    let mut group = c.benchmark_group("dataset_4096");
    group.throughput(Throughput::Elements(4096));
    for spec in ["cf,dicf,bcf", "all"] {
        let set = parse_spec(spec, &SpecOptions::default()).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let id = BenchmarkId::new(format!("{spec}({})", set.len()), format!("{threads}t"));
            group.bench_function(id, |b| {
                b.iter(|| pool.install(|| set.extract_grids(14, 14, &grids).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
