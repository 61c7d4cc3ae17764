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
    assert!(
        shared.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        shared.display()
    );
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

/// A 16 x 16 grid of 1 cm cells (`topograsp grid --size 16`) sees a 0.05 m box on cells
/// 6..=9 of both axes: one point at the centre of each of those cells.
fn box_cloud(dir: &Path) -> std::path::PathBuf {
    let mut points = Vec::new();
    for i in 6..=9 {
        for j in 6..=9 {
            let at = |k: i32| (k as f32 + 0.5) * 0.01 - 0.08;
            points.push([at(i), at(j), 0.05]);
        }
    }
    let p = dir.join("box.pcd");
    topograsp_cloud::pcd::write_pcd(
        &p,
        &topograsp_cloud::Cloud::from_points(points),
        topograsp_cloud::pcd::PcdEncoding::Ascii,
    )
    .unwrap();
    p
}

fn stdout_of(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn extract_reads_the_json_that_grid_writes_by_extension_or_content() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = box_cloud(dir.path());
    let (csv, json) = (dir.path().join("g.csv"), dir.path().join("g.json"));
    for (fmt, out) in [("csv", &csv), ("json", &json)] {
        topograsp()
            .arg("grid")
            .arg(&cloud)
            .args(["--size", "16", "--format", fmt, "-o"])
            .arg(out)
            .assert()
            .success();
    }
    let extract = |grid: &Path| {
        stdout_of(
            topograsp()
                .args([
                    "features", "extract", "--defs", "cf,dicf", "--format", "csv",
                ])
                .arg("--grid")
                .arg(grid),
        )
    };
    let from_csv = extract(&csv);
    // Centred window = top-left (1, 1): cf_r0 is the mean of the 4 centre cells, all in the box.
    let row: Vec<f64> = from_csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(row[0], 0.05f32 as f64);
    assert_eq!(extract(&json), from_csv);
    // No telling extension: the content says JSON.
    let txt = dir.path().join("g.txt");
    std::fs::copy(&json, &txt).unwrap();
    assert_eq!(extract(&txt), from_csv);
    // Every window of the JSON grid, too.
    let all = stdout_of(
        topograsp()
            .args([
                "features",
                "extract",
                "--defs",
                "bcf",
                "--all-windows",
                "--grid",
            ])
            .arg(&json),
    );
    assert_eq!(all.lines().count(), 9);
}

#[test]
fn a_malformed_json_grid_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.json");
    let name = p.display().to_string();
    let fails = |text: &str, want: &str| {
        std::fs::write(&p, text).unwrap();
        topograsp()
            .args(["features", "extract", "--defs", "cf", "--grid"])
            .arg(&p)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(want));
    };
    fails(
        "{\"cells\": [[0",
        &format!("{name}: not a JSON grid (expected {{\"rows\""),
    );
    fails("[[0, 1]]", &format!("{name}: the JSON is not an object"));
    fails("{\"rows\": 1}", &format!("{name}: no \"cells\" field"));
    fails(
        "{\"cells\": []}",
        &format!("{name}: \"cells\" holds no row"),
    );
    fails(
        "{\"cells\": [[0, 1], [2]]}",
        &format!("{name}: cells[1] has 1 values, expected 2 like cells[0]"),
    );
    fails(
        "{\"cells\": [[0, \"x\"]]}",
        &format!(
            "{name}: cells[0][1] is \"x\", not a number (expected a height in metres or null)"
        ),
    );
    fails(
        "{\"rows\": 3, \"cols\": 1, \"cells\": [[0]]}",
        &format!("{name}: \"rows\" is 3 but \"cells\" holds 1 (expected them equal)"),
    );
    fails(
        "{\"resolution_m\": -1, \"cells\": [[0]]}",
        &format!("{name}: \"resolution_m\" is -1 (expected metres > 0)"),
    );
    fails(
        "{\"cells\": [[0, 1], [2, 3]]}",
        &format!("{name}: a 2 x 2 grid is smaller than the 14 x 14 window"),
    );
    // An empty cell of a `--fill nan` grid is null in the JSON: no height to compute with.
    let cloud = box_cloud(dir.path());
    let nan = dir.path().join("nan.json");
    topograsp()
        .arg("grid")
        .arg(&cloud)
        .args(["--size", "16", "--fill", "nan", "--format", "json", "-o"])
        .arg(&nan)
        .assert()
        .success();
    topograsp()
        .args(["features", "extract", "--defs", "cf", "--grid"])
        .arg(&nan)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(format!(
            "{}: cell row 0, column 0 is NaN (null: an empty cell of a `topograsp grid --fill nan` \
             grid); features need a finite height in every cell",
            nan.display()
        )));
}

/// The features of an unlabelled grid flow into `predict`: grid -> features extract --grid ->
/// predict, in every feature file format; training on them says why not.
#[test]
fn grid_features_predict_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grids = dataset(d);
    let train = d.join("train.svm");
    topograsp()
        .args(["features", "extract", "--defs", "bcf", "--grids"])
        .arg(&grids)
        .arg("-o")
        .arg(&train)
        .assert()
        .success();
    let model = d.join("m.model");
    topograsp()
        .args(["train", "--learner", "knn", "--features"])
        .arg(&train)
        .arg("-o")
        .arg(&model)
        .assert()
        .success();
    // `topograsp grid scene.pcd --size 14 > g.csv`
    let cloud = box_cloud(d);
    let g = d.join("g.csv");
    let grid_csv = stdout_of(topograsp().arg("grid").arg(&cloud).args(["--size", "14"]));
    std::fs::write(&g, grid_csv).unwrap();
    let predict = |features: &Path, extra: &[&str]| {
        let out = topograsp()
            .arg("predict")
            .arg("--model")
            .arg(&model)
            .arg("--features")
            .arg(features)
            .args(extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{stderr}");
        assert_eq!(stderr, "", "no warning: the sidecar names the features");
        String::from_utf8(out.stdout).unwrap()
    };
    let mut answers = Vec::new();
    for file in ["f.svm", "f.csv", "f.npy"] {
        let f = d.join(file);
        topograsp()
            .args(["features", "extract", "--defs", "bcf", "--grid"])
            .arg(&g)
            .arg("-o")
            .arg(&f)
            .assert()
            .success()
            .stderr(predicate::str::contains(format!(
                "wrote 1 unlabelled row (label 0) x 7 features (bcf) to {}",
                f.display()
            )));
        let text = predict(&f, &[]);
        let (label, score) = text.trim_end().split_once(' ').unwrap();
        let s: f64 = score.parse().unwrap();
        assert_eq!(label, if s > 0.0 { "+1" } else { "-1" }, "{file}: {text}");
        assert_eq!(predict(&f, &["--truth"]), format!("0 {text}"), "{file}");
        answers.push(text);
        // Training and evaluation need labels, and say so with the file and line.
        let first_row = if file == "f.csv" { 2 } else { 1 };
        let place = if file == "f.npy" {
            format!("{}, row 1", f.display())
        } else {
            format!("{}:{first_row}", f.display())
        };
        let why = if file == "f.csv" {
            "the csv header has no `label` column, so every row is unlabelled (1 row)"
        } else {
            "label 0: every row is unlabelled (1 row)"
        };
        topograsp()
            .args(["train", "--learner", "knn", "-o"])
            .arg(d.join("x.model"))
            .arg("--features")
            .arg(&f)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(format!(
                "{place}: {why}; the file holds unlabelled rows"
            )))
            .stderr(predicate::str::contains(
                "which only `topograsp predict` takes",
            ));
    }
    assert_eq!(answers[0], answers[1]);
    assert_eq!(answers[0], answers[2]);
    // The same row with a label is predicted the same.
    let labelled = d.join("labelled.svm");
    let text = std::fs::read_to_string(d.join("f.svm")).unwrap();
    std::fs::write(&labelled, text.replacen('0', "+1", 1)).unwrap();
    std::fs::copy(d.join("f.svm.meta.json"), d.join("labelled.svm.meta.json")).unwrap();
    let meta = std::fs::read_to_string(d.join("labelled.svm.meta.json")).unwrap();
    std::fs::write(
        d.join("labelled.svm.meta.json"),
        meta.replace("\"labels\":[0]", "\"labels\":[1]"),
    )
    .unwrap();
    assert_eq!(predict(&labelled, &[]), answers[0]);
    // `features extract --grid g.csv > bare.svm`: the same rows without a sidecar, so no names
    // and no width (trailing zeros are omitted); predict pads the rows to the model's 7
    // features as libsvm reads them, gives the same answer and no warning that "f1" is not the
    // model's "bcf_r0".
    let bare = d.join("bare.svm");
    let text = stdout_of(
        topograsp()
            .args(["features", "extract", "--defs", "bcf", "--grid"])
            .arg(&g),
    );
    assert_eq!(text, std::fs::read_to_string(d.join("f.svm")).unwrap());
    assert!(!text.contains(" 7:"), "{text}");
    std::fs::write(&bare, text).unwrap();
    assert_eq!(predict(&bare, &[]), answers[0]);
    // Names that differ from the model's still get the warning.
    let renamed = d.join("renamed.csv");
    let csv = std::fs::read_to_string(d.join("f.csv")).unwrap();
    std::fs::write(&renamed, csv.replacen("bcf_r0", "cf_r0", 1)).unwrap();
    topograsp()
        .arg("predict")
        .arg("--model")
        .arg(&model)
        .arg("--features")
        .arg(&renamed)
        .assert()
        .success()
        .stdout(answers[0].clone())
        .stderr(format!(
            "warning: {}: feature 1 is named \"cf_r0\" but the model's is \"bcf_r0\"\n",
            renamed.display()
        ));
    // The sidecar keeps where the row came from.
    let rows = topograsp_features::files::read_feature_rows(&d.join("f.svm")).unwrap();
    assert_eq!(rows.sources, vec![format!("{} window 0,0", g.display())]);
    assert_eq!(rows.feature_names[0], "bcf_r0");
}
