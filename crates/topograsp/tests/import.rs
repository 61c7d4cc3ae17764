//! CLI tests of `topograsp import cornell` / `import rectangles` and of `data.cornell` in
//! experiment files, on the synthetic Cornell-format fixture (`topograsp_import::synthetic`):
//! the written dataset equals the library's import, bad data is reported per file with exit
//! status 1, and `topograsp run` with leave-one-chunk-out tests each object fold once.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;
use topograsp_grid::dataset::GridDataset;
use topograsp_import::synthetic::write_cornell_fixture;
use topograsp_import::{import_cornell, Corners, ImportOptions, Objects};

fn bin() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

#[test]
fn import_cornell_writes_the_library_dataset_and_reports_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("cornell");
    write_cornell_fixture(&data, Corners::OpeningFirst).unwrap();
    let grids = dir.path().join("grids");
    let out = bin()
        .args(["import", "cornell"])
        .arg(&data)
        .arg("-o")
        .arg(&grids)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    // image 0110 has rectangles but no cloud: reported, the rest imported, exit status 1
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "skipped 02/pcd0110cpos.txt: the cloud pcd0110.txt is missing beside it: the \
             image's rectangles are left out\n"
        ),
        "{stderr}"
    );
    assert!(
        stderr.contains("skipped 01/pcd0100cpos.txt: rectangle 1 (lines 1-4): a corner is NaN\n"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "of 11 images (43 rectangles): 40 rectangles used; rectangles skipped: 1 with NaN \
             corners, 1 outside the image, 1 over missing pixels; 1 file skipped\n"
        ),
        "{stderr}"
    );
    assert!(
        stdout.starts_with(&format!(
            "{}: 40 grids of 14x14 (40 rectangles of 10 images), 20 positive, 20 negative, \
             10 groups, 5 chunks; 1 file skipped; ",
            grids.display()
        )),
        "{stdout}"
    );
    let written = GridDataset::read(&grids).unwrap();
    let lib = import_cornell(&data, &Objects::InFolder, &ImportOptions::default(), &|| {}).unwrap();
    assert_eq!(written, lib.dataset);
    let index = std::fs::read_to_string(grids.join("index.csv")).unwrap();
    assert!(
        index
            .lines()
            .nth(1)
            .unwrap()
            .contains("01/pcd0100cpos.txt#2"),
        "{index}"
    );
    assert_eq!(
        std::fs::read_to_string(grids.join("rectangles.csv"))
            .unwrap()
            .lines()
            .count(),
        41
    );

    // the other corner order, flips and image-wise chunks through the flags
    let plate = dir.path().join("plate");
    write_cornell_fixture(&plate, Corners::PlateFirst).unwrap();
    let flipped = dir.path().join("flipped");
    bin()
        .args([
            "import",
            "cornell",
            "--corners",
            "plate-first",
            "--augment",
            "flips",
        ])
        .arg("--per-image")
        .arg(&plate)
        .arg("-o")
        .arg(&flipped)
        .assert()
        .code(1);
    let f = GridDataset::read(&flipped).unwrap();
    assert_eq!(f.len(), 160);
    let worst = (0..40)
        .map(|k| {
            f.cells(4 * k)
                .iter()
                .zip(written.cells(k))
                .map(|(a, b)| (a - b).abs())
                .fold(0f32, f32::max)
        })
        .fold(0f32, f32::max);
    assert!(worst < 1e-5, "{worst}");
    // image-wise: 10 images in 5 chunks, 2 images each
    let chunks = f.chunks.as_ref().unwrap();
    assert_eq!(chunks[0], 1);
    assert_eq!(chunks[4 * 4], 2);
}

#[test]
fn import_cornell_refuses_what_is_not_cornell() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.txt"), "hello").unwrap();
    let out = bin()
        .args(["import", "cornell"])
        .arg(dir.path())
        .arg("-o")
        .arg(dir.path().join("grids"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("not a Cornell grasping folder: no pcdNNNN.txt clouds"),
        "{stderr}"
    );
    assert!(!dir.path().join("grids").exists());
    // no z.txt: the way out is named
    let data = dir.path().join("cornell");
    write_cornell_fixture(&data, Corners::OpeningFirst).unwrap();
    std::fs::remove_file(data.join("z.txt")).unwrap();
    let out = bin()
        .args(["import", "cornell"])
        .arg(&data)
        .arg("-o")
        .arg(dir.path().join("grids"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("give --objects FILE or --per-image when there is no DIR/z.txt or DIR/processedData/z.txt"),
        "{stderr}"
    );
    // a bad option names itself
    let out = bin()
        .args(["import", "cornell", "--chunks", "0"])
        .arg(&data)
        .args(["--per-image", "-o"])
        .arg(dir.path().join("grids"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("0 chunks: expected 1..=255 folds of objects"),
        "{stderr}"
    );
    assert!(!dir.path().join("grids").exists());
}

fn results(out_dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out_dir.join("results.json")).unwrap()).unwrap()
}

/// `data.cornell = "DIR"` with leave-one-chunk-out: the thesis's matrix (here 2 feature sets x
/// 2 learners) with one fold per object fold; each fold tests exactly one object's 8 grids.
/// The same experiment on the dataset `topograsp import cornell` writes gives the same scores.
#[test]
fn run_on_data_cornell_splits_by_object() {
    let dir = tempfile::tempdir().unwrap();
    write_cornell_fixture(&dir.path().join("cornell"), Corners::OpeningFirst).unwrap();
    let exp = |name: &str, data: &str| {
        let p = dir.path().join(format!("{name}.toml"));
        std::fs::write(
            &p,
            format!(
                "output = \"{name}-out\"\nseed = 3\n[data]\n{data}\n[test]\n\
                 protocol = \"leave-one-chunk-out\"\n[features]\nsets = [\"cf\", \"dicf,bcf\"]\n\
                 [[learner]]\nname = \"knn\"\nparams = {{ k = 3 }}\n[[learner]]\nname = \"tree\"\n"
            ),
        )
        .unwrap();
        p
    };
    let out = bin()
        .arg("run")
        .arg(exp("c", "cornell = \"cornell\""))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // the image without a cloud is a skipped file (exit status 1, as `import cornell`); the
    // rectangles left out are noted, not failures
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("skipped 02/pcd0110cpos.txt: the cloud pcd0110.txt is missing"),
        "{stderr}"
    );
    assert!(
        stderr.contains("left out 01/pcd0100cpos.txt: rectangle 1 (lines 1-4): a corner is NaN"),
        "{stderr}"
    );
    assert!(
        stderr.contains("1 input file(s) could not be read and were skipped"),
        "{stderr}"
    );
    let v = results(&dir.path().join("c-out"));
    assert_eq!(v["train"]["instances"], 40);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert_eq!(r["protocol"], "leave-one-chunk-out");
        assert_eq!(r["n_test"], 40);
        assert_eq!(r["folds"]["folds"], 5);
        let per_fold = r["per_fold"].as_array().unwrap();
        assert_eq!(per_fold.len(), 5);
        for s in per_fold {
            let m = &s["confusion_matrix"];
            let cell = |i: usize, j: usize| m[i][j].as_u64().unwrap();
            // one object (2 images x 4 rectangles), 4 positive
            assert_eq!(
                cell(0, 0) + cell(0, 1) + cell(1, 0) + cell(1, 1),
                8,
                "{}",
                r["id"]
            );
            assert_eq!(cell(1, 0) + cell(1, 1), 4, "{}", r["id"]);
        }
    }

    // the imported dataset as data.grids: the same scores
    bin()
        .args(["import", "cornell", "cornell", "-o", "grids"])
        .current_dir(dir.path())
        .assert()
        .code(1);
    bin()
        .arg("run")
        .arg(exp("g", "grids = \"grids\""))
        .assert()
        .success();
    let g = results(&dir.path().join("g-out"));
    let scores = |v: &Value| -> Vec<Value> {
        v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["per_fold"].clone())
            .collect()
    };
    assert_eq!(scores(&v), scores(&g));
}

/// `import rectangles`: an organised cloud with a Jacquard file (its turned negative made), the
/// dataset equal to the library's; the pixel-mapping flags are checked.
#[test]
fn import_rectangles_takes_organised_clouds_and_jacquard_files() {
    let dir = tempfile::tempdir().unwrap();
    // a camera 1 m above a table looking down (optical frame), a 4 x 8 cm box 5 cm high
    let (w, h, f) = (80usize, 60usize, 500.0f64);
    let mut data = String::new();
    for r in 0..h {
        for c in 0..w {
            let (u, v) = (c as f64 - 40.0, r as f64 - 30.0);
            let z = if u.abs() <= 10.0 && v.abs() <= 20.0 {
                0.95
            } else {
                1.0
            };
            data.push_str(&format!("{} {} {}\n", u * z / f, v * z / f, z));
        }
    }
    std::fs::write(
        dir.path().join("scene.pcd"),
        format!(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH {w}\nHEIGHT {h}\nPOINTS {}\nDATA ascii\n{data}",
            w * h
        ),
    )
    .unwrap();
    std::fs::write(dir.path().join("g.txt"), "40;30;0;30;8\n").unwrap();
    let list = dir.path().join("pairs.csv");
    std::fs::write(&list, "cloud,rectangles,object\nscene.pcd,g.txt,7\n").unwrap();
    let out_dir = dir.path().join("grids");
    let out = bin()
        .args(["import", "rectangles"])
        .arg(&list)
        .arg("-o")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains(
            "of 1 image (2 rectangles): 2 rectangles used; no rectangle skipped; 0 files skipped"
        ),
        "{stderr}"
    );
    let written = GridDataset::read(&out_dir).unwrap();
    assert_eq!(written.labels, vec![1, -1]);
    assert_eq!(written.sources, vec!["g.txt#1", "g.txt#1-turned"]);
    let lib = topograsp_import::import_pairs(
        &list,
        &ImportOptions {
            mapping: topograsp_import::PixelMapping::Organised,
            metres_per_unit: 1.0,
            ..ImportOptions::default()
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(written, lib.dataset);
    // --negatives none keeps the positive only; --image alone is refused with the way out
    let none = dir.path().join("none");
    bin()
        .args(["import", "rectangles", "--negatives", "none"])
        .arg(&list)
        .arg("-o")
        .arg(&none)
        .assert()
        .success();
    assert_eq!(GridDataset::read(&none).unwrap().labels, vec![1]);
    let out = bin()
        .args(["import", "rectangles", "--image", "80x60"])
        .arg(&list)
        .arg("-o")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("--image is for --index-field or --intrinsics"),
        "{stderr}"
    );
    let out = bin()
        .args([
            "import",
            "rectangles",
            "--intrinsics",
            "0,500,40,30",
            "--image",
            "80x60",
        ])
        .arg(&list)
        .arg("-o")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("expected focal lengths FX, FY > 0 pixels"),
        "{stderr}"
    );
    assert!(!dir.path().join("x").exists());
}
