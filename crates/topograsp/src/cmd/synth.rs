//! `topograsp synth`: a simulated, labelled depth-camera dataset.
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_synth::label::Cause;
use topograsp_synth::{Preset, SynthConfig};

use crate::cmd::common::{parse_floats, progress};

/// The starting parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// 2,869 training scenes (11,476 instances once flipped) + 560 test scenes (2,240), ~64 % failures.
    Thesis,
    /// 300 training + 100 test scenes, for quick runs and tests.
    Small,
}

/// How the summary is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SummaryFormat {
    /// A readable table.
    Text,
    /// One JSON object.
    Json,
}

/// Generate a simulated, labelled depth-camera dataset.
///
/// Writes OUTPUT/train/ and OUTPUT/test/, each with positive/*.pcd, negative/*.pcd (points in
/// the camera frame, binary_compressed) and manifest.json (seed, parameters, and per scene: file,
/// label, chunk 1-5, camera pose for table_from_camera, failure cause, exact object geometry).
/// Labels come from the thesis's rule on the exact geometry: an object under the centre, at
/// most 10 cm wide along the closing axis (table x), fingers at least 4 cm deep. The same seed
/// gives byte-identical files whatever the number of threads. `topograsp grids --dataset
/// OUTPUT/train` reads the result directly.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Starting parameters; the options below change them.
    #[arg(long, value_enum, default_value_t = PresetArg::Thesis)]
    pub preset: PresetArg,
    /// Output folder (gets train/ and test/).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: PathBuf,
    /// Number of training scenes (default: the preset's, 2,869 or 300).
    #[arg(long, value_name = "N")]
    pub scenes: Option<usize>,
    /// Number of test scenes (default: the preset's, 560 or 100; 0 = no test split).
    #[arg(long, value_name = "N")]
    pub test_scenes: Option<usize>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Share of graspable scenes, 0..1 (default 0.36, like the thesis's test set).
    #[arg(long, value_name = "F")]
    pub positive_fraction: Option<f64>,
    /// Relative shares of the failure causes, e.g. `too_wide=2,finger_blocked=1` (causes not
    /// named keep their default share). Causes: nothing_at_centre, centre_on_edge, too_wide,
    /// finger_outside_scene, too_flat, finger_blocked.
    #[arg(long, value_name = "CAUSE=SHARE,...")]
    pub cause_shares: Option<String>,
    /// Factor on the depth noise sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m (default 1; 0 = none).
    #[arg(long, value_name = "X")]
    pub noise_scale: Option<f64>,
    /// Mean number of clutter objects around the centre (default 1.5).
    #[arg(long, value_name = "X")]
    pub clutter: Option<f64>,
    /// Share of scenes whose centre object rests on another object, 0..1 (default 0.25).
    #[arg(long, value_name = "F")]
    pub heap_fraction: Option<f64>,
    /// Share of scenes drawn close to a rule boundary (width near 10 cm, depth near 4 cm, ...),
    /// 0..1 (default 0.35); more makes the data harder to learn.
    #[arg(long, value_name = "F")]
    pub hard_fraction: Option<f64>,
    /// Camera distance range to the scene centre, metres (default 0.5,1.0).
    #[arg(long, value_name = "MIN,MAX")]
    pub camera_distance: Option<String>,
    /// Camera elevation range (downward angle from horizontal), degrees (default 30,70).
    #[arg(long, value_name = "MIN,MAX")]
    pub camera_elevation: Option<String>,
    /// Probability that a pixel is missing (default 0.01).
    #[arg(long, value_name = "P")]
    pub missing_rate: Option<f64>,
    /// Labelling rule: largest graspable width along the closing axis, cm (default 10).
    #[arg(long, value_name = "CM")]
    pub max_width_cm: Option<f64>,
    /// Labelling rule: smallest finger depth, cm (default 4).
    #[arg(long, value_name = "CM")]
    pub min_depth_cm: Option<f64>,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    pub format: SummaryFormat,
}

/// The generator's parameters from the arguments.
pub fn config_from(a: &SynthArgs) -> Result<SynthConfig> {
    let preset = match a.preset {
        PresetArg::Thesis => Preset::Thesis,
        PresetArg::Small => Preset::Small,
    };
    let mut c = preset.config();
    c.seed = a.seed;
    if let Some(n) = a.scenes {
        c.train_scenes = n;
    }
    if let Some(n) = a.test_scenes {
        c.test_scenes = n;
    }
    if let Some(f) = a.positive_fraction {
        c.positive_fraction = f;
    }
    if let Some(text) = &a.cause_shares {
        let mut shares = c.cause_shares.as_array();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let Some((name, value)) = part.split_once('=') else {
                bail!("--cause-shares: {part:?} is not CAUSE=SHARE");
            };
            let name = name.trim();
            let Some(k) = Cause::FAILURES.iter().position(|c| c.as_str() == name) else {
                let names: Vec<&str> = Cause::FAILURES.iter().map(|c| c.as_str()).collect();
                bail!(
                    "--cause-shares: unknown cause {name:?}; expected one of {}",
                    names.join(", ")
                );
            };
            shares[k] = value.trim().parse::<f64>().with_context(|| {
                format!("--cause-shares: share {value:?} of {name} is not a number")
            })?;
        }
        let s = &mut c.cause_shares;
        [
            s.nothing_at_centre,
            s.centre_on_edge,
            s.too_wide,
            s.finger_outside_scene,
            s.too_flat,
            s.finger_blocked,
        ] = shares;
    }
    if let Some(x) = a.noise_scale {
        c.sensor.noise_scale = x;
    }
    if let Some(x) = a.clutter {
        c.clutter = x;
    }
    if let Some(x) = a.heap_fraction {
        c.heap_fraction = x;
    }
    if let Some(x) = a.hard_fraction {
        c.hard_fraction = x;
    }
    if let Some(text) = &a.camera_distance {
        c.camera_distance_m = parse_floats::<2>(text, "--camera-distance")?;
    }
    if let Some(text) = &a.camera_elevation {
        let [lo, hi] = parse_floats::<2>(text, "--camera-elevation")?;
        c.camera_elevation_rad = [lo.to_radians(), hi.to_radians()];
    }
    if let Some(x) = a.missing_rate {
        c.sensor.missing_rate = x;
    }
    if let Some(x) = a.max_width_cm {
        c.rule.max_width_m = x / 100.0;
    }
    if let Some(x) = a.min_depth_cm {
        c.rule.min_depth_m = x / 100.0;
    }
    c.validate()?;
    Ok(c)
}

pub fn synth(a: SynthArgs) -> Result<ExitCode> {
    let cfg = config_from(&a)?;
    let total = (cfg.train_scenes + cfg.test_scenes) as u64;
    if total == 0 {
        bail!("nothing to generate: --scenes and --test-scenes are both 0");
    }
    let bar = progress(total, "scenes");
    let started = std::time::Instant::now();
    let summary = topograsp_synth::generate(&cfg, &a.output, &|| bar.inc(1))
        .with_context(|| format!("cannot write the dataset to {}", a.output.display()))?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{total} scenes in {secs:.1} s ({:.0} scenes/s)",
        total as f64 / secs.max(1e-9)
    );
    match a.format {
        SummaryFormat::Text => print!("{summary}"),
        SummaryFormat::Json => {
            let splits: Vec<serde_json::Value> = summary
                .splits
                .iter()
                .map(|s| {
                    let causes: serde_json::Map<String, serde_json::Value> = s
                        .by_cause
                        .iter()
                        .map(|(c, k)| (c.as_str().to_string(), (*k).into()))
                        .collect();
                    let chunks: Vec<serde_json::Value> = s
                        .by_chunk
                        .iter()
                        .enumerate()
                        .map(|(k, (neg, pos))| {
                            serde_json::json!({"chunk": k + 1, "negative": neg, "positive": pos})
                        })
                        .collect();
                    serde_json::json!({
                        "split": s.name,
                        "dir": s.dir.display().to_string(),
                        "scenes": s.scenes,
                        "positive": s.positives,
                        "negative": s.negatives,
                        "causes": causes,
                        "chunks": chunks,
                        "off_target": s.off_target,
                        "points": s.points,
                    })
                })
                .collect();
            println!(
                "{}",
                serde_json::to_string_pretty(
                    &serde_json::json!({ "seed": cfg.seed, "splits": splits })
                )?
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
