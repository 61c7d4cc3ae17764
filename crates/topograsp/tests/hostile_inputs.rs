//! Issue 16: every subcommand that reads a file answers a bad one with exit status 2 and a
//! message naming the file, never a panic, an abort or a huge allocation. Each case writes one
//! hostile file (empty, junk, truncated, a huge count, NaN) next to good ones and runs the
//! command on it.

use std::path::{Path, PathBuf};

use assert_cmd::Command;

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

/// Runs `args` (with `{dir}` replaced by the folder) and checks exit 2, the file named in the
/// message, and no panic.
fn fails_naming(dir: &Path, args: &[&str], file: &str, want: &str) {
    let args: Vec<String> = args
        .iter()
        .map(|a| a.replace("{dir}", &dir.display().to_string()))
        .collect();
    let out = topograsp().current_dir(dir).args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(
        stderr.contains(file),
        "{args:?} should name {file}: {stderr}"
    );
    assert!(
        stderr.contains(want),
        "{args:?} should say {want:?}: {stderr}"
    );
}

fn put(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

const GOOD_SVM: &str = "+1 1:0.5 2:1\n-1 1:0.2 2:0.1\n+1 1:0.7\n-1 2:3\n+1 1:0.6 2:0.9\n-1 1:0.1\n";

const HUGE_PCD: &[u8] = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n\
    WIDTH 4294967295\nHEIGHT 4294967295\nPOINTS 18446744073709551615\nDATA binary\n\x00\x00";

const HUGE_PLY: &[u8] =
    b"ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n\
    property float x\nproperty float y\nproperty float z\nend_header\n\x00\x00\x00\x00";

/// A folder with a good feature file and a knn model trained on it.
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    put(dir.path(), "good.svm", GOOD_SVM.as_bytes());
    topograsp()
        .current_dir(dir.path())
        .args([
            "train",
            "--features",
            "good.svm",
            "--learner",
            "knn",
            "--param",
            "k=1",
        ])
        .args(["-o", "good.model"])
        .assert()
        .success();
    dir
}

#[test]
fn issue_16_clouds_grids_and_pictures() {
    let dir = setup();
    let d = dir.path();
    put(d, "huge.pcd", HUGE_PCD);
    put(d, "huge.ply", HUGE_PLY);
    put(d, "empty.pcd", b"");
    put(d, "junk.ply", b"\x00\xff\xfe binary junk");
    for cloud in ["huge.pcd", "huge.ply", "empty.pcd", "junk.ply"] {
        fails_naming(d, &["grid", cloud], cloud, "");
        fails_naming(d, &["show", cloud, "-o", "x.png"], cloud, "");
        fails_naming(d, &["grasp", cloud], cloud, "");
    }
    fails_naming(d, &["grid", "huge.pcd"], "huge.pcd", "truncated data");
    fails_naming(d, &["grid", "huge.ply"], "huge.ply", "truncated data");
    // Coordinates near f32's limit: a top view would need more cells than usize holds.
    put(
        d,
        "far.pcd",
        b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nPOINTS 2\nDATA ascii\n\
          3e38 3e38 0\n-3e38 -3e38 1\n",
    );
    fails_naming(
        d,
        &["show", "far.pcd", "-o", "x.png"],
        "far.pcd",
        "(at most 2048)",
    );
    // Grid files: junk, a huge npy shape, an empty csv.
    put(d, "g.csv", b"");
    put(d, "g.json", b"{\"cells\": [[[[[[[[[[[[[[[[[[[[[[[[");
    let mut npy = b"\x93NUMPY\x01\x00\x76\x00".to_vec();
    let mut h =
        "{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }".to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    npy[8..10].copy_from_slice(&(h.len() as u16).to_le_bytes());
    npy.extend_from_slice(h.as_bytes());
    put(d, "g.npy", &npy);
    for g in ["g.csv", "g.json", "g.npy"] {
        fails_naming(d, &["show", g, "-o", "x.png"], g, "");
        fails_naming(
            d,
            &["features", "extract", "--defs", "cf", "--grid", g],
            g,
            "",
        );
    }
    // A grid dataset whose meta.json claims 2^64 - 1 grids.
    let ds = d.join("ds");
    std::fs::create_dir(&ds).unwrap();
    put(
        &ds,
        "meta.json",
        br#"{"format_version":1,"rows":14,"cols":14,"resolution_m":0.01,"fill":null,"count":18446744073709551615,"n_positive":0,"n_negative":0}"#,
    );
    put(&ds, "grids.npy", &npy);
    put(&ds, "index.csv", b"index,label,group,flip,source\n");
    fails_naming(d, &["show", "ds", "-o", "x.png"], "ds", "");
    fails_naming(
        d,
        &[
            "features", "extract", "--defs", "cf", "--grids", "ds", "-o", "f.svm",
        ],
        "ds",
        "",
    );
    fails_naming(
        d,
        &["features", "generate", "--grids", "ds", "-o", "h.toml"],
        "ds",
        "",
    );
}

#[test]
fn issue_16_feature_definitions_files_and_models() {
    let dir = setup();
    let d = dir.path();
    put(
        d,
        "bad.toml",
        b"[[feature]]\nkind = \"haf\"\n[[[[[[[[[[[[[[[[[[[[",
    );
    put(
        d,
        "deep.toml",
        "a = "
            .bytes()
            .chain(std::iter::repeat_n(b'[', 100_000))
            .collect::<Vec<_>>()
            .as_slice(),
    );
    put(d, "Features.txt", b"5\t8\t0\t4\t99999999999999999999\n");
    let row = format!("{}0\n", "0,".repeat(13));
    put(d, "g.csv", row.repeat(14).as_bytes());
    for defs in ["bad.toml", "deep.toml", "Features.txt"] {
        fails_naming(
            d,
            &["features", "extract", "--defs", defs, "--grid", "g.csv"],
            defs,
            "",
        );
        fails_naming(d, &["features", "list", defs], defs, "");
    }
    // Feature files: the index from the issue, NaN, empty, a huge npy width.
    put(d, "huge.svm", b"+1 1:1 4294967295:1\n-1 1:0\n");
    put(d, "nan.svm", b"+1 1:nan\n-1 1:0\n");
    put(d, "empty.svm", b"");
    put(d, "junk.csv", b"\xff\xfe\x00");
    for f in ["huge.svm", "nan.svm", "empty.svm", "junk.csv"] {
        fails_naming(
            d,
            &[
                "train",
                "--features",
                f,
                "--learner",
                "tree",
                "-o",
                "t.model",
            ],
            f,
            "",
        );
        fails_naming(
            d,
            &["evaluate", "--model", "good.model", "--features", f],
            f,
            "",
        );
        fails_naming(
            d,
            &["cv", "--features", f, "--learner", "tree", "--folds", "2"],
            f,
            "",
        );
        fails_naming(
            d,
            &[
                "compare",
                "--model",
                "good.model",
                "--model",
                "good.model",
                "--features",
                f,
            ],
            f,
            "",
        );
        if f != "empty.svm" {
            fails_naming(
                d,
                &["predict", "--model", "good.model", "--features", f],
                f,
                "",
            );
        }
    }
    fails_naming(
        d,
        &[
            "train",
            "--features",
            "huge.svm",
            "--learner",
            "tree",
            "-o",
            "t",
        ],
        "huge.svm",
        "above the limit of 1048576 features",
    );
    // The issue's range file: 34 GB and an abort before.
    put(d, "range", b"x\n-1 1\n4294967295 -1 1\n");
    fails_naming(
        d,
        &[
            "train",
            "--features",
            "good.svm",
            "--learner",
            "knn",
            "--range",
            "range",
            "-o",
            "k",
        ],
        "range",
        "line 3: index 4294967295 is above the limit of 1048576 features",
    );
    put(
        d,
        "scene.pcd",
        b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0.05\n",
    );
    // Model files: empty, truncated, a huge payload length, another file.
    let good = std::fs::read(d.join("good.model")).unwrap();
    put(d, "empty.model", b"");
    put(d, "cut.model", &good[..good.len() / 2]);
    let mut long = good.clone();
    long[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
    put(d, "long.model", &long);
    for m in ["empty.model", "cut.model", "long.model", "good.svm"] {
        fails_naming(
            d,
            &["predict", "--model", m, "--features", "good.svm"],
            m,
            "",
        );
        fails_naming(
            d,
            &["evaluate", "--model", m, "--features", "good.svm"],
            m,
            "",
        );
        fails_naming(d, &["grasp", "scene.pcd", "--model", m], m, "");
    }
}

#[test]
fn issue_16_experiments_and_synth_folders() {
    let dir = setup();
    let d = dir.path();
    put(
        d,
        "deep.toml",
        "x = "
            .bytes()
            .chain(std::iter::repeat_n(b'{', 50_000))
            .collect::<Vec<_>>()
            .as_slice(),
    );
    put(d, "junk.toml", b"\xff\xfe\x00\x01");
    put(d, "empty.toml", b"");
    for e in ["deep.toml", "junk.toml", "empty.toml"] {
        fails_naming(d, &["run", e], e, "");
    }
    // A synth split whose manifest is junk, used by grids and by an experiment.
    let s = d.join("split");
    std::fs::create_dir(&s).unwrap();
    put(&s, "manifest.json", "[".repeat(100_000).as_bytes());
    fails_naming(
        d,
        &["grids", "--dataset", "split", "-o", "out"],
        "manifest.json",
        "",
    );
    let example = topograsp_pipeline::config::EXAMPLE
        .replace(
            "synth = { preset = \"small\", seed = 7 }",
            "dataset = \"split\"",
        )
        .replace("# dataset = \"my-synth/test\"", "dataset = \"split\"");
    assert!(example.contains("dataset = \"split\""));
    put(d, "exp.toml", example.as_bytes());
    fails_naming(d, &["run", "exp.toml"], "manifest.json", "");
}
