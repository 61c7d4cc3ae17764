//! The generic rectangle import: a list of cloud,rectangles pairs, organised clouds or clouds
//! with pinhole intrinsics, Jacquard-style rectangle files and their turned negatives.

use std::fmt::Write;
use std::path::Path;

use topograsp_import::{
    import_pairs, ImageSize, ImportOptions, Intrinsics, Negatives, PixelMapping,
};

const FX: f64 = 500.0;
const W: usize = 80;
const H: usize = 60;

/// A camera 1 m above a table looking straight down (optical frame: z forward), a 4 x 8 cm box
/// 5 cm high under the image centre, long along the image's rows. Organised (WIDTH 80 HEIGHT 60)
/// or the same points unorganised.
fn write_scene(path: &Path, organised: bool) {
    let mut data = String::new();
    for r in 0..H {
        for c in 0..W {
            let (u, v) = (c as f64 - 40.0, r as f64 - 30.0);
            // the box: 20 px (4 cm at 1 m) across the columns, 40 px along the rows
            let on_box = u.abs() <= 10.0 && v.abs() <= 20.0;
            let z = if on_box { 0.95 } else { 1.0 };
            writeln!(data, "{} {} {}", u * z / FX, v * z / FX, z).unwrap();
        }
    }
    let (w, h) = if organised { (W, H) } else { (W * H, 1) };
    let header = format!(
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH {w}\nHEIGHT {h}\nPOINTS {}\nDATA ascii\n",
        W * H
    );
    std::fs::write(path, header + &data).unwrap();
}

#[test]
fn jacquard_grasps_on_organised_and_projected_clouds() {
    let dir = tempfile::tempdir().unwrap();
    write_scene(&dir.path().join("org.pcd"), true);
    write_scene(&dir.path().join("flat.pcd"), false);
    // closing across the box (along x, theta 0): 30 px opening, 8 px jaw
    std::fs::write(dir.path().join("g.txt"), "40;30;0;30;8\n").unwrap();
    std::fs::write(
        dir.path().join("org.csv"),
        "cloud,rectangles,object\norg.pcd,g.txt,7\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("flat.csv"),
        "cloud,rectangles\nflat.pcd,g.txt\n",
    )
    .unwrap();
    let opts = ImportOptions {
        mapping: PixelMapping::Organised,
        metres_per_unit: 1.0,
        ..ImportOptions::default()
    };
    let org = import_pairs(&dir.path().join("org.csv"), &opts, &|| {}).unwrap();
    assert_eq!(
        org.report.summary(),
        "of 1 image (2 rectangles): 2 rectangles used; no rectangle skipped; 0 files skipped"
    );
    let ds = &org.dataset;
    assert_eq!(ds.labels, vec![1, -1]);
    assert_eq!(ds.sources, vec!["g.txt#1", "g.txt#1-turned"]);
    assert_eq!(ds.groups, vec![0, 0]);
    let (pos, neg) = (&org.rectangles[0].geometry, &org.rectangles[1].geometry);
    assert_eq!(org.rectangles[0].object, Some(7));
    // the table normal points to the camera (the box votes it up): heights are above the table
    assert!((pos.height_m - 0.05).abs() < 1e-6, "{}", pos.height_m);
    assert!(pos.roll_rad.abs() < 1e-9, "{}", pos.roll_rad);
    assert!(
        (neg.roll_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{}",
        neg.roll_rad
    );
    // 30 px at 0.95 m (the box) to 1 m (the table) is 5.7 to 6 cm
    assert!(
        pos.opening_m > 0.057 && pos.opening_m < 0.06,
        "{}",
        pos.opening_m
    );
    // the positive's grid: the box (4 cm across the closing rows) stands in the middle rows
    let g = ds.grid(0);
    assert!(
        (g.get(7, 7) - 0.05).abs() < 1e-4 && g.get(0, 7).abs() < 1e-4,
        "{:?}",
        g.row(7)
    );
    // the negative is the same place turned: the box runs along its rows
    let n = ds.grid(1);
    assert!(
        (n.get(4, 7) - 0.05).abs() < 1e-4 && n.get(7, 0).abs() < 1e-4,
        "{:?}",
        n.row(7)
    );

    // the same points unorganised, with the camera's intrinsics: the same grids
    let flat_opts = ImportOptions {
        mapping: PixelMapping::Intrinsics {
            intrinsics: Intrinsics {
                fx: FX,
                fy: FX,
                cx: 40.0,
                cy: 30.0,
            },
            size: ImageSize {
                width: W,
                height: H,
            },
        },
        ..opts.clone()
    };
    let flat = import_pairs(&dir.path().join("flat.csv"), &flat_opts, &|| {}).unwrap();
    assert_eq!(flat.dataset.grids, ds.grids);
    // positives only: the dataset has no negatives
    let none = import_pairs(
        &dir.path().join("org.csv"),
        &ImportOptions {
            negatives: Negatives::None,
            ..opts.clone()
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(none.dataset.labels, vec![1]);
    // an unorganised cloud read as organised: the file is reported, nothing is built
    let bad = import_pairs(&dir.path().join("flat.csv"), &opts, &|| {}).unwrap();
    assert_eq!(bad.dataset.len(), 0);
    assert!(
        bad.report.lines()[0].starts_with("skipped flat.pcd: "),
        "{:?}",
        bad.report.lines()
    );
    assert!(bad.report.lines()[0].contains("not an organised cloud"));
}
