//! `topograsp`: learn where to grasp unknown objects from the topography of a point cloud.
//!
//! One exit path: `main` -> [`run`] -> `Result<ExitCode>`. Exit status 0 = success, 1 = a
//! requested check failed or some inputs of a batch were skipped, 2 = an error (its cause chain
//! is printed to stderr). A closed stdout (e.g. `| head`) is not an error.

mod cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Learn where to grasp unknown objects from the topography of a point cloud.
///
/// A depth camera's point cloud becomes height grids (1 cm cells, highest point per cell),
/// grids become features (HAF, SHAF, CF, DICF, BCF), and a classifier decides whether the centre
/// of a 14 x 14 cm patch is a good place to close a two-finger gripper. Start with
/// `topograsp demo`.
#[derive(Debug, Parser)]
#[command(name = "topograsp", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build one height grid of a point cloud (PCD or PLY) in the grasp frame.
    Grid(cmd::grid::GridArgs),
    /// Build a labelled grid dataset from folders of point clouds (or a synth dataset).
    Grids(cmd::grid::GridsArgs),
    /// Import rectangle-labelled images (the Cornell grasping dataset, or any cloud + grasp
    /// rectangles in pixels) as a grid dataset.
    #[command(subcommand)]
    Import(cmd::import::ImportCommand),
    /// Draw a height grid or a cloud's top view as a PNG with a colour scale.
    Show(cmd::grid::ShowArgs),
    /// Extract features from grids, or generate HAF definitions.
    #[command(subcommand)]
    Features(cmd::features::FeaturesCommand),
    /// Generate a simulated, labelled depth-camera dataset.
    Synth(cmd::synth::SynthArgs),
    /// List the learners with their parameters, defaults and meanings.
    Learners(cmd::learners::LearnersArgs),
    /// Train a model on a feature file.
    Train(cmd::eval::TrainArgs),
    /// Evaluate a model on a labelled feature file.
    Evaluate(cmd::eval::EvaluateArgs),
    /// Cross-validate a learner on a feature file.
    Cv(cmd::eval::CvArgs),
    /// Compare two models on one test set (McNemar's exact test).
    Compare(cmd::eval::CompareArgs),
    /// Predict labels and scores for every instance of a feature file.
    Predict(cmd::eval::PredictArgs),
    /// Assemble the outputs of `synth`, `grids` or `features extract` run with `--shard K/N`.
    Merge(cmd::merge::MergeArgs),
    /// Write a commented experiment file to start from.
    Init(cmd::run::InitArgs),
    /// Run an experiment file: grids, features, models, results and a report.
    Run(cmd::run::RunArgs),
    /// Generate the thesis dataset and run the thesis's whole experiment matrix.
    Demo(cmd::run::DemoArgs),
    /// Find the best grasps in a scene's point cloud.
    Grasp(cmd::grasp::GraspArgs),
    /// Serve the Grasp Evaluator, a local web page for experiments and grasps.
    ///
    /// The thesis's four modes (from PCD files, height grids, feature vectors, testing a saved
    /// model) plus simulated data and experiment files, a learner panel generated from
    /// `topograsp learners`, live progress, a result board with the report's plots, and a grasp
    /// page. Everything is compiled into topograsp; nothing is fetched from the internet. The URL
    /// goes alone to stdout; Ctrl-C stops (runs going on are cancelled, their finished stages
    /// cached). From another machine, forward the port: `ssh -L 8765:localhost:8765 HOST`, then
    /// open http://localhost:8765/ there. The API and safety rules: docs/serve.md.
    Serve(cmd::serve::ServeArgs),
    /// Benchmarks: `bench grasps`, the grasp-success benchmark on simulated tables.
    #[command(subcommand)]
    Bench(cmd::bench::BenchCommand),
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Grid(a) => cmd::grid::grid(a),
        Command::Grids(a) => cmd::grid::grids(a),
        Command::Import(c) => cmd::import::import(c),
        Command::Show(a) => cmd::grid::show(a),
        Command::Features(c) => cmd::features::features(c),
        Command::Synth(a) => cmd::synth::synth(a),
        Command::Learners(a) => cmd::learners::learners(a),
        Command::Train(a) => cmd::eval::train(a),
        Command::Evaluate(a) => cmd::eval::evaluate(a),
        Command::Cv(a) => cmd::eval::cv(a),
        Command::Compare(a) => cmd::eval::compare(a),
        Command::Predict(a) => cmd::eval::predict(a),
        Command::Merge(a) => cmd::merge::merge(a),
        Command::Init(a) => cmd::run::init(a),
        Command::Run(a) => cmd::run::run(a),
        Command::Demo(a) => cmd::run::demo(a),
        Command::Grasp(a) => cmd::grasp::grasp(a),
        Command::Serve(a) => cmd::serve::serve(a),
        Command::Bench(c) => cmd::bench::bench(c),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(err) => {
            if cmd::common::is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {err}");
            for cause in cmd::common::causes_to_print(&err) {
                eprintln!("  caused by: {cause}");
            }
            // a full disk deep in a stage's chain says what to do, once
            if cmd::common::is_disk_full(&err)
                && !err
                    .chain()
                    .any(|c| c.to_string().contains("the disk is full"))
            {
                eprintln!(
                    "  the disk is full: free some space and run the command again (a run keeps \
                     every finished artifact and resumes there)"
                );
            }
            ExitCode::from(2)
        }
    }
}
