//! Fit / predict of `knn`, `tree` and `forest` on the workload size: 11,476 training
//! rows x 343 features, 2,240 query rows (a fixed synthetic dataset built here, outside the
//! timed loops). scikit-learn on the same size (docs/DEPENDENCIES.md): 3-NN predict 0.22 s,
//! tree fit 6.8 s, forest (10 trees) fit 1.57 s; kiddo's k-d tree at 7-D: 0.016 s.
//!
//! `cargo bench -p topograsp-learn --bench trees -- --warm-up-time 1 --measurement-time 3`

mod common;

use common::{synthetic, D, MIXED_10};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use topograsp_learn::forest::ForestParams;
use topograsp_learn::knn::{KnnAlgorithm, KnnParams};
use topograsp_learn::tree::TreeParams;
use topograsp_learn::{Dataset, Learner, Model};

const TRAIN: usize = 11_476;
const TEST: usize = 2_240;
/// Query rows of one planner call.
const PLANNER_QUERIES: usize = 16;

fn benches(c: &mut Criterion) {
    let train = synthetic(&MIXED_10, TRAIN, 1);
    let test = synthetic(&MIXED_10, TEST, 2);
    let id = format!("{TRAIN}x{D}");
    let mut g = c.benchmark_group("trees");
    g.sample_size(10);

    let knn = KnnParams {
        algorithm: KnnAlgorithm::Brute,
        ..Default::default()
    }
    .fit(&train)
    .expect("knn fits");
    g.bench_function(
        BenchmarkId::new("knn_predict", format!("{id}_q{TEST}")),
        |b| b.iter(|| knn.predict(test.features()).expect("predicts")),
    );
    // A planner-sized call (a few candidate grasps): per-call overhead dominates.
    let few = test.subset(&(0..PLANNER_QUERIES).collect::<Vec<_>>());
    g.bench_function(
        BenchmarkId::new("knn_predict", format!("{id}_q{PLANNER_QUERIES}")),
        |b| b.iter(|| knn.predict(few.features()).expect("predicts")),
    );
    // Low dimension (the first 7 columns): `auto` picks the k-d tree.
    let cols: Vec<usize> = (0..7).collect();
    let low = |d: &Dataset| {
        let x: Vec<f64> = (0..d.n_rows())
            .flat_map(|i| cols.iter().map(move |&c| d.row(i)[c]))
            .collect();
        Dataset::new(x, cols.len(), d.labels().to_vec()).expect("valid")
    };
    let (train7, test7) = (low(&train), low(&test));
    let kd = KnnParams::default().fit(&train7).expect("knn fits");
    assert!(kd.uses_kd_tree());
    g.bench_function(
        BenchmarkId::new("knn_kd_tree_predict", format!("{TRAIN}x7_q{TEST}")),
        |b| b.iter(|| kd.predict(test7.features()).expect("predicts")),
    );
    g.bench_function(BenchmarkId::new("tree_fit", &id), |b| {
        b.iter(|| TreeParams::default().fit(&train).expect("fits"))
    });
    let tree = TreeParams::default().fit(&train).expect("fits");
    g.bench_function(
        BenchmarkId::new("tree_predict", format!("{id}_q{TEST}")),
        |b| b.iter(|| tree.predict(test.features()).expect("predicts")),
    );
    g.bench_function(BenchmarkId::new("forest_fit", &id), |b| {
        b.iter(|| ForestParams::default().fit(&train).expect("fits"))
    });
    let forest = ForestParams::default().fit(&train).expect("fits");
    g.bench_function(
        BenchmarkId::new("forest_predict", format!("{id}_q{TEST}")),
        |b| b.iter(|| forest.predict(test.features()).expect("predicts")),
    );
    g.finish();
}

criterion_group!(trees, benches);
criterion_main!(trees);
