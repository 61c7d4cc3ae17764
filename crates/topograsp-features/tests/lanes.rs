//! Issue 21: batches of windows are evaluated eight at a time (one window per vector lane);
//! every value must have the bits of the one-window path (`extract_grid_window`), for every
//! family, both SHAF rules, haf_grasping's own definitions, ragged batch sizes, and heights
//! chosen to hit the edge cases (equal strips, signed zeros, negative, tiny and large values).

use std::path::Path;

use topograsp_features::{parse_spec, FeatureSet, SpecOptions, WINDOW};
use topograsp_grid::HeightGrid;

/// A deterministic grid: random heights mixed with runs of equal values, zeros of both signs,
/// negative, subnormal-sized and large heights.
fn grid(rows: usize, cols: usize, seed: u64) -> HeightGrid {
    let mut x = seed.wrapping_mul(0x9e3779b97f4a7c15) | 1;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut g = HeightGrid::zeros(rows, cols, 0.01);
    for c in g.cells.iter_mut() {
        let r = next();
        *c = match r % 10 {
            0 => 0.0,
            1 => -0.0,
            2 => 0.15,
            3 => -(((r >> 8) % 1000) as f32) * 1e-4,
            4 => ((r >> 8) % 7) as f32 * 1e-30,
            5 => 1e6,
            _ => ((r >> 8) % 100_000) as f32 * 3.1e-6,
        };
    }
    g
}

/// Flat steps (a box on a table): equal strips, so SHAF's ties (`GDiff = 0`) and equal ring
/// extremes occur.
fn blocky(rows: usize, cols: usize, seed: u64) -> HeightGrid {
    let mut g = HeightGrid::zeros(rows, cols, 0.01);
    for i in 0..rows {
        for j in 0..cols {
            let level = (i / 5 + j / 4 + seed as usize) % 3;
            g.set(i, j, [0.0, 0.15, 0.05][level]);
        }
    }
    g
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every window of `g` through the one-window path.
fn one_by_one(set: &FeatureSet, g: &HeightGrid) -> Vec<Vec<f64>> {
    let (nt, nl) = (g.rows + 1 - WINDOW, g.cols + 1 - WINDOW);
    let mut rows = Vec::new();
    for t in 0..nt {
        for l in 0..nl {
            let mut out = vec![0.0; set.len()];
            set.extract_grid_window(g, t, l, &mut out).unwrap();
            rows.push(out);
        }
    }
    rows
}

fn check(set: &FeatureSet, name: &str) {
    for seed in 0..6u64 {
        // 17 x 22 cells: 4 x 9 = 36 windows, not a multiple of 8.
        let g = if seed < 3 {
            grid(17, 22, seed + 1)
        } else {
            blocky(17, 22, seed)
        };
        let want = one_by_one(set, &g);
        let nf = set.len();
        let all = set.extract_all_windows(&g).unwrap();
        for (k, w) in want.iter().enumerate() {
            assert_eq!(
                bits(&all.data[k * nf..(k + 1) * nf]),
                bits(w),
                "{name}: window {k}"
            );
        }
        // A mask keeping 3 of every 5 windows; then any list of windows, with repeats.
        let keep: Vec<bool> = (0..want.len()).map(|k| k % 5 < 3).collect();
        let m = set.extract_windows_masked(&g, &keep).unwrap();
        for (row, &w) in m.windows.iter().enumerate() {
            assert_eq!(
                bits(&m.data[row * nf..(row + 1) * nf]),
                bits(&want[w]),
                "{name}: masked {w}"
            );
        }
        let list = [35usize, 0, 7, 7, 12, 3, 30, 1, 2, 9, 35];
        for n in [0, 1, 8, 9, list.len()] {
            let mut out = vec![f64::NAN; n * nf];
            set.extract_windows_into(&g, &list[..n], &mut out).unwrap();
            for (row, &w) in list[..n].iter().enumerate() {
                assert_eq!(
                    bits(&out[row * nf..(row + 1) * nf]),
                    bits(&want[w]),
                    "{name}: into {w}"
                );
            }
        }
        // Centred windows of a stack of grids (the dataset path), 11 grids of 16 x 15.
        let stack: Vec<HeightGrid> = (0..11).map(|k| grid(16, 15, 100 + seed * 11 + k)).collect();
        let flat: Vec<f32> = stack.iter().flat_map(|g| g.cells.iter().copied()).collect();
        let got = set.extract_grids(16, 15, &flat).unwrap();
        for (k, g) in stack.iter().enumerate() {
            let mut out = vec![0.0; nf];
            set.extract_grid_window(g, 1, 0, &mut out).unwrap();
            assert_eq!(
                bits(&got[k * nf..(k + 1) * nf]),
                bits(&out),
                "{name}: grid {k}"
            );
        }
    }
}

#[test]
fn eight_windows_at_a_time_give_the_bits_of_one_at_a_time() {
    let compat = SpecOptions {
        haf_grasping_compat: true,
        ..SpecOptions::default()
    };
    for (spec, opts) in [
        ("all", SpecOptions::default()),
        ("haf,shaf", compat),
        ("bcf", SpecOptions::default()),
        ("cf,dicf", SpecOptions::default()),
        ("shaf,cf", compat),
    ] {
        let set = parse_spec(spec, &opts).unwrap();
        check(&set, spec);
    }
}

#[test]
fn haf_graspings_own_definitions_too() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf/Features.txt");
    assert!(
        f.exists(),
        "../shared/haf is needed (CI lays it beside the clone)"
    );
    for compat in [false, true] {
        let opts = SpecOptions {
            haf_grasping_compat: compat,
            ..SpecOptions::default()
        };
        let set = parse_spec(f.to_str().unwrap(), &opts).unwrap();
        check(&set, &format!("Features.txt compat={compat}"));
    }
}

#[test]
fn extract_windows_into_names_what_is_wrong() {
    let set = parse_spec("bcf", &SpecOptions::default()).unwrap();
    let g = grid(15, 16, 1);
    let mut out = vec![0.0; 2 * set.len()];
    let e = set
        .extract_windows_into(&g, &[1, 6], &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e, "window 6 is not one of the 2 x 3 = 6 windows of a 15 x 16 grid",
        "{e}"
    );
    let e = set
        .extract_windows_into(&g, &[1], &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e, "the output holds 14 values, expected 1 windows x 7 features = 7",
        "{e}"
    );
}
