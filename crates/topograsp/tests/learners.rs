//! `topograsp learners`: the list of learners and their parameters, as text and JSON.

use assert_cmd::Command;
use predicates::prelude::*;

fn topograsp() -> Command {
    Command::cargo_bin("topograsp").unwrap()
}

#[test]
fn json_lists_every_learner_with_its_parameters() {
    let out = topograsp()
        .args(["learners", "--format", "json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "svm-linear",
            "svm-rbf",
            "sgd",
            "knn",
            "tree",
            "forest",
            "logistic",
            "vote",
            "stack"
        ]
    );
    let knn = &v[3];
    assert_eq!(
        knn["params"][0],
        serde_json::json!({
            "name": "k",
            "default": "3",
            "range": "1..=training rows",
            "meaning": "number of nearest neighbours that vote"
        })
    );
    let forest = v[5]["params"].as_array().unwrap();
    let mf = forest.iter().find(|p| p["name"] == "max_features").unwrap();
    assert_eq!(mf["default"], "sqrt");
    for l in v.as_array().unwrap() {
        assert!(!l["summary"].as_str().unwrap().is_empty());
        for p in l["params"].as_array().unwrap() {
            assert!(!p["meaning"].as_str().unwrap().is_empty(), "{p}");
        }
    }
}

#[test]
fn text_shows_one_learner_aligned() {
    topograsp()
        .args(["learners", "knn"])
        .assert()
        .success()
        .stdout(
            "knn: exact k-nearest neighbours, Euclidean (brute force or k-d tree)\n\
             \x20 k          3        1..=training rows       number of nearest neighbours that vote\n\
             \x20 weights    uniform  uniform | distance      a neighbour's vote: 1, or 1/distance\n\
             \x20 algorithm  auto     auto | brute | kd_tree  search method (same answers); auto = k-d tree up to 16 features\n",
        );
}

#[test]
fn unknown_learner_is_an_error_with_a_hint() {
    topograsp()
        .args(["learners", "forrest"])
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::contains(
            "error: unknown learner \"forrest\"; did you mean forest? (learners: svm-linear, svm-rbf, sgd, knn, tree, forest, logistic, vote, stack)",
        ));
}
