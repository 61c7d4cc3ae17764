//! Fit / predict of `svm-rbf`, `svm-linear`, `sgd` and `logistic` on the workload
//! size: 11,476 training rows x 343 features, 2,240 query rows.
//!
//! The data is a fixed synthetic set built here (outside the timed loops), or, when
//! `TOPOGRASP_BENCH_TRAIN` and `TOPOGRASP_BENCH_TEST` name two dense svmlight files (e.g. the
//! ones `bench/compare_sklearn.py` uses), those files.
//!
//! `cargo bench -p topograsp-learn --bench svm -- --warm-up-time 1 --measurement-time 3`
//! (add a filter such as `svm_rbf_predict` to run one).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use topograsp_learn::logistic::LogisticParams;
use topograsp_learn::sgd::SgdParams;
use topograsp_learn::svm_linear::SvmLinearParams;
use topograsp_learn::svm_rbf::SvmRbfParams;
use topograsp_learn::{Dataset, Learner, Model};

const TRAIN: usize = 11_476;
const TEST: usize = 2_240;
const D: usize = 343;

/// Noisy labels from a few informative features; the rest redundant or noise, in [-1, 1]
/// (the thesis scales features to [-1, 1]).
fn synthetic(n: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::with_capacity(n * D);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let inf: Vec<f64> = (0..12).map(|_| rng.random_range(-1.0..1.0)).collect();
        let score = inf[0] + 0.8 * inf[1] - 0.6 * inf[2] * inf[3] + 0.4 * inf[4] * inf[4] - 0.2
            + 0.5 * rng.random_range(-1.0..1.0);
        for k in 0..D {
            let v = if k < 12 {
                inf[k]
            } else if k < 60 {
                0.5 * inf[k % 12] - 0.4 * inf[(k + 5) % 12]
            } else {
                rng.random_range(-1.0..1.0)
            };
            x.push(v);
        }
        y.push(if score > 0.0 { 1 } else { -1 });
    }
    Dataset::new(x, D, y).expect("valid synthetic data")
}

/// A dense svmlight file (every feature written, labels +1/-1).
fn read_svmlight(path: &str) -> Dataset {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (mut x, mut y, mut d) = (Vec::new(), Vec::new(), 0);
    for (k, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        let Some(label) = it.next() else { continue };
        y.push(
            label
                .parse::<f64>()
                .unwrap_or_else(|_| panic!("{path}:{}", k + 1)) as i8,
        );
        let before = x.len();
        for tok in it {
            let v = tok.split_once(':').and_then(|(_, v)| v.parse::<f64>().ok());
            x.push(v.unwrap_or_else(|| panic!("{path}:{}: {tok:?}", k + 1)));
        }
        d = x.len() - before;
    }
    Dataset::new(x, d, y).expect("dense svmlight rows")
}

fn data() -> (Dataset, Dataset, String) {
    match (
        std::env::var("TOPOGRASP_BENCH_TRAIN"),
        std::env::var("TOPOGRASP_BENCH_TEST"),
    ) {
        (Ok(a), Ok(b)) => {
            let (tr, te) = (read_svmlight(&a), read_svmlight(&b));
            let id = format!("file{}x{}", tr.n_rows(), tr.n_features());
            (tr, te, id)
        }
        _ => (
            synthetic(TRAIN, 1),
            synthetic(TEST, 2),
            format!("{TRAIN}x{D}"),
        ),
    }
}

fn fit_predict<L: Learner>(
    c: &mut Criterion,
    name: &str,
    params: &L,
    train: &Dataset,
    test: &Dataset,
    id: &str,
) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    g.bench_function(BenchmarkId::new(format!("{name}_fit"), id), |b| {
        b.iter(|| params.fit(train).expect("fits"))
    });
    let model = params.fit(train).expect("fits");
    g.bench_function(
        BenchmarkId::new(
            format!("{name}_predict"),
            format!("{id}_q{}", test.n_rows()),
        ),
        |b| b.iter(|| model.decision_function(test.features()).expect("predicts")),
    );
    g.finish();
}

fn benches(c: &mut Criterion) {
    let (train, test, id) = data();
    fit_predict(
        c,
        "svm_linear",
        &SvmLinearParams::default(),
        &train,
        &test,
        &id,
    );
    fit_predict(c, "sgd", &SgdParams::default(), &train, &test, &id);
    fit_predict(
        c,
        "logistic",
        &LogisticParams::default(),
        &train,
        &test,
        &id,
    );
    fit_predict(c, "svm_rbf", &SvmRbfParams::default(), &train, &test, &id);
}

criterion_group!(svm, benches);
criterion_main!(svm);
