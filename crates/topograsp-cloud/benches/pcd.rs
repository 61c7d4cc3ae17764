//! PCD parsing speed: the targets are the haf table scene (binary_compressed, ~77k
//! points) in < 3 ms and ascii at >= 150 MB/s.
//!
//! `cargo bench -p topograsp-cloud --bench pcd -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::path::Path;
use topograsp_cloud::pcd::{encode_pcd, parse_pcd, PcdEncoding};
use topograsp_cloud::{lzf, Cloud};

fn shared() -> Option<std::path::PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    p.is_dir().then_some(p)
}

/// A deterministic cloud shaped like a depth image of a table (smooth, 4-6 significant digits).
fn generated(n: usize) -> Cloud {
    let side = (n as f64).sqrt().ceil() as usize;
    let points = (0..n)
        .map(|i| {
            let (r, c) = ((i / side) as f32, (i % side) as f32);
            let x = r * 0.000_731 - 0.35;
            let y = c * 0.000_587 - 0.3;
            let z = 0.02 * (x * 13.0).sin() * (y * 7.0).cos() + 0.000_013 * (i % 97) as f32;
            [x, y, z]
        })
        .collect();
    Cloud::from_points(points)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("pcd");
    if let Some(dir) = shared() {
        let table = dir.join("table2_mult_obj_rcs_1428580941635676.pcd");
        let bytes = std::fs::read(&table).expect("read table2");
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function("haf_table2_binary_compressed_76691pts", |b| {
            b.iter(|| parse_pcd(black_box(&bytes), "table2.pcd").unwrap())
        });
        g.bench_function("haf_table2_read_cloud_from_file", |b| {
            b.iter(|| topograsp_cloud::read_cloud(black_box(&table)).unwrap())
        });
        let ascii = std::fs::read(dir.join("pcd2.pcd")).expect("read pcd2");
        g.throughput(Throughput::Bytes(ascii.len() as u64));
        g.bench_function("haf_pcd2_ascii_5088pts", |b| {
            b.iter(|| parse_pcd(black_box(&ascii), "pcd2.pcd").unwrap())
        });
    } else {
        eprintln!("skipping the haf files: ../shared not found");
    }
    let n = 1_000_000;
    let cloud = generated(n);
    for encoding in PcdEncoding::ALL {
        let bytes = encode_pcd(&cloud, encoding);
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_with_input(
            BenchmarkId::new(format!("parse_{}", encoding.keyword()), n),
            &bytes,
            |b, bytes| b.iter(|| parse_pcd(black_box(bytes), "generated.pcd").unwrap()),
        );
    }
    g.finish();

    let mut g = c.benchmark_group("lzf");
    let raw: Vec<u8> = encode_pcd(&generated(100_000), PcdEncoding::Binary);
    let packed = lzf::compress(&raw);
    g.throughput(Throughput::Bytes(raw.len() as u64));
    g.bench_function(BenchmarkId::new("decompress", raw.len()), |b| {
        b.iter(|| lzf::decompress(black_box(&packed), raw.len()).unwrap())
    });
    g.bench_function(BenchmarkId::new("compress", raw.len()), |b| {
        b.iter(|| lzf::compress(black_box(&raw)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
