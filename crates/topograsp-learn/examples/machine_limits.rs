//! The machine's limits for the "know the limit" table of docs/benchmarks.md (issue 21): the
//! multiply-add peak of one core in f32 and f64, with 256-bit (AVX2 + FMA) and 512-bit
//! (AVX-512F) vectors, and the memory bandwidth (a STREAM-like read and copy of arrays far
//! larger than the L2 cache), on one and on two threads.
//!
//! Each figure is work per second of the threads' own CPU time (Linux
//! `/proc/thread-self/schedstat`), so other processes on a loaded machine disturb it much less
//! than wall time (wall time is printed beside it). The peak loops run 12 independent
//! accumulator chains of fused multiply-adds (more than latency x ports, so the FMA ports are
//! the only limit); their results are printed so the compiler cannot drop them.
//!
//! `cargo run --release -p topograsp-learn --example machine_limits`

use std::time::Instant;

/// Nanoseconds this thread has run on a CPU, if the kernel tells.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Runs `work` on `threads` threads at once; returns (the sum of their CPU seconds, the wall
/// seconds, the sum of their results).
fn on_threads(threads: usize, work: impl Fn(usize) -> f64 + Sync) -> (f64, f64, f64) {
    let t0 = Instant::now();
    let (cpu, sum) = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let work = &work;
                s.spawn(move || {
                    let c0 = cpu_ns();
                    let r = work(t);
                    ((cpu_ns() - c0) as f64 * 1e-9, r)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("the thread finishes"))
            .fold((0.0, 0.0), |(c, s), (c1, r)| (c + c1, s + r))
    });
    (cpu, t0.elapsed().as_secs_f64(), sum)
}

#[cfg(target_arch = "x86_64")]
mod peak {
    use std::arch::x86_64::*;

    const CHAINS: usize = 12;

    /// `iters` x 12 FMAs of 8 f32 lanes: returns a lane of the result.
    #[target_feature(enable = "avx2,fma")]
    pub fn f32_avx2(iters: u64) -> f64 {
        let mut acc = [_mm256_set1_ps(0.0); CHAINS];
        let a = _mm256_set1_ps(0.999_999);
        let b = _mm256_set1_ps(1e-7);
        for _ in 0..iters {
            for v in &mut acc {
                *v = _mm256_fmadd_ps(*v, a, b);
            }
        }
        let mut out = [0.0f32; 8];
        let mut s = acc[0];
        for v in &acc[1..] {
            s = _mm256_add_ps(s, *v);
        }
        // SAFETY: `out` holds 8 f32, the width of the store.
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), s) };
        f64::from(out[0])
    }

    /// `iters` x 12 FMAs of 16 f32 lanes.
    #[target_feature(enable = "avx512f")]
    pub fn f32_avx512(iters: u64) -> f64 {
        let mut acc = [_mm512_set1_ps(0.0); CHAINS];
        let a = _mm512_set1_ps(0.999_999);
        let b = _mm512_set1_ps(1e-7);
        for _ in 0..iters {
            for v in &mut acc {
                *v = _mm512_fmadd_ps(*v, a, b);
            }
        }
        let mut s = acc[0];
        for v in &acc[1..] {
            s = _mm512_add_ps(s, *v);
        }
        f64::from(_mm512_reduce_add_ps(s))
    }

    /// `iters` x 12 FMAs of 4 f64 lanes.
    #[target_feature(enable = "avx2,fma")]
    pub fn f64_avx2(iters: u64) -> f64 {
        let mut acc = [_mm256_set1_pd(0.0); CHAINS];
        let a = _mm256_set1_pd(0.999_999);
        let b = _mm256_set1_pd(1e-7);
        for _ in 0..iters {
            for v in &mut acc {
                *v = _mm256_fmadd_pd(*v, a, b);
            }
        }
        let mut out = [0.0f64; 4];
        let mut s = acc[0];
        for v in &acc[1..] {
            s = _mm256_add_pd(s, *v);
        }
        // SAFETY: `out` holds 4 f64, the width of the store.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), s) };
        out[0]
    }

    /// `iters` x 12 FMAs of 8 f64 lanes.
    #[target_feature(enable = "avx512f")]
    pub fn f64_avx512(iters: u64) -> f64 {
        let mut acc = [_mm512_set1_pd(0.0); CHAINS];
        let a = _mm512_set1_pd(0.999_999);
        let b = _mm512_set1_pd(1e-7);
        for _ in 0..iters {
            for v in &mut acc {
                *v = _mm512_fmadd_pd(*v, a, b);
            }
        }
        let mut s = acc[0];
        for v in &acc[1..] {
            s = _mm512_add_pd(s, *v);
        }
        _mm512_reduce_add_pd(s)
    }

    pub const FMAS_PER_ITER: u64 = CHAINS as u64;
}

#[cfg(target_arch = "x86_64")]
fn peaks() {
    const ITERS: u64 = 200_000_000;
    type Kernel = fn(u64) -> f64;
    let have_avx2 = is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
    let have_avx512 = is_x86_feature_detected!("avx512f");
    // SAFETY (all four): each kernel's only requirement is its CPU feature, checked in the
    // `have` column before it is called.
    let kernels: [(&str, bool, u64, Kernel); 4] = [
        ("f32, AVX2 + FMA (8 lanes)", have_avx2, 8, |n| unsafe {
            peak::f32_avx2(n)
        }),
        ("f32, AVX-512 (16 lanes)", have_avx512, 16, |n| unsafe {
            peak::f32_avx512(n)
        }),
        ("f64, AVX2 + FMA (4 lanes)", have_avx2, 4, |n| unsafe {
            peak::f64_avx2(n)
        }),
        ("f64, AVX-512 (8 lanes)", have_avx512, 8, |n| unsafe {
            peak::f64_avx512(n)
        }),
    ];
    println!(
        "multiply-add peak (2 FLOP per lane per FMA), GFLOP per CPU-second and per wall second:"
    );
    for (name, have, lanes, kernel) in kernels {
        if !have {
            println!("  {name:<28} not available on this CPU");
            continue;
        }
        kernel(1_000_000);
        for threads in [1, 2] {
            let (cpu, wall, sum) = on_threads(threads, |_| kernel(ITERS));
            let flop = (threads as u64 * ITERS * peak::FMAS_PER_ITER * lanes * 2) as f64;
            println!(
                "  {name:<28} {threads} thread(s): {:>6.1} GFLOP/CPU-s, {:>6.1} GFLOP/s wall  (checksum {sum:.3})",
                flop / cpu * 1e-9,
                flop / wall * 1e-9
            );
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn peaks() {
    println!("multiply-add peak: only measured on x86-64");
}

/// Sums every value of `v` (8 independent sums, so the adds are not the limit).
fn read_sum(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    for c in v.chunks_exact(8) {
        for k in 0..8 {
            acc[k] += c[k];
        }
    }
    acc.iter().sum()
}

fn bandwidth() {
    // 512 MiB per thread for reading, far beyond the 4 MiB L2 of a core; the L3 reported by
    // the VM (480 MiB, shared with the host's other guests) cannot hold it either.
    const MIB: usize = 1 << 20;
    let values = 512 * MIB / 8;
    let src: Vec<Vec<f64>> = (0..2)
        .map(|t| (0..values).map(|k| (k % 1000) as f64 + t as f64).collect())
        .collect();
    println!(
        "memory bandwidth (arrays of 512 MiB per thread), GB per CPU-second and per wall second:"
    );
    for threads in [1, 2] {
        read_sum(&src[0]);
        let reps = 3;
        let (cpu, wall, sum) = on_threads(threads, |t| {
            (0..reps)
                .map(|_| read_sum(std::hint::black_box(&src[t])))
                .sum()
        });
        let bytes = (threads * reps * values * 8) as f64;
        println!(
            "  read (sum)            {threads} thread(s): {:>6.1} GB/CPU-s, {:>6.1} GB/s wall  (checksum {sum:.0})",
            bytes / cpu * 1e-9,
            bytes / wall * 1e-9
        );
    }
    let half = values / 2;
    for threads in [1, 2] {
        // Written before the clock starts: `vec![0.0; n]` maps untouched zero pages, and the
        // first copy would then time the page faults (a VM's are slow), not the memory.
        let mut dst: Vec<Vec<f64>> = (0..threads).map(|_| vec![1.0f64; half]).collect();
        let reps = 3;
        let t0 = Instant::now();
        let cpu: f64 = std::thread::scope(|s| {
            let hs: Vec<_> = dst
                .iter_mut()
                .enumerate()
                .map(|(t, d)| {
                    let from = &src[t][..half];
                    s.spawn(move || {
                        let c0 = cpu_ns();
                        for _ in 0..reps {
                            d.copy_from_slice(std::hint::black_box(from));
                        }
                        (cpu_ns() - c0) as f64 * 1e-9
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().expect("finishes")).sum()
        });
        let wall = t0.elapsed().as_secs_f64();
        // A copy reads and writes every byte.
        let bytes = (threads * reps * half * 8 * 2) as f64;
        println!(
            "  copy (read + write)   {threads} thread(s): {:>6.1} GB/CPU-s, {:>6.1} GB/s wall  (checksum {:.0})",
            bytes / cpu * 1e-9,
            bytes / wall * 1e-9,
            dst[0][half - 1]
        );
    }
}

fn main() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average at the start: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    peaks();
    bandwidth();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average at the end: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
}
