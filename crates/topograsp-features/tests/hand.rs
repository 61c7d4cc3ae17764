//! Hand-computed windows for every family: flat, one tall cell, a ramp along each axis, a
//! centred box. Heights are small integers or halves, exact in f32 and f64, so most expected
//! values are exact; circle averages are compared within 1e-12.
//!
//! Ring sizes used below, counted by hand with p = 2i - 13, q = 2j - 13 (odd, -13..13) and
//! ring r = {4r^2 <= p^2 + q^2 < 4(r+1)^2}. In one quadrant (p, q > 0) the values of p^2 + q^2
//! are: ring 0: (1,1)=2; ring 1: (1,3),(3,1)=10; ring 2: (1,5),(5,1)=26, (3,3)=18, (3,5),(5,3)=34;
//! ring 3: (1,7),(7,1)=50, (5,5)=50, (3,7),(7,3)=58; ring 4: (1,9),(9,1)=82, (3,9),(9,3)=90,
//! (5,7),(7,5)=74, (7,7)=98; ring 5: 8 cells; ring 6: 11 cells. Times 4 quadrants:
//! |B_0..B_6| = 4, 8, 20, 20, 28, 32, 44 (156 cells; the 40 corner cells are outside), so
//! |I_1..I_6| = 4, 12, 32, 52, 80, 112.

use topograsp_features::{FeatureDef, FeatureSet, NamedFeature, Region};
use topograsp_grid::{HeightGrid, IntegralImage};

fn set(compat: bool) -> FeatureSet {
    let mut f = vec![
        NamedFeature {
            name: "h_two".into(),
            def: FeatureDef::Haf {
                // 2 x (rows 0..1, cols 0..2: 6 cells) - (rows 5..8, cols 5..8: 16 cells)
                regions: vec![Region::new(0, 1, 0, 2, 2.0), Region::new(5, 8, 5, 8, -1.0)],
            },
        },
        NamedFeature {
            name: "h_four".into(),
            def: FeatureDef::Haf {
                // rows 12..13 (+1), rows 0..1 (-1), the centre box (+1), the whole window (-0.25)
                regions: vec![
                    Region::new(12, 13, 0, 13, 1.0),
                    Region::new(0, 1, 0, 13, -1.0),
                    Region::new(5, 8, 5, 8, 1.0),
                    Region::new(0, 13, 0, 13, -0.25),
                ],
            },
        },
        NamedFeature {
            name: "s".into(),
            def: FeatureDef::Shaf {
                regions: [
                    Region::new(2, 11, 4, 5, 1.0),
                    Region::new(2, 11, 6, 7, 1.0),
                    Region::new(2, 11, 8, 9, 1.0),
                ],
            },
        },
    ];
    for fam in ["cf", "dicf", "bcf"] {
        f.extend(topograsp_features::builtin(fam).unwrap());
    }
    FeatureSet::new("hand", f, compat).unwrap()
}

/// Values by name for a window, checked through every entry point (grid window, integral image,
/// all windows of a grid that is exactly the window, a batch of one grid).
fn values(grid: &HeightGrid, compat: bool) -> Vec<(String, f64)> {
    let s = set(compat);
    let mut a = vec![0.0; s.len()];
    s.extract_grid_window(grid, 0, 0, &mut a).unwrap();
    let mut b = vec![0.0; s.len()];
    s.extract_window(&IntegralImage::new(grid), 0, 0, &mut b);
    assert_eq!(a, b, "integral-image entry point");
    let all = s.extract_all_windows(grid).unwrap();
    assert_eq!((all.n_top, all.n_left), (1, 1));
    assert_eq!(all.data, a, "all windows");
    assert_eq!(s.extract_grids(14, 14, &grid.cells).unwrap(), a, "batch");
    s.names().iter().cloned().zip(a).collect()
}

fn get(v: &[(String, f64)], name: &str) -> f64 {
    v.iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name}"))
        .1
}

fn close(v: &[(String, f64)], name: &str, want: f64) {
    let got = get(v, name);
    assert!(
        (got - want).abs() <= 1e-12,
        "{name}: got {got}, expected {want}"
    );
}

fn grid_of(f: impl Fn(usize, usize) -> f32) -> HeightGrid {
    let mut g = HeightGrid::zeros(14, 14, 0.01);
    for i in 0..14 {
        for j in 0..14 {
            g.set(i, j, f(i, j));
        }
    }
    g
}

#[test]
fn flat_window() {
    let g = grid_of(|_, _| 0.5);
    let v = values(&g, false);
    // 2 x 6 x 0.5 - 16 x 0.5 = -2
    assert_eq!(get(&v, "h_two"), -2.0);
    // 14 - 14 + 8 - 0.25 x 98 = -16.5
    assert_eq!(get(&v, "h_four"), -16.5);
    // all three strips hold 20 x 0.5 = 10: GDiff = 0 >= 0 -> 0
    assert_eq!(get(&v, "s"), 0.0);
    close(&v, "cf_r0", 0.5); // Avg(B_0) - Avg(empty) = 0.5 - 0
    for r in 1..=6 {
        close(&v, &format!("cf_r{r}"), 0.0);
        assert_eq!(get(&v, &format!("dicf_r{r}")), 0.0);
    }
    for r in 0..=6 {
        close(&v, &format!("bcf_r{r}"), 0.5);
    }
    // haf_grasping mode: the 4th region never counts (14 - 14 + 8 = 8) and a tie gives -1.
    let c = values(&g, true);
    assert_eq!(get(&c, "h_four"), 8.0);
    assert_eq!(get(&c, "s"), -1.0);
}

#[test]
fn one_tall_cell() {
    // Cell (3, 6): p = -7, q = -1, p^2 + q^2 = 50: ring 3. u = -3.5, v = -0.5, d = sqrt(12.5).
    let g = grid_of(|i, j| if (i, j) == (3, 6) { 1.0 } else { 0.0 });
    let v = values(&g, false);
    assert_eq!(get(&v, "h_two"), 0.0); // neither region holds (3, 6)
    assert_eq!(get(&v, "h_four"), -0.25);
    assert_eq!(get(&v, "s"), 1.0); // middle strip (rows 2..11, cols 6..7) = 1, others 0
    for r in 0..=2 {
        close(&v, &format!("cf_r{r}"), 0.0);
    }
    close(&v, "cf_r3", 1.0 / 20.0); // Avg(B_3) = 1/20, Avg(I_3) = 0
    close(&v, "cf_r4", -1.0 / 52.0); // Avg(B_4) = 0, Avg(I_4) = 1/52
    close(&v, "cf_r5", -1.0 / 80.0);
    close(&v, "cf_r6", -1.0 / 112.0);
    for r in 1..=3 {
        assert_eq!(get(&v, &format!("dicf_r{r}")), 0.0);
    }
    for r in 4..=6 {
        assert_eq!(get(&v, &format!("dicf_r{r}")), 1.0);
    }
    // BCF_3: weight of (3, 6) is |p| / sqrt(p^2 + q^2) = 7 / sqrt(50); the ring's weights per
    // quadrant are 1/sqrt50, 7/sqrt50, 5/sqrt50 (s = 50) and 3/sqrt58, 7/sqrt58 (s = 58).
    let ring3 = 4.0 * (13.0 / 50f64.sqrt() + 10.0 / 58f64.sqrt());
    close(&v, "bcf_r3", (7.0 / 50f64.sqrt()) / ring3);
    // The same cell across the closing axis, (6, 3): p = -1, weight 1 / sqrt(50), much less.
    let g2 = grid_of(|i, j| if (i, j) == (6, 3) { 1.0 } else { 0.0 });
    let v2 = values(&g2, false);
    close(&v2, "bcf_r3", (1.0 / 50f64.sqrt()) / ring3);
    for r in [0, 1, 2, 4, 5, 6] {
        close(&v, &format!("bcf_r{r}"), 0.0);
    }
}

#[test]
fn ramp_along_rows() {
    // h = i: rings are symmetric about i = 6.5, so every ring averages 6.5.
    let g = grid_of(|i, _| i as f32);
    let v = values(&g, false);
    // 2 x 14 x... rows 0..1, cols 0..2: (0 + 1) x 3 = 3 -> 6; box rows 5..8 x 4 cols: 26 x 4 = 104
    assert_eq!(get(&v, "h_two"), 6.0 - 104.0);
    // rows 12..13: 14 x 25 = 350; rows 0..1: 14; box 104; whole: 14 x 91 = 1274 -> -318.5
    assert_eq!(get(&v, "h_four"), 350.0 - 14.0 + 104.0 - 318.5);
    // strips: 2 cols x (2 + ... + 11 = 65) = 130 each: tie -> 0
    assert_eq!(get(&v, "s"), 0.0);
    close(&v, "cf_r0", 6.5);
    for r in 1..=6 {
        close(&v, &format!("cf_r{r}"), 0.0);
    }
    // I_r spans rows 6-k..7+k with k = r - 1 (ring r-1 reaches |p| = 2r - 1): max - min = 2r - 1.
    for r in 1..=6 {
        assert_eq!(
            get(&v, &format!("dicf_r{r}")),
            (2 * r - 1) as f64,
            "dicf_r{r}"
        );
    }
    for r in 0..=6 {
        close(&v, &format!("bcf_r{r}"), 6.5);
    }
}

#[test]
fn ramp_along_columns() {
    let g = grid_of(|_, j| j as f32);
    let v = values(&g, false);
    // rows 0..1, cols 0..2: 2 x (0 + 1 + 2) = 6 -> 12; box: 4 x 26 = 104
    assert_eq!(get(&v, "h_two"), 12.0 - 104.0);
    // rows 12..13: 2 x 91 = 182; rows 0..1: 182; box 104; whole 14 x 91 x 0.25 = 318.5
    assert_eq!(get(&v, "h_four"), 182.0 - 182.0 + 104.0 - 318.5);
    // strips: 10 rows x (4 + 5) = 90, 10 x 13 = 130, 10 x 17 = 170: GDiff = -40 -> -1
    assert_eq!(get(&v, "s"), -1.0);
    close(&v, "cf_r0", 6.5);
    for r in 1..=6 {
        close(&v, &format!("cf_r{r}"), 0.0);
        assert_eq!(get(&v, &format!("dicf_r{r}")), (2 * r - 1) as f64);
    }
    for r in 0..=6 {
        close(&v, &format!("bcf_r{r}"), 6.5);
    }
}

#[test]
fn centred_box() {
    // Rows 5..8, cols 5..8 at height 1: p, q in {+-1, +-3}: ring 0 (4 cells, s = 2), ring 1
    // (8 cells, s = 10), ring 2 (the 4 cells (+-3, +-3), s = 18).
    let g = grid_of(|i, j| {
        if (5..=8).contains(&i) && (5..=8).contains(&j) {
            1.0
        } else {
            0.0
        }
    });
    let v = values(&g, false);
    assert_eq!(get(&v, "h_two"), -16.0);
    assert_eq!(get(&v, "h_four"), 16.0 - 4.0);
    // strips: first col 5 rows 5..8 = 4, middle cols 6..7 = 8, last col 8 = 4: GDiff = 4
    assert_eq!(get(&v, "s"), 4.0);
    close(&v, "cf_r0", 1.0);
    close(&v, "cf_r1", 1.0 - 1.0);
    close(&v, "cf_r2", 4.0 / 20.0 - 12.0 / 12.0);
    close(&v, "cf_r3", 0.0 - 16.0 / 32.0);
    close(&v, "cf_r4", -16.0 / 52.0);
    close(&v, "cf_r5", -16.0 / 80.0);
    close(&v, "cf_r6", -16.0 / 112.0);
    let dicf: Vec<f64> = (1..=6).map(|r| get(&v, &format!("dicf_r{r}"))).collect();
    assert_eq!(dicf, vec![0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
    close(&v, "bcf_r0", 1.0);
    close(&v, "bcf_r1", 1.0);
    // Ring 2 weights per quadrant: 1/sqrt26, 5/sqrt26, 3/sqrt18, 3/sqrt34, 5/sqrt34; the box
    // holds the (3, 3) cells.
    let ring2 = 6.0 / 26f64.sqrt() + 3.0 / 18f64.sqrt() + 8.0 / 34f64.sqrt();
    close(&v, "bcf_r2", (3.0 / 18f64.sqrt()) / ring2);
    for r in 3..=6 {
        close(&v, &format!("bcf_r{r}"), 0.0);
    }
}

#[test]
fn windows_of_a_larger_grid_are_those_of_the_window_alone() {
    let mut big = HeightGrid::zeros(20, 17, 0.01);
    for (k, c) in big.cells.iter_mut().enumerate() {
        *c = ((k * 7919) % 31) as f32 * 0.01;
    }
    let s = set(false);
    let all = s.extract_all_windows(&big).unwrap();
    assert_eq!((all.n_top, all.n_left), (7, 4));
    let ii = IntegralImage::new(&big);
    let mut out = vec![0.0; s.len()];
    for top in 0..7 {
        for left in 0..4 {
            let w = big.window(top, left, 14, 14).unwrap();
            s.extract_grid_window(&w, 0, 0, &mut out).unwrap();
            assert_eq!(all.window(top, left), &out[..]);
            s.extract_window(&ii, top, left, &mut out);
            assert_eq!(all.window(top, left), &out[..]);
        }
    }
    let keep: Vec<bool> = (0..28).map(|k| k % 3 == 0).collect();
    let m = s.extract_windows_masked(&big, &keep).unwrap();
    assert_eq!(
        m.windows,
        (0..28).filter(|k| k % 3 == 0).collect::<Vec<_>>()
    );
    for (r, &w) in m.windows.iter().enumerate() {
        assert_eq!(
            &m.data[r * s.len()..(r + 1) * s.len()],
            all.window(w / 4, w % 4)
        );
    }
    let e = s
        .extract_windows_masked(&big, &keep[..5])
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "the window mask has 5 entries, expected 7 x 4 = 28 for a 20 x 17 grid"
    );
    let small = HeightGrid::zeros(13, 20, 0.01);
    let e = s.extract_all_windows(&small).unwrap_err().to_string();
    assert_eq!(
        e,
        "a 14 x 14 window at row 0, column 0 does not fit a 13 x 20 grid"
    );
}

#[test]
fn specs_combine_in_order() {
    use topograsp_features::{parse_spec, SpecOptions};
    let o = SpecOptions::default();
    assert_eq!(parse_spec("all", &o).unwrap().len(), 343);
    assert_eq!(parse_spec("haf,shaf", &o).unwrap().len(), 323);
    assert_eq!(parse_spec("cf, dicf ,bcf", &o).unwrap().len(), 20);
    let s = parse_spec("bcf,cf", &o).unwrap();
    assert_eq!(s.names()[0], "bcf_r0");
    assert_eq!(s.names()[7], "cf_r0");
    let e = parse_spec("cf,cf", &o).unwrap_err().to_string();
    assert!(e.contains("attribute name \"cf_r0\" appears twice"), "{e}");
    let e = parse_spec("cf,nope", &o).unwrap_err().to_string();
    assert!(e.contains("\"nope\" is neither a built-in set"), "{e}");
    let e = parse_spec("cf,,dicf", &o).unwrap_err().to_string();
    assert!(e.contains("an empty item"), "{e}");
}
