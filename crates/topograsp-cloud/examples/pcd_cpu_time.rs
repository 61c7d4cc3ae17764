//! The parse figures of `benches/pcd.rs` as CPU time of the parsing thread (Linux
//! `/proc/thread-self/schedstat`), which other processes on a loaded machine disturb far less
//! than wall time. Wall time is printed beside it.
//!
//! `cargo run --release -p topograsp-cloud --example pcd_cpu_time`

use std::path::Path;
use std::time::Instant;
use topograsp_cloud::pcd::{encode_pcd, parse_pcd, PcdEncoding};
use topograsp_cloud::Cloud;

/// Nanoseconds this thread has run on a CPU, if the kernel tells.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn report(what: &str, bytes: usize, iterations: usize, mut run: impl FnMut()) {
    run();
    let (c0, w0) = (cpu_ns(), Instant::now());
    for _ in 0..iterations {
        run();
    }
    let wall_ms = w0.elapsed().as_secs_f64() * 1e3 / iterations as f64;
    let mb = bytes as f64 / 1e6;
    match (c0, cpu_ns()) {
        (Some(a), Some(b)) => {
            let cpu_ms = (b - a) as f64 / 1e6 / iterations as f64;
            println!(
                "{what:<44} cpu {cpu_ms:8.3} ms ({:6.0} MB/s)   wall {wall_ms:8.3} ms",
                mb / cpu_ms * 1e3
            );
        }
        _ => println!(
            "{what:<44} wall {wall_ms:8.3} ms ({:6.0} MB/s)",
            mb / wall_ms * 1e3
        ),
    }
}

/// The same generated cloud as the Criterion bench.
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

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    if dir.is_dir() {
        let table = dir.join("table2_mult_obj_rcs_1428580941635676.pcd");
        let bytes = std::fs::read(&table).expect("read table2");
        report(
            "haf table2 binary_compressed (76,691 pts)",
            bytes.len(),
            200,
            || {
                std::hint::black_box(parse_pcd(&bytes, "table2.pcd").unwrap());
            },
        );
        report(
            "haf table2 read_cloud (file read + parse)",
            bytes.len(),
            200,
            || {
                std::hint::black_box(topograsp_cloud::read_cloud(&table).unwrap());
            },
        );
        let ascii = std::fs::read(dir.join("pcd2.pcd")).expect("read pcd2");
        report("haf pcd2 ascii (5,088 pts)", ascii.len(), 500, || {
            std::hint::black_box(parse_pcd(&ascii, "pcd2.pcd").unwrap());
        });
    } else {
        eprintln!("skipping the haf files: ../shared not found");
    }
    let cloud = generated(1_000_000);
    for encoding in PcdEncoding::ALL {
        let bytes = encode_pcd(&cloud, encoding);
        report(
            &format!("generated 1M pts {}", encoding.keyword()),
            bytes.len(),
            5,
            || {
                std::hint::black_box(parse_pcd(&bytes, "generated.pcd").unwrap());
            },
        );
    }
    for encoding in PcdEncoding::ALL {
        let size = encode_pcd(&cloud, encoding).len();
        report(
            &format!("write 1M pts {} (to memory)", encoding.keyword()),
            size,
            3,
            || {
                std::hint::black_box(encode_pcd(&cloud, encoding));
            },
        );
    }
}
