//! haf_grasping's production definitions (`../shared/haf/Features.txt`) on a real Kinect scene
//! (`../shared/haf/table2_*.pcd`): every line parses, and on every 14 x 14 window of the scene's
//! 56 x 56 grid each value equals a plain region-by-region computation (no integral image,
//! the columns read independently of the library), in the default and the compat mode.

use std::path::{Path, PathBuf};

use topograsp_features::{parse_spec, Family, SpecOptions};
use topograsp_grid::{build_grid, GridConfig, HeightGrid};

fn shared() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(
        p.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        p.display()
    );
    p
}

/// The 20 columns of each line, parsed here without the library.
fn columns(text: &str) -> Vec<([i64; 16], [f64; 4])> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 20, "{l:?}");
            let mut idx = [0i64; 16];
            let mut w = [0f64; 4];
            for c in 0..16 {
                idx[c] = f[c].trim().parse().unwrap();
            }
            for c in 0..4 {
                w[c] = f[16 + c].trim().parse().unwrap();
            }
            (idx, w)
        })
        .collect()
}

/// Region value w * (sum of the cells) of region r of a line, by plain summation; None when
/// skipped (weight 0, x2 < x1, y2 < y1, or x2 = y2 = 0).
fn region(
    grid: &HeightGrid,
    top: usize,
    left: usize,
    idx: &[i64; 16],
    w: &[f64; 4],
    r: usize,
) -> Option<f64> {
    let [x1, x2, y1, y2] = [idx[4 * r], idx[4 * r + 1], idx[4 * r + 2], idx[4 * r + 3]];
    if w[r] == 0.0 || x2 < x1 || y2 < y1 || (x2 == 0 && y2 == 0) {
        return None;
    }
    let mut sum = 0.0f64;
    for i in x1..=x2 {
        for j in y1..=y2 {
            sum += grid.get(top + i as usize, left + j as usize) as f64;
        }
    }
    Some(w[r] * sum)
}

fn plain(
    grid: &HeightGrid,
    top: usize,
    left: usize,
    line: usize,
    idx: &[i64; 16],
    w: &[f64; 4],
    compat: bool,
) -> f64 {
    if line < 302 {
        let n = if compat { 3 } else { 4 };
        let mut v = 0.0;
        for r in 0..n {
            if let Some(x) = region(grid, top, left, idx, w, r) {
                v += x;
            }
        }
        v
    } else {
        let rv: Vec<f64> = (0..3)
            .map(|r| region(grid, top, left, idx, w, r).unwrap_or(0.0))
            .collect();
        let gdiff = rv[1] - rv[0].max(rv[2]);
        let ok = if compat {
            rv[1] > rv[0] && rv[1] > rv[2]
        } else {
            gdiff >= 0.0
        };
        if ok {
            gdiff
        } else {
            -1.0
        }
    }
}

#[test]
fn features_txt_equals_plain_computation_on_table2() {
    let shared = shared();
    let defs = shared.join("haf/Features.txt");
    let text = std::fs::read_to_string(&defs).unwrap();
    let cols = columns(&text);
    assert_eq!(cols.len(), 323);

    let pcd = std::fs::read_dir(shared.join("haf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("table2_")
        })
        .expect("a table2_*.pcd in ../shared/haf");
    let cloud = topograsp_cloud::read_cloud(&pcd).unwrap().cloud;
    // Grasp frame as haf_grasping with a straight-down approach: shift by minus the centre (the
    // cloud's mean x, y at z = 0), lift by 0.15 m.
    let n = cloud.points.len() as f64;
    let cx = cloud.points.iter().map(|p| p[0] as f64).sum::<f64>() / n;
    let cy = cloud.points.iter().map(|p| p[1] as f64).sum::<f64>() / n;
    let pts: Vec<[f32; 3]> = cloud
        .points
        .iter()
        .map(|p| {
            [
                (p[0] as f64 - cx) as f32,
                (p[1] as f64 - cy) as f32,
                p[2] + 0.15,
            ]
        })
        .collect();
    let grid = build_grid(&pts, &GridConfig::square(56, 0.01));
    assert!(
        grid.cells.iter().filter(|&&h| h != 0.0).count() > 500,
        "the scene fills the grid"
    );

    for compat in [false, true] {
        let opts = SpecOptions {
            haf_count: 302,
            haf_grasping_compat: compat,
        };
        let set = parse_spec(defs.to_str().unwrap(), &opts).unwrap();
        assert_eq!(set.len(), 323);
        assert_eq!(
            set.family_counts(),
            vec![(Family::Haf, 302), (Family::Shaf, 21)]
        );
        assert_eq!(set.names()[0], "Features_haf1");
        assert_eq!(set.names()[302], "Features_shaf1");
        let all = set.extract_all_windows(&grid).unwrap();
        assert_eq!((all.n_top, all.n_left), (43, 43));
        let mut shaf_minus_one = 0;
        let mut differs_by_mode = 0;
        for top in 0..43 {
            for left in 0..43 {
                let got = all.window(top, left);
                for (k, (idx, w)) in cols.iter().enumerate() {
                    let want = plain(&grid, top, left, k, idx, w, compat);
                    assert_eq!(
                        got[k],
                        want,
                        "line {} at window ({top}, {left}), compat {compat}",
                        k + 1
                    );
                    if k >= 302 && want == -1.0 {
                        shaf_minus_one += 1;
                    }
                    if want != plain(&grid, top, left, k, idx, w, !compat) {
                        differs_by_mode += 1;
                    }
                }
            }
        }
        // The test exercises both SHAF branches and the lines where the modes differ.
        assert!(
            shaf_minus_one > 0 && shaf_minus_one < 43 * 43 * 21,
            "{shaf_minus_one}"
        );
        assert!(
            differs_by_mode > 0,
            "the 4th-region and tie quirks show on this scene"
        );
    }
}

#[test]
fn haf_count_moves_the_shaf_boundary() {
    let shared = shared();
    let defs = shared.join("haf/Features.txt");
    let opts = SpecOptions {
        haf_count: 323,
        haf_grasping_compat: false,
    };
    let set = parse_spec(defs.to_str().unwrap(), &opts).unwrap();
    assert_eq!(set.family_counts(), vec![(Family::Haf, 323)]);
    // With fewer HAF lines, a HAF line with a 4th region becomes a SHAF and is refused.
    let opts = SpecOptions {
        haf_count: 0,
        haf_grasping_compat: false,
    };
    let e = parse_spec(defs.to_str().unwrap(), &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Features.txt:"), "{e}");
}
