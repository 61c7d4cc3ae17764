//! `topograsp grid`, `grids`, `show`: height grids of point clouds, grid datasets, pictures.
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_cloud::frames::{table_from_camera, GraspFrame};
use topograsp_cloud::{read_cloud, Cloud, RigidTransform};
use topograsp_grid::batch::build_dataset_with;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::file::GridFileFormat;
use topograsp_grid::picture::{height_map, PictureOptions};
use topograsp_grid::{build_grid_transformed, Fill, GridConfig, HeightGrid};
use topograsp_pipeline::scenes;

use crate::cmd::common::{parse_floats, progress, vec3};

/// Size, resolution and fill of a grid.
#[derive(Debug, Clone, clap::Args)]
pub struct GridOptions {
    /// Cells per side: the grid has SIZE x SIZE cells (rows from x, columns from y).
    #[arg(long, default_value_t = 14, value_name = "N")]
    pub size: usize,
    /// Cell edge in metres; the grid covers -SIZE*RES/2 < x, y < SIZE*RES/2 around the centre.
    #[arg(long, default_value_t = 0.01, value_name = "M")]
    pub resolution: f64,
    /// What a cell without points holds: zero, nan, min (the grid's lowest height) or a height
    /// in metres.
    #[arg(long, default_value = "zero", value_name = "FILL")]
    pub fill: String,
}

impl GridOptions {
    pub(crate) fn config(&self) -> Result<GridConfig> {
        let fill: Fill = self.fill.parse().context("--fill")?;
        let cfg = GridConfig {
            rows: self.size,
            cols: self.size,
            resolution_m: self.resolution,
            fill,
        };
        cfg.validate().context("--size / --resolution")?;
        Ok(cfg)
    }
}

/// The grasp frame of haf_grasping (see `topograsp_cloud::frames::GraspFrame`).
#[derive(Debug, Clone, clap::Args)]
pub struct FrameOptions {
    /// Grasp-search centre X,Y,Z in the cloud's frame, metres (default 0,0,0).
    #[arg(long, value_parser = vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub center: Option<[f64; 3]>,
    /// Approach vector AX,AY,AZ (0,0,1 = from above, the cloud's frame unchanged).
    #[arg(long, value_parser = vec3, default_value = "0,0,1", value_name = "AX,AY,AZ", allow_hyphen_values = true)]
    pub approach: [f64; 3],
    /// Gripper roll about the grasp frame's z axis, degrees.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "DEG",
        allow_hyphen_values = true
    )]
    pub roll: f64,
    /// Lift added to z after the approach rotation, metres (haf_grasping uses 0.15).
    #[arg(
        long = "z-offset",
        default_value_t = 0.0,
        value_name = "M",
        allow_hyphen_values = true
    )]
    pub z_offset: f64,
}

impl FrameOptions {
    fn frame(&self, centre: [f64; 3]) -> Result<GraspFrame> {
        if !self.roll.is_finite() || !self.z_offset.is_finite() {
            bail!("--roll and --z-offset must be finite numbers");
        }
        if self.approach.iter().all(|v| *v == 0.0) {
            bail!("--approach 0,0,0 has no direction (expected e.g. 0,0,1)");
        }
        Ok(GraspFrame {
            centre_m: centre,
            approach: self.approach,
            z_offset_m: self.z_offset,
            roll_rad: self.roll.to_radians(),
        })
    }
}

/// Output format of `topograsp grid`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GridFormat {
    /// SIZE lines of SIZE comma-separated heights in metres (6 decimals); line i = row i.
    Csv,
    /// {"rows", "cols", "resolution_m", "cells": [[row 0], ...]} (null = NaN).
    Json,
    /// NumPy float32 array of shape (SIZE, SIZE); needs -o.
    Npy,
}

/// Arguments of `topograsp grid`.
///
/// Reads CLOUD (PCD or PLY), moves it into haf_grasping's grasp frame (minus the centre,
/// rotated for the approach vector, lifted by the z offset, rolled) and bins it: row
/// i = floor((x + N*res/2) / res), column j likewise from y, each cell the highest z, empty
/// cells 0 (see --fill). haf_grasping's production grid is `--size 56 --z-offset 0.15
/// --center X,Y,0`.
#[derive(Debug, clap::Args)]
pub struct GridArgs {
    /// The point cloud (.pcd or .ply).
    pub cloud: PathBuf,
    #[command(flatten)]
    pub grid: GridOptions,
    #[command(flatten)]
    pub frame: FrameOptions,
    /// Output format.
    #[arg(long, value_enum, default_value_t = GridFormat::Csv)]
    pub format: GridFormat,
    /// Write to this file (atomically) instead of stdout.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: Option<PathBuf>,
}

/// Grid augmentation of `topograsp grids`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Augment {
    /// Only the originals.
    None,
    /// Each original plus its three mirrors (columns, rows, both), in the original's group.
    Flips,
}

/// Arguments of `topograsp grids`.
///
/// Builds a labelled grid dataset (DATASET/grids.npy float32 n x N x N, index.csv with
/// index,label,group,chunk,flip,source, meta.json) from the clouds (.pcd, .ply) in a positive and a
/// negative folder, or from a `topograsp synth` split folder. Each cloud is moved to the table
/// frame (--camera, or each scene's own pose with --dataset) and binned in a grid centred on the
/// table origin. Clouds are read in parallel; a file that cannot be read is reported and skipped
/// (exit status 1). Reader warnings (e.g. data after the POINTS points) and points dropped for
/// NaN or infinite coordinates are reported per file on stderr, with a summary count at the
/// end; stdout gets the one-line result.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Clouds are read in parallel. A file that cannot be read is reported \
    (\"skipped FILE: why\") and left out, and the exit status is 1. Reader warnings (e.g. data \
    after the POINTS points) and points dropped for NaN or infinite coordinates are reported per \
    file on stderr, then one summary line (\"of N clouds: K with reader warnings ..., K with NaN \
    or infinite points dropped ..., K skipped\"); stdout gets the one result line."
)]
pub struct GridsArgs {
    /// Folder of clouds where the grasp succeeds (label +1).
    #[arg(
        long,
        value_name = "DIR",
        requires = "negative",
        conflicts_with = "dataset"
    )]
    pub positive: Option<PathBuf>,
    /// Folder of clouds where the grasp fails (label -1).
    #[arg(
        long,
        value_name = "DIR",
        requires = "positive",
        conflicts_with = "dataset"
    )]
    pub negative: Option<PathBuf>,
    /// A `topograsp synth` split folder (holding manifest.json): labels, camera poses, each
    /// scene as its group and its chunk (1-5) in the chunk column.
    #[arg(long, value_name = "SYNTH_DIR", required_unless_present = "positive")]
    pub dataset: Option<PathBuf>,
    /// Output folder of the grid dataset.
    #[arg(short = 'o', long = "output", value_name = "DATASET")]
    pub output: PathBuf,
    /// Camera pose of every cloud: translation DX,DY,DZ (metres) and ROLL,PITCH,YAW (degrees);
    /// p_table = Rz(yaw) Ry(pitch) Rx(roll) (p - d). Default: the clouds are in the table frame.
    #[arg(
        long,
        value_name = "DX,DY,DZ,ROLL,PITCH,YAW",
        allow_hyphen_values = true,
        conflicts_with = "dataset"
    )]
    pub camera: Option<String>,
    /// Add mirrored grids.
    #[arg(long, value_enum, default_value_t = Augment::None)]
    pub augment: Augment,
    #[command(flatten)]
    pub grid: GridOptions,
    /// Build only the grids of shard K of N of the scenes (round robin in the order the
    /// scenes are listed: positives then negatives by file name, or the manifest's order).
    /// `topograsp merge grids OUT SHARD_DIR...` makes the dataset one process writes.
    #[arg(long, value_name = "K/N", value_parser = crate::cmd::common::parse_shard)]
    pub shard: Option<topograsp_pipeline::shard::Shard>,
}

/// Arguments of `topograsp show`.
///
/// Draws a height map as a PNG with a colour scale: a grid written by `topograsp grid` (.csv,
/// .json, .npy), one grid of a dataset folder written by `topograsp grids` (--index), or a
/// cloud's top view (.pcd, .ply). A cloud is binned like `topograsp grid` when --center is
/// given, else the whole cloud is shown from above (empty cells grey).
#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    /// A grid (.csv, .json, .npy), a grid dataset folder, or a point cloud (.pcd, .ply).
    pub input: PathBuf,
    /// Which grid of a dataset folder to draw (0-based, the index column of index.csv).
    #[arg(long, default_value_t = 0, value_name = "K")]
    pub index: usize,
    /// The PNG to write.
    #[arg(short = 'o', long = "output", value_name = "PNG")]
    pub output: PathBuf,
    /// Cells per side for a cloud with --center (default 56).
    #[arg(long, value_name = "N")]
    pub size: Option<usize>,
    /// Cell edge in metres for a cloud; also the resolution of a csv grid (default 0.01).
    #[arg(long, default_value_t = 0.01, value_name = "M")]
    pub resolution: f64,
    #[command(flatten)]
    pub frame: FrameOptions,
    /// Pixels per cell (default: about 448 pixels for the whole grid).
    #[arg(long, value_name = "PX")]
    pub cell_px: Option<u32>,
}

fn load_cloud(path: &Path) -> Result<Cloud> {
    let loaded = read_cloud(path)?; // its errors name the file
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    if loaded.dropped_non_finite > 0 {
        eprintln!(
            "note: {}: {} points with NaN or infinite coordinates were dropped",
            path.display(),
            loaded.dropped_non_finite
        );
    }
    Ok(loaded.cloud)
}

fn fmt_height(v: f32) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else {
        format!("{v:.6}")
    }
}

/// CSV text of a grid: one line per row.
fn grid_csv(g: &HeightGrid) -> String {
    let mut s = String::with_capacity(g.cells.len() * 10);
    for i in 0..g.rows {
        let line: Vec<String> = g.row(i).iter().map(|v| fmt_height(*v)).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

fn grid_json(g: &HeightGrid) -> String {
    let rows: Vec<Vec<serde_json::Value>> = (0..g.rows)
        .map(|i| {
            g.row(i)
                .iter()
                .map(|v| {
                    if v.is_finite() {
                        // Through the shortest decimal of the f32, so the file shows 0.15, not
                        // 0.15000000596046448.
                        serde_json::Value::from(v.to_string().parse::<f64>().unwrap_or(0.0))
                    } else {
                        serde_json::Value::Null
                    }
                })
                .collect()
        })
        .collect();
    let v = serde_json::json!({
        "rows": g.rows,
        "cols": g.cols,
        "resolution_m": g.resolution_m,
        "cells": rows,
    });
    format!("{}\n", serde_json::to_string(&v).expect("json of numbers"))
}

/// `topograsp grid`.
pub fn grid(a: GridArgs) -> Result<ExitCode> {
    let cfg = a.grid.config()?;
    let frame = a.frame.frame(a.frame.center.unwrap_or([0.0; 3]))?;
    let cloud = load_cloud(&a.cloud)?;
    let g = build_grid_transformed(&cloud.points, &frame.grasp_from_input(), &cfg);
    let occupied = g
        .cells
        .iter()
        .filter(|v| v.is_finite() && **v != 0.0)
        .count();
    eprintln!(
        "{}: {} points, {} of {} cells with a non-zero height",
        a.cloud.display(),
        cloud.len(),
        occupied,
        g.cells.len()
    );
    let bytes = match a.format {
        GridFormat::Csv => grid_csv(&g).into_bytes(),
        GridFormat::Json => grid_json(&g).into_bytes(),
        GridFormat::Npy => {
            if a.output.is_none() {
                bail!("--format npy writes binary data: give an output file with -o");
            }
            topograsp_io::npy::encode(&[g.rows, g.cols], &g.cells)
        }
    };
    match &a.output {
        Some(path) => topograsp_io::write_bytes_atomic(path, &bytes)
            .with_context(|| format!("writing {}", path.display()))?,
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(&bytes)?;
            out.flush()?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn camera_transform(text: Option<&str>) -> Result<RigidTransform> {
    let Some(text) = text else {
        return Ok(RigidTransform::identity());
    };
    let [dx, dy, dz, roll, pitch, yaw] = parse_floats::<6>(text, "--camera")?;
    Ok(table_from_camera(
        [dx, dy, dz],
        roll.to_radians(),
        pitch.to_radians(),
        yaw.to_radians(),
    ))
}

/// `topograsp grids`.
pub fn grids(a: GridsArgs) -> Result<ExitCode> {
    let cfg = a.grid.config()?;
    let items = match (&a.dataset, &a.positive, &a.negative) {
        (Some(d), _, _) => scenes::synth_items(d)
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("--dataset {}", d.display()))?,
        (None, Some(p), Some(n)) => scenes::folder_items(
            [(p, "--positive"), (n, "--negative")],
            camera_transform(a.camera.as_deref())?,
        )
        .map_err(anyhow::Error::msg)?,
        _ => bail!("give --positive DIR and --negative DIR, or --dataset SYNTH_DIR"),
    };
    let flips = a.augment == Augment::Flips;
    let all_items = items;
    let items = match a.shard {
        Some(shard) => topograsp_pipeline::merge::owned_items(&all_items, shard),
        None => all_items.clone(),
    };
    let pb = progress(items.len() as u64, "grids");
    let started = std::time::Instant::now();
    // What each reader accepted but found odd, collected from the parallel reads and reported
    // in input order once the bar is gone.
    let notes: std::sync::Mutex<Vec<ReadNotes>> = std::sync::Mutex::new(Vec::new());
    let (ds, skipped) = build_dataset_with(&items, &cfg, flips, &|| pb.inc(1), |path| {
        let loaded = read_cloud(path).map_err(|e| e.to_string())?;
        if !loaded.warnings.is_empty() || loaded.dropped_non_finite > 0 {
            notes
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(ReadNotes {
                    path: path.to_path_buf(),
                    warnings: loaded.warnings,
                    dropped_non_finite: loaded.dropped_non_finite,
                });
        }
        Ok(loaded.cloud)
    });
    pb.finish_and_clear();
    let mut notes = notes
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let order: std::collections::HashMap<&Path, usize> = items
        .iter()
        .enumerate()
        .rev()
        .map(|(k, it)| (it.path.as_path(), k))
        .collect();
    notes.sort_by_key(|n| order.get(n.path.as_path()).copied().unwrap_or(usize::MAX));
    report_batch(&notes, &skipped);
    eprintln!("{}", batch_summary(&notes, skipped.len(), items.len()));
    ds.write_with_fill(&a.output, Some(cfg.fill))
        .with_context(|| format!("writing the grid dataset {}", a.output.display()))?;
    if let Some(shard) = a.shard {
        use topograsp_pipeline::merge::{job_key, rows_per_item, Kind, ShardSidecar};
        let job = job_key(
            Kind::Grids,
            &[
                ("items", format!("{all_items:?}")),
                ("grid", format!("{cfg:?}")),
                ("flips", flips.to_string()),
            ],
        );
        let mut sidecar = ShardSidecar::new(Kind::Grids, shard, all_items.len(), job);
        sidecar.rows = rows_per_item(&items, &ds);
        sidecar.write(&a.output)?;
    }
    let meta = ds.meta(Some(cfg.fill));
    println!(
        "{}: {} grids of {}x{} ({} clouds{}), {} positive, {} negative, {} groups; {} skipped; {:.2} s",
        a.output.display(),
        meta.count,
        cfg.rows,
        cfg.cols,
        items.len() - skipped.len(),
        if flips { " x 4 flips" } else { "" },
        meta.positives,
        meta.negatives,
        meta.groups,
        skipped.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(if skipped.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// What a batch's reader accepted but found odd in one cloud.
struct ReadNotes {
    path: PathBuf,
    warnings: Vec<String>,
    dropped_non_finite: usize,
}

/// Prints each cloud's reader warnings and NaN-drop count, then each skipped file, to stderr.
fn report_batch(notes: &[ReadNotes], skipped: &[topograsp_grid::batch::Skipped]) {
    for n in notes {
        for w in &n.warnings {
            // A reader's warning names its file already.
            eprintln!("warning: {w}");
        }
        if n.dropped_non_finite > 0 {
            eprintln!(
                "note: {}: {} points with NaN or infinite coordinates were dropped",
                n.path.display(),
                n.dropped_non_finite
            );
        }
    }
    for s in skipped {
        eprintln!("skipped {}: {}", s.path.display(), s.error);
    }
}

/// The closing stderr line of a batch: how many clouds had reader warnings, had points dropped
/// for NaN or infinite coordinates, or were skipped.
fn batch_summary(notes: &[ReadNotes], n_skipped: usize, n_items: usize) -> String {
    let warned: Vec<&ReadNotes> = notes.iter().filter(|n| !n.warnings.is_empty()).collect();
    let n_warnings: usize = warned.iter().map(|n| n.warnings.len()).sum();
    let dropped: Vec<&ReadNotes> = notes.iter().filter(|n| n.dropped_non_finite > 0).collect();
    let n_dropped: usize = dropped.iter().map(|n| n.dropped_non_finite).sum();
    let plural = |k: usize, one: &str, many: &str| {
        if k == 1 {
            format!("{k} {one}")
        } else {
            format!("{k} {many}")
        }
    };
    format!(
        "of {}: {} with reader warnings ({}), {} with NaN or infinite points dropped ({}), {} skipped",
        plural(n_items, "cloud", "clouds"),
        warned.len(),
        plural(n_warnings, "warning", "warnings"),
        dropped.len(),
        plural(n_dropped, "point", "points"),
        n_skipped
    )
}

/// Reads a grid written by `topograsp grid` (.csv, .json or .npy, by the extension).
fn read_grid_file(path: &Path, resolution_m: f64) -> Result<HeightGrid> {
    if GridFileFormat::from_extension(path).is_none() {
        bail!(
            "{}: unknown extension {:?} (expected a grid .csv/.json/.npy or a cloud .pcd/.ply)",
            path.display(),
            path.extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default()
        );
    }
    Ok(topograsp_grid::file::read_grid_file(path, resolution_m)?)
}

/// The top view of a whole cloud: a grid around the middle of its x-y bounds.
fn top_view(cloud: &Cloud, resolution_m: f64, name: &str) -> Result<HeightGrid> {
    let (lo, hi) = cloud
        .bounds()
        .with_context(|| format!("{name}: the cloud has no point to show"))?;
    let centre = [
        (lo[0] as f64 + hi[0] as f64) / 2.0,
        (lo[1] as f64 + hi[1] as f64) / 2.0,
    ];
    let extent = ((hi[0] - lo[0]).max(hi[1] - lo[1])) as f64;
    // Checked as a float: a cloud spanning 1e38 m (or overflowing f32) has more cells than
    // usize holds.
    let cells = (extent / resolution_m).ceil() + 2.0;
    if cells.is_nan() || cells > 2048.0 {
        bail!(
            "{name}: the cloud spans {extent:.2} m, {cells} cells of {resolution_m} m per side (at most 2048): use a larger --resolution"
        );
    }
    let n = (cells as usize).max(2);
    let cfg = GridConfig {
        rows: n,
        cols: n,
        resolution_m,
        fill: Fill::Nan,
    };
    let t = RigidTransform::translation([-centre[0], -centre[1], 0.0]);
    Ok(build_grid_transformed(&cloud.points, &t, &cfg))
}

/// `topograsp show`.
pub fn show(a: ShowArgs) -> Result<ExitCode> {
    let ext = a
        .input
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let name = a.input.display().to_string();
    let (grid, title) = if a.input.is_dir() {
        let ds = GridDataset::read(&a.input)
            .with_context(|| format!("reading the grid dataset {name}"))?;
        if a.index >= ds.len() {
            bail!(
                "--index {}: the dataset {name} holds {} grids (0..={})",
                a.index,
                ds.len(),
                ds.len().saturating_sub(1)
            );
        }
        let k = a.index;
        let title = format!(
            "#{k} label {:+} group {} {}: {}",
            ds.labels[k], ds.groups[k], ds.flips[k], ds.sources[k]
        );
        (ds.grid(k), title)
    } else if ext == "pcd" || ext == "ply" {
        let cloud = load_cloud(&a.input)?;
        match a.frame.center {
            Some(c) => {
                let cfg = GridConfig {
                    rows: a.size.unwrap_or(56),
                    cols: a.size.unwrap_or(56),
                    resolution_m: a.resolution,
                    fill: Fill::Nan,
                };
                cfg.validate().context("--size / --resolution")?;
                let frame = a.frame.frame(c)?;
                let g = build_grid_transformed(&cloud.points, &frame.grasp_from_input(), &cfg);
                (g, format!("{name} at {:.3},{:.3},{:.3}", c[0], c[1], c[2]))
            }
            None => {
                if !(a.resolution.is_finite() && a.resolution > 0.0) {
                    bail!("--resolution {}: expected metres > 0", a.resolution);
                }
                (
                    top_view(&cloud, a.resolution, &name)?,
                    format!("{name} (top view)"),
                )
            }
        }
    } else {
        (read_grid_file(&a.input, a.resolution)?, name.clone())
    };
    let pic = height_map(
        &grid,
        &PictureOptions {
            title,
            cell_px: a.cell_px,
        },
    );
    pic.write_png(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    eprintln!(
        "{}: {}x{} pixels, grid {}x{}",
        a.output.display(),
        pic.width,
        pic.height,
        grid.rows,
        grid.cols
    );
    Ok(ExitCode::SUCCESS)
}
