//! Tests of the results files (JSON, CSV, the summary) and of the planner pick; `sample_run`
//! serves the other results modules' tests too.

use super::*;

pub(crate) fn sample_run(fs: &str, learner: &str, acc: f64) -> RunResult {
    RunResult {
        id: format!("{fs}/{learner}"),
        feature_set: fs.into(),
        feature_spec: fs.to_ascii_lowercase(),
        n_features: 7,
        learner: learner.into(),
        label: learner.into(),
        params: vec![
            ("k".into(), "3".into()),
            ("weights".into(), "uniform".into()),
        ],
        scale: "minmax".into(),
        protocol: "separate".into(),
        n_train: 100,
        n_test: 40,
        scores: Scores {
            precision: 0.5,
            recall: 0.25,
            f1: 1.0 / 3.0,
            accuracy: acc,
            auroc: Some(0.75),
            confusion_matrix: [[20, 4], [12, 4]],
        },
        roc: vec![[0.0, 0.0], [0.25, 0.5], [1.0, 1.0]],
        folds: None,
        per_fold: vec![],
        build_seconds: 0.5,
        predict_seconds: 0.25,
        predict_per_instance_seconds: 0.25 / 40.0,
        feature_per_instance_seconds: Some(0.125 / 40.0),
        model_keys: vec!["k1".into()],
        result_key: "r1".into(),
        grasps: None,
        grid_of: None,
        inner_cv: None,
    }
}

pub(crate) fn sample() -> Results {
    Results {
        tool: "topograsp".into(),
        version: "0.1.0".into(),
        experiment: serde_json::json!({"seed": 1}),
        from: "pcd".into(),
        train: DataSize {
            instances: 100,
            positives: 40,
            negatives: 60,
            groups: 25,
            skipped: 0,
        },
        test: Some(DataSize::default()),
        runs: vec![
            sample_run("HAF", "knn", 0.6),
            sample_run("CF, \"x\"", "tree", 0.7),
        ],
        mcnemar: Some(McNemarTable {
            best: "CF/tree".into(),
            rows: vec![McNemarRow {
                other: "HAF/knn".into(),
                best_only_right: 5,
                other_only_right: 1,
                p_value: 0.21875,
            }],
        }),
        planner_pick: Some(PlannerPick {
            run: "HAF/knn".into(),
            rule: PICK_RULE.into(),
            auroc: 0.75,
            f1: 1.0 / 3.0,
            cost_per_window_seconds: 0.375 / 40.0,
            model_file: Some(PLANNER_MODEL_FILE.into()),
            f1_relaxed: false,
        }),
        stage_seconds: vec![("grids".into(), 1.0)],
        total_seconds: 2.0,
        cache: vec![CacheEvent {
            stage: "grids".into(),
            item: "train".into(),
            key: "abc".into(),
            status: CacheStatus::Computed,
        }],
        grasp_heuristic: None,
    }
}

/// A run with the given scores and costs (microseconds per instance).
fn scored(id: &str, auroc: Option<f64>, f1: f64, feature_us: f64, predict_us: f64) -> RunResult {
    let mut r = sample_run(id, "knn", 0.7);
    r.id = id.into();
    r.scores.auroc = auroc;
    r.scores.f1 = f1;
    r.feature_per_instance_seconds = Some(feature_us * 1e-6);
    r.predict_per_instance_seconds = predict_us * 1e-6;
    r
}

fn pick_id(runs: &[RunResult]) -> Option<&str> {
    planner_pick_index(runs).map(|i| runs[i].id.as_str())
}

#[test]
fn planner_pick_is_the_cheapest_run_within_both_tolerances() {
    let runs = vec![
        scored("best", Some(0.92), 0.80, 4.0, 1.0),       // 5 us
        scored("close", Some(0.915), 0.78, 1.5, 0.5),     // 2 us
        scored("auroc-out", Some(0.905), 0.80, 0.5, 0.5), // 0.015 below: out
        scored("f1-out", Some(0.92), 0.765, 0.2, 0.3),    // 0.035 below: out
    ];
    assert_eq!(pick_id(&runs), Some("close"));
    // the tolerances are inclusive: 0.01 below in AUROC and 0.03 below in F1 still count
    let mut edge = runs.clone();
    edge.push(scored("edge", Some(0.91), 0.77, 1.0, 0.5)); // 1.5 us
    assert_eq!(pick_id(&edge), Some("edge"));
    // the cost is features + prediction, not either alone
    let runs = vec![
        scored("fast-features", Some(0.9), 0.8, 0.1, 9.0), // 9.1 us
        scored("fast-predict", Some(0.9), 0.8, 9.0, 0.2),  // 9.2 us
        scored("balanced", Some(0.9), 0.8, 3.0, 3.0),      // 6 us
    ];
    assert_eq!(pick_id(&runs), Some("balanced"));
    // with one run, that run
    assert_eq!(pick_id(&runs[..1]), Some("fast-features"));
}

#[test]
fn planner_pick_relaxes_the_f1_reference_when_no_run_is_within_both() {
    let runs = vec![
        scored("ranker", Some(0.92), 0.70, 0.5, 0.5), // 0.04 below the relaxed F1
        scored("near", Some(0.915), 0.74, 1.5, 1.5),  // the relaxed F1 reference
        scored("cheap-near", Some(0.912), 0.72, 1.0, 1.0), // within 0.03 of 0.74
        scored("classifier", Some(0.85), 0.80, 0.1, 0.1), // best F1, AUROC 0.07 below
    ];
    // 0.80 is the best F1, and no run within 0.01 of 0.92 in AUROC has F1 >= 0.77
    assert_eq!(pick_id(&runs), Some("cheap-near"));
    let p = PlannerPick::of(&runs, None).unwrap();
    assert!(p.f1_relaxed);
    // one run within both: no relaxing, even when it is the dearest
    let mut both = runs.clone();
    both.push(scored("both", Some(0.911), 0.775, 9.0, 9.0));
    assert_eq!(pick_id(&both), Some("both"));
    assert!(!PlannerPick::of(&both, None).unwrap().f1_relaxed);
}

#[test]
fn planner_pick_ties_go_to_fewer_features_then_higher_auroc_then_first() {
    let mut a = scored("a", Some(0.90), 0.8, 1.0, 1.0);
    let mut b = scored("b", Some(0.905), 0.8, 1.0, 1.0);
    a.n_features = 343;
    b.n_features = 343;
    let mut c = scored("c", Some(0.90), 0.8, 1.0, 1.0);
    c.n_features = 7;
    // fewer features first, whatever the order
    assert_eq!(pick_id(&[a.clone(), b.clone(), c.clone()]), Some("c"));
    assert_eq!(pick_id(&[c.clone(), a.clone(), b.clone()]), Some("c"));
    // same features: higher AUROC
    assert_eq!(pick_id(&[a.clone(), b.clone()]), Some("b"));
    assert_eq!(pick_id(&[b.clone(), a.clone()]), Some("b"));
    // all equal: the earlier run
    let mut a2 = a.clone();
    a2.id = "a2".into();
    assert_eq!(pick_id(&[a.clone(), a2.clone()]), Some("a"));
    assert_eq!(pick_id(&[a2, a]), Some("a2"));
}

#[test]
fn planner_pick_skips_runs_without_auroc_f1_or_cost() {
    // the cheapest runs have no usable AUROC, F1 or cost; they neither win nor set the best
    let runs = vec![
        scored("nan-auroc", Some(f64::NAN), 0.99, 0.1, 0.1),
        scored("no-auroc", None, 0.99, 0.1, 0.1),
        scored("nan-f1", Some(0.99), f64::NAN, 0.1, 0.1),
        scored("slow", Some(0.80), 0.70, 5.0, 5.0),
        scored("fast", Some(0.795), 0.69, 1.0, 1.0),
    ];
    assert_eq!(pick_id(&runs), Some("fast"));
    let mut no_cost = runs.clone();
    no_cost[4].feature_per_instance_seconds = None;
    assert_eq!(pick_id(&no_cost), Some("slow"));
    no_cost[3].predict_per_instance_seconds = f64::NAN;
    assert_eq!(pick_id(&no_cost), None);
    assert_eq!(pick_id(&runs[..3]), None);
    assert_eq!(pick_id(&[]), None);
    assert_eq!(PlannerPick::of(&[], Some(PLANNER_MODEL_FILE.into())), None);
}

#[test]
fn planner_pick_record_and_summary_line() {
    let runs = vec![
        scored("All/forest", Some(0.95), 0.85, 20.0, 30.0),
        scored("BCF/forest", Some(0.945), 0.84, 0.75, 0.5),
    ];
    let p = PlannerPick::of(&runs, Some(PLANNER_MODEL_FILE.into())).unwrap();
    assert_eq!(p.run, "BCF/forest");
    assert_eq!(p.rule, PICK_RULE);
    assert_eq!((p.auroc, p.f1), (0.945, 0.84));
    assert!((p.cost_per_window_seconds - 1.25e-6).abs() < 1e-15);
    assert!(!p.f1_relaxed);
    assert_eq!(
        p.summary_line("separate"),
        "planner pick: BCF/forest (AUROC 0.945, F1 0.840, 1.2 us per window) -> planner-model.tgm"
    );
    let p = PlannerPick::of(&runs, None).unwrap();
    assert_eq!(
        p.summary_line("kfold k=2"),
        "planner pick: BCF/forest (AUROC 0.945, F1 0.840, 1.2 us per window); no model file \
         saved: kfold k=2 trains one model per fold (train one on all the data with \
         `topograsp train`)"
    );
    assert_eq!(fmt_duration(12.4e-6), "12 us");
    assert_eq!(fmt_duration(2.5e-3), "2.5 ms");
}

#[test]
fn results_without_the_pick_and_feature_costs_still_read() {
    let mut v = serde_json::to_value(sample()).unwrap();
    v.as_object_mut().unwrap().remove("planner_pick");
    for r in v["runs"].as_array_mut().unwrap() {
        r.as_object_mut()
            .unwrap()
            .remove("feature_per_instance_seconds");
    }
    let old: Results = serde_json::from_value(v).unwrap();
    assert_eq!(old.planner_pick, None);
    assert!(old
        .runs
        .iter()
        .all(|r| r.feature_per_instance_seconds.is_none()));
    let mut expected = sample();
    expected.planner_pick = None;
    for r in &mut expected.runs {
        r.feature_per_instance_seconds = None;
    }
    assert_eq!(old, expected);
    // such runs have no cost, so no pick
    assert_eq!(planner_pick_index(&old.runs), None);
}

#[test]
fn json_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("results.json");
    let r = sample();
    r.write_json(&p).unwrap();
    assert_eq!(Results::read_json(&p).unwrap(), r);
}

#[test]
fn csv_has_one_row_per_run_and_quotes_when_needed() {
    let text = sample().csv();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0].split(',').count(), 34);
    assert!(lines[0].contains(
        ",predict_per_instance_seconds,feature_per_instance_seconds,grasp_tables,\
         grasp_graspable,success_at_1,success_at_1_low,success_at_1_high,success_at_k,\
         success_at_k_low,success_at_k_high,top_k,plan_median_seconds"
    ));
    assert!(lines[1].starts_with(
        "HAF/knn,HAF,haf,7,knn,knn,k=3;weights=uniform,minmax,separate,100,40,0.5,0.25,"
    ));
    // no grasp benchmark: ten empty cells
    assert!(lines[1].ends_with(",0.6,0.75,20,4,12,4,0.5,0.25,0.00625,0.003125,,,,,,,,,,"));
    // with one: 3 of 4 at 1 (Wilson 30.1-95.4), 4 of 4 at k
    let mut r = sample();
    r.runs[0].grasps = Some(GraspSuccess {
        tables: 5,
        graspable: 4,
        top_k: 2,
        all: Rates {
            at_1: Rate::new(3, 4),
            at_k: Rate::new(4, 4),
        },
        singles: Rates {
            at_1: Rate::new(1, 1),
            at_k: Rate::new(1, 1),
        },
        clutter: Rates {
            at_1: Rate::new(2, 3),
            at_k: Rate::new(3, 3),
        },
        reasons: vec![],
        plan_median_seconds: 0.5,
        plan_p90_seconds: 0.75,
        key: "g".into(),
    });
    let text = r.csv();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let a1 = Rate::new(3, 4);
    assert!((a1.low - 0.300_6).abs() < 1e-4 && (a1.high - 0.954_4).abs() < 1e-4);
    let tail: Vec<String> = vec![
        "5".into(),
        "4".into(),
        "0.75".into(),
        a1.low.to_string(),
        a1.high.to_string(),
        "1".into(),
        Rate::new(4, 4).low.to_string(),
        Rate::new(4, 4).high.to_string(),
        "2".into(),
        "0.5".into(),
    ];
    assert_eq!(row[24..], tail[..]);
    assert!(
        lines[2].starts_with("\"CF, \"\"x\"\"/tree\",\"CF, \"\"x\"\"\""),
        "{}",
        lines[2]
    );
}

#[test]
fn summary_is_aligned_and_names_the_best() {
    let s = sample().summary_table();
    let lines: Vec<&str> = s.lines().collect();
    assert!(lines[0].starts_with("FD"));
    assert!(lines[1].chars().all(|c| c == '-'));
    assert!(lines[2].contains("0.600"));
    assert_eq!(lines[lines.len() - 2], "best run: CF/tree");
    assert_eq!(
        lines.last().unwrap(),
        &"planner pick: HAF/knn (AUROC 0.750, F1 0.333, 9.4 ms per window) -> planner-model.tgm"
    );
    // right-aligned numeric columns end at the same place
    assert_eq!(lines[2].len(), lines[3].len());
}

#[test]
fn without_timing_drops_seconds_cache_and_the_pick_only() {
    let v = serde_json::to_value(sample()).unwrap();
    let s = without_timing(v);
    let text = s.to_string();
    assert!(!text.contains("_seconds"));
    assert!(!text.contains("\"cache\""));
    assert!(!text.contains("planner_pick"));
    assert!(text.contains("\"accuracy\":0.6"));
    let mut other = sample();
    other.runs[0].build_seconds = 99.0;
    other.total_seconds = 5.0;
    other.runs[1].feature_per_instance_seconds = None;
    other.planner_pick = None;
    assert_eq!(s, without_timing(serde_json::to_value(other).unwrap()));
    let mut other = sample();
    other.runs[0].scores.accuracy = 0.61;
    assert_ne!(s, without_timing(serde_json::to_value(other).unwrap()));
}
