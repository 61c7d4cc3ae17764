//! Bulk predict on the planner-sized batch of `bench/compare_sklearn_py.py` (22,188 rows x 343
//! features, in memory) for every learner, as wall time and as CPU time of the whole process
//! (all threads, Linux `/proc/self/stat`), which a machine shared with other work disturbs far
//! less than wall time. The rates against the machine's limits (`--example machine_limits`) go
//! into the "know the limit" table of docs/benchmarks.md: bytes of rows read per CPU-second for
//! the linear models, rows per CPU-second for the trees, FLOP per CPU-second of the distance
//! product for k-NN (2 n_queries n_train d) and of the kernel rows for svm-rbf.
//!
//! `cargo run --release -p topograsp-learn --example predict_cpu_time [-- LEARNER...]`

#[path = "../benches/common/mod.rs"]
mod common;

use common::{cpu_s, load_average, synthetic, D, UNIFORM_MINMAX};
use std::time::Instant;
use topograsp_learn::learners::{AnyModel, LearnerSpec};
use topograsp_learn::Model;

const TRAIN: usize = 11_476;
const QUERIES: usize = 22_188;

fn main() {
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "{QUERIES} query rows x {D} features, models fitted on {TRAIN} rows; load average {}",
        load_average()
    );
    let train = synthetic(&UNIFORM_MINMAX, TRAIN, 1);
    let test = synthetic(&UNIFORM_MINMAX, QUERIES, 2);
    let bytes = (QUERIES * D * 8) as f64;
    println!(
        "{:<11} {:>9} {:>9} {:>5}  rate per CPU-second",
        "learner", "wall ms", "CPU ms", "reps"
    );
    for name in [
        "svm-linear",
        "sgd",
        "logistic",
        "tree",
        "forest",
        "knn",
        "svm-rbf",
    ] {
        if !wanted.is_empty() && !wanted.iter().any(|w| w == name) {
            continue;
        }
        let spec = LearnerSpec::parse(name, &[]).expect("a learner");
        let model = spec.fit(&train).expect("fits");
        let x = test.features();
        model.decision_function(x).expect("predicts"); // warm-up (k-NN's f32 copy)
        let reps = match name {
            "knn" | "svm-rbf" => 1,
            _ => 20,
        };
        let (c0, w0) = (cpu_s(), Instant::now());
        let mut check = 0.0;
        for _ in 0..reps {
            check += model.decision_function(x).expect("predicts")[QUERIES / 2];
        }
        let wall = w0.elapsed().as_secs_f64() / reps as f64;
        let cpu = (cpu_s() - c0) / reps as f64;
        let rate = match name {
            "knn" => format!(
                "{:.1} GFLOP/CPU-s of the distance product",
                2.0 * (QUERIES * TRAIN * D) as f64 / cpu * 1e-9
            ),
            "svm-rbf" => {
                let n_sv = match &model {
                    AnyModel::SvmRbf(m) => m.coef.len(),
                    _ => 0,
                };
                format!(
                    "{:.1} GFLOP/CPU-s of kernel rows ({n_sv} support vectors)",
                    2.0 * (QUERIES * n_sv * D) as f64 / cpu * 1e-9
                )
            }
            "tree" | "forest" => format!("{:.1} M rows/CPU-s", QUERIES as f64 / cpu * 1e-6),
            _ => format!("{:.1} GB/CPU-s of rows read", bytes / cpu * 1e-9),
        };
        println!(
            "{name:<11} {:>9.2} {:>9.2} {reps:>5}  {rate}  (checksum {check:.4})",
            wall * 1e3,
            cpu * 1e3
        );
    }
}
