//! The pipeline's own overheads (the stages' work is benchmarked by the crates that do it):
//! verifying a cached artifact (re-hashing its files against the manifest) and rendering the
//! report of the thesis's 36-run matrix.
//!
//! `cargo bench -p topograsp-pipeline --bench pipeline -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use topograsp_pipeline::cache::{Cache, KeyBuilder, Lookup};
use topograsp_pipeline::results::{DataSize, Results, RunResult, Scores};

fn lookup(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let cache = Cache::new(dir.path());
    // the `All` feature matrix of the thesis preset: 11,476 x 343 float64 = 31.5 MB
    let bytes = vec![7u8; 11_476 * 343 * 8];
    let key = KeyBuilder::new("features", 1).text("x", "all").finish();
    cache
        .store("features", &key, |d| {
            std::fs::write(d.join("x.npy"), &bytes).unwrap();
            Ok(())
        })
        .unwrap();
    let mut g = c.benchmark_group("cache_lookup");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.sample_size(10);
    g.bench_function(BenchmarkId::new("verify", "31.5MB"), |b| {
        b.iter(|| assert!(matches!(cache.lookup("features", &key), Lookup::Valid(_))))
    });
    g.finish();
}

fn report(c: &mut Criterion) {
    let sets = ["HAF", "HAF-SHAF", "CF", "DICF", "BCF", "All"];
    let learners = ["svm-linear", "svm-rbf", "sgd", "knn", "tree", "forest"];
    let mut runs = Vec::new();
    for s in sets {
        for l in learners {
            let roc: Vec<[f64; 2]> = (0..=2240)
                .map(|i| {
                    let f = i as f64 / 2240.0;
                    [f, f.sqrt()]
                })
                .collect();
            runs.push(RunResult {
                id: format!("{s}/{l}"),
                feature_set: s.into(),
                feature_spec: s.to_lowercase(),
                n_features: 343,
                learner: l.into(),
                label: l.into(),
                params: vec![("C".into(), "1".into())],
                scale: "minmax".into(),
                protocol: "separate".into(),
                n_train: 11_476,
                n_test: 2_240,
                scores: Scores {
                    precision: 0.8,
                    recall: 0.7,
                    f1: 0.75,
                    accuracy: 0.85,
                    auroc: Some(0.9),
                    confusion_matrix: [[1300, 134], [200, 606]],
                },
                roc,
                folds: None,
                per_fold: vec![],
                build_seconds: 1.0,
                predict_seconds: 0.1,
                predict_per_instance_seconds: 0.1 / 2240.0,
                feature_per_instance_seconds: Some(1e-6),
                model_keys: vec![],
                result_key: String::new(),
                grasps: None,
                grid_of: None,
                inner_cv: None,
            });
        }
    }
    let results = Results {
        tool: "topograsp".into(),
        version: "bench".into(),
        experiment: serde_json::Value::Null,
        from: "pcd".into(),
        train: DataSize::default(),
        test: None,
        runs,
        mcnemar: None,
        planner_pick: None,
        stage_seconds: vec![],
        total_seconds: 0.0,
        cache: vec![],
        grasp_heuristic: None,
    };
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function(
        BenchmarkId::new("render", "36 runs x 2241 roc points"),
        |b| b.iter(|| topograsp_pipeline::report::render(&results).len()),
    );
    g.finish();
}

criterion_group!(benches, lookup, report);
criterion_main!(benches);
