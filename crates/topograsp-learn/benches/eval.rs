//! Evaluation costs at the thesis's sizes: metrics (with exact AUROC and the ROC curve) on a
//! 5,738-instance test set, min-max scaling of 11,476 x 343 features, and the grouped 5-fold
//! split of 11,476 rows in groups of 4 (an original and its 3 flips).
//!
//! `cargo bench -p topograsp-learn --bench eval -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use topograsp_learn::metrics::Metrics;
use topograsp_learn::{scale, split, Dataset};

fn bench_metrics(c: &mut Criterion) {
    let n = 5738;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let truth: Vec<i8> = (0..n)
        .map(|_| if rng.random_bool(0.35) { 1 } else { -1 })
        .collect();
    // Scores rounded to 1/300 so that there are ties, as k-NN or tree scores have.
    let scores: Vec<f64> = truth
        .iter()
        .map(|&t| ((t as f64 * 0.4 + rng.random_range(-1.0..1.0)) * 300.0).round() / 300.0)
        .collect();
    let pred: Vec<i8> = scores
        .iter()
        .map(|&s| if s > 0.0 { 1 } else { -1 })
        .collect();
    c.bench_with_input(BenchmarkId::new("metrics_compute", n), &n, |b, _| {
        b.iter(|| {
            Metrics::compute(black_box(&truth), black_box(&pred), black_box(&scores)).unwrap()
        })
    });
}

fn bench_scale_and_split(c: &mut Criterion) {
    let (n, d) = (11_476, 343);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let x: Vec<f64> = (0..n * d).map(|_| rng.random_range(-3.0..3.0)).collect();
    let y: Vec<i8> = (0..n).map(|i| if i % 3 == 0 { 1 } else { -1 }).collect();
    let groups: Vec<u64> = (0..n as u64).map(|i| i / 4).collect();
    let data = Dataset::new(x, d, y).unwrap().with_groups(groups).unwrap();
    let id = format!("{n}x{d}");
    c.bench_with_input(BenchmarkId::new("fit_minmax", &id), &data, |b, data| {
        b.iter(|| scale::fit_minmax(black_box(data), 0.0, 1.0).unwrap())
    });
    let scaler = scale::fit_minmax(&data, 0.0, 1.0).unwrap();
    c.bench_with_input(
        BenchmarkId::new("transform_minmax", &id),
        &data,
        |b, data| {
            b.iter_batched_ref(
                || data.features().data.to_vec(),
                |m| scaler.transform_in_place(m, d),
                criterion::BatchSize::LargeInput,
            )
        },
    );
    c.bench_with_input(BenchmarkId::new("grouped_kfold_5", n), &data, |b, data| {
        b.iter(|| split::grouped_kfold(data.labels(), &data.groups, 5, 0).unwrap())
    });
}

criterion_group!(benches, bench_metrics, bench_scale_and_split);
criterion_main!(benches);
