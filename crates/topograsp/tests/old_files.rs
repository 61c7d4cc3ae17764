//! Files written before issue 12 (grid dataset format 1, feature sidecar version 1, a model
//! file), committed as the old code wrote them: they still load, or are refused with a message
//! that says what to do.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;

fn bin() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

#[test]
fn an_old_model_file_predicts_what_it_predicted() {
    let out = bin()
        .arg("predict")
        .arg("--model")
        .arg(fixture(
            "topograsp-learn/tests/data/tree-before-issue-12.model",
        ))
        .arg("--features")
        .arg(fixture("topograsp-features/tests/data/f-v1.svm"))
        .arg("--truth")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    // the old binary's scores: the training rows, each at its label's leaf (+-0.5)
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 48);
    for l in &lines {
        let f: Vec<&str> = l.split(' ').collect();
        let want = if f[0] == "+1" { "0.5" } else { "-0.5" };
        assert_eq!((f[1], f[2]), (f[0], want), "{l}");
    }
}

#[test]
fn an_old_grid_dataset_and_sidecar_read_and_leave_one_chunk_out_says_what_to_do() {
    let dir = tempfile::tempdir().unwrap();
    let grids = fixture("topograsp-grid/tests/data/grids-v1");
    // a format 1 grid dataset still extracts
    let f = dir.path().join("f.svm");
    bin()
        .args(["features", "extract", "--defs", "cf", "--grids"])
        .arg(&grids)
        .arg("-o")
        .arg(&f)
        .assert()
        .success();
    // its features (and an old version 1 sidecar) have no chunks: cv --chunks says where to get them
    for file in [f, fixture("topograsp-features/tests/data/f-v1.svm")] {
        bin()
            .arg("cv")
            .arg("--features")
            .arg(&file)
            .args(["--learner", "tree", "--chunks"])
            .assert()
            .code(2)
            .stderr(predicate::str::contains(
                "records none (the rows come from folders of clouds, a file without sidecar, or a \
                 version 1 sidecar); extract the features from a grid dataset made by `topograsp \
                 grids --dataset SYNTH_DIR`",
            ));
        // grouped protocols still run on its stored ids
        bin()
            .arg("cv")
            .arg("--features")
            .arg(&file)
            .args(["--learner", "tree", "--folds", "2", "--grouped"])
            .assert()
            .success();
    }
    // an experiment on it: leave-one-chunk-out is refused with the way out
    let exp = dir.path().join("exp.toml");
    std::fs::write(
        &exp,
        format!(
            "output = \"out\"\n[data]\ngrids = {:?}\n[test]\nprotocol = \"leave-one-chunk-out\"\n\
             [features]\nsets = [\"cf\"]\n[[learner]]\nname = \"tree\"\n",
            grids.display().to_string()
        ),
    )
    .unwrap();
    bin()
        .arg("run")
        .arg(&exp)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "has none (its index.csv has no chunk ids: it was made from folders of clouds, or by \
             a topograsp before grid dataset format 2); make it with `topograsp grids --dataset \
             SYNTH_DIR`",
        ));
}
