//! Bytes per second of reading feature files (svmlight, csv, npy) as `topograsp train` reads
//! them (`read_feature_rows`, sidecar included), one thread, on a thesis-shaped file: 343
//! attributes of full-precision values, a quarter of them zero (omitted in svmlight).
//!
//! `cargo bench -p topograsp-features --bench parse -- --warm-up-time 1 --measurement-time 3`
//! Target (issue 21): >= 300 MB/s for svmlight, csv and npy on one core.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use topograsp_data::Dataset;
use topograsp_features::files::{read_feature_rows, write_features, Format};

/// Rows of the generated file (3,000 x 343: about 14 MB of svmlight).
const ROWS: usize = 3_000;
const FEATURES: usize = 343;

/// A thesis-shaped dataset from a fixed-seed generator (splitmix64).
fn dataset() -> Dataset {
    let mut s = 0x2154_u64;
    let mut next = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let x: Vec<f64> = (0..ROWS * FEATURES)
        .map(|_| {
            let r = next();
            if r % 4 == 0 {
                0.0
            } else {
                // Features of min-max or raw HAF scale: |v| in [1e-3, 10).
                ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((r % 5) as i32 - 2)
            }
        })
        .collect();
    let y = (0..ROWS).map(|i| if i % 3 == 0 { 1 } else { -1 }).collect();
    Dataset::new(x, FEATURES, y).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let ds = dataset();
    let mut group = c.benchmark_group("read_feature_rows_3000x343");
    for (ext, format) in [
        ("svm", Format::Svmlight),
        ("csv", Format::Csv),
        ("npy", Format::Npy),
    ] {
        let p = dir.path().join(format!("f.{ext}"));
        write_features(&p, &ds, &[], format).unwrap();
        let bytes = std::fs::metadata(&p).unwrap().len();
        let rows = read_feature_rows(&p).unwrap();
        assert_eq!((rows.n_rows(), rows.n_features), (ROWS, FEATURES));
        group.throughput(Throughput::Bytes(bytes));
        group.bench_function(format!("{ext} ({:.1} MB)", bytes as f64 / 1e6), |b| {
            b.iter(|| read_feature_rows(&p).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
