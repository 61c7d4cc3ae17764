//! Bulk predict on a planner-sized batch (issue 21): 10,000 query rows x 343 features, in
//! memory, through `Model::decision_function`, for every learner the planner may carry. Only
//! the scoring is timed; the models are fitted once on 2,000 synthetic rows beforehand.
//!
//! `cargo bench -p topograsp-learn --bench predict -- --warm-up-time 1 --measurement-time 3`
//! Targets (issue 21): every learner >= 2x scikit-learn, the linear ones >= 5x (run
//! `bench/compare_sklearn.py` in the same session for scikit-learn's side).

mod common;

use common::{synthetic, D, UNIFORM};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use topograsp_learn::forest::ForestParams;
use topograsp_learn::knn::{KnnAlgorithm, KnnParams};
use topograsp_learn::logistic::LogisticParams;
use topograsp_learn::sgd::SgdParams;
use topograsp_learn::svm_linear::SvmLinearParams;
use topograsp_learn::tree::TreeParams;
use topograsp_learn::{Dataset, Learner, Model};

const TRAIN: usize = 2_000;
const QUERIES: usize = 10_000;

fn one(c: &mut Criterion, name: &str, model: &dyn Model, test: &Dataset) {
    let mut g = c.benchmark_group("predict");
    g.sample_size(20);
    g.throughput(Throughput::Elements(test.n_rows() as u64));
    g.bench_function(
        BenchmarkId::new(name, format!("{}x{D}", test.n_rows())),
        |b| b.iter(|| model.decision_function(test.features()).expect("predicts")),
    );
    g.finish();
}

fn benches(c: &mut Criterion) {
    let train = synthetic(&UNIFORM, TRAIN, 1);
    let test = synthetic(&UNIFORM, QUERIES, 2);
    let fitted: Vec<(&str, Box<dyn Model>)> = vec![
        (
            "svm_linear",
            Box::new(SvmLinearParams::default().fit(&train).expect("fits")),
        ),
        (
            "sgd",
            Box::new(SgdParams::default().fit(&train).expect("fits")),
        ),
        (
            "logistic",
            Box::new(LogisticParams::default().fit(&train).expect("fits")),
        ),
        (
            "tree",
            Box::new(TreeParams::default().fit(&train).expect("fits")),
        ),
        (
            "forest",
            Box::new(ForestParams::default().fit(&train).expect("fits")),
        ),
        (
            "knn_brute",
            Box::new(
                KnnParams {
                    algorithm: KnnAlgorithm::Brute,
                    ..Default::default()
                }
                .fit(&train)
                .expect("fits"),
            ),
        ),
    ];
    for (name, m) in &fitted {
        one(c, name, m.as_ref(), &test);
    }
}

criterion_group!(predict, benches);
criterion_main!(predict);
