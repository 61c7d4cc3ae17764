//! CLI tests of `topograsp grid`, `grids` and `show`.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;
use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
use topograsp_cloud::Cloud;

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

/// `topograsp grids` of the clouds in `pos` and `neg` into `out`, as 4 x 4 grids of 25 cm cells
/// (the small grids these tests' few-point clouds fill).
fn small_grids(pos: &Path, neg: &Path, out: &Path) -> Command {
    let mut c = topograsp();
    c.args(["grids", "--positive", pos.to_str().unwrap()])
        .args(["--negative", neg.to_str().unwrap()])
        .args([
            "-o",
            out.to_str().unwrap(),
            "--size",
            "4",
            "--resolution",
            "0.25",
        ]);
    c
}

fn shared() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(
        p.join("haf").is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        p.display()
    );
    p
}

fn parse_csv(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect()
}

/// A cloud in the table frame with points in known cells of a 4 x 4 grid of 0.25 m.
fn write_scene(path: &Path, height: f32) {
    let cloud = Cloud::from_points(vec![
        [0.125, 0.375, height],       // row 2, col 3
        [0.125, 0.375, height / 2.0], // same cell, lower
        [-0.25, -0.4, 0.5],           // on the border of rows 0|1: row 1, col 0
        [0.5, 0.0, 9.0],              // on the outer bound: dropped
    ]);
    write_pcd(path, &cloud, PcdEncoding::Ascii).unwrap();
}

#[test]
fn grid_csv_has_known_cells_and_six_decimals() {
    let dir = tempfile::tempdir().unwrap();
    let pcd = dir.path().join("scene.pcd");
    write_scene(&pcd, 0.125);
    let out = topograsp()
        .args([
            "grid",
            pcd.to_str().unwrap(),
            "--size",
            "4",
            "--resolution",
            "0.25",
        ])
        .assert()
        .success()
        .stderr(predicate::str::contains("4 points, 2 of 16 cells"));
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert_eq!(
        text,
        "0.000000,0.000000,0.000000,0.000000\n\
         0.500000,0.000000,0.000000,0.000000\n\
         0.000000,0.000000,0.000000,0.125000\n\
         0.000000,0.000000,0.000000,0.000000\n"
    );
    // The grasp frame: centre shifts, z offset lifts, roll 90 degrees maps (x, y) to (-y, x).
    let out = topograsp()
        .args([
            "grid",
            pcd.to_str().unwrap(),
            "--size",
            "4",
            "--resolution",
            "0.25",
        ])
        .args([
            "--center",
            "0.125,0.375,0",
            "--z-offset",
            "0.5",
            "--roll",
            "90",
        ])
        .args(["--format", "json"])
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["rows"], 4);
    assert_eq!(v["resolution_m"], 0.25);
    // (0.125, 0.375) - centre = (0, 0) -> row 2, col 2, height 0.625.
    assert_eq!(v["cells"][2][2], 0.625);
    // (-0.25, -0.4) - centre = (-0.375, -0.775); rolled: (0.775, -0.375): outside (> 0.5).
    // (0.5, 0, 9) - centre = (0.375, -0.375); rolled: (0.375, 0.375): row 3, col 3, 9.5.
    assert_eq!(v["cells"][3][3], 9.5);
    let filled: usize = (0..4)
        .map(|i| {
            (0..4)
                .filter(|&j| v["cells"][i][j].as_f64().unwrap() != 0.0)
                .count()
        })
        .sum();
    assert_eq!(filled, 2);
}

#[test]
fn grid_npy_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let pcd = dir.path().join("scene.pcd");
    write_scene(&pcd, 0.125);
    let npy = dir.path().join("g.npy");
    topograsp()
        .args([
            "grid",
            pcd.to_str().unwrap(),
            "--size",
            "4",
            "--resolution",
            "0.25",
        ])
        .args(["--format", "npy", "-o", npy.to_str().unwrap()])
        .assert()
        .success()
        .stdout("");
    let arr = topograsp_io::npy::read::<f32>(&npy).unwrap();
    assert_eq!(arr.shape, vec![4, 4]);
    assert_eq!(arr.data[2 * 4 + 3], 0.125);
    topograsp()
        .args(["grid", pcd.to_str().unwrap(), "--format", "npy"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("give an output file with -o"));
    topograsp()
        .args(["grid", pcd.to_str().unwrap(), "--size", "0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("rows = 0: expected 1..=4096"));
    topograsp()
        .args(["grid", pcd.to_str().unwrap(), "--fill", "lots"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "expected zero, nan, min or a finite height",
        ));
    topograsp()
        .args(["grid", pcd.to_str().unwrap(), "--center", "1,2"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "expected 3 comma-separated numbers",
        ));
    // the file once, the operating system's reason once (the printer used to show the cloud
    // reader's source again as a cause, and a context named the file a second time)
    let missing = dir.path().join("missing.pcd");
    topograsp()
        .args(["grid", missing.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(format!(
            "error: {}: cannot read: No such file or directory (os error 2)\n",
            missing.display()
        ));
    let bad = dir.path().join("bad.pcd");
    std::fs::write(
        &bad,
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 x 1\n",
    )
    .unwrap();
    topograsp()
        .args(["grid", bad.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.pcd"));
}

#[test]
fn grids_builds_a_dataset_and_skips_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let pos = dir.path().join("pos");
    let neg = dir.path().join("neg");
    std::fs::create_dir_all(&pos).unwrap();
    std::fs::create_dir_all(&neg).unwrap();
    // The camera is 1 m above the table, axes aligned: p_table = p - (0, 0, 1).
    let lift = |p: &Path, h: f32| {
        let c = Cloud::from_points(vec![[0.1, 0.3, 1.0 + h], [-0.3, -0.3, 1.0 + h / 2.0]]);
        write_pcd(p, &c, PcdEncoding::BinaryCompressed).unwrap();
    };
    lift(&pos.join("b.pcd"), 0.2);
    lift(&pos.join("a.pcd"), 0.1);
    lift(&neg.join("c.pcd"), 0.3);
    std::fs::write(neg.join("d.pcd"), "not a pcd file\n").unwrap();
    std::fs::write(neg.join("notes.txt"), "ignored").unwrap();
    let out = dir.path().join("ds");
    let assert = topograsp()
        .args(["grids", "--positive", pos.to_str().unwrap()])
        .args([
            "--negative",
            neg.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(["--camera", "0,0,1,0,0,0", "--augment", "flips"])
        .args(["--size", "4", "--resolution", "0.25"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("skipped").and(predicate::str::contains("d.pcd")));
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    assert!(
        stdout.contains(
            "12 grids of 4x4 (3 clouds x 4 flips), 8 positive, 4 negative, 3 groups; 1 skipped"
        ),
        "{stdout}"
    );
    let ds = topograsp_grid::dataset::GridDataset::read(&out).unwrap();
    assert_eq!(ds.len(), 12);
    // Sorted by name: a.pcd (group 0), b.pcd (group 1), then c.pcd (group 2).
    assert!(ds.sources[0].ends_with("a.pcd") && ds.sources[4].ends_with("b.pcd"));
    assert_eq!(ds.groups, vec![0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
    assert_eq!(&ds.labels[7..9], &[1, -1]);
    let g = ds.grid(4);
    assert!((g.get(2, 3) - 0.2).abs() < 1e-6);
    let png = dir.path().join("k5.png");
    topograsp()
        .args([
            "show",
            out.to_str().unwrap(),
            "--index",
            "5",
            "-o",
            png.to_str().unwrap(),
        ])
        .assert()
        .success()
        .stderr(predicate::str::contains("grid 4x4"));
    assert!(png.is_file());
    topograsp()
        .args([
            "show",
            out.to_str().unwrap(),
            "--index",
            "12",
            "-o",
            png.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("--index 12: the dataset")
                .and(predicate::str::contains("holds 12 grids (0..=11)")),
        );
    assert!((g.get(0, 0) - 0.1).abs() < 1e-6);
    let mirrored = ds.grid(5);
    assert!((mirrored.get(2, 0) - 0.2).abs() < 1e-6);
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    assert!(index.starts_with("index,label,group,chunk,flip,source\n0,1,0,,none,"));
    assert_eq!(ds.chunks, None, "folders of clouds have no chunks");
    // Without --camera the clouds are taken as table-frame clouds: same cells, 1 m higher.
    let out2 = dir.path().join("ds2");
    topograsp()
        .args(["grids", "--positive", pos.to_str().unwrap()])
        .args([
            "--negative",
            neg.to_str().unwrap(),
            "-o",
            out2.to_str().unwrap(),
        ])
        .args(["--size", "4", "--resolution", "0.25"])
        .assert()
        .code(1);
    let ds2 = topograsp_grid::dataset::GridDataset::read(&out2).unwrap();
    assert_eq!(ds2.len(), 3);
    assert!((ds2.grid(0).get(2, 3) - 1.1).abs() < 1e-6);
}

/// `topograsp grids` killed while writing leaves its temporary file (`.topograsp-*.tmp`, the
/// atomic write's) in the output folder, and no `meta.json`: the next run into that folder
/// removes it (not a file of the user's) and writes what a run into a fresh folder writes.
#[test]
fn grids_into_the_folder_of_a_killed_run_removes_its_temporary_files() {
    let dir = tempfile::tempdir().unwrap();
    let (pos, neg) = (dir.path().join("pos"), dir.path().join("neg"));
    for (d, h) in [(&pos, 0.2f32), (&neg, 0.1)] {
        std::fs::create_dir_all(d).unwrap();
        let c = Cloud::from_points(vec![[0.1, 0.3, h], [-0.3, -0.3, h / 2.0]]);
        write_pcd(&d.join("a.pcd"), &c, PcdEncoding::Ascii).unwrap();
    }
    let grids = |out: &Path| {
        small_grids(&pos, &neg, out).assert().success();
    };
    let (fresh, killed) = (dir.path().join("fresh"), dir.path().join("killed"));
    grids(&fresh);
    grids(&killed);
    // what a kill while grids.npy was being replaced leaves
    std::fs::remove_file(killed.join("meta.json")).unwrap();
    std::fs::write(killed.join(".topograsp-Xy12Zq.tmp"), b"half a grids.npy").unwrap();
    std::fs::write(killed.join("notes.tmp"), b"the user's").unwrap();
    grids(&killed);
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&fresh), ["grids.npy", "index.csv", "meta.json"]);
    assert_eq!(
        names(&killed),
        ["grids.npy", "index.csv", "meta.json", "notes.tmp"]
    );
    for f in ["grids.npy", "index.csv", "meta.json"] {
        let (a, b) = (fresh.join(f), killed.join(f));
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap(), "{f}");
    }
    let ds = topograsp_grid::dataset::GridDataset::read(&killed).unwrap();
    assert_eq!((ds.len(), ds.labels.clone()), (2, vec![1, -1]));
    assert_eq!(ds.grid(0).get(2, 3), 0.2);
}

#[test]
fn grids_reports_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let out = dir.path().join("ds");
    topograsp()
        .args(["grids", "--positive", empty.to_str().unwrap()])
        .args([
            "--negative",
            empty.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--positive: no .pcd or .ply file in",
        ));
    topograsp()
        .args(["grids", "--positive", empty.to_str().unwrap()])
        .args([
            "--negative",
            empty.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(["--camera", "0,0,1,0,0"])
        .assert()
        .code(2);
    topograsp()
        .args([
            "grids",
            "--dataset",
            empty.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("manifest.json"));
    // --positive needs --negative (clap's usage error).
    topograsp()
        .args([
            "grids",
            "--positive",
            empty.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--negative"));
    assert!(!out.exists());
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    (
        u32::from_be_bytes([b[16], b[17], b[18], b[19]]),
        u32::from_be_bytes([b[20], b[21], b[22], b[23]]),
    )
}

#[test]
fn show_draws_grids_and_clouds() {
    let dir = tempfile::tempdir().unwrap();
    let pcd = dir.path().join("scene.pcd");
    write_scene(&pcd, 0.125);
    for fmt in ["csv", "json", "npy"] {
        let g = dir.path().join(format!("g.{fmt}"));
        topograsp()
            .args([
                "grid",
                pcd.to_str().unwrap(),
                "--size",
                "4",
                "--resolution",
                "0.25",
            ])
            .args(["--format", fmt, "-o", g.to_str().unwrap()])
            .assert()
            .success();
        let png = dir.path().join(format!("{fmt}.png"));
        topograsp()
            .args(["show", g.to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--cell-px", "20"])
            .assert()
            .success()
            .stderr(predicate::str::contains("grid 4x4"));
        let (w, h) = png_size(&png);
        assert!(w >= 80 + 20 && h >= 80, "{w}x{h}");
    }
    let png = dir.path().join("top.png");
    topograsp()
        .args(["show", pcd.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .assert()
        .success()
        // x spans 0.75 m, y 0.775 m: ceil(0.775 / 0.01) + 2 = 80 cells per side.
        .stderr(predicate::str::contains("grid 80x80"));
    topograsp()
        .args(["show", pcd.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .args(["--center", "0,0,0", "--size", "20"])
        .assert()
        .success()
        .stderr(predicate::str::contains("grid 20x20"));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "0,1,2\n0,x,2\n").unwrap();
    topograsp()
        .args(["show", bad.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "bad.csv, line 2: value 2: \"x\" is not a number",
        ));
    std::fs::write(&bad, "0,1,2\n0,2\n").unwrap();
    topograsp()
        .args(["show", bad.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "bad.csv, line 2: 2 values, expected 3 like line 1",
        ));
    let txt = dir.path().join("grid.txt");
    std::fs::write(&txt, "1").unwrap();
    topograsp()
        .args(["show", txt.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("unknown extension \"txt\""));
}

/// haf_grasping's rules (../shared/haf/README.md), written out step by step: shift by minus the
/// centre, rotate about z by b then about x by a (from the approach vector), lift by 0.15 m,
/// rotate about z by the roll; PCL keeps the transformed points as float; bin into 1 cm cells of
/// a 56 x 56 grid over -0.28 < x, y < 0.28, highest z per cell, empty cells 0.
fn haf_reference(
    points: &[[f32; 3]],
    centre: [f64; 3],
    approach: [f64; 3],
    roll_rad: f64,
) -> Vec<f64> {
    let [ax, ay, az] = approach;
    let (a, b) = if ax == 0.0 && ay == 0.0 {
        (if az >= 0.0 { 0.0 } else { std::f64::consts::PI }, 0.0)
    } else {
        (
            std::f64::consts::FRAC_PI_2 - az.atan2((ax * ax + ay * ay).sqrt()),
            std::f64::consts::FRAC_PI_2 - ay.atan2(ax),
        )
    };
    let rot_z = |t: f64, (x, y): (f64, f64)| (x * t.cos() - y * t.sin(), x * t.sin() + y * t.cos());
    let mut grid = vec![f64::NEG_INFINITY; 56 * 56];
    for p in points {
        let (x, y, z) = (
            p[0] as f64 - centre[0],
            p[1] as f64 - centre[1],
            p[2] as f64 - centre[2],
        );
        let (x, y) = rot_z(b, (x, y));
        let (y, z) = (y * a.cos() - z * a.sin(), y * a.sin() + z * a.cos());
        let z = z + 0.15;
        let (x, y) = rot_z(roll_rad, (x, y));
        let (x, y, z) = (x as f32 as f64, y as f32 as f64, z as f32 as f64);
        if x > -0.28 && x < 0.28 && y > -0.28 && y < 0.28 {
            let i = ((x + 0.28) / 0.01).floor() as usize;
            let j = ((y + 0.28) / 0.01).floor() as usize;
            let k = i * 56 + j;
            grid[k] = grid[k].max(z);
        }
    }
    grid.iter()
        .map(|v| if *v == f64::NEG_INFINITY { 0.0 } else { *v })
        .collect()
}

#[test]
fn grid_equals_haf_graspings_rules_on_the_shared_clouds() {
    let shared = shared();
    let mut files: Vec<PathBuf> = std::fs::read_dir(shared.join("haf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "pcd"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for (n, file) in files.iter().enumerate() {
        let cloud = topograsp_cloud::read_cloud(file).unwrap().cloud;
        let k = cloud.len() as f64;
        let mx = cloud.points.iter().map(|p| p[0] as f64).sum::<f64>() / k;
        let my = cloud.points.iter().map(|p| p[1] as f64).sum::<f64>() / k;
        let centre = format!("{mx:.4},{my:.4},0");
        let c: Vec<f64> = centre.split(',').map(|v| v.parse().unwrap()).collect();
        // Straight down for all; a tilted approach and a roll for every other file.
        let (approach, roll_deg) = if n % 2 == 0 {
            ("0,0,1", 0.0)
        } else {
            ("0.3,-0.2,1", 30.0)
        };
        let av: Vec<f64> = approach.split(',').map(|v| v.parse().unwrap()).collect();
        let out = topograsp()
            .arg("grid")
            .arg(file)
            .args(["--size", "56", "--z-offset", "0.15", "--center", &centre])
            .args(["--approach", approach, "--roll", &roll_deg.to_string()])
            .assert()
            .success();
        let ours = parse_csv(std::str::from_utf8(&out.get_output().stdout).unwrap());
        assert_eq!(ours.len(), 56);
        let want = haf_reference(
            &cloud.points,
            [c[0], c[1], c[2]],
            [av[0], av[1], av[2]],
            f64::to_radians(roll_deg),
        );
        let mut occupied = 0;
        for i in 0..56 {
            assert_eq!(ours[i].len(), 56);
            for j in 0..56 {
                let (o, w) = (ours[i][j], want[i * 56 + j]);
                assert!(
                    (o - w).abs() <= 5.1e-7,
                    "{}: cell ({i}, {j}): ours {o}, haf rules {w}",
                    file.display()
                );
                occupied += (w != 0.0) as usize;
            }
        }
        assert!(occupied > 20, "{}: only {occupied} cells", file.display());
    }
}

#[test]
fn grids_reads_a_synth_manifest_with_each_scenes_camera_and_chunk() {
    use topograsp_cloud::frames::CameraPose;
    use topograsp_synth::manifest::{Manifest, SceneRecord};
    let dir = tempfile::tempdir().unwrap();
    let split = dir.path().join("train");
    std::fs::create_dir_all(split.join("positive")).unwrap();
    std::fs::create_dir_all(split.join("negative")).unwrap();
    let mut scenes = Vec::new();
    for (k, (label, chunk, dz)) in [(1i8, 2u8, 1.0f64), (-1, 5, 0.5), (1, 2, 2.0)]
        .into_iter()
        .enumerate()
    {
        let sub = if label > 0 { "positive" } else { "negative" };
        let file = format!("{sub}/scene_{k:05}.pcd");
        // The camera sits dz above the table origin, axes aligned: table z = camera z - dz.
        let c = Cloud::from_points(vec![[0.125, -0.375, dz as f32 + 0.25]]);
        write_pcd(&split.join(&file), &c, PcdEncoding::BinaryCompressed).unwrap();
        scenes.push(SceneRecord {
            index: k as u64,
            file,
            label,
            chunk,
            camera: CameraPose {
                translation_m: [0.0, 0.0, dz],
                ..CameraPose::default()
            },
            cause: if label > 0 {
                "graspable".into()
            } else {
                "too_wide".into()
            },
            centre_object: None,
            width_m: None,
            depth_m: None,
            points: 1,
            objects: Vec::new(),
        });
    }
    Manifest::new(1, "train", Default::default(), scenes)
        .write(&split)
        .unwrap();
    let out = dir.path().join("grids");
    topograsp()
        .args([
            "grids",
            "--dataset",
            split.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(["--size", "4", "--resolution", "0.25", "--augment", "flips"])
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "12 grids of 4x4 (3 clouds x 4 flips), 8 positive, 4 negative, 3 groups; 0 skipped",
        ));
    let ds = topograsp_grid::dataset::GridDataset::read(&out).unwrap();
    // group = the scene, chunk = its synth chunk: two fields, never one for the other
    assert_eq!(ds.groups, vec![0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
    assert_eq!(ds.chunks, Some(vec![2, 2, 2, 2, 5, 5, 5, 5, 2, 2, 2, 2]));
    assert_eq!(ds.labels[4], -1);
    for k in [0, 4, 8] {
        // (0.125, -0.375) -> row 2, column 0; table height 0.25 m whatever the camera height.
        assert!((ds.grid(k).get(2, 0) - 0.25).abs() < 1e-6, "{k}");
    }
    assert!(ds.sources[4].ends_with("negative/scene_00001.pcd"));
}

/// An ascii PCD of `points` whose header says `POINTS declared`.
fn ascii_pcd(path: &Path, declared: usize, points: &[&str]) {
    let mut s = String::from(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n",
    );
    s += &format!(
        "WIDTH {declared}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {declared}\nDATA ascii\n"
    );
    for p in points {
        s += p;
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn grids_reports_reader_warnings_and_dropped_points_per_file() {
    let dir = tempfile::tempdir().unwrap();
    let (pos, neg) = (dir.path().join("pos"), dir.path().join("neg"));
    std::fs::create_dir_all(&pos).unwrap();
    std::fs::create_dir_all(&neg).unwrap();
    // a.pcd: 3 data lines for POINTS 2 (as two haf_grasping files); b.pcd: one NaN point and
    // one infinite one; c.pcd: clean; d.pcd: not a PCD file.
    let a = pos.join("a.pcd");
    ascii_pcd(&a, 2, &["0.1 0.1 0.2", "0 0 0.1", "0.05 0.05 0.3"]);
    let b = pos.join("b.pcd");
    ascii_pcd(&b, 3, &["nan nan nan", "0.1 0.1 0.2", "0.2 inf 0.1"]);
    ascii_pcd(&neg.join("c.pcd"), 1, &["0.1 0.1 0.2"]);
    let d = neg.join("d.pcd");
    std::fs::write(&d, "not a pcd file\n").unwrap();
    let out = dir.path().join("ds");
    let run = |neg_dir: &Path| small_grids(&pos, neg_dir, &out).output().unwrap();
    let o = run(&neg);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8(o.stderr).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines[0],
        format!(
            "warning: {}: line 14: data after the 2 points of POINTS ignored",
            a.display()
        ),
        "{stderr}"
    );
    assert_eq!(
        lines[1],
        format!(
            "note: {}: 2 points with NaN or infinite coordinates were dropped",
            b.display()
        )
    );
    assert!(
        lines[2].starts_with(&format!("skipped {}: ", d.display())),
        "{stderr}"
    );
    assert_eq!(
        lines[3],
        "of 4 clouds: 1 with reader warnings (1 warning), 1 with NaN or infinite points \
         dropped (2 points), 1 skipped"
    );
    assert_eq!(lines.len(), 4, "{stderr}");
    // stdout keeps the one result line.
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(
        stdout.contains("3 grids of 4x4 (3 clouds), 2 positive, 1 negative, 3 groups; 1 skipped"),
        "{stdout}"
    );
    // The warned-about clouds are in the dataset, with what the reader kept.
    let ds = topograsp_grid::dataset::GridDataset::read(&out).unwrap();
    assert!(ds.sources[0].ends_with("a.pcd") && ds.sources[1].ends_with("b.pcd"));
    // A clean batch says so in its summary and exits 0.
    std::fs::remove_file(&d).unwrap();
    std::fs::remove_file(&a).unwrap();
    std::fs::remove_file(&b).unwrap();
    ascii_pcd(&pos.join("e.pcd"), 1, &["0 0 0.1"]);
    let o = run(&neg);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        String::from_utf8(o.stderr).unwrap(),
        "of 2 clouds: 0 with reader warnings (0 warnings), 0 with NaN or infinite points \
         dropped (0 points), 0 skipped\n"
    );
}
