//! `topograsp bench ...`: benchmarks that print figures; `bench grasps` is the end-to-end
//! grasp-success benchmark on simulated tables.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_benchmark::methods::{table_heuristic_config, table_planner_config, Method};
use topograsp_benchmark::picture::{draw_failure, failure_sample, PX_PER_M};
use topograsp_benchmark::run::{run, BenchConfig, TableSource};
use topograsp_benchmark::summary::Summary;
use topograsp_planner::{short_number, EvalKernel, Evaluation, ModelSource, PlannerConfig};

use crate::cmd::common::progress;
use crate::cmd::judge::{judge_cmd, GripperArgs, JudgeArgs};
use crate::cmd::synth::TableArgs;

/// Benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// Does the grasp succeed? The planner and three baselines on simulated tables, every
    /// grasp judged on the exact geometry.
    ///
    /// Generates the `bench` preset's tables in memory (or reads a folder from `topograsp synth
    /// --preset bench`), moves each cloud into the table frame with its camera pose, and runs
    /// each method on it: `model` (the planner with --model, the built-in BCF forest by default,
    /// scores evaluation), `haf-votes` (haf_grasping's approach: the built-in HAF+SHAF linear SVM
    /// with vote counting, the same search), `heuristic` (the highest object blob closed across
    /// its narrowest extent) and `random` (a random non-empty window and roll). Every method
    /// searches the whole table, limits openings to the gripper's stroke and puts the fingertips
    /// --finger-depth below the local top.
    ///
    /// The judge then decides each of the top-k grasps on the exact geometry: approach collision
    /// (fingers and palm coming down), closing (both fingers first touch the same object, no
    /// wider than the stroke, at least --min-depth of overlap), stability (closing forces inside
    /// the friction cones, centre of mass within --com-tolerance of the closing line). Rates are
    /// over the tables where the judge's oracle finds a grasp; tables without one count as
    /// "abstained" when a method returns nothing. See docs/benchmark.md.
    ///
    /// Prints success@1 and success@k with 95 % Wilson intervals, per layout (single, spread,
    /// touching, heap), per object kind, the top-1 failure reasons, ungraspable tables and the
    /// planning time per table (median and 90th percentile, wall clock, release builds only make
    /// sense). Exit status 0, 1 when some table files could not be read (they are listed), 2 on
    /// an error.
    Grasps(Box<GraspsArgs>),
    /// Judge given grasps on one table of a `synth --preset bench` folder, on its exact
    /// geometry: success or the first failed rule.
    ///
    /// Judges grasps on one table of a folder written by `topograsp synth --preset bench`, on its
    /// exact geometry: the verdict (success or the first failed rule: approach_collision,
    /// table_collision, on_table, on_nothing, two_objects, too_wide, shallow, not_antipodal,
    /// off_centre) with what the judge measured (object, contacts, width, depth, centre-of-mass
    /// offset). Grasps are in the table frame (metres): --fingers X1,Y1,Z1,X2,Y2,Z2 (the fingers'
    /// inner faces on the closing line, at the fingertips' height), or --grasps FILE with the JSON
    /// of `topograsp grasp --format json` run on the table's cloud in the table frame. Exit status
    /// 0 when every grasp holds, 1 when one fails, 2 on an error.
    Judge(JudgeArgs),
}

/// Arguments of `topograsp bench grasps` (its help is on [`BenchCommand::Grasps`]).
#[derive(Debug, clap::Args)]
pub struct GraspsArgs {
    /// A table folder from `topograsp synth --preset bench` (default: generate the tables in
    /// memory with the options below).
    #[arg(long, value_name = "DIR")]
    pub scenes: Option<PathBuf>,
    /// Seed of the generated tables (and of the random baseline and the picture sample).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Generated tables.
    #[command(flatten)]
    pub table: TableArgs,
    /// The planner's model (a topograsp model file from `train`, `run` or `demo`). Default:
    /// the built-in model (the demo's planner pick).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// The model's evaluation: `scores` (the planner's default) or haf_grasping's `votes`.
    #[arg(long, default_value = "scores", value_parser = ["scores", "votes"])]
    pub evaluation: String,
    /// The planner's neighbour weights: `haf`, `single`, or d_row:d_col:weight triples
    /// (as `topograsp grasp --kernel`; every planner method).
    #[arg(long, default_value = "haf", value_name = "KERNEL")]
    pub kernel: String,
    /// The planner's roll step, degrees (every planner method).
    #[arg(long, default_value_t = 15.0, value_name = "DEG")]
    pub roll_step: f64,
    /// The model's threshold: grasps are returned only when their evaluation is above this
    /// (decision units; the vote sum with --evaluation votes).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "T",
        allow_hyphen_values = true
    )]
    pub threshold: f64,
    /// Grasps judged per method and table (success@k).
    #[arg(long, default_value_t = 5, value_name = "K")]
    pub top_k: usize,
    /// The methods besides `model`: a comma list of haf-votes, heuristic, random,
    /// model-uncentred (`model` without the planner's centring refit, `topograsp grasp
    /// --centre-on-object false`), or `none`.
    #[arg(
        long,
        default_value = "haf-votes,heuristic,random",
        value_name = "LIST"
    )]
    pub baselines: String,
    /// Fingertips this far below the local top of the object, cm (every method).
    #[arg(long, default_value_t = 2.5, value_name = "CM")]
    pub finger_depth: f64,
    /// The judge's gripper.
    #[command(flatten)]
    pub gripper: GripperArgs,
    /// Output format.
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
    /// Draw a sample of each method's failures into this folder
    /// (METHOD-table_NNNNN-REASON.png: the table's height map, the true object outlines in
    /// white, the top-1 grasp in red, the others in cyan).
    #[arg(long, value_name = "DIR")]
    pub pictures: Option<PathBuf>,
    /// Failures drawn per method.
    #[arg(long, default_value_t = 6, value_name = "N")]
    pub pictures_per_method: usize,
    /// Also write every table's results to this JSON file: per table its index, layout,
    /// object count, whether the oracle finds a grasp, and per method (in the order of
    /// `methods`) the grasps, their verdicts and the time; then the skipped tables.
    #[arg(long, value_name = "FILE")]
    pub details: Option<PathBuf>,
}

/// The first line of /proc/loadavg, if there is one.
fn load_average() -> Option<String> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    Some(
        text.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" "),
    )
}

fn grasps(a: GraspsArgs) -> Result<ExitCode> {
    let gripper = a.gripper.gripper()?;
    if a.top_k == 0 {
        bail!("--top-k 0: expected at least 1");
    }
    if !(a.finger_depth.is_finite() && a.finger_depth >= 0.0) {
        bail!(
            "--finger-depth {}: expected centimetres >= 0",
            short_number(a.finger_depth)
        );
    }
    let source = match &a.scenes {
        Some(dir) => {
            if a.table.any() {
                bail!(
                    "--scenes reads its tables as they are: drop --tables, --objects, \
                     --layouts, --too-wide-fraction and --flat-fraction"
                );
            }
            TableSource::folder(dir).with_context(|| format!("table folder {}", dir.display()))?
        }
        None => {
            let cfg = a.table.config(a.seed)?;
            cfg.validate()?;
            TableSource::Generated(cfg)
        }
    };
    if source.is_empty() {
        bail!("no tables to benchmark");
    }
    let size = source.config().table_size_m;
    if !(a.roll_step.is_finite() && a.roll_step > 0.0 && a.roll_step <= 180.0) {
        bail!(
            "--roll-step {}: expected degrees in (0, 180]",
            short_number(a.roll_step)
        );
    }
    let planner_cfg = PlannerConfig {
        kernel: EvalKernel::parse(&a.kernel).context("--kernel")?,
        ..table_planner_config(
            size,
            &gripper,
            a.finger_depth / 100.0,
            a.top_k,
            a.roll_step.to_radians(),
        )
    };
    let model_cfg = PlannerConfig {
        evaluation: if a.evaluation == "votes" {
            Evaluation::Votes
        } else {
            Evaluation::Scores
        },
        min_score: a.threshold,
        ..planner_cfg.clone()
    };
    // A topograsp model file only: the benchmark's planner has no libsvm options.
    let model = match &a.model {
        Some(path) => ModelSource::File(path.clone()),
        None => ModelSource::BuiltIn,
    }
    .load(false)?;
    let mut methods = vec![Method::planner("model", model.clone(), model_cfg.clone())?];
    for name in a
        .baselines
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        match name {
            "none" => {}
            "haf-votes" => methods.push(Method::haf_votes(&planner_cfg)?),
            "heuristic" => methods.push(Method::heuristic(table_heuristic_config(
                &gripper,
                a.finger_depth / 100.0,
            ))),
            "random" => methods.push(Method::random(&planner_cfg, a.seed)?),
            "model-uncentred" => methods.push(Method::planner(
                "model-uncentred",
                model.clone(),
                PlannerConfig {
                    centre_on_object: false,
                    ..model_cfg.clone()
                },
            )?),
            other => bail!(
                "--baselines: unknown method {other:?}; expected haf-votes, heuristic, random, \
                 model-uncentred or none"
            ),
        }
    }
    let cfg = BenchConfig {
        top_k: a.top_k,
        gripper,
        ..BenchConfig::default()
    };
    let load_before = load_average();
    let bar = progress(source.len() as u64, "tables");
    let started = std::time::Instant::now();
    let result = run(&methods, &source, &cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let load_after = load_average();
    let infos: Vec<_> = methods.iter().map(|m| m.info()).collect();
    let summary = Summary::of(&result, &infos, cfg.top_k, cfg.gripper);
    eprintln!(
        "{} tables, {} methods in {:.1} s (load average before {}, after {})",
        result.tables.len(),
        methods.len(),
        started.elapsed().as_secs_f64(),
        load_before.as_deref().unwrap_or("?"),
        load_after.as_deref().unwrap_or("?")
    );
    for (i, message) in &result.skipped {
        eprintln!("skipped table {i}: {message}");
    }
    if result.tables.is_empty() {
        // every table skipped: nothing was measured, which is an error, not a partial batch
        let what = a.scenes.as_ref().map_or_else(
            || "the generated tables".to_string(),
            |d| d.display().to_string(),
        );
        bail!(
            "{what}: none of its {} tables could be read (each is named above); nothing was \
             benchmarked",
            result.skipped.len()
        );
    }
    if let Some(dir) = &a.pictures {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut written = 0;
        for (m, method) in methods.iter().enumerate() {
            for k in failure_sample(&result, m, a.pictures_per_method, a.seed) {
                let t = &result.tables[k];
                let input = source.load(t.position)?;
                let attempt = &t.attempts[m];
                let pic = draw_failure(
                    &input.points_in_table,
                    &input.scene,
                    &attempt.grasps,
                    &gripper,
                    size,
                    PX_PER_M,
                );
                let reason = attempt.top1().map_or("no_grasp", |o| o.as_str());
                let path = dir.join(format!("{}-table_{:05}-{reason}.png", method.name, t.index));
                topograsp_io::write_bytes_atomic(&path, &pic.encode_png())
                    .with_context(|| format!("writing {}", path.display()))?;
                written += 1;
            }
        }
        eprintln!("{written} failure pictures in {}", dir.display());
    }
    if let Some(path) = &a.details {
        topograsp_io::write_atomic(path, |w| {
            let v = serde_json::json!({ "methods": infos, "run": result });
            serde_json::to_writer(&mut *w, &v).map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })
        .with_context(|| format!("writing {}", path.display()))?;
    }
    let mut out = std::io::stdout().lock();
    if a.format == "json" {
        let v = serde_json::json!({
            "summary": summary,
            "planner": model_cfg,
            "tables": source.config(),
            "load_average": { "before": load_before, "after": load_after },
        });
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        write!(out, "{summary}")?;
    }
    out.flush()?;
    Ok(if result.skipped.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Runs a `bench` subcommand.
pub fn bench(c: BenchCommand) -> Result<ExitCode> {
    match c {
        BenchCommand::Grasps(a) => grasps(*a),
        BenchCommand::Judge(a) => judge_cmd(a),
    }
}
