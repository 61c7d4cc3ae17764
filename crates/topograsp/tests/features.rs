//! `topograsp features extract|generate|list` end to end.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::Flip;

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

/// A 16 x 16 grid CSV with a 0.5-high 4 x 4 box on the centre cells (rows/cols 6..9).
fn box_csv(dir: &Path) -> std::path::PathBuf {
    let mut s = String::new();
    for i in 0..16 {
        let row: Vec<&str> = (0..16)
            .map(|j| {
                if (6..=9).contains(&i) && (6..=9).contains(&j) {
                    "0.5"
                } else {
                    "0"
                }
            })
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    let p = dir.join("grid.csv");
    std::fs::write(&p, s).unwrap();
    p
}

/// 24 labelled 14 x 14 grids: positives hold a box 2 rows long, negatives one 12 rows long.
fn dataset(dir: &Path) -> std::path::PathBuf {
    let mut g = GridDataset::new(14, 14, 0.01);
    for k in 0..24usize {
        let positive = k % 2 == 0;
        let half = if positive { 1 } else { 6 };
        for i in 0..14usize {
            for j in 0..14usize {
                let inside = (7 - half..7 + half).contains(&i) && (4..10).contains(&j);
                let ripple = ((i * 3 + j * 5 + k) % 7) as f32 * 0.001;
                g.grids.push(if inside { 0.06 } else { 0.0 } + ripple);
            }
        }
        g.labels.push(if positive { 1 } else { -1 });
        g.groups.push((k / 4) as u64);
        g.sources.push(format!("scene{k}.pcd"));
        g.flips.push(Flip::None);
    }
    let p = dir.join("grids");
    g.write(&p).unwrap();
    p
}

#[test]
fn list_prints_names_in_order() {
    topograsp()
        .args(["features", "list", "cf"])
        .assert()
        .success()
        .stdout("cf_r0\ncf_r1\ncf_r2\ncf_r3\ncf_r4\ncf_r5\ncf_r6\n");
    let out = topograsp()
        .args(["features", "list", "all"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 343);
    assert_eq!(text.lines().nth(302), Some("shaf_01"));
    assert_eq!(text.lines().last(), Some("bcf_r6"));
}

#[test]
fn extract_one_window_of_a_grid() {
    let dir = tempfile::tempdir().unwrap();
    let grid = box_csv(dir.path());
    // Centred window of a 16 x 16 grid = top-left (1, 1): the box covers its rows/cols 5..8.
    // cf_r0 = 0.5; cf_r1 = 0.5 - 0.5 = 0; dicf_r1 = dicf_r2 = 0, dicf_r3 = 0.5.
    let centred = topograsp()
        .args(["features", "extract", "--defs", "cf,dicf", "--grid"])
        .arg(&grid)
        .args(["--format", "csv"])
        .output()
        .unwrap();
    assert!(centred.status.success());
    let text = String::from_utf8(centred.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "cf_r0,cf_r1,cf_r2,cf_r3,cf_r4,cf_r5,cf_r6,dicf_r1,dicf_r2,dicf_r3,dicf_r4,dicf_r5,dicf_r6"
    );
    let values: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(values[0], 0.5);
    assert_eq!(values[1], 0.0);
    assert_eq!(&values[7..], &[0.0, 0.0, 0.5, 0.5, 0.5, 0.5]);
    assert!(lines.next().is_none());
    topograsp()
        .args([
            "features", "extract", "--defs", "cf,dicf", "--at", "1,1", "--format", "csv", "--grid",
        ])
        .arg(&grid)
        .assert()
        .success()
        .stdout(text.clone());
    // svmlight: label 0 (unlabelled), zeros omitted.
    topograsp()
        .args([
            "features", "extract", "--defs", "cf", "--at", "1,1", "--grid",
        ])
        .arg(&grid)
        .assert()
        .success()
        .stdout(predicate::str::starts_with("0 1:0.5 3:"));
    // Every window: 3 x 3 of them.
    let all = topograsp()
        .args([
            "features",
            "extract",
            "--defs",
            "cf",
            "--all-windows",
            "--format",
            "csv",
            "--grid",
        ])
        .arg(&grid)
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8(all.stdout).unwrap().lines().count(),
        1 + 9
    );
    topograsp()
        .args(["features", "extract", "--defs", "cf", "--at", "3,0", "--grid"])
        .arg(&grid)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--at 3,0: the 14 x 14 window does not fit the 16 x 16 grid (expected ROW <= 2, COL <= 2)",
        ));
}

#[test]
fn extract_a_dataset_keeps_groups_and_sources() {
    let dir = tempfile::tempdir().unwrap();
    let grids = dataset(dir.path());
    let out = dir.path().join("f.svm");
    topograsp()
        .args(["features", "extract", "--defs", "cf,shaf", "--grids"])
        .arg(&grids)
        .arg("-o")
        .arg(&out)
        .assert()
        .success()
        .stderr(predicate::str::contains("wrote 24 rows x 28 features"));
    let f = topograsp_features::files::read_features(&out).unwrap();
    assert_eq!(f.dataset.n_rows(), 24);
    assert_eq!(f.dataset.groups[5], 1);
    assert_eq!(f.sources[3], "scene3.pcd");
    assert_eq!(f.dataset.feature_names[7], "shaf_01");
    // npy needs a file; csv to stdout has a header.
    topograsp()
        .args([
            "features", "extract", "--defs", "cf", "--format", "npy", "--grids",
        ])
        .arg(&grids)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--format npy needs an output file",
        ));
    topograsp()
        .args([
            "features", "extract", "--defs", "cf", "--format", "csv", "--grids",
        ])
        .arg(&grids)
        .assert()
        .success()
        .stdout(predicate::str::starts_with("label,cf_r0,"));
}

#[test]
fn generate_is_deterministic_and_its_output_is_a_spec() {
    let dir = tempfile::tempdir().unwrap();
    let grids = dataset(dir.path());
    let (a, b, s) = (
        dir.path().join("a.toml"),
        dir.path().join("b.toml"),
        dir.path().join("s.toml"),
    );
    for p in [&a, &b] {
        topograsp()
            .args(["features", "generate", "--count", "5", "--grids"])
            .arg(&grids)
            .arg("-o")
            .arg(p)
            .arg("--shaf")
            .arg(&s)
            .assert()
            .success()
            .stdout(predicate::str::starts_with(
                "name\tfscore\tregions\nhaf_001\t",
            ));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let spec = format!("{},{}", a.display(), s.display());
    let out = topograsp()
        .args(["features", "list", &spec])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap().lines().count(),
        5 + 21
    );
}

#[test]
fn bad_definitions_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.txt");
    std::fs::write(
        &p,
        "0\t1\t0\t3\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t1\t0\t0\t0\n1\t2\t3\n",
    )
    .unwrap();
    topograsp()
        .args(["features", "list"])
        .arg(&p)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{}:2: 3 values (expected 20",
            p.display()
        )));
    let t = dir.path().join("bad.toml");
    std::fs::write(
        &t,
        "version = 1\n\n[[feature]]\nname = \"c\"\nkind = \"dicf\"\nradius = 0\n",
    )
    .unwrap();
    topograsp()
        .args(["features", "list"])
        .arg(&t)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{}:3: feature 1 (\"c\"): dicf radius 0 is out of range (expected 1..=6)",
            t.display()
        )));
}

#[test]
fn fischinger_file_in_haf_grasping_mode() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if !shared.is_dir() {
        println!("skipping: ../shared not found");
        return;
    }
    let defs = shared.join("haf/Features.txt");
    let dir = tempfile::tempdir().unwrap();
    let grid = box_csv(dir.path());
    for compat in [false, true] {
        let mut cmd = topograsp();
        cmd.args(["features", "extract", "--defs"])
            .arg(&defs)
            .arg("--grid")
            .arg(&grid)
            .args(["--format", "csv"]);
        if compat {
            cmd.arg("--haf-grasping-compat");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let header = text.lines().next().unwrap();
        assert_eq!(header.split(',').count(), 323);
        assert!(header.starts_with("Features_haf1,"));
    }
}
