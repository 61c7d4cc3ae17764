//! `topograsp synth`: a simulated, labelled depth-camera dataset.
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_synth::label::Cause;
use topograsp_synth::table_set::generate_tables;
use topograsp_synth::{Layout, Preset, SynthConfig, TableConfig};

use crate::cmd::common::{parse_floats, progress};

/// The starting parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PresetArg {
    /// 2,869 training scenes (11,476 instances once flipped) + 560 test scenes (2,240), ~64 % failures.
    Thesis,
    /// 300 training + 100 test scenes, for quick runs and tests.
    Small,
    /// 500 whole tables (60 x 40 cm, 1-10 objects) for `topograsp bench grasps`: unlabelled,
    /// each object's exact geometry in the manifest.
    Bench,
}

/// The parameters of table scenes (the `bench` preset), shared by `synth --preset bench` and
/// `bench grasps`.
#[derive(Debug, Clone, clap::Args)]
pub struct TableArgs {
    /// Bench preset: number of tables (default 500).
    #[arg(long, value_name = "N")]
    pub tables: Option<usize>,
    /// Bench preset: object count range of a cluttered table, MIN,MAX (default 2,10; a
    /// `single` table has one).
    #[arg(long, value_name = "MIN,MAX")]
    pub objects: Option<String>,
    /// Bench preset: relative shares of the layouts, e.g. `single=1,heap=0` (layouts not named
    /// keep their default share: single 0.3, spread 0.3, touching 0.2, heap 0.2).
    #[arg(long, value_name = "LAYOUT=SHARE,...")]
    pub layouts: Option<String>,
    /// Bench preset: share of objects too wide for a 10 cm stroke in every direction, 0..1
    /// (default 0.12).
    #[arg(long, value_name = "F")]
    pub too_wide_fraction: Option<f64>,
    /// Bench preset: share of thin, flat objects (books, plates 0.5-2.5 cm high), 0..1
    /// (default 0.12).
    #[arg(long, value_name = "F")]
    pub flat_fraction: Option<f64>,
}

impl TableArgs {
    /// True when any option was given.
    pub fn any(&self) -> bool {
        self.tables.is_some()
            || self.objects.is_some()
            || self.layouts.is_some()
            || self.too_wide_fraction.is_some()
            || self.flat_fraction.is_some()
    }

    /// The bench preset's parameters with these options and `seed`.
    pub fn config(&self, seed: u64) -> Result<TableConfig> {
        let mut c = TableConfig::bench();
        c.seed = seed;
        if let Some(n) = self.tables {
            c.tables = n;
        }
        if let Some(text) = &self.objects {
            let [lo, hi] = parse_floats::<2>(text, "--objects")?;
            if lo.fract() != 0.0 || hi.fract() != 0.0 || lo < 0.0 || hi < 0.0 {
                bail!("--objects {text:?}: expected two whole numbers MIN,MAX");
            }
            c.objects = [lo as usize, hi as usize];
        }
        if let Some(text) = &self.layouts {
            for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                let Some((name, value)) = part.split_once('=') else {
                    bail!("--layouts: {part:?} is not LAYOUT=SHARE");
                };
                let Some(l) = Layout::from_name(name.trim()) else {
                    let names: Vec<&str> = Layout::ALL.iter().map(|l| l.as_str()).collect();
                    bail!(
                        "--layouts: unknown layout {:?}; expected one of {}",
                        name.trim(),
                        names.join(", ")
                    );
                };
                let share = value.trim().parse::<f64>().with_context(|| {
                    format!("--layouts: share {value:?} of {l} is not a number")
                })?;
                c.layout_shares.set(l, share);
            }
        }
        if let Some(x) = self.too_wide_fraction {
            c.too_wide_fraction = x;
        }
        if let Some(x) = self.flat_fraction {
            c.flat_fraction = x;
        }
        Ok(c)
    }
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
///
/// `--preset bench` writes whole tables instead: OUTPUT/scenes/table_*.pcd and
/// OUTPUT/manifest.json (per table: file, layout, camera pose, every object's exact geometry),
/// for `topograsp bench grasps --scenes OUTPUT`. Its options are --tables, --objects,
/// --layouts, --too-wide-fraction, --flat-fraction, --seed, --noise-scale, --missing-rate,
/// --camera-distance (default 0.8,1.1) and --camera-elevation (default 50,80).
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
    /// Table scenes (--preset bench only).
    #[command(flatten)]
    pub table: TableArgs,
    /// Generate only the scenes of shard K of N: scene i of each split when i % N = K - 1
    /// (patch presets only). `topograsp merge synth OUT SHARD_DIR...` makes the dataset one
    /// process writes (the shards' manifests deal chunks among their own scenes; the merge
    /// deals them over all).
    #[arg(long, value_name = "K/N", value_parser = crate::cmd::common::parse_shard)]
    pub shard: Option<topograsp_pipeline::shard::Shard>,
}

/// The generator's parameters from the arguments.
pub fn config_from(a: &SynthArgs) -> Result<SynthConfig> {
    let preset = match a.preset {
        PresetArg::Thesis => Preset::Thesis,
        PresetArg::Small => Preset::Small,
        PresetArg::Bench => bail!("--preset bench makes table scenes, not patch scenes"),
    };
    if a.table.any() {
        bail!(
            "--tables, --objects, --layouts, --too-wide-fraction and --flat-fraction are \
             options of --preset bench"
        );
    }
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

/// The table generator's parameters from the arguments of `synth --preset bench`.
pub fn table_config_from(a: &SynthArgs) -> Result<TableConfig> {
    let patch_only = [
        ("--scenes", a.scenes.is_some()),
        ("--test-scenes", a.test_scenes.is_some()),
        ("--positive-fraction", a.positive_fraction.is_some()),
        ("--cause-shares", a.cause_shares.is_some()),
        ("--clutter", a.clutter.is_some()),
        ("--heap-fraction", a.heap_fraction.is_some()),
        ("--hard-fraction", a.hard_fraction.is_some()),
        ("--max-width-cm", a.max_width_cm.is_some()),
        ("--min-depth-cm", a.min_depth_cm.is_some()),
    ];
    if let Some((name, _)) = patch_only.iter().find(|(_, given)| *given) {
        bail!(
            "{name} is an option of the patch presets (thesis, small); --preset bench takes \
             --tables, --objects, --layouts, --too-wide-fraction, --flat-fraction"
        );
    }
    let mut c = a.table.config(a.seed)?;
    if let Some(x) = a.noise_scale {
        c.sensor.noise_scale = x;
    }
    if let Some(x) = a.missing_rate {
        c.sensor.missing_rate = x;
    }
    if let Some(text) = &a.camera_distance {
        c.camera_distance_m = parse_floats::<2>(text, "--camera-distance")?;
    }
    if let Some(text) = &a.camera_elevation {
        let [lo, hi] = parse_floats::<2>(text, "--camera-elevation")?;
        c.camera_elevation_rad = [lo.to_radians(), hi.to_radians()];
    }
    c.validate()?;
    Ok(c)
}

fn synth_tables(a: &SynthArgs) -> Result<ExitCode> {
    let cfg = table_config_from(a)?;
    if cfg.tables == 0 {
        bail!("nothing to generate: --tables is 0");
    }
    let bar = progress(cfg.tables as u64, "tables");
    let started = std::time::Instant::now();
    let summary = generate_tables(&cfg, &a.output, &|| bar.inc(1))
        .with_context(|| format!("cannot write the tables to {}", a.output.display()))?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{} tables in {secs:.1} s ({:.1} tables/s)",
        cfg.tables,
        cfg.tables as f64 / secs.max(1e-9)
    );
    match a.format {
        SummaryFormat::Text => print!("{summary}"),
        SummaryFormat::Json => {
            let layouts: serde_json::Map<String, serde_json::Value> = summary
                .by_layout
                .iter()
                .map(|(l, k)| (l.as_str().to_string(), (*k).into()))
                .collect();
            let kinds: serde_json::Map<String, serde_json::Value> = summary
                .by_kind
                .iter()
                .map(|(kind, k)| {
                    let name = serde_json::to_value(kind).unwrap_or_default();
                    (name.as_str().unwrap_or("").to_string(), (*k).into())
                })
                .collect();
            println!(
                "{}",
                serde_json::to_string_pretty(&serde_json::json!({
                    "seed": cfg.seed,
                    "dir": summary.dir.display().to_string(),
                    "tables": summary.tables,
                    "layouts": layouts,
                    "objects": kinds,
                    "points": summary.points,
                }))?
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub fn synth(a: SynthArgs) -> Result<ExitCode> {
    if a.preset == PresetArg::Bench {
        if a.shard.is_some() {
            bail!(
                "--shard is an option of the patch presets (thesis, small), not of --preset bench"
            );
        }
        return synth_tables(&a);
    }
    let cfg = config_from(&a)?;
    let total = (cfg.train_scenes + cfg.test_scenes) as u64;
    if total == 0 {
        bail!("nothing to generate: --scenes and --test-scenes are both 0");
    }
    let owned = match a.shard {
        Some(s) => (s.len_of(cfg.train_scenes) + s.len_of(cfg.test_scenes)) as u64,
        None => total,
    };
    let bar = progress(owned, "scenes");
    let started = std::time::Instant::now();
    let summary = match a.shard {
        None => topograsp_synth::generate(&cfg, &a.output, &|| bar.inc(1)),
        Some(shard) => topograsp_synth::dataset::generate_part(
            &cfg,
            &a.output,
            &|i| shard.owns(i as usize),
            &|| bar.inc(1),
        ),
    }
    .with_context(|| format!("cannot write the dataset to {}", a.output.display()))?;
    if let Some(shard) = a.shard {
        use topograsp_pipeline::merge::{job_key, Kind, ShardSidecar};
        let job = job_key(Kind::Synth, &[("config", serde_json::to_string(&cfg)?)]);
        ShardSidecar::new(Kind::Synth, shard, total as usize, job).write(&a.output)?;
    }
    let total = owned;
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
