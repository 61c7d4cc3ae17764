//! `[grasp_benchmark]` in experiments: each run's model planning on simulated tables, judged;
//! the same numbers as the benchmark crate gives for that model, cached, and errors that name
//! the key.

use std::path::Path;

use topograsp_benchmark::methods::{table_heuristic_config, table_planner_config, Method};
use topograsp_benchmark::run::{run as bench_run, BenchConfig, TableSource};
use topograsp_benchmark::summary::Summary;
use topograsp_judge::Gripper;
use topograsp_learn::model_file::ModelFile;
use topograsp_pipeline::config::{GraspTables, DEFAULT_FINGER_DEPTH_M};
use topograsp_pipeline::engine::{run, Entry, NoProgress};
use topograsp_pipeline::results::{without_timing, CacheStatus, GraspSuccess};
use topograsp_pipeline::Experiment;
use topograsp_planner::GraspModel;
use topograsp_synth::TableConfig;

const BASE: &str = "output = \"out\"\nseed = 2\n[data]\n\
    synth = { preset = \"small\", seed = 5, scenes = 24, test_scenes = 8 }\n\
    [features]\nsets = [\"bcf\"]\n[[learner]]\nname = \"tree\"\n";

fn parse(extra: &str, dir: &Path) -> Result<Experiment, String> {
    Experiment::parse(&format!("{BASE}{extra}"), &dir.join("exp.toml")).map_err(|e| e.to_string())
}

/// The benchmark crate's own numbers for `method` on `tables` (the independent reference).
fn reference(method: Method, tables: TableConfig, top_k: usize) -> GraspSuccess {
    let cfg = BenchConfig {
        top_k,
        ..BenchConfig::default()
    };
    let r = bench_run(
        std::slice::from_ref(&method),
        &TableSource::Generated(tables),
        &cfg,
        &|| {},
    )
    .unwrap();
    GraspSuccess::of(
        &Summary::of(&r, &[method.info()], top_k, cfg.gripper),
        0,
        "",
    )
}

/// Everything but the timing and the key.
fn rates(g: &GraspSuccess) -> String {
    format!(
        "{} {} {:?} {:?} {:?} {:?}",
        g.tables, g.graspable, g.all, g.singles, g.clutter, g.reasons
    )
}

#[test]
fn each_runs_model_is_judged_on_the_tables_as_the_benchmark_judges_it_and_cached() {
    let dir = tempfile::tempdir().unwrap();
    let exp = parse(
        "[grasp_benchmark]\ntables = 6\nseed = 3\ntop_k = 2\nroll_step_deg = 45\n",
        dir.path(),
    )
    .unwrap();
    let gb = exp.grasp_benchmark.clone().unwrap();
    let GraspTables::Generated { config, .. } = &gb.tables else {
        panic!("generated tables expected");
    };
    assert_eq!((config.tables, config.seed), (6, 3));
    let r = run(&exp, Entry::Pcd, &NoProgress).unwrap();
    let got = r.runs[0].grasps.clone().expect("the run is benchmarked");
    assert_eq!((got.tables, got.top_k), (6, 2));

    // the reference: the run's model (the planner pick, the only run) through the benchmark
    let out = dir.path().join("out");
    let bytes = std::fs::read(out.join("planner-model.tgm")).unwrap();
    let model = GraspModel::from_model_file(
        ModelFile::from_bytes(&bytes, Path::new("m")).unwrap(),
        false,
    )
    .unwrap();
    let planner = table_planner_config(
        config.table_size_m,
        &Gripper::default(),
        DEFAULT_FINGER_DEPTH_M,
        2,
        45f64.to_radians(),
    );
    let method = Method::planner("model", model, planner).unwrap();
    assert_eq!(rates(&got), rates(&reference(method, **config, 2)));
    let heuristic = Method::heuristic(table_heuristic_config(
        &Gripper::default(),
        DEFAULT_FINGER_DEPTH_M,
    ));
    let h = r.grasp_heuristic.clone().unwrap();
    assert_eq!(rates(&h), rates(&reference(heuristic, **config, 2)));

    // results.csv carries the rates, the summary a column and a line
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    assert_eq!(row[col("success_at_1")], got.all.at_1.rate.to_string());
    assert_eq!(row[col("success_at_k_high")], got.all.at_k.high.to_string());
    assert_eq!(row[col("grasp_tables")], "6");
    let summary = r.summary_table();
    assert!(
        summary.lines().next().unwrap().ends_with("success@1"),
        "{summary}"
    );
    assert!(
        summary.contains(&format!(
            "grasp success@1 on 6 simulated tables ({} graspable, top-k 2); geometric heuristic ",
            got.graspable
        )),
        "{summary}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Grasp success on simulated tables</h2>"));

    // the rerun reuses both artifacts and gives the same results
    let again = run(&exp, Entry::Pcd, &NoProgress).unwrap();
    let grasps: Vec<_> = again.cache.iter().filter(|e| e.stage == "grasps").collect();
    assert_eq!(grasps.len(), 2);
    assert!(grasps.iter().all(|e| e.status == CacheStatus::Reused));
    let v =
        |r: &topograsp_pipeline::results::Results| without_timing(serde_json::to_value(r).unwrap());
    assert_eq!(v(&again), v(&r));

    // another gripper is another artifact
    let exp2 = parse(
        "[grasp_benchmark]\ntables = 6\nseed = 3\ntop_k = 2\nroll_step_deg = 45\n\
         gripper = { stroke_m = 0.08 }\n",
        dir.path(),
    )
    .unwrap();
    let third = run(&exp2, Entry::Pcd, &NoProgress).unwrap();
    assert!(third
        .cache
        .iter()
        .filter(|e| e.stage == "grasps")
        .all(|e| e.status == CacheStatus::Computed));
}

#[test]
fn grasp_benchmark_errors_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("exp.toml");
    let f = p.display();
    let at = |extra: &str| parse(extra, dir.path()).unwrap_err();
    // BASE has 8 lines, so [grasp_benchmark] is line 9 and its first key line 10
    assert_eq!(
        at("[grasp_benchmark]\ntabels = 3\n"),
        format!(
            "{f}: line 10: unknown key `grasp_benchmark.tabels`; did you mean `tables`?; known \
             keys in [grasp_benchmark]: preset, tables, seed, scenes, top_k, finger_depth_m, \
             roll_step_deg, runs, gripper"
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\ntables = 0\n"),
        format!(
            "{f}: line 10: bad value 0 for key `grasp_benchmark.tables`; expected a positive \
             number of tables (the preset has 500)"
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\npreset = \"bnech\"\n"),
        format!(
            "{f}: line 10: bad value \"bnech\" for key `grasp_benchmark.preset`; did you mean \
             `bench`?; expected one of bench"
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\ngripper = { stroke_m = -1.0 }\n"),
        format!(
            "{f}: line 10: bad value for key `grasp_benchmark.gripper.stroke_m`: -1: expected a \
             positive number of metres"
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\nruns = [\"HAF/*\"]\n"),
        format!(
            "{f}: line 10: pattern \"HAF/*\" in `grasp_benchmark.runs` matches no run; runs are \
             named FEATURE_SET/LEARNER_LABEL: BCF/tree"
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\nruns = [\"*\", \"!BCF/*\"]\n"),
        format!("{f}: line 10: `grasp_benchmark.runs` leaves out every run; select at least one")
    );
    assert_eq!(
        at("[grasp_benchmark]\nscenes = \"nowhere\"\n"),
        format!(
            "{f}: line 10: key `grasp_benchmark.scenes`: {} has no manifest.json (expected a \
             folder written by `topograsp synth --preset bench`)",
            dir.path().join("nowhere").display()
        )
    );
    assert_eq!(
        at("[grasp_benchmark]\nscenes = \".\"\ntables = 4\n"),
        format!(
            "{f}: line 11: key `grasp_benchmark.tables` is for generated tables; \
             `grasp_benchmark.scenes` reads its tables as they are: remove one of them"
        )
    );
    let kfold = BASE.replace("[features]", "[test]\nprotocol = \"kfold\"\n[features]");
    let e = Experiment::parse(&format!("{kfold}[grasp_benchmark]\n"), &p)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{f}: line 11: [grasp_benchmark] plans with each run's one model, but protocol \
             \"kfold k=2\" trains one model per fold; use protocol \"separate\", \"holdout\" or \
             \"grouped-holdout\", or remove [grasp_benchmark]"
        )
    );
    // the defaults
    let exp = parse("[grasp_benchmark]\n", dir.path()).unwrap();
    let gb = exp.grasp_benchmark.unwrap();
    assert_eq!(gb.top_k, 5);
    assert_eq!(gb.finger_depth_m, 0.025);
    assert_eq!(gb.gripper, Gripper::default());
    assert_eq!(gb.runs, ["*"]);
    assert!(
        matches!(gb.tables, GraspTables::Generated { ref config, .. } if **config == TableConfig::bench())
    );
    assert!(parse("", dir.path()).unwrap().grasp_benchmark.is_none());
}

#[test]
fn a_table_folder_gives_the_numbers_of_the_same_tables_generated() {
    let dir = tempfile::tempdir().unwrap();
    let config = TableConfig {
        tables: 3,
        seed: 4,
        ..TableConfig::bench()
    };
    topograsp_synth::table_set::generate_tables(&config, &dir.path().join("tables"), &|| {})
        .unwrap();
    let extra = "top_k = 2\nroll_step_deg = 60\nruns = [\"BCF/*\"]\n";
    let folder = parse(
        &format!("[grasp_benchmark]\nscenes = \"tables\"\n{extra}"),
        dir.path(),
    )
    .unwrap();
    assert_eq!(
        folder.grasp_benchmark.as_ref().unwrap().tables,
        GraspTables::Folder {
            dir: dir.path().join("tables")
        }
    );
    let from_folder = run(&folder, Entry::Pcd, &NoProgress).unwrap();
    let generated = parse(
        &format!("[grasp_benchmark]\ntables = 3\nseed = 4\n{extra}"),
        dir.path(),
    )
    .unwrap();
    let from_memory = run(&generated, Entry::Pcd, &NoProgress).unwrap();
    let a = from_folder.runs[0].grasps.as_ref().unwrap();
    let b = from_memory.runs[0].grasps.as_ref().unwrap();
    assert_eq!(a.tables, 3);
    assert_eq!(rates(a), rates(b));
    assert_ne!(a.key, b.key);
}
