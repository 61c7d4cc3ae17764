//! The full 12-roll search on haf_grasping's real table scene (../shared/haf/table2_*.pcd,
//! ~100k points, 56 x 56 grid), with a linear SVM on HAF+SHAF and with a forest on BCF, and an
//! estimate of haf_grasping's approach (per roll: the feature vectors written as svmlight
//! text, then two process launches, as its `svm-scale` and `svm-predict` calls).
//!
//! Models: `TOPOGRASP_BENCH_SVM` and `TOPOGRASP_BENCH_FOREST` may name topograsp model files
//! (e.g. trained by `topograsp train` on the thesis preset); otherwise the built-in default
//! model is used for its combination and the other is fitted here on random features of the
//! right width (speed depends on the model's size, not on what it learnt; the forest gets
//! the default 100 trees).
//!
//! `compat_vs_default` plans the same scene with the same model, haf_grasping's linear libsvm
//! model on Features.txt with its range file (../shared/haf/compat/model_lin.model), in
//! topograsp's default mode and in `--haf-grasping-compat` mode (both roll modes), around the
//! search centre haf_grasping was given (issue 20: compat within 1.5x of default).
//!
//! Run: `cargo bench -p topograsp-planner --bench plan -- --warm-up-time 1 --measurement-time 3`

use std::io::Write;
use std::process::Command;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use topograsp_features::{parse_spec, SpecOptions};
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::{Dataset, Scaler};
use topograsp_planner::{GraspModel, ModelSource, Planner, PlannerConfig};

#[path = "../tests/support/haf.rs"]
mod support;
use support::{haf_dir, haf_libsvm_model};

fn model(env: &str, spec: &str, learner: &str) -> GraspModel {
    if let Ok(p) = std::env::var(env) {
        return ModelSource::File(p.into()).load(false).expect("model");
    }
    let builtin = GraspModel::builtin().expect("built-in model");
    if builtin.features().spec() == spec && builtin.model().learner() == learner {
        return builtin;
    }
    let fs = parse_spec(spec, &SpecOptions::default()).unwrap();
    let nf = fs.len();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let n = 2000;
    let x: Vec<f64> = (0..n * nf).map(|_| rng.random_range(-1.0..1.0)).collect();
    let y: Vec<i8> = (0..n)
        .map(|i| {
            if x[i * nf] + 0.3 * x[i * nf + 1] > 0.0 {
                1
            } else {
                -1
            }
        })
        .collect();
    let data = Dataset::new(x, nf, y).unwrap();
    let m = LearnerSpec::parse(learner, &[])
        .unwrap()
        .fit(&data)
        .unwrap();
    GraspModel::new(fs, Scaler::None, m, format!("{learner} on random {spec}")).unwrap()
}

fn bench(c: &mut Criterion) {
    let haf = haf_dir();
    let Some(scene) = std::fs::read_dir(&haf).ok().and_then(|d| {
        d.flatten().map(|e| e.path()).find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("table2_")
        })
    }) else {
        eprintln!("skipping: ../shared not found");
        return;
    };
    let cloud = topograsp_cloud::read_cloud(&scene).unwrap().cloud;
    let (lo, hi) = cloud.bounds().unwrap();
    let cfg = PlannerConfig {
        centre_m: [
            (lo[0] as f64 + hi[0] as f64) / 2.0,
            (lo[1] as f64 + hi[1] as f64) / 2.0,
            0.0,
        ],
        ..PlannerConfig::default()
    };
    let mut g = c.benchmark_group("plan_table2");
    g.sample_size(20);
    let mut scored = 0;
    for (name, env, spec, learner) in [
        (
            "svm-linear_haf+shaf",
            "TOPOGRASP_BENCH_SVM",
            "haf,shaf",
            "svm-linear",
        ),
        ("forest_bcf", "TOPOGRASP_BENCH_FOREST", "bcf", "forest"),
    ] {
        let planner = Planner::new(model(env, spec, learner), cfg.clone()).unwrap();
        let r = planner.plan(&cloud.points).unwrap();
        scored = r.windows_scored;
        g.bench_with_input(
            BenchmarkId::new(name, format!("{}pts_12rolls_56x56", cloud.len())),
            &planner,
            |b, p| b.iter(|| p.plan(&cloud.points).unwrap()),
        );
    }
    // haf_grasping's way, per roll: the roll's feature vectors (323 HAF+SHAF values each, as
    // libsvm text) written to a file, then two process launches (a trivial program stands in
    // for svm-scale and svm-predict, so their own work is not counted).
    let per_roll = scored / 12;
    let fs = parse_spec("haf,shaf", &SpecOptions::default()).unwrap();
    let nf = fs.len();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let values: Vec<f64> = (0..per_roll * nf)
        .map(|_| rng.random_range(-0.2..0.2))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("features.txt");
    g.bench_function(
        BenchmarkId::new(
            "haf_grasping_overhead_estimate",
            format!("12rolls_{per_roll}windows_text_plus_2_spawns"),
        ),
        |b| {
            b.iter(|| {
                for _ in 0..12 {
                    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
                    for row in values.chunks_exact(nf) {
                        f.write_all(b"1").unwrap();
                        for (k, v) in row.iter().enumerate() {
                            write!(f, " {}:{}", k + 1, v).unwrap();
                        }
                        f.write_all(b"\n").unwrap();
                    }
                    f.flush().unwrap();
                    drop(f);
                    for _ in 0..2 {
                        Command::new("true").status().unwrap();
                    }
                }
            })
        },
    );
    g.finish();
    compat_vs_default(c, &cloud.points);
}

fn compat_vs_default(c: &mut Criterion, points: &[[f32; 3]]) {
    // haf_grasping's search centre for this scene (haf-results.json).
    let centre_m = [0.134, 0.18, 0.0];
    let default = Planner::new(
        haf_libsvm_model(false),
        PlannerConfig {
            centre_m,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let compat = |show_only_best: bool| {
        Planner::new(
            haf_libsvm_model(true),
            PlannerConfig {
                centre_m,
                haf_show_only_best_grasp: show_only_best,
                ..PlannerConfig::haf_grasping()
            },
        )
        .unwrap()
    };
    let mut g = c.benchmark_group("compat_vs_default_table2_model_lin");
    g.sample_size(20);
    for (name, p) in [
        ("default", default),
        ("haf_grasping_compat", compat(false)),
        ("haf_grasping_compat_show_only_best", compat(true)),
    ] {
        let r = p.plan(points).unwrap();
        let id = format!("{}rolls_{}windows", r.rolls, r.windows_scored);
        g.bench_with_input(BenchmarkId::new(name, id), &p, |b, p| {
            b.iter(|| p.plan(points).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
