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
