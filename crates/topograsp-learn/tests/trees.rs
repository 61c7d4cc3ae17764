//! knn / tree / forest / ensembles / registry / model files: agreement with the scikit-learn
//! outputs written by `bench/reference_trees.py`, round trips, and every error case.

use proptest::prelude::*;
use serde_json::Value;
use std::path::PathBuf;
use topograsp_learn::learners::{list_learners, AnyModel, LearnerSpec};
use topograsp_learn::model_file::{ModelFile, FORMAT_VERSION};
use topograsp_learn::{DataError, Dataset, LearnError, MatRef, Model, Scaler};

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The fixed test set (dense svmlight, every feature written).
fn small() -> Dataset {
    let text = std::fs::read_to_string(data_dir().join("small.svmlight")).unwrap();
    let mut x = Vec::new();
    let mut y = Vec::new();
    for line in text.lines() {
        let mut parts = line.split_whitespace();
        y.push(parts.next().unwrap().parse::<i8>().unwrap());
        for t in parts {
            x.push(t.split_once(':').unwrap().1.parse::<f64>().unwrap());
        }
    }
    let d = x.len() / y.len();
    Dataset::new(x, d, y).unwrap()
}

fn split(data: &Dataset, n_train: usize) -> (Dataset, Dataset) {
    let tr: Vec<usize> = (0..n_train).collect();
    let te: Vec<usize> = (n_train..data.n_rows()).collect();
    (data.subset(&tr), data.subset(&te))
}

fn reference() -> Value {
    let text = std::fs::read_to_string(data_dir().join("reference_trees.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn labels(v: &Value) -> Vec<i8> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_i64().unwrap() as i8)
        .collect()
}

fn pairs(p: &[(&str, &str)]) -> Vec<(String, String)> {
    p.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
fn knn_matches_sklearn_neighbours_predictions_and_probabilities() {
    let r = reference();
    let n_train = r["n_train"].as_u64().unwrap() as usize;
    let (train, test) = split(&small(), n_train);
    let models = r["models"].as_object().unwrap();
    let mut checked = 0;
    for (name, m) in models.iter().filter(|(n, _)| n.starts_with("knn_")) {
        let p = &m["params"];
        let k = p["k"].as_u64().unwrap().to_string();
        let spec = LearnerSpec::parse(
            "knn",
            &pairs(&[
                ("k", &k),
                ("weights", p["weights"].as_str().unwrap()),
                ("algorithm", p["algorithm"].as_str().unwrap()),
            ]),
        )
        .unwrap();
        let LearnerSpec::Knn(params) = &spec else {
            panic!()
        };
        let model = topograsp_learn::Learner::fit(params, &train).unwrap();
        let nb = model.kneighbors(test.features()).unwrap();
        let ref_ind = m["neighbors"].as_array().unwrap();
        let ref_dist = m["distances"].as_array().unwrap();
        for q in 0..test.n_rows() {
            let ours: Vec<u64> = nb[q].iter().map(|&(i, _)| i as u64).collect();
            let theirs: Vec<u64> = ref_ind[q]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect();
            assert_eq!(ours, theirs, "{name} query {q}");
            for (&(_, d2), dr) in nb[q].iter().zip(floats(&ref_dist[q])) {
                assert!((d2.sqrt() - dr).abs() < 1e-9, "{name} query {q}");
            }
        }
        let any = spec.fit(&train).unwrap();
        assert_eq!(
            any.predict(test.features()).unwrap(),
            labels(&m["predict"]),
            "{name}"
        );
        let proba = any.predict_proba(test.features()).unwrap().unwrap();
        for (a, b) in proba.iter().zip(floats(&m["proba_pos"])) {
            assert!((a - b).abs() < 1e-12, "{name}: {a} vs {b}");
        }
        checked += 1;
    }
    assert_eq!(checked, 6);
}

#[test]
fn shallow_trees_equal_one_of_sklearns_and_deep_ones_agree_as_sklearn_seeds_do() {
    let r = reference();
    let n_train = r["n_train"].as_u64().unwrap() as usize;
    let (train, test) = split(&small(), n_train);
    for (name, m) in r["models"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(n, _)| n.starts_with("tree_"))
    {
        let crit = m["params"]["criterion"].as_str().unwrap();
        let depth = m["params"]["max_depth"]
            .as_u64()
            .map_or("none".to_string(), |d| d.to_string());
        let spec = LearnerSpec::parse(
            "tree",
            &pairs(&[("criterion", crit), ("max_depth", &depth)]),
        )
        .unwrap();
        let AnyModel::Tree(model) = spec.fit(&train).unwrap() else {
            panic!()
        };
        let ours = model.predict(test.features()).unwrap();
        let trees = m["trees"].as_array().unwrap();
        let same_tree = || {
            trees.iter().any(|t| {
                let nodes = t["nodes"].as_array().unwrap();
                nodes.len() == model.nodes().len()
                    && nodes.iter().zip(model.nodes()).all(|(a, b)| {
                        let leaf = a["feature"].as_i64().unwrap() < 0;
                        (a["proba_pos"].as_f64().unwrap() - b.proba).abs() < 1e-12
                            && if leaf {
                                b.feature == u32::MAX
                            } else {
                                a["feature"].as_i64().unwrap() == b.feature as i64
                                    && a["threshold"].as_str().unwrap().parse::<f64>().unwrap()
                                        == b.threshold
                                    && a["left"].as_u64().unwrap() == b.left as u64
                                    && a["right"].as_u64().unwrap() == b.right as u64
                            }
                    })
            })
        };
        if depth != "none" {
            assert!(
                same_tree(),
                "{name}: not one of scikit-learn's {} trees",
                trees.len()
            );
        } else {
            // Every leaf is pure (the training rows are distinct), as scikit-learn's.
            assert_eq!(model.predict(train.features()).unwrap(), train.labels());
            let best = trees
                .iter()
                .map(|t| {
                    let p = labels(&t["predict"]);
                    p.iter().zip(&ours).filter(|(a, b)| a == b).count() as f64 / p.len() as f64
                })
                .fold(0.0, f64::max);
            let floor = m["min_pairwise_test_agreement_over_20_seeds"]
                .as_f64()
                .unwrap();
            assert!(best >= floor, "{name}: agreement {best} < {floor}");
        }
    }
}

/// Every learner with parameters that keep it fast on the small set.
fn every_learner() -> Vec<LearnerSpec> {
    list_learners()
        .iter()
        .map(|info| {
            let p: Vec<(String, String)> = match info.name {
                "forest" => pairs(&[("n_estimators", "4")]),
                "vote" => pairs(&[("learners", "knn:k=5;tree:max_depth=4;forest:n_estimators=3")]),
                "stack" => pairs(&[("learners", "knn;tree:max_depth=3"), ("folds", "3")]),
                _ => vec![],
            };
            LearnerSpec::parse(info.name, &p).unwrap()
        })
        .collect()
}

#[test]
fn every_learner_round_trips_through_a_model_file() {
    let (train, test) = split(&small(), 150);
    let dir = tempfile::tempdir().unwrap();
    for spec in every_learner() {
        let model = spec.fit(&train).unwrap();
        assert_eq!(model.learner(), spec.name());
        let file = ModelFile::new(&spec, model.clone(), Scaler::None, "custom", &train, 0.5);
        let path = dir.path().join(format!("{}.model", spec.name()));
        file.save(&path).unwrap();
        let back = ModelFile::load(&path).unwrap();
        assert_eq!(back, file, "{}", spec.name());
        assert_eq!(back.learner, spec.name());
        assert_eq!(back.format_version, FORMAT_VERSION);
        assert_eq!(back.feature_names, train.feature_names);
        assert_eq!(
            LearnerSpec::parse(&back.learner, &back.params).unwrap(),
            spec
        );
        let x = test.features();
        assert_eq!(
            back.model.decision_function(x).unwrap(),
            model.decision_function(x).unwrap(),
            "{}",
            spec.name()
        );
        assert_eq!(back.model.predict(x).unwrap(), model.predict(x).unwrap());
        assert_eq!(
            back.model.predict_proba(x).unwrap(),
            model.predict_proba(x).unwrap()
        );
        // Better than chance on held-out rows.
        let acc = model
            .predict(x)
            .unwrap()
            .iter()
            .zip(test.labels())
            .filter(|(a, b)| a == b)
            .count() as f64
            / test.n_rows() as f64;
        assert!(acc > 0.6, "{}: accuracy {acc}", spec.name());
    }
}

#[test]
fn damaged_model_files_are_refused_with_the_file_named() {
    let (train, _) = split(&small(), 150);
    let spec = LearnerSpec::parse("tree", &pairs(&[("max_depth", "3")])).unwrap();
    let file = ModelFile::new(
        &spec,
        spec.fit(&train).unwrap(),
        Scaler::None,
        "custom",
        &train,
        0.0,
    );
    let bytes = file.to_bytes().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.model");
    let shown = p.display().to_string();
    let load = |b: &[u8]| {
        std::fs::write(&p, b).unwrap();
        ModelFile::load(&p).unwrap_err().to_string()
    };
    assert_eq!(
        load(&bytes[..bytes.len() - 10]),
        format!(
            "{shown}: truncated: the header announces {} payload bytes but only {} follow",
            bytes.len() - 24,
            bytes.len() - 34
        )
    );
    assert_eq!(
        load(&bytes[..12]),
        format!("{shown}: truncated: 12 bytes, shorter than the 24-byte header")
    );
    let mut tampered = bytes.clone();
    let last = tampered.len() - 1;
    tampered[last] ^= 1;
    let e = load(&tampered);
    assert!(
        e.starts_with(&format!("{shown}: checksum mismatch (stored ")),
        "{e}"
    );
    assert!(e.ends_with("the file is damaged or was modified"), "{e}");
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&2u32.to_le_bytes());
    assert_eq!(
        load(&other),
        format!(
            "{shown}: model file format version 2, but this topograsp ({}) reads version 1; \
             retrain the model with this version",
            env!("CARGO_PKG_VERSION")
        )
    );
    assert_eq!(
        load(b"+1 1:0.5\n"),
        format!(
            "{shown}: not a topograsp model file (it starts with \"+1 1:0.5\", expected \"TGMODEL\\n\")"
        )
    );
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        load(&longer),
        format!(
            "{shown}: 1 unexpected bytes after the {}-byte payload",
            bytes.len() - 24
        )
    );
    let missing = dir.path().join("none.model");
    assert!(matches!(
        ModelFile::load(&missing),
        Err(LearnError::Io { .. })
    ));
}

#[test]
fn every_learner_refuses_bad_data_with_an_error() {
    let one_class = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![1, 1]).unwrap();
    let nan = Dataset::new(vec![0.0, f64::NAN, 2.0, 3.0], 2, vec![1, -1]).unwrap();
    let inf = Dataset::new(vec![0.0, 1.0, f64::INFINITY, 3.0], 2, vec![1, -1]).unwrap();
    let empty = Dataset::new(vec![], 2, vec![]).unwrap();
    let (train, _) = split(&small(), 150);
    for spec in every_learner() {
        let n = spec.name();
        assert!(
            matches!(
                spec.fit(&one_class),
                Err(LearnError::Data(DataError::OneClass { label: 1 }))
            ),
            "{n}"
        );
        assert!(
            matches!(
                spec.fit(&nan),
                Err(LearnError::Data(DataError::NonFinite {
                    row: 0,
                    col: 1,
                    ..
                }))
            ),
            "{n}"
        );
        assert!(
            matches!(
                spec.fit(&inf),
                Err(LearnError::Data(DataError::NonFinite {
                    row: 1,
                    col: 0,
                    ..
                }))
            ),
            "{n}"
        );
        assert!(
            matches!(spec.fit(&empty), Err(LearnError::Data(DataError::Empty))),
            "{n}"
        );
        let model = spec.fit(&train).unwrap();
        let wrong = MatRef::new(&[0.0; 9], 9).unwrap();
        let e = model.predict(wrong).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the model was fitted on 10 features but got 9",
            "{n}"
        );
        assert!(model.decision_function(wrong).is_err(), "{n}");
    }
}

#[test]
fn knn_learns_xor() {
    let x = vec![
        0.0, 0.0, 0.1, 0.1, 1.0, 1.0, 0.9, 0.9, 0.0, 1.0, 0.1, 0.9, 1.0, 0.0, 0.9, 0.1,
    ];
    let y = vec![-1, -1, -1, -1, 1, 1, 1, 1];
    let data = Dataset::new(x, 2, y).unwrap();
    for alg in ["brute", "kd_tree"] {
        let m = LearnerSpec::parse("knn", &pairs(&[("algorithm", alg)]))
            .unwrap()
            .fit(&data)
            .unwrap();
        let q = MatRef::new(&[0.05, 0.05, 0.95, 0.95, 0.05, 0.95, 0.95, 0.05], 2).unwrap();
        assert_eq!(m.predict(q).unwrap(), vec![-1, -1, 1, 1], "{alg}");
    }
}

#[test]
fn ensemble_parameters_parse_and_errors_name_the_member() {
    let spec = LearnerSpec::parse(
        "vote",
        &pairs(&[("learners", " knn:k=5, weights=distance ; tree:max_depth=2 ")]),
    )
    .unwrap();
    assert_eq!(
        spec.values()[0].1,
        "knn:k=5,weights=distance,algorithm=auto;tree:criterion=gini,max_depth=2,\
         min_samples_split=2,min_samples_leaf=1,max_features=none,seed=0"
    );
    let e = LearnerSpec::parse("vote", &pairs(&[("learners", "knn:k=0")]))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "learner knn: parameter k = \"0\" is not valid (expected a whole number >= 1)"
    );
    let e = LearnerSpec::parse("stack", &pairs(&[("learners", "knn;vote")]))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "ensemble member \"vote\": members cannot be vote or stack"
    );
    let e = LearnerSpec::parse("vote", &pairs(&[("learners", "knn:k")]))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "parameter \"k\" is not of the form name=value");
    let e = LearnerSpec::parse("vote", &pairs(&[("learners", " ; ")]))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("ensemble members \" ; \": expected at least one"),
        "{e}"
    );
    let e = LearnerSpec::parse("vote", &pairs(&[("learners", "knn;tre")]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean tree?"), "{e}");
}

#[test]
fn hard_vote_of_three_is_the_majority() {
    let (train, test) = split(&small(), 150);
    let members = ["knn:k=5", "tree:max_depth=3", "forest:n_estimators=3"];
    let vote = LearnerSpec::parse("vote", &pairs(&[("learners", &members.join(";"))]))
        .unwrap()
        .fit(&train)
        .unwrap();
    let each: Vec<Vec<i8>> = members
        .iter()
        .map(|m| {
            let (name, p) = m.split_once(':').unwrap();
            let (k, v) = p.split_once('=').unwrap();
            LearnerSpec::parse(name, &pairs(&[(k, v)]))
                .unwrap()
                .fit(&train)
                .unwrap()
                .predict(test.features())
                .unwrap()
        })
        .collect();
    let got = vote.predict(test.features()).unwrap();
    for r in 0..test.n_rows() {
        let pos = each.iter().filter(|p| p[r] > 0).count();
        assert_eq!(got[r], if pos >= 2 { 1 } else { -1 });
    }
    let soft = LearnerSpec::parse(
        "vote",
        &pairs(&[("learners", "knn;tree:max_depth=3"), ("voting", "soft")]),
    )
    .unwrap()
    .fit(&train)
    .unwrap();
    assert!(soft.predict_proba(test.features()).unwrap().is_some());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn permuting_training_rows_keeps_knn_predictions(seed in 0u64..1000, k in 1usize..6) {
        use rand::seq::SliceRandom;
        use rand::SeedableRng;
        let (train, test) = split(&small(), 150);
        let mut order: Vec<usize> = (0..train.n_rows()).collect();
        order.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        let permuted = train.subset(&order);
        for alg in ["brute", "kd_tree"] {
            let spec = LearnerSpec::parse("knn", &pairs(&[("k", &k.to_string()), ("algorithm", alg)])).unwrap();
            let a = spec.fit(&train).unwrap().predict_proba(test.features()).unwrap();
            let b = spec.fit(&permuted).unwrap().predict_proba(test.features()).unwrap();
            prop_assert_eq!(a, b);
        }
    }
}

#[test]
fn a_model_file_with_a_consistent_checksum_but_broken_tree_is_refused() {
    let (train, _) = split(&small(), 150);
    let spec = LearnerSpec::parse("tree", &pairs(&[("max_depth", "2")])).unwrap();
    let model = spec.fit(&train).unwrap();
    // A crafted model: the root's left child points past the nodes.
    let mut v = serde_json::to_value(&model).unwrap();
    v["Tree"]["nodes"][0]["left"] = serde_json::json!(999);
    let broken: AnyModel = serde_json::from_value(v).unwrap();
    let file = ModelFile::new(&spec, broken, Scaler::None, "custom", &train, 0.0);
    let e = ModelFile::from_bytes(&file.to_bytes().unwrap(), std::path::Path::new("x.model"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "x.model: the tree model is inconsistent: node 0 has an invalid split or children"
    );
}
