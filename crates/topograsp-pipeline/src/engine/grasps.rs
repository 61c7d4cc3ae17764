//! Stage 6 (with `[grasp_benchmark]`): each selected run's model plans on the benchmark's
//! simulated tables and every top-k grasp is judged on the exact geometry
//! ([`topograsp_benchmark`]); the geometric heuristic runs on the same tables as the reference.
//!
//! One artifact per run (`grasps.json`), keyed by the model's key, the tables (the generator's
//! parameters, or a table folder's content hash), the planner's configuration, the gripper,
//! top-k and the benchmark's version; the heuristic's artifact by the same without a model.
//! Every run that is not cached plans in one pass over the tables, so each table is generated
//! (or read) once however many runs there are.

use topograsp_benchmark::methods::{table_heuristic_config, table_planner_config, Method};
use topograsp_benchmark::run::{run_cancellable, BenchConfig, TableSource};
use topograsp_benchmark::summary::Summary;
use topograsp_benchmark::BenchError;
use topograsp_planner::{GraspModel, ModelSource, PlannerError};

use super::*;
use crate::config::{GraspBenchmark, GraspTables};
use crate::results::GraspSuccess;

/// The benchmark's code version in every key: a new topograsp may plan or judge differently.
const BENCH_VERSION: &str = concat!("benchmark ", env!("CARGO_PKG_VERSION"));

/// A grasp artifact (`grasps.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GraspArtifact {
    method: String,
    success: GraspSuccess,
}

/// The tables of `gb`, and the key part naming them.
fn tables_of(gb: &GraspBenchmark) -> Result<(TableSource, Key)> {
    match &gb.tables {
        GraspTables::Generated { config, .. } => Ok((
            TableSource::Generated(**config),
            KeyBuilder::new("grasp-tables", 1)
                .json("generated", config)
                .finish(),
        )),
        GraspTables::Folder { dir } => {
            let source = TableSource::folder(dir)
                .map_err(|e| PipelineError::stage("grasps", dir.display().to_string(), e))?;
            Ok((source, hash_folder("grasp-tables", dir)?))
        }
    }
}

/// A run's saved model (its `model.bin`, a topograsp model file) through the planner's loader;
/// a file the cache cannot read is an I/O error on it, as every other artifact's.
fn load_model(dir: &Path, id: &str, compat: bool) -> Result<GraspModel> {
    ModelSource::File(dir.join("model.bin"))
        .load(compat)
        .map_err(|e| match e {
            PlannerError::Read { path, source } => PipelineError::io(path, source),
            e => PipelineError::stage("grasps", id.to_string(), e),
        })
}

/// Stage 6: the grasp success of each selected run (by run id) and of the heuristic.
pub(super) fn grasps_stage(
    ctx: &mut Ctx<'_>,
    gb: &GraspBenchmark,
    runs: &[RunSpec],
    model_keys: &BTreeMap<String, Vec<Key>>,
) -> Result<(BTreeMap<String, GraspSuccess>, Option<GraspSuccess>)> {
    let exp = ctx.exp;
    let (source, tables_key) = tables_of(gb)?;
    let planner = table_planner_config(
        source.config().table_size_m,
        &gb.gripper,
        gb.finger_depth_m,
        gb.top_k,
        gb.roll_step_rad,
    );
    let cfg = BenchConfig {
        top_k: gb.top_k,
        gripper: gb.gripper,
        ..BenchConfig::default()
    };
    let base = || {
        KeyBuilder::new("grasps", GRASPS_FORMAT)
            .key("tables", &tables_key)
            .json("gripper", &gb.gripper)
            .json("top_k", &gb.top_k)
            .json("finger_depth_m", &gb.finger_depth_m)
            .text("version", BENCH_VERSION)
    };
    // (item, key, method to run when not cached)
    let mut wanted: Vec<(String, Key)> = Vec::new();
    let heuristic_key = base().text("method", "heuristic").finish();
    wanted.push(("heuristic".into(), heuristic_key));
    for r in runs.iter().filter(|r| gb.selects(&r.id)) {
        let mk = &model_keys[&r.id];
        if mk.len() != 1 {
            continue; // the checker allows only protocols of one model per run
        }
        let key = base()
            .key("model", &mk[0])
            .json("planner", &planner)
            .json("haf_grasping_compat", &exp.haf_grasping_compat)
            .finish();
        wanted.push((r.id.clone(), key));
    }
    let mut found: BTreeMap<String, GraspSuccess> = BTreeMap::new();
    let mut methods = Vec::new();
    let mut pending: Vec<(String, Key, CacheStatus)> = Vec::new();
    for (position, (item, key)) in wanted.iter().enumerate() {
        if !ctx.handles(Stage::Grasps, position) {
            continue;
        }
        match ctx.find("grasps", item, key) {
            Ok(dir) => {
                let a: GraspArtifact = read_json(&dir.join("grasps.json"), "grasps")?;
                ctx.event("grasps", item, key, CacheStatus::Reused);
                found.insert(item.clone(), a.success);
            }
            Err(_) if !ctx.may_compute(Stage::Grasps, position, item) => {}
            Err(status) => {
                let method = if item == "heuristic" {
                    Method::heuristic(table_heuristic_config(&gb.gripper, gb.finger_depth_m))
                } else {
                    let mk = &model_keys[item][0];
                    let mdir = ctx.saved("models", &format!("{item} fold 1"), mk, Entry::Model)?;
                    let model = load_model(&mdir, item, exp.haf_grasping_compat)?;
                    Method::planner(item, model, planner.clone())
                        .map_err(|e| PipelineError::stage("grasps", item.clone(), e))?
                };
                methods.push(method);
                pending.push((item.clone(), key.clone(), status));
            }
        }
    }
    let n = source.len() as u64;
    ctx.progress
        .stage("grasps", if methods.is_empty() { 0 } else { n });
    if !methods.is_empty() {
        ctx.check_cancelled()?;
        let runs_text = match pending.iter().filter(|p| p.0 != "heuristic").count() {
            1 => "1 run".to_string(),
            k => format!("{k} runs"),
        };
        ctx.progress.item(&format!(
            "grasps: {runs_text} planning on {} simulated tables",
            fmt_count(n)
        ));
        let progress = ctx.progress;
        let bench = run_cancellable(&methods, &source, &cfg, &|| progress.tick(1), &|| {
            progress.cancelled()
        })
        .map_err(|e| match e {
            BenchError::Cancelled => PipelineError::Cancelled,
            e => PipelineError::stage("grasps", "the benchmark's tables", e),
        })?;
        for (i, message) in &bench.skipped {
            ctx.progress
                .warn(&format!("grasp benchmark: table {i} skipped: {message}"));
        }
        let infos: Vec<_> = methods.iter().map(|m| m.info()).collect();
        let summary = Summary::of(&bench, &infos, cfg.top_k, cfg.gripper);
        for (m, (item, key, status)) in pending.into_iter().enumerate() {
            let a = GraspArtifact {
                method: infos[m].description.clone(),
                success: GraspSuccess::of(&summary, m, &key.0),
            };
            ctx.cache.store("grasps", &key, |tmp| {
                write_json(&tmp.join("grasps.json"), &a)
            })?;
            ctx.event("grasps", &item, &key, status);
            found.insert(item, a.success);
        }
    }
    // not there when another shard owns it, or (a merge) when it is missing
    let heuristic = found.remove("heuristic");
    Ok((found, heuristic))
}
