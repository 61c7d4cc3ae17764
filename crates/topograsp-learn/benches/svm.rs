//! Fit / predict of `svm-rbf`, `svm-linear`, `sgd` and `logistic` on the workload
//! size: 11,476 training rows x 343 features, 2,240 query rows.
//!
//! The data is a fixed synthetic set built here (outside the timed loops), or, when
//! `TOPOGRASP_BENCH_TRAIN` and `TOPOGRASP_BENCH_TEST` name two dense svmlight files (e.g. the
//! ones `bench/compare_sklearn.py` uses), those files.
//!
//! `cargo bench -p topograsp-learn --bench svm -- --warm-up-time 1 --measurement-time 3`
//! (add a filter such as `svm_rbf_predict` to run one).

mod common;

use common::{synthetic, D, MIXED_12};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use topograsp_learn::logistic::LogisticParams;
use topograsp_learn::sgd::SgdParams;
use topograsp_learn::svm_linear::SvmLinearParams;
use topograsp_learn::svm_rbf::SvmRbfParams;
use topograsp_learn::{Dataset, Learner, Model};

const TRAIN: usize = 11_476;
const TEST: usize = 2_240;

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
            synthetic(&MIXED_12, TRAIN, 1),
            synthetic(&MIXED_12, TEST, 2),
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
