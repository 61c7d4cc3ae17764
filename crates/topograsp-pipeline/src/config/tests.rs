//! Tests of the experiment file: defaults, every error's key, line and wording, the docs'
//! example.

use std::path::{Path, PathBuf};

use super::check::resolve;
use super::raw::TOP_KEYS;
use super::*;
use crate::error::Result;

fn parse(text: &str) -> Result<Experiment> {
    Experiment::parse(text, Path::new("/tmp/exp.toml"))
}

const MINIMAL: &str = r#"
[data]
synth = { preset = "small", seed = 3 }
[features]
sets = ["haf,shaf", "cf"]
[[learner]]
name = "knn"
params = { k = 3 }
"#;

#[test]
fn example_parses_to_the_thesis_matrix() {
    let e = parse(EXAMPLE).unwrap();
    assert_eq!(e.output, PathBuf::from("/tmp/topograsp-out"));
    assert!(e.separate_test().is_some());
    let names: Vec<_> = e.feature_sets.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["HAF", "HAF-SHAF", "CF", "DICF", "BCF", "All"]);
    let learners: Vec<_> = e.learners.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        learners,
        ["svm-linear", "svm-rbf", "sgd", "knn", "tree", "forest"]
    );
    assert!(e.augment_flips);
}

#[test]
fn minimal_file_gets_the_defaults() {
    let e = parse(MINIMAL).unwrap();
    assert_eq!(e.seed, 0);
    assert_eq!(
        (e.grid_rows, e.grid_cols, e.grid_resolution_m),
        (14, 14, 0.01)
    );
    assert_eq!(e.scale, ScaleMethod::MinMax);
    assert_eq!(e.protocol, Protocol::Separate);
    assert_eq!(
        e.test,
        Some(Source::Synth {
            preset: "small".into(),
            seed: 3,
            scenes: None,
            test_scenes: None,
            part: "test".into()
        })
    );
    assert_eq!(e.feature_sets[0].name, "HAF-SHAF");
    assert_eq!(e.feature_sets[0].spec, "haf,shaf");
    assert_eq!(
        e.learners[0].params,
        vec![("k".to_string(), "3".to_string())]
    );
}

#[test]
fn unknown_key_names_the_key_its_line_and_a_suggestion() {
    let text = MINIMAL.replace("[features]", "[grid]\nresloution_m = 0.02\n[features]");
    let e = parse(&text).unwrap_err().to_string();
    assert_eq!(
        e,
        "/tmp/exp.toml: line 5: unknown key `grid.resloution_m`; did you mean `resolution_m`?; \
         known keys in [grid]: rows, cols, resolution_m"
    );
    let e = parse(&format!("sed = 1\n{MINIMAL}"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown key `sed`; did you mean `seed`?"), "{e}");
    assert!(e.contains("line 1:"), "{e}");
}

#[test]
fn bad_values_name_the_key_and_what_is_accepted() {
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfodl\"\n");
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("bad value \"kfodl\" for key `test.protocol`; did you mean `kfold`?; expected one of separate, holdout, grouped-holdout, kfold, grouped-kfold, leave-one-chunk-out"),
        "{e}"
    );
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"holdout\"\ntest_portion = 1.5\n");
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("bad value 1.5 for key `test.test_portion`"),
        "{e}"
    );
    let text = MINIMAL.replace("\"cf\"", "\"cff\"");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("\"cff\""), "{e}");
    assert!(e.contains("did you mean `cf`?"), "{e}");
    let text = format!("scale = \"min-max\"\n{MINIMAL}");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("for key `scale`; did you mean `minmax`?"), "{e}");
    // a wrong type: toml's message with the line
    let text = MINIMAL.replace("seed = 3", "seed = \"x\"");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("line 3"), "{e}");
}

#[test]
fn kfold_uses_floor_of_one_over_p() {
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfold\"\ntest_portion = 0.3\n");
    assert_eq!(parse(&text).unwrap().protocol, Protocol::Kfold { k: 3 });
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"grouped-kfold\"\ntest_portion = 0.2\n");
    assert_eq!(
        parse(&text).unwrap().protocol,
        Protocol::GroupedKfold { k: 5 }
    );
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfold\"\ntest_portion = 0.6\n");
    assert!(parse(&text)
        .unwrap_err()
        .to_string()
        .contains("k = floor(1/p) = 1"));
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"holdout\"\n");
    assert_eq!(parse(&text).unwrap().protocol, Protocol::Holdout { p: 0.5 });
    let text = format!("{MINIMAL}\n[test]\nprotocol = \"grouped-holdout\"\ntest_portion = 0.25\n");
    assert_eq!(
        parse(&text).unwrap().protocol,
        Protocol::GroupedHoldout { p: 0.25 }
    );
}

#[test]
fn leave_one_chunk_out_is_a_protocol_of_sources_with_chunks() {
    let loco = "\n[test]\nprotocol = \"leave-one-chunk-out\"\n";
    let e = parse(&format!("{MINIMAL}{loco}")).unwrap();
    assert_eq!(e.protocol, Protocol::LeaveOneChunkOut);
    assert_eq!(
        serde_json::to_value(&e).unwrap()["protocol"],
        serde_json::json!({ "kind": "leave-one-chunk-out" })
    );
    // the other protocols serialise as before
    let e = parse(MINIMAL).unwrap();
    assert_eq!(
        serde_json::to_value(&e).unwrap()["protocol"]["kind"],
        "separate"
    );
    // a synth folder or a grid dataset: accepted here, their chunks are read by the run
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().display().to_string();
    for key in ["dataset", "grids"] {
        let text = MINIMAL.replace(
            "synth = { preset = \"small\", seed = 3 }",
            &format!("{key} = {folder:?}"),
        );
        let e = parse(&format!("{text}{loco}")).unwrap();
        assert_eq!(e.protocol, Protocol::LeaveOneChunkOut, "{key}");
    }
    // folders of clouds have no chunks: the key, its line and what is needed
    let text = MINIMAL.replace(
        "synth = { preset = \"small\", seed = 3 }",
        &format!("positive = {folder:?}\nnegative = {folder:?}"),
    );
    let e = parse(&format!("{text}{loco}")).unwrap_err().to_string();
    assert_eq!(
        e,
        "/tmp/exp.toml: line 12: protocol \"leave-one-chunk-out\" in `test.protocol` needs \
         each scene's chunk, and folders of clouds (`data.positive` + `data.negative`) have \
         none; use `data.synth`, `data.dataset` (a `topograsp synth` folder: its \
         manifest.json gives each scene's chunk 1-5) or `data.grids` (a grid dataset made by \
         `topograsp grids --dataset`, whose index.csv holds each grid's chunk), or protocol \
         \"grouped-kfold\""
    );
    // one fold per chunk: no test portion
    let e = parse(&format!("{MINIMAL}{loco}test_portion = 0.2\n"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "/tmp/exp.toml: line 12: key `test.test_portion` is not for protocol \
         \"leave-one-chunk-out\", which has one fold per chunk of the data; remove it"
    );
    // it splits [data]: no test set of its own
    let e = parse(&format!("{MINIMAL}{loco}dataset = {folder:?}\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "protocol \"leave-one-chunk-out\" splits [data]; a test set in [test] is only \
             for protocol \"separate\""
        ),
        "{e}"
    );
    // a misspelling is suggested
    let e = parse(&format!(
        "{MINIMAL}\n[test]\nprotocol = \"leave-one-chunk-ot\"\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("did you mean `leave-one-chunk-out`?"), "{e}");
}

#[test]
fn data_needs_exactly_one_source() {
    let text = MINIMAL.replace("synth = { preset = \"small\", seed = 3 }", "");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("[data] has no data source"), "{e}");
    let text = MINIMAL.replace("seed = 3 }", "seed = 3 }\ndataset = \"/tmp\"");
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("several data sources (synth, dataset)"), "{e}");
}

#[test]
fn duplicate_labels_are_refused() {
    let text = format!("{MINIMAL}\n[[learner]]\nname = \"knn\"\n");
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("two [[learner]] tables have the label \"knn\""),
        "{e}"
    );
}

#[test]
fn docs_show_the_same_example() {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/experiment.md");
    let text = std::fs::read_to_string(&doc).unwrap();
    let start = text.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + text[start..].find("```").unwrap();
    assert_eq!(
        &text[start..end],
        EXAMPLE,
        "docs/experiment.md and src/example.toml differ"
    );
}

#[test]
fn paths_are_relative_to_the_file_without_dot_components() {
    assert_eq!(
        resolve(Path::new("a/b"), Path::new(".")),
        PathBuf::from("a/b")
    );
    assert_eq!(
        resolve(Path::new("."), Path::new("./x")),
        PathBuf::from("x")
    );
    assert_eq!(resolve(Path::new("."), Path::new(".")), PathBuf::from("."));
    assert_eq!(
        resolve(Path::new("a"), Path::new("/abs/y")),
        PathBuf::from("/abs/y")
    );
}

#[test]
fn did_you_mean_picks_near_words_only() {
    assert_eq!(did_you_mean("lerner", TOP_KEYS), Some("learner"));
    assert_eq!(did_you_mean("zzzzzz", TOP_KEYS), None);
}

/// Every built-in feature set of `topograsp-features` is accepted in an experiment file, with
/// its display name (a new family's set needs nothing more here: the list is the features').
#[test]
fn every_built_in_set_name_parses_in_an_experiment_file() {
    for name in topograsp_features::set::BUILTIN_NAMES {
        let text = MINIMAL.replace("[\"haf,shaf\", \"cf\"]", &format!("[{name:?}]"));
        let e = parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(e.feature_sets[0].spec, name);
        let display = if name == "all" {
            "All".to_string()
        } else {
            name.to_ascii_uppercase()
        };
        assert_eq!(e.feature_sets[0].name, display);
    }
}

#[test]
fn data_cornell_is_a_source_with_chunks() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("cornell")).unwrap();
    let file = dir.path().join("exp.toml");
    let text = "[data]\ncornell = \"cornell\"\n[test]\nprotocol = \"leave-one-chunk-out\"\n\
                [features]\nsets = [\"cf\"]\n[[learner]]\nname = \"knn\"\n";
    let exp = Experiment::parse(text, &file).unwrap();
    assert_eq!(
        exp.data,
        Source::Cornell {
            dir: dir.path().join("cornell")
        }
    );
    assert_eq!(exp.protocol, Protocol::LeaveOneChunkOut);
    // a missing folder, and two sources at once, name the key
    let e = Experiment::parse(&text.replace("\"cornell\"\n", "\"nope\"\n"), &file)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 2: key `data.cornell`: "), "{e}");
    assert!(e.ends_with("nope is not a folder"), "{e}");
    let both = text.replace("[data]\n", "[data]\ngrids = \"cornell\"\n");
    let e = Experiment::parse(&both, &file).unwrap_err().to_string();
    assert!(
        e.contains("[data] has several data sources (grids, cornell)"),
        "{e}"
    );
    // a separate test set may be a Cornell folder too
    let sep = text.replace(
        "protocol = \"leave-one-chunk-out\"\n",
        "protocol = \"separate\"\ncornell = \"cornell\"\n",
    );
    let exp = Experiment::parse(&sep, &file).unwrap();
    assert!(matches!(exp.test, Some(Source::Cornell { .. })));
}

const GRID: &str = r#"
[data]
synth = { preset = "small", seed = 3 }
[features]
sets = ["cf", "bcf"]
[[learner]]
name = "svm-rbf"
params = { probability = false, C = [0.1, 1, 10], gamma = [0.01, 0.1] }
[[learner]]
name = "knn"
params = { k = 3 }
"#;

#[test]
fn list_parameters_expand_to_a_grid_of_named_runs_in_a_stable_order() {
    let e = parse(GRID).unwrap();
    let l = &e.learners[0];
    assert_eq!(l.params, [("probability".to_string(), "false".to_string())]);
    assert_eq!(
        l.grid,
        [
            ("C".to_string(), vec!["0.1".into(), "1".into(), "10".into()]),
            ("gamma".to_string(), vec!["0.01".into(), "0.1".into()]),
        ]
    );
    let ids: Vec<String> = e.runs().into_iter().map(|r| r.id).collect();
    let mut expected = Vec::new();
    for fs in ["CF", "BCF"] {
        for c in ["0.1", "1", "10"] {
            for g in ["0.01", "0.1"] {
                expected.push(format!("{fs}/svm-rbf[C={c},gamma={g}]"));
            }
        }
        expected.push(format!("{fs}/knn"));
    }
    assert_eq!(ids, expected);
    assert_eq!(e.runs()[1].candidates[0].params.len(), 3);
    assert_eq!(e.inner_cv, None);
    // under inner_cv: one run per (feature set, learner) choosing among the 6 sets
    let cv = parse(&format!(
        "inner_cv = {{ folds = 4, metric = \"auroc\" }}\n{GRID}"
    ))
    .unwrap();
    assert_eq!(
        cv.inner_cv,
        Some(InnerCv {
            folds: 4,
            metric: GridMetric::Auroc
        })
    );
    let runs = cv.runs();
    let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids, ["CF/svm-rbf", "CF/knn", "BCF/svm-rbf", "BCF/knn"]);
    assert_eq!(runs[0].candidates.len(), 6);
    assert_eq!(runs[0].candidates[3].name, "svm-rbf[C=1,gamma=0.1]");
    // the defaults: 3 folds, accuracy
    let d = parse(&format!("inner_cv = {{}}\n{GRID}")).unwrap();
    assert_eq!(
        d.inner_cv,
        Some(InnerCv {
            folds: 3,
            metric: GridMetric::Accuracy
        })
    );
}

#[test]
fn grid_and_inner_cv_errors_name_the_key_and_line() {
    let err = |text: &str| parse(text).unwrap_err().to_string();
    assert_eq!(
        err(&GRID.replace("C = [0.1, 1, 10]", "C = []")),
        "/tmp/exp.toml: line 8: key `learner[0].params.C` (svm-rbf) is an empty list; give at \
         least one value, e.g. [0.1, 1, 10]"
    );
    assert_eq!(
        err(&GRID.replace("C = [0.1, 1, 10]", "C = [1, 1]")),
        "/tmp/exp.toml: line 8: the list of key `learner[0].params.C` (svm-rbf) holds 1 twice"
    );
    assert_eq!(
        err(&GRID.replace("C = [0.1, 1, 10]", "C = [[1]]")),
        "/tmp/exp.toml: line 8: bad value in the list of key `learner[0].params.C` (svm-rbf): \
         expected strings, numbers or booleans"
    );
    assert_eq!(
        err(&format!("inner_cv = {{ folds = 1 }}\n{GRID}")),
        "/tmp/exp.toml: line 1: bad value 1 for key `inner_cv.folds`; expected 2..=20 inner folds"
    );
    assert_eq!(
        err(&format!("inner_cv = {{ metric = \"f2\" }}\n{GRID}")),
        "/tmp/exp.toml: line 1: bad value \"f2\" for key `inner_cv.metric`; did you mean `f1`?; \
         expected one of accuracy, f1, auroc, precision, recall"
    );
    assert_eq!(
        err(&format!("inner_cv = {{ fold = 3 }}\n{GRID}")),
        "/tmp/exp.toml: line 1: unknown key `inner_cv.fold`; did you mean `folds`?; known keys \
         in [inner_cv]: folds, metric"
    );
    assert_eq!(
        err(&format!("inner_cv = {{ folds = 3 }}\n{MINIMAL}")),
        "/tmp/exp.toml: line 1: key `inner_cv` chooses among a learner's parameter sets, but no \
         [[learner]] has a list parameter (e.g. params = { C = [0.1, 1, 10] }); remove it or add \
         a grid"
    );
    let huge = GRID.replace(
        "gamma = [0.01, 0.1]",
        &format!(
            "gamma = [{}]",
            (1..=400)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    assert_eq!(
        err(&huge),
        "/tmp/exp.toml: line 8: the grid of [[learner]] 1 (svm-rbf) has 1200 parameter sets; at \
         most 1000 are allowed"
    );
    // a grid set's name may not be another learner's label
    let clash = format!("{GRID}[[learner]]\nname = \"knn\"\nlabel = \"svm-rbf[C=1,gamma=0.1]\"\n");
    assert_eq!(
        err(&clash),
        "/tmp/exp.toml: line 14: two [[learner]] runs are named \"svm-rbf[C=1,gamma=0.1]\"; give \
         one a distinct `label`"
    );
}
