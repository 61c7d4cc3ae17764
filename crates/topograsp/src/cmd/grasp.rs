//! `topograsp grasp`: the best grasps in a scene's point cloud.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use topograsp_cloud::read_cloud;
use topograsp_planner::picture::draw_grasps;
use topograsp_planner::{
    default_centre_m, parse_area_cm, short_number, EvalKernel, Evaluation, GraspModel, ModelSource,
    OptionNames, Planner, PlannerConfig,
};

use crate::cmd::common::vec3;

/// The modes and the haf_grasping settings they match (printed after the options).
const MODES: &str = "Modes and the haf_grasping setting each matches:
  (default)            topograsp's own planner; no haf_grasping setting (scores of the
                       model, fitted opening, its own window test, f64 arithmetic).
  --haf-grasping-compat
                       haf_grasping's action server with show_only_best_grasp = false: every
                       roll searched, the same grasp as haf_grasping (its float arithmetic,
                       feature text, window test, 6 cm opening, finger height).
  --haf-grasping-compat --haf-show-only-best-grasp
                       show_only_best_grasp = true, the haf_grasping client's default: the
                       roll loop stops after the first roll whose best vote sum is >= 119.
See docs/planner.md.";

/// Arguments of `topograsp grasp`.
///
/// Searches the cloud for two-finger grasps: for every gripper roll the cloud becomes a height
/// grid around the search centre, every 14 x 14 cm window with points near its centre is scored
/// by the model, the scores are combined over neighbouring windows, and the best distinct
/// positions are printed, best first. Exit status 0 when at least one grasp was found, 1 when
/// none is above the threshold, 2 on an error. Which haf_grasping setting each mode matches:
/// [`MODES`].
#[derive(Debug, clap::Args)]
#[command(after_help = MODES)]
pub struct GraspArgs {
    /// The scene's point cloud (PCD or PLY), in a frame with z up and the table at z = 0
    /// (e.g. the robot's).
    pub cloud: PathBuf,
    /// A topograsp model file (from `topograsp train`, or `run`/`demo`: their
    /// planner-model.tgm), or with --haf-grasping-compat a libsvm model file. Default: the
    /// model built into topograsp, the demo's planner pick (a forest on BCF, trained on the
    /// synth thesis preset; see docs/planner.md).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// For a libsvm --model: the feature definitions (e.g. haf_grasping's Features.txt or a
    /// spec such as haf,shaf).
    #[arg(long, value_name = "SPEC")]
    pub features: Option<String>,
    /// For a libsvm --model: svm-scale's range file (e.g. range21062012_allfeatures).
    #[arg(long, value_name = "FILE")]
    pub range: Option<PathBuf>,
    /// Reproduce haf_grasping's action server exactly, as with `show_only_best_grasp` false
    /// (every roll searched): its 56 x 56 grid, float32 transform and binning, float
    /// integral image, feature rules and 4-digit feature text, svm-scale's %g, vote
    /// evaluation, 0.15 m lift, window test, 6 cm opening and finger height. --model is then
    /// a libsvm model with --range and --features (e.g. Features.txt); --area in whole
    /// centimetres, --roll-step in whole degrees. JSON output adds haf_grasping's own answer
    /// (`eval` = votes - 20, `roll` in radians, `graspPoint1`, `graspPoint2`,
    /// `averagedGraspPoint`).
    #[arg(long)]
    pub haf_grasping_compat: bool,
    /// With --haf-grasping-compat: haf_grasping's `show_only_best_grasp` true (its client's
    /// default): the roll loop stops after the first roll whose best vote sum is at least 119,
    /// so a later, better roll is not searched.
    #[arg(long, requires = "haf_grasping_compat")]
    pub haf_show_only_best_grasp: bool,
    /// Search centre X,Y,Z in the cloud's frame, metres. Default: the middle of the cloud's
    /// x-y extent, at z = 0.
    #[arg(long, value_parser = vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub center: Option<[f64; 3]>,
    /// Search area XxY in centimetres: grasp centres are searched in this rectangle around
    /// the centre (haf_grasping's 32 x 44 cm "box" is 18x30 here: it subtracts a 7 cm border;
    /// whole centimetres with --haf-grasping-compat).
    #[arg(long, default_value = "18x30", value_name = "XxY")]
    pub area: String,
    /// Approach vector AX,AY,AZ (0,0,1 = straight down onto the table).
    #[arg(long, value_parser = vec3, default_value = "0,0,1", value_name = "AX,AY,AZ", allow_hyphen_values = true)]
    pub approach: [f64; 3],
    /// Roll step in degrees: rolls 0, step, ... below 180 are searched (with
    /// --haf-grasping-compat: whole degrees, haf_grasping's rolls k * step for k < 190 / step).
    #[arg(long, default_value_t = 15.0, value_name = "DEG")]
    pub roll_step: f64,
    /// Lift added to heights in the grasp frame, metres (default 0; 0.15 with
    /// --haf-grasping-compat).
    #[arg(long = "z-offset", value_name = "M", allow_hyphen_values = true)]
    pub z_offset: Option<f64>,
    /// How many distinct grasps to print at most.
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub top: usize,
    /// Smallest distance between printed grasps' centres, centimetres.
    #[arg(long, default_value_t = 2.0, value_name = "CM")]
    pub min_distance: f64,
    /// A grasp is printed only when its evaluation is above this (decision units; for
    /// --haf-grasping-compat the vote sum, at most 123).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub threshold: Option<f64>,
    /// Neighbour weights: `haf` (haf_grasping's 29 taps: centre 55, direct neighbours 4, ...),
    /// `single`, or d_row:d_col:weight triples separated by commas.
    #[arg(long, default_value = "haf", value_name = "KERNEL")]
    pub kernel: String,
    /// Combine neighbours' decision values (`scores`) or haf_grasping's +1/-1 votes (`votes`).
    /// Default: scores (votes with --haf-grasping-compat).
    #[arg(long, value_name = "HOW")]
    pub evaluation: Option<String>,
    /// A fixed gripper opening (distance between the finger points), centimetres. Default:
    /// fitted to the object, each finger half a cell beyond it (6 cm fixed with
    /// --haf-grasping-compat).
    #[arg(long, value_name = "CM")]
    pub opening: Option<f64>,
    /// The gripper's widest opening, centimetres: fitted grasps wider than this are not
    /// returned (the next best ones are). Default: no limit (a fitted opening is at most the
    /// window's 14 cm). Ignored with --opening.
    #[arg(long, value_name = "CM")]
    pub max_opening: Option<f64>,
    /// Slide each returned grasp across the closing line to the middle of the object there
    /// (fitted openings only; at most 14 cm; the object's run ends where its top jumps by more
    /// than 5 mm, at a touching neighbour): a patch model does not know where along a long
    /// object to close. On by default: on the 500 `bench` tables it raises the built-in model's
    /// success@1 from 55.2 to 72.4 %, see docs/benchmark.md. `--centre-on-object false`
    /// returns the search's windows as they are.
    #[arg(
        long,
        value_name = "BOOL",
        num_args = 0..=1,
        default_value_t = true,
        default_missing_value = "true",
        action = clap::ArgAction::Set
    )]
    pub centre_on_object: bool,
    /// Output format.
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
    /// Also draw the grasps over the scene's height map into this PNG file.
    #[arg(long, value_name = "FILE")]
    pub picture: Option<PathBuf>,
}

/// The model --model, --features, --range and --haf-grasping-compat name (the planner's rules
/// and messages, shared with the ROS nodes and the Python binding).
fn load_model(a: &GraspArgs) -> Result<GraspModel> {
    Ok(ModelSource::load_options(
        a.model.as_deref(),
        a.features.as_deref(),
        a.range.as_deref(),
        a.haf_grasping_compat,
        &OptionNames::CLI,
    )?)
}

/// The best grasp as haf_grasping's `GraspOutput` names it: `eval` is its vote sum - 20,
/// `roll` radians (its `float32`), the points as found. `null` without a grasp (haf_grasping
/// would then answer eval -20 at an arbitrary place).
fn haf_answer(grasps: &[topograsp_planner::Grasp]) -> serde_json::Value {
    let Some(g) = grasps.first() else {
        return serde_json::Value::Null;
    };
    let roll = (g.roll_deg * topograsp_cloud::frames::HAF_PI / 180.0) as f32;
    serde_json::json!({
        "eval": g.score - 20.0,
        "roll": roll,
        "graspPoint1": g.finger_points[0],
        "graspPoint2": g.finger_points[1],
        "averagedGraspPoint": g.center,
    })
}

pub fn grasp(a: GraspArgs) -> Result<ExitCode> {
    let loaded = read_cloud(&a.cloud)?;
    for w in &loaded.warnings {
        // Reader warnings already name the file and line.
        eprintln!("warning: {w}");
    }
    let points = &loaded.cloud.points;
    let model = load_model(&a)?;
    let mut cfg = if a.haf_grasping_compat {
        PlannerConfig::haf_grasping()
    } else {
        PlannerConfig::default()
    };
    cfg.area_m = parse_area_cm("--area", &a.area)?;
    cfg.haf_show_only_best_grasp = a.haf_show_only_best_grasp;
    cfg.approach = a.approach;
    if !(a.roll_step.is_finite() && a.roll_step > 0.0 && a.roll_step <= 180.0) {
        bail!(
            "--roll-step {}: expected degrees in (0, 180]",
            short_number(a.roll_step)
        );
    }
    cfg.roll_step_rad = a.roll_step.to_radians();
    if let Some(z) = a.z_offset {
        cfg.z_offset_m = z;
    }
    cfg.top_n = a.top;
    cfg.nms_distance_m = a.min_distance / 100.0;
    if let Some(t) = a.threshold {
        cfg.min_score = t;
    }
    cfg.kernel = EvalKernel::parse(&a.kernel).context("--kernel")?;
    if let Some(e) = &a.evaluation {
        cfg.evaluation = match e.as_str() {
            "scores" => Evaluation::Scores,
            "votes" => Evaluation::Votes,
            other => bail!("--evaluation {other:?}: expected scores or votes"),
        };
    }
    if let Some(o) = a.opening {
        cfg.opening_m = Some(o / 100.0);
    }
    if let Some(o) = a.max_opening {
        if !(o.is_finite() && o > 0.0) {
            bail!(
                "--max-opening {}: expected centimetres > 0",
                short_number(o)
            );
        }
        cfg.max_opening_m = Some(o / 100.0);
    }
    cfg.centre_on_object = a.centre_on_object;
    cfg.centre_m = a.center.unwrap_or_else(|| default_centre_m(points));
    let planner = Planner::new(model, cfg).context("grasp search options")?;
    let start = Instant::now();
    let found = planner
        .plan(points)
        .with_context(|| format!("searching {}", a.cloud.display()))?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "{}: {} points, model {}, {} rolls of a {n} x {n} grid, {} windows scored in {:.1} ms",
        a.cloud.display(),
        points.len(),
        planner.model().description(),
        found.rolls,
        found.windows_scored,
        seconds * 1e3,
        n = found.grid_side,
    );
    if let Some(p) = &a.picture {
        let title = format!(
            "{}: {} grasp{}",
            a.cloud
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            found.grasps.len(),
            if found.grasps.len() == 1 { "" } else { "s" }
        );
        let pic = draw_grasps(&planner, points, &found.grasps, &title);
        topograsp_io::write_bytes_atomic(p, &pic.encode_png())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let mut out = std::io::stdout().lock();
    if a.format == "json" {
        let mut v = serde_json::json!({ "grasps": found.grasps, "seconds": seconds });
        if a.haf_grasping_compat {
            v["haf_grasping"] = haf_answer(&found.grasps);
        }
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else if found.grasps.is_empty() {
        writeln!(
            out,
            "no grasp above the threshold {}",
            planner.config().min_score
        )?;
    } else {
        writeln!(
            out,
            "rank  score      center x,y,z (m)              roll  finger 1 x,y,z (m)            finger 2 x,y,z (m)"
        )?;
        for (k, g) in found.grasps.iter().enumerate() {
            let p = |v: [f64; 3]| format!("{:+.4},{:+.4},{:+.4}", v[0], v[1], v[2]);
            writeln!(
                out,
                "{:>4}  {:<9.4}  {:<28}  {:>4.0}  {:<28}  {}",
                k + 1,
                g.score,
                p(g.center),
                g.roll_deg,
                p(g.finger_points[0]),
                p(g.finger_points[1])
            )?;
        }
    }
    out.flush()?;
    Ok(if found.grasps.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
