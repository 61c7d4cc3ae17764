//! The one place where the pipeline calls the lower layers (synth, cloud, grid, features,
//! learn); each returns the lower layer's error whole ([`Cause`]) for the stage error that wraps
//! it, so the cause chain reaches the user.

use std::path::Path;

use topograsp_cloud::frames::CameraPose;
use topograsp_grid::batch::SceneItem;
pub use topograsp_grid::dataset::GridDataset;
use topograsp_learn::Dataset;

use crate::config::{ScaleMethod, Source};
use crate::error::Cause;

/// Versions of the layers whose output the cache keys depend on (a new release of a layer
/// may change its numbers, so artifacts made by another version are not reused).
pub const SYNTH_VERSION: &str = concat!("synth ", env!("CARGO_PKG_VERSION"));
/// See [`SYNTH_VERSION`].
pub const FEATURES_VERSION: &str = concat!("features ", env!("CARGO_PKG_VERSION"));
/// See [`SYNTH_VERSION`].
pub const LEARN_VERSION: &str = concat!("learn ", env!("CARGO_PKG_VERSION"));

/// See [`SYNTH_VERSION`].
pub const IMPORT_VERSION: &str = concat!("import ", env!("CARGO_PKG_VERSION"));

/// A saved model: the learner's model file.
pub type Model = topograsp_learn::model_file::ModelFile;

/// The generator's parameters of a synth preset with these overrides.
pub fn synth_config(
    preset: &str,
    seed: u64,
    scenes: Option<usize>,
    test_scenes: Option<usize>,
) -> Result<topograsp_synth::SynthConfig, Cause> {
    let p = topograsp_synth::Preset::from_name(preset)
        .ok_or_else(|| format!("unknown synth preset {preset:?} (expected thesis or small)"))?;
    let mut cfg = p.config();
    cfg.seed = seed;
    if let Some(n) = scenes {
        cfg.train_scenes = n;
    }
    if let Some(n) = test_scenes {
        cfg.test_scenes = n;
    }
    Ok(cfg)
}

/// Generates scenes `range` of split `split` (`train` or `test`) of `cfg` into `dir` (one
/// block of a sharded generation).
pub fn synth_generate_block(
    cfg: &topograsp_synth::SynthConfig,
    split: &str,
    range: std::ops::Range<usize>,
    dir: &Path,
    tick: &(dyn Fn() + Sync),
) -> Result<(), Cause> {
    let (name, id) = topograsp_synth::dataset::SPLITS
        .into_iter()
        .find(|(n, _)| *n == split)
        .ok_or_else(|| format!("no split {split:?}"))?;
    let n = if name == "train" {
        cfg.train_scenes
    } else {
        cfg.test_scenes
    };
    topograsp_synth::dataset::generate_split_part(
        cfg,
        name,
        id,
        n,
        &|i| range.contains(&(i as usize)),
        &dir.join(name),
        tick,
    )
    .map_err(Cause::from)?;
    Ok(())
}

/// Generates the whole synth dataset of `cfg` (`train/` and `test/`) into `dir`.
pub fn synth_generate(
    cfg: &topograsp_synth::SynthConfig,
    dir: &Path,
    tick: &(dyn Fn() + Sync),
) -> Result<(), Cause> {
    topograsp_synth::generate(cfg, dir, tick).map_err(Cause::from)?;
    Ok(())
}

/// The clouds of a source with labels, groups, chunks and poses ([`crate::scenes`]).
pub fn scene_items(src: &Source, dir: Option<&Path>) -> Result<Vec<SceneItem>, Cause> {
    match src {
        Source::Synth { .. } | Source::Manifest { .. } => {
            Ok(crate::scenes::synth_items(dir.ok_or("no folder")?)?)
        }
        Source::Folders {
            positive,
            negative,
            camera,
        } => {
            let pose = CameraPose {
                translation_m: camera.translation_m,
                roll_rad: camera.roll_rad,
                pitch_rad: camera.pitch_rad,
                yaw_rad: camera.yaw_rad,
            };
            Ok(crate::scenes::folder_items(
                [(positive, "data.positive"), (negative, "data.negative")],
                pose.table_from_camera(),
            )?)
        }
        Source::Grids { .. } => Err("a saved grid dataset has no clouds".into()),
        Source::Cornell { .. } => Err("a Cornell folder is imported, not read as scenes".into()),
    }
}

/// The number of images of a Cornell folder (for the progress bar).
pub fn cornell_images(dir: &Path) -> usize {
    topograsp_import::cornell::count_images(dir)
}

/// Imports a Cornell folder as `topograsp import cornell DIR` does with its defaults (objects
/// from `DIR/z.txt` or `DIR/processedData/z.txt`, 5 object folds as chunks, opening-first
/// corners, millimetres), with the experiment's grid; `tick(1)` per image. The skipped files come back as (file, why), as for
/// clouds (they make `topograsp run` exit 1, as `topograsp import` does); the rectangles left
/// out (NaN corners, outside the image, over missing pixels: facts of the dataset, not
/// failures) and the readers' warnings come back as notes to show.
pub fn cornell_grids(
    dir: &Path,
    rows: usize,
    cols: usize,
    resolution_m: f64,
    flips: bool,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<(GridDataset, Vec<(String, String)>, Vec<String>), Cause> {
    let opts = topograsp_import::ImportOptions {
        grid: topograsp_grid::GridConfig {
            rows,
            cols,
            resolution_m,
            ..Default::default()
        },
        flips,
        ..Default::default()
    };
    let out =
        topograsp_import::import_cornell(dir, &topograsp_import::Objects::InFolder, &opts, &|| {
            tick(1)
        })
        .map_err(Cause::from)?;
    let r = out.report;
    let mut notes: Vec<String> = r
        .skipped_rectangles
        .iter()
        .map(|(_, p)| format!("left out {}: {}", p.file, p.message))
        .collect();
    notes.extend(r.warnings.iter().cloned());
    if !r.skipped_rectangles.is_empty() {
        notes.push(format!("Cornell import: {}", r.summary()));
    }
    let skipped = r
        .skipped_files
        .into_iter()
        .map(|p| (p.file, p.message))
        .collect();
    Ok((out.dataset, skipped, notes))
}

/// Builds the grid dataset of `items`, reading one cloud at a time per thread.
pub fn build_grids(
    items: &[SceneItem],
    rows: usize,
    cols: usize,
    resolution_m: f64,
    flips: bool,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<(GridDataset, Vec<(String, String)>), Cause> {
    let cfg = topograsp_grid::GridConfig {
        rows,
        cols,
        resolution_m,
        ..Default::default()
    };
    cfg.validate().map_err(Cause::from)?;
    let (data, skipped) =
        topograsp_grid::batch::build_dataset_with(items, &cfg, flips, &|| tick(1), |p: &Path| {
            topograsp_cloud::read_cloud(p)
                .map(|l| l.cloud)
                .map_err(|e| e.to_string())
        });
    Ok((
        data,
        skipped
            .into_iter()
            .map(|s| (s.path.display().to_string(), s.error))
            .collect(),
    ))
}

/// Number of grids.
pub fn grids_len(g: &GridDataset) -> usize {
    g.len()
}

/// The source path of each grid.
pub fn grids_sources(g: &GridDataset) -> Vec<String> {
    g.sources.clone()
}

/// Writes a grid dataset into `dir`.
pub fn grids_write(g: &GridDataset, dir: &Path) -> Result<(), Cause> {
    g.write(dir).map_err(Cause::from)
}

/// Reads a grid dataset.
pub fn grids_read(dir: &Path) -> Result<GridDataset, Cause> {
    GridDataset::read(dir).map_err(Cause::from)
}

fn spec_options(haf_count: Option<usize>, compat: bool) -> topograsp_features::set::SpecOptions {
    let mut o = topograsp_features::set::SpecOptions {
        haf_grasping_compat: compat,
        ..Default::default()
    };
    if let Some(n) = haf_count {
        o.haf_count = n;
    }
    o
}

/// Extracts a feature matrix (groups and chunks kept) from the centred window of every grid
/// ([`topograsp_features::FeatureSet::extract_dataset`], as `features extract --grids`).
pub fn extract(
    spec: &str,
    haf_count: Option<usize>,
    compat: bool,
    g: &GridDataset,
) -> Result<Dataset, Cause> {
    let set = topograsp_features::set::parse_spec(spec, &spec_options(haf_count, compat))
        .map_err(Cause::from)?;
    set.extract_dataset(g).map_err(Cause::from)
}

/// The effective parameter values of a learner (validated), the experiment's seed included
/// where the learner takes one ([`LearnerSpec::parse_seeded`], as `topograsp cv --seed`).
///
/// [`LearnerSpec::parse_seeded`]: topograsp_learn::learners::LearnerSpec::parse_seeded
pub fn learner_values(
    name: &str,
    params: &[(String, String)],
    seed: u64,
) -> Result<Vec<(String, String)>, Cause> {
    topograsp_learn::learners::LearnerSpec::parse_seeded(name, params, seed)
        .map(|s| s.values())
        .map_err(Cause::from)
}

/// Fits scaler + learner on `train` ([`topograsp_learn::protocol::fit_scaled`], as `cv`).
pub fn fit(
    name: &str,
    params: &[(String, String)],
    scale: ScaleMethod,
    feature_spec: &str,
    train: &Dataset,
) -> Result<Model, Cause> {
    use topograsp_learn::protocol::{fit_scaled, Scaling};
    let spec = topograsp_learn::learners::LearnerSpec::parse(name, params).map_err(Cause::from)?;
    let t = fit_scaled(&spec, &Scaling::Fit(scale), train).map_err(Cause::from)?;
    Ok(Model::new(
        &spec,
        t.model,
        t.scaler,
        feature_spec,
        train,
        t.build_seconds,
    ))
}

/// Saves a model file.
pub fn model_save(m: &Model, path: &Path) -> Result<(), Cause> {
    m.save(path).map_err(Cause::from)
}

/// Loads a model file.
pub fn model_load(path: &Path) -> Result<Model, Cause> {
    Model::load(path).map_err(Cause::from)
}

/// Decision scores of `m` on `test` (scaled with the model's scaler).
pub fn scores(m: &Model, test: &Dataset) -> Result<Vec<f64>, Cause> {
    topograsp_learn::protocol::score_scaled(&m.model, &m.scaler, test)
        .map(|(s, _)| s)
        .map_err(Cause::from)
}

/// Every metric and the ROC curve.
pub fn metrics(
    truth: &[i8],
    pred: &[i8],
    scores: &[f64],
) -> Result<topograsp_learn::metrics::Metrics, Cause> {
    topograsp_learn::metrics::Metrics::compute(truth, pred, scores).map_err(Cause::from)
}

/// McNemar's exact two-sided p-value from the discordant counts.
pub fn mcnemar(b: u64, c: u64) -> f64 {
    topograsp_learn::stats::mcnemar_from_counts(b, c).p_value
}
