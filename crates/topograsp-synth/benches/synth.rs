//! Scenes per second: drawing the objects, rendering the cloud, and whole scenes written to
//! disk (the thesis preset's 3,429 scenes should take < 15 s on 2 cores, i.e. >= 300 scenes/s).
//!
//! `cargo bench -p topograsp-synth -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use topograsp_cloud::pcd::{try_encode_pcd, PcdEncoding};
use topograsp_cloud::Cloud;
use topograsp_synth::dataset::{generate_split, scene_rng, targets};
use topograsp_synth::generate::{draw_camera, draw_scene, generate_scene};
use topograsp_synth::sensor::render;
use topograsp_synth::SynthConfig;

fn bench(c: &mut Criterion) {
    let cfg = SynthConfig::default();
    let n = 64;
    let tg = targets(&cfg, 1, n);
    let mut g = c.benchmark_group("synth");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function(BenchmarkId::new("draw_scene", n), |b| {
        b.iter(|| {
            for (i, t) in tg.iter().enumerate() {
                let mut rng = scene_rng(1, 1, i as u64);
                black_box(draw_scene(&mut rng, *t, &cfg));
            }
        })
    });
    let drawn: Vec<_> = tg
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut rng = scene_rng(1, 1, i as u64);
            let (s, _) = draw_scene(&mut rng, *t, &cfg);
            (s, draw_camera(&mut rng, &cfg))
        })
        .collect();
    let half = cfg.rule.scene_half_m + cfg.sensor.margin_m;
    g.bench_function(BenchmarkId::new("render", n), |b| {
        b.iter(|| {
            for (i, (s, cam)) in drawn.iter().enumerate() {
                let mut rng = scene_rng(1, 2, i as u64);
                black_box(render(s, cam, &cfg.sensor, half, &mut rng));
            }
        })
    });
    let clouds: Vec<Cloud> = tg
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut rng = scene_rng(1, 1, i as u64);
            Cloud::from_points(generate_scene(&mut rng, *t, &cfg).points_in_camera)
        })
        .collect();
    g.bench_function(BenchmarkId::new("encode_pcd", n), |b| {
        b.iter(|| {
            for c in &clouds {
                black_box(try_encode_pcd(c, PcdEncoding::BinaryCompressed).unwrap());
            }
        })
    });
    let dir = tempfile::tempdir().unwrap();
    let n_split = 256;
    g.throughput(Throughput::Elements(n_split as u64));
    g.bench_function(BenchmarkId::new("generate_split_to_disk", n_split), |b| {
        b.iter(|| generate_split(&cfg, "train", 1, n_split, dir.path(), &|| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
