//! `topograsp init`, `run`, `demo`: experiment files and the staged, cached experiment.
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use indicatif::ProgressBar;
use topograsp_pipeline::config::EXAMPLE;
use topograsp_pipeline::engine::{self, Entry, Progress};
use topograsp_pipeline::lock::LockWait;
use topograsp_pipeline::results::{CacheStatus, Results, PICK_RULE, PLANNER_MODEL_FILE};
use topograsp_pipeline::shard::{Shard, Stage};
use topograsp_pipeline::Experiment;

/// Arguments of `topograsp init`.
#[derive(Debug, clap::Args)]
pub struct InitArgs {
    /// Write the example experiment to FILE instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Overwrite FILE if it exists.
    #[arg(long)]
    force: bool,
}

/// What a run writes into its output folder, and the planner pick's rule (the end of
/// `run --help` and `demo --help`).
fn outputs_help() -> String {
    format!(
        "Outputs, in the output folder:
  results.json       every run's metrics, parameters and timings, the best run, the planner pick
  results.csv        one row per run
  report.html        the thesis-style table, ROC curves, bar charts, McNemar tests, the picks
  {}  the planner pick's model, for `topograsp grasp SCENE --model FILE`
                     (protocols with one model only: separate, holdout)
  state.json, cache/ every stage's artifacts, for later runs and --from

The planner pick is, {}.",
        PLANNER_MODEL_FILE, PICK_RULE
    )
}

/// Arguments of `topograsp run`.
#[derive(Debug, clap::Args)]
#[command(after_help = outputs_help())]
pub struct RunArgs {
    /// The experiment file (TOML; `topograsp init` writes a commented example).
    experiment: PathBuf,
    /// Where to start: `pcd` (from point clouds: every stage, reusing valid cached artifacts),
    /// `grids` (from the grid datasets saved by the last run; clouds are not read), `features`
    /// (from its saved feature matrices), `model` (test its saved models on the saved test set).
    #[arg(long, value_name = "STAGE", default_value = "pcd", value_parser = parse_from)]
    from: Entry,
    /// Output folder, overriding the experiment's `output`.
    #[arg(short, long, value_name = "DIR")]
    output: Option<PathBuf>,
    /// When another run is using the output folder (it holds `<output>/run.lock`), wait for
    /// it to finish instead of refusing.
    #[arg(long)]
    wait: bool,
    /// Progress on stderr: `auto` (bars on a terminal, nothing otherwise) or `plain` (one line
    /// per stage, work item and end of stage, for logs and scripts).
    #[arg(long, value_name = "STYLE", default_value = "auto", value_parser = ["auto", "plain"])]
    progress: String,
    /// Run one stage only, for a sharded run: `data` (synth generation), `grids`, `features`,
    /// `models` or `grasps`, with `--shard K/N` (default 1/1, the whole stage). The stages before
    /// it must be complete in the output folder's cache. Its artifacts go into that cache as a
    /// whole run makes them; the shard's report goes to `<output>/shards/STAGE-KofN.json`.
    /// Shards of one stage may run at once (on machines sharing the folder); run `--merge`
    /// when every stage's shards are done. See "Sharding" in the README.
    #[arg(long, value_name = "STAGE", value_parser = parse_stage, conflicts_with_all = ["merge", "from"])]
    stage: Option<Stage>,
    /// With --stage: compute the stage's units that shard K of N owns (round robin over the
    /// stage's unit order: units K-1, K-1+N, ...; K = 1..=N). Re-running a shard reuses what it
    /// had finished.
    #[arg(long, value_name = "K/N", requires = "stage", value_parser = super::common::parse_shard)]
    shard: Option<Shard>,
    /// Assemble the shards: the whole run with every stage's artifacts already cached (none is
    /// computed; only the results), writing results.json, results.csv and report.html as one
    /// `topograsp run` does. Fails naming the missing units and the shard that did not finish.
    #[arg(long, conflicts_with = "from")]
    merge: bool,
}

fn parse_stage(s: &str) -> std::result::Result<Stage, String> {
    s.parse::<Stage>().map_err(|e| e.to_string())
}

/// Arguments of `topograsp demo`.
#[derive(Debug, clap::Args)]
#[command(after_help = outputs_help())]
pub struct DemoArgs {
    /// Output folder (the generated data, cache, results, report.html and planner-model.tgm).
    #[arg(short, long, value_name = "DIR", default_value = "topograsp-demo")]
    output: PathBuf,
    /// The same matrix on the `small` preset (a few hundred scenes; seconds, not minutes).
    #[arg(long)]
    quick: bool,
}

fn parse_from(s: &str) -> std::result::Result<Entry, String> {
    Entry::parse(s).ok_or_else(|| format!("{s:?} is not one of pcd, grids, features, model"))
}

pub fn init(a: InitArgs) -> Result<ExitCode> {
    match a.output {
        None => {
            std::io::stdout().write_all(EXAMPLE.as_bytes())?;
        }
        Some(p) => {
            if p.exists() && !a.force {
                bail!("{} exists; use --force to overwrite it", p.display());
            }
            topograsp_io::write_bytes_atomic(&p, EXAMPLE.as_bytes())
                .with_context(|| format!("cannot write {}", p.display()))?;
            eprintln!(
                "wrote {}; edit it, then: topograsp run {}",
                p.display(),
                p.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Progress bars on stderr, one per stage (hidden when stderr is not a terminal), or with
/// `plain`, one line per stage start (`stage: grids train (40)`), item (`  grids train: 4 / 40
/// clouds`) and stage end (`stage done`).
struct Bars {
    bar: Mutex<Option<ProgressBar>>,
    plain: bool,
}

impl Progress for Bars {
    fn stage(&self, name: &str, total: u64) {
        if self.plain {
            eprintln!("stage: {name} ({total})");
            return;
        }
        let mut b = self.bar.lock().expect("bar lock");
        if let Some(old) = b.take() {
            old.finish_and_clear();
        }
        *b = Some(super::common::progress(total, name));
    }
    fn item(&self, text: &str) {
        if self.plain {
            eprintln!("  {text}");
        }
    }
    fn tick(&self, n: u64) {
        if let Some(b) = self.bar.lock().expect("bar lock").as_ref() {
            b.inc(n);
        }
    }
    fn stage_done(&self) {
        if self.plain {
            eprintln!("stage done");
        }
        if let Some(b) = self.bar.lock().expect("bar lock").take() {
            b.finish_and_clear();
        }
    }
    fn warn(&self, message: &str) {
        match self.bar.lock().expect("bar lock").as_ref() {
            Some(b) => b.suspend(|| eprintln!("warning: {message}")),
            None => eprintln!("warning: {message}"),
        }
    }
}

/// How `execute` runs: waiting for the output folder's lock or not, plain progress lines or not.
#[derive(Debug, Clone, Copy, Default)]
struct Style {
    wait: bool,
    plain: bool,
}

fn execute(exp: &Experiment, from: Entry, style: Style) -> Result<ExitCode> {
    let bars = Bars {
        bar: Mutex::new(None),
        plain: style.plain,
    };
    let wait = if style.wait {
        LockWait::Wait
    } else {
        LockWait::Refuse
    };
    let results = engine::run_with_lock(exp, from, &bars, wait)?;
    print_results(exp, &results)
}

/// `run --stage STAGE --shard K/N`: one shard of one stage; a line saying what it did.
fn execute_shard(exp: &Experiment, stage: Stage, shard: Shard, style: Style) -> Result<ExitCode> {
    let bars = Bars {
        bar: Mutex::new(None),
        plain: style.plain,
    };
    let report = engine::run_stage_shard(exp, &exp.output, stage, shard, &bars)?;
    let units = match report.units.len() {
        1 => "1 unit".to_string(),
        n => format!("{n} units"),
    };
    println!(
        "shard {shard} of stage {stage}: {units} ({} computed, {} reused) in {}",
        report.computed(),
        report.reused(),
        exp.output.join("cache").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `run --merge`: the results of the shards.
fn execute_merge(exp: &Experiment, style: Style) -> Result<ExitCode> {
    let bars = Bars {
        bar: Mutex::new(None),
        plain: style.plain,
    };
    let results = if style.wait {
        let lock = topograsp_pipeline::lock::RunLock::acquire(
            &exp.output,
            LockWait::Wait,
            &|line| bars.warn(line),
            &|| false,
        )?;
        engine::merge_holding(exp, &exp.output, &bars, &lock)?
    } else {
        engine::merge(exp, &exp.output, &bars)?
    };
    print_results(exp, &results)
}

/// The summary of a finished run (or merge) on stdout, the cache summary on stderr; exit 1
/// when input files were skipped.
fn print_results(exp: &Experiment, results: &Results) -> Result<ExitCode> {
    print_cache_summary(results);
    let mut out = std::io::stdout().lock();
    out.write_all(results.summary_table().as_bytes())?;
    let dir = &exp.output;
    writeln!(out, "report:  {}", dir.join("report.html").display())?;
    writeln!(out, "results: {}", dir.join("results.json").display())?;
    writeln!(out, "         {}", dir.join("results.csv").display())?;
    if let Some(f) = results
        .planner_pick
        .as_ref()
        .and_then(|p| p.model_file.as_ref())
    {
        let p = dir.join(f);
        writeln!(
            out,
            "model:   {} (the planner pick; topograsp grasp SCENE --model {})",
            p.display(),
            p.display()
        )?;
    }
    let skipped = results.train.skipped + results.test.as_ref().map_or(0, |t| t.skipped);
    if skipped > 0 {
        eprintln!(
            "{skipped} input file(s) could not be read and were skipped (see the warnings above)"
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// One stderr line per stage: how many artifacts were reused, computed, recomputed or loaded.
fn print_cache_summary(r: &Results) {
    let mut stages: Vec<&str> = Vec::new();
    for e in &r.cache {
        if !stages.contains(&e.stage.as_str()) {
            stages.push(&e.stage);
        }
    }
    for s in stages {
        let parts: Vec<String> = [
            CacheStatus::Reused,
            CacheStatus::Computed,
            CacheStatus::Recomputed,
            CacheStatus::Loaded,
        ]
        .iter()
        .filter_map(|st| {
            let n = r
                .cache
                .iter()
                .filter(|e| e.stage == s && e.status == *st)
                .count();
            (n > 0).then(|| format!("{n} {}", st.as_str()))
        })
        .collect();
        eprintln!("{s:>9}: {}", parts.join(", "));
    }
    eprintln!("{:>9}: {:.1} s", "total", r.total_seconds);
}

pub fn run(a: RunArgs) -> Result<ExitCode> {
    let mut exp = Experiment::read(&a.experiment)?;
    if let Some(o) = a.output {
        exp.output = o;
    }
    let style = Style {
        wait: a.wait,
        plain: a.progress == "plain",
    };
    if let Some(stage) = a.stage {
        return execute_shard(&exp, stage, a.shard.unwrap_or(Shard::WHOLE), style);
    }
    if a.merge {
        return execute_merge(&exp, style);
    }
    execute(&exp, a.from, style)
}

/// Tables of the demo's grasp benchmark (`--quick`: [`DEMO_QUICK_TABLES`]).
pub const DEMO_TABLES: usize = 40;
/// Tables of `demo --quick`'s grasp benchmark.
pub const DEMO_QUICK_TABLES: usize = 4;

/// The demo's `[grasp_benchmark]`: a modest number of `bench` tables, and the runs whose
/// models a planner can afford (the RBF SVMs and the k-NNs on HAF cost 60-250 us a window,
/// ~20,000 windows a table: seconds per table; `--quick` keeps the 7-attribute sets only).
fn demo_grasp_benchmark(quick: bool) -> String {
    let (tables, runs) = if quick {
        (DEMO_QUICK_TABLES, "\"CF/*\", \"BCF/*\", \"!*/svm-rbf\"")
    } else {
        (
            DEMO_TABLES,
            "\"*\", \"!*/svm-rbf\", \"!HAF*/knn\", \"!All/knn\"",
        )
    };
    format!(
        "\n# The demo's grasp benchmark: each run's model plans on {tables} simulated tables, judged\n\
         # on the exact geometry (see the commented [grasp_benchmark] above).\n\
         [grasp_benchmark]\ntables = {tables}\nseed = 0\ntop_k = 5\nruns = [{runs}]\n"
    )
}

/// The demo's experiment: the thesis's matrix on a synth preset, output in the file's folder,
/// with a grasp benchmark on a few simulated tables.
pub fn demo_experiment(quick: bool) -> String {
    let preset = if quick { "small" } else { "thesis" };
    let body = EXAMPLE
        .replace(
            "synth = { preset = \"small\", seed = 7 }",
            &format!("synth = {{ preset = \"{preset}\", seed = 7 }}"),
        )
        .replace("output = \"topograsp-out\"", "output = \".\"");
    format!(
        "# Written by `topograsp demo{}`; rerun with `topograsp run <this file>`.\n{body}{}",
        if quick { " --quick" } else { "" },
        demo_grasp_benchmark(quick)
    )
}

pub fn demo(a: DemoArgs) -> Result<ExitCode> {
    let dir = a.output;
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let file = dir.join("experiment.toml");
    let text = demo_experiment(a.quick);
    topograsp_io::write_bytes_atomic(&file, text.as_bytes())
        .with_context(|| format!("cannot write {}", file.display()))?;
    eprintln!(
        "demo: the thesis's matrix (6 feature sets x 6 learners) on the {} preset, and grasp \
         success on {} simulated tables, in {}",
        if a.quick { "small" } else { "thesis" },
        if a.quick {
            DEMO_QUICK_TABLES
        } else {
            DEMO_TABLES
        },
        dir.display()
    );
    let exp = Experiment::read(&file)?;
    let code = execute(&exp, Entry::Pcd, Style::default())?;
    eprintln!(
        "open {} in a browser",
        Path::new(&dir).join("report.html").display()
    );
    Ok(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demos_grasp_benchmark_leaves_out_the_runs_too_slow_to_plan_with() {
        for (quick, tables, selected) in [(false, DEMO_TABLES, 27), (true, DEMO_QUICK_TABLES, 10)] {
            let exp =
                Experiment::parse(&demo_experiment(quick), Path::new("d/experiment.toml")).unwrap();
            let gb = exp.grasp_benchmark.expect("the demo benchmarks grasps");
            let ids: Vec<String> = exp
                .feature_sets
                .iter()
                .flat_map(|s| {
                    exp.learners
                        .iter()
                        .map(move |l| format!("{}/{}", s.name, l.label))
                })
                .collect();
            let chosen: Vec<&String> = ids.iter().filter(|id| gb.selects(id)).collect();
            assert_eq!(chosen.len(), selected, "quick {quick}: {chosen:?}");
            assert!(chosen.iter().all(|id| !id.ends_with("/svm-rbf")));
            assert!(chosen.iter().any(|id| *id == "CF/knn"), "quick {quick}");
            assert!(!chosen.iter().any(|id| *id == "HAF-SHAF/knn"));
            match gb.tables {
                topograsp_pipeline::config::GraspTables::Generated { config, .. } => {
                    assert_eq!((config.tables, config.seed), (tables, 0));
                }
                other => panic!("{other:?}"),
            }
        }
    }
}
