//! `topograsp features extract|generate|list`.
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_features::files::{self, Format};
use topograsp_features::generate::{generate_hafs, shaf_strips, GenerateConfig};
use topograsp_features::tomldefs::to_toml;
use topograsp_features::{parse_spec, FeatureDef, FeatureSet, SpecOptions, WINDOW};
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::file::{parse_grid, GridFileFormat};
use topograsp_grid::HeightGrid;

/// `topograsp features ...`
#[derive(Debug, clap::Subcommand)]
pub enum FeaturesCommand {
    /// Extract features from a grid dataset (one row per grid) or from one grid.
    Extract(ExtractArgs),
    /// Generate HAF definitions by F-score selection on a labelled grid dataset.
    Generate(GenerateArgs),
    /// Print the attribute names of a feature spec, one per line.
    List(ListArgs),
}

/// `--defs`'s help, naming the built-in sets from `topograsp-features`' one list.
fn defs_help() -> String {
    let names = topograsp_features::set::BUILTIN_NAMES;
    let (all, parts) = names.split_last().expect("built-in names");
    format!(
        "Feature spec: a comma list of built-in sets ({}, {all} = {}) and definition files \
         (*.toml = topograsp's format, anything else = Fischinger's Features.txt format) or \
         folders of them.",
        parts.join(", "),
        parts.join(",")
    )
}

/// How definitions are read (shared by `extract` and `list`).
#[derive(Debug, clap::Args)]
pub struct DefsArgs {
    /// Feature spec: a comma list of built-in sets and definition files or folders.
    #[arg(long = "defs", value_name = "SPEC", long_help = defs_help())]
    pub defs: String,
    /// In Fischinger-format files, the number of leading lines that are HAF; the rest are SHAF.
    #[arg(long, value_name = "N", default_value_t = 302)]
    pub haf_count: usize,
    /// Evaluate as haf_grasping does: a HAF's 4th region never counts and a SHAF is -1 also
    /// when its middle region equals a neighbour.
    #[arg(long)]
    pub haf_grasping_compat: bool,
}

impl DefsArgs {
    fn set(&self) -> Result<FeatureSet> {
        let opts = SpecOptions {
            haf_count: self.haf_count,
            haf_grasping_compat: self.haf_grasping_compat,
        };
        parse_spec(&self.defs, &opts)
            .with_context(|| format!("reading feature spec {:?}", self.defs))
    }
}

/// Arguments of `topograsp features extract`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["grids", "grid"])))]
pub struct ExtractArgs {
    #[command(flatten)]
    pub defs: DefsArgs,
    /// A grid dataset folder (grids.npy + index.csv + meta.json): one feature row per grid,
    /// from its centred 14 x 14 window, with the grid's label; groups and sources go to the
    /// sidecar OUT.meta.json.
    #[arg(long, value_name = "DATASET")]
    pub grids: Option<PathBuf>,
    /// One height grid, as `topograsp grid` writes it: .csv (one line per row of comma-separated
    /// heights), .json ({"rows", "cols", "resolution_m", "cells"}) or a 2-D .npy; the format
    /// comes from the extension, else from the content. The rows are unlabelled (label 0);
    /// `topograsp predict` takes them.
    #[arg(long, value_name = "GRID")]
    pub grid: Option<PathBuf>,
    /// With --grid: the top-left cell ROW,COL of the 14 x 14 window (default: the centred window).
    #[arg(
        long,
        value_name = "ROW,COL",
        requires = "grid",
        conflicts_with = "all_windows"
    )]
    pub at: Option<String>,
    /// With --grid: every 14 x 14 window, one row per window in (row, col) order of its top-left cell.
    #[arg(long, requires = "grid")]
    pub all_windows: bool,
    /// Output format: svmlight (label index:value), csv (header of names), npy (needs -o).
    /// Default: from the extension of -o (.csv, .npy), else svmlight.
    #[arg(long, value_name = "FORMAT", value_parser = ["svmlight", "libsvm", "csv", "npy"])]
    pub format: Option<String>,
    /// Output file (default: stdout). A file also gets the sidecar OUT.meta.json (attribute
    /// names, labels, groups, sources; with --grid every label is 0 = unlabelled).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// With --grids and -o: extract only the rows of shard K of N (dataset rows K-1, K-1+N,
    /// ...), plus OUT.shard.json. `topograsp merge features OUT SHARD_FILE...` makes the file
    /// one process writes (in the format of OUT's extension).
    #[arg(long, value_name = "K/N", requires_all = ["grids", "output"], value_parser = crate::cmd::common::parse_shard)]
    pub shard: Option<topograsp_pipeline::shard::Shard>,
}

/// Arguments of `topograsp features generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// A labelled grid dataset folder to rank the candidates on (its centred 14 x 14 windows).
    #[arg(long, value_name = "DATASET")]
    pub grids: PathBuf,
    /// Number of HAFs to keep.
    #[arg(long, value_name = "N", default_value_t = 302)]
    pub count: usize,
    /// Skip a candidate whose |Pearson correlation| with an already kept HAF exceeds this.
    #[arg(long, value_name = "R", default_value_t = 0.98)]
    pub max_corr: f64,
    /// Output definition file (topograsp's TOML format).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: PathBuf,
    /// Also write the 21 SHAF strips (made by rule) to this TOML file.
    #[arg(long, value_name = "FILE")]
    pub shaf: Option<PathBuf>,
}

/// Arguments of `topograsp features list`.
#[derive(Debug, clap::Args)]
pub struct ListArgs {
    /// Feature spec (as --defs of `extract`).
    #[arg(value_name = "SPEC")]
    pub spec: String,
    /// In Fischinger-format files, the number of leading lines that are HAF.
    #[arg(long, value_name = "N", default_value_t = 302)]
    pub haf_count: usize,
    /// haf_grasping compatibility mode (as `extract`).
    #[arg(long)]
    pub haf_grasping_compat: bool,
    /// Also print each attribute's family and definition.
    #[arg(long)]
    pub long: bool,
}

pub fn features(cmd: FeaturesCommand) -> Result<ExitCode> {
    match cmd {
        FeaturesCommand::Extract(a) => extract(a),
        FeaturesCommand::Generate(a) => generate(a),
        FeaturesCommand::List(a) => list(a),
    }
}

fn output_format(format: Option<&str>, output: Option<&Path>) -> Format {
    match format {
        Some(f) => Format::from_name(f).expect("clap checked the format"),
        None => output.map_or(Format::Svmlight, Format::from_path),
    }
}

fn extract(a: ExtractArgs) -> Result<ExitCode> {
    let set = a.defs.set()?;
    let format = output_format(a.format.as_deref(), a.output.as_deref());
    if format == Format::Npy && a.output.is_none() {
        bail!("--format npy needs an output file (-o OUT.npy)");
    }
    if let Some(dir) = &a.grids {
        let ds = GridDataset::read(dir)
            .with_context(|| format!("reading grid dataset {}", dir.display()))?;
        if let (Some(shard), Some(out)) = (a.shard, &a.output) {
            return extract_shard(&a.defs, &set, dir, &ds, shard, out, format);
        }
        let features = set
            .extract_dataset(&ds)
            .with_context(|| format!("extracting features of {}", dir.display()))?;
        match &a.output {
            Some(out) => {
                files::write_features(out, &features, &ds.sources, format)
                    .with_context(|| format!("writing {}", out.display()))?;
                eprintln!(
                    "wrote {} rows x {} features ({}) to {} (+ {})",
                    features.n_rows(),
                    features.n_features(),
                    set.spec(),
                    out.display(),
                    files::meta_path(out).display()
                );
            }
            None => {
                let stdout = std::io::stdout();
                let mut w = std::io::BufWriter::new(stdout.lock());
                files::write_labelled_to(&mut w, &features, format)?;
                w.flush()?;
            }
        }
        return Ok(ExitCode::SUCCESS);
    }
    let path = a.grid.as_ref().expect("clap requires --grids or --grid");
    let grid = read_grid(path)?;
    if grid.rows < WINDOW || grid.cols < WINDOW {
        bail!(
            "{}: a {} x {} grid is smaller than the {WINDOW} x {WINDOW} window",
            path.display(),
            grid.rows,
            grid.cols
        );
    }
    let (data, sources) = if a.all_windows {
        let w = set.extract_all_windows(&grid)?;
        let sources = (0..w.n_top)
            .flat_map(|r| (0..w.n_left).map(move |c| (r, c)))
            .map(|(r, c)| format!("{} window {r},{c}", path.display()))
            .collect();
        (w.data, sources)
    } else {
        let (top, left) = match &a.at {
            Some(text) => {
                let [r, c] = crate::cmd::common::parse_floats::<2>(text, "--at")?;
                if r < 0.0 || c < 0.0 || r.fract() != 0.0 || c.fract() != 0.0 {
                    bail!("--at: expected ROW,COL as two non-negative integers, got {text:?}");
                }
                (r as usize, c as usize)
            }
            None => ((grid.rows - WINDOW) / 2, (grid.cols - WINDOW) / 2),
        };
        if top + WINDOW > grid.rows || left + WINDOW > grid.cols {
            bail!(
                "--at {top},{left}: the 14 x 14 window does not fit the {} x {} grid \
                 (expected ROW <= {}, COL <= {})",
                grid.rows,
                grid.cols,
                grid.rows - WINDOW,
                grid.cols - WINDOW
            );
        }
        let mut out = vec![0.0; set.len()];
        set.extract_grid_window(&grid, top, left, &mut out)?;
        (out, vec![format!("{} window {top},{left}", path.display())])
    };
    match &a.output {
        Some(out) => {
            files::write_unlabelled_features(out, set.names(), &data, &sources, format)
                .with_context(|| format!("writing {}", out.display()))?;
            let n = sources.len();
            eprintln!(
                "wrote {n} unlabelled {} (label 0) x {} features ({}) to {} (+ {})",
                if n == 1 { "row" } else { "rows" },
                set.len(),
                set.spec(),
                out.display(),
                files::meta_path(out).display()
            );
        }
        None => {
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::new(stdout.lock());
            files::write_unlabelled_to(&mut w, set.names(), &data, format)?;
            w.flush()?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `features extract --grids DIR --shard K/N -o OUT`: the shard's rows and `OUT.shard.json`
/// (an empty shard writes the sidecar only).
fn extract_shard(
    defs: &DefsArgs,
    set: &FeatureSet,
    dir: &Path,
    ds: &GridDataset,
    shard: topograsp_pipeline::shard::Shard,
    out: &Path,
    format: Format,
) -> Result<ExitCode> {
    use topograsp_pipeline::cache::hash_file;
    use topograsp_pipeline::merge::{job_key, owned_rows, Kind, ShardSidecar};
    let mut grids_hash = String::new();
    for f in ["grids.npy", "index.csv", "meta.json"] {
        let p = dir.join(f);
        let (n, h) = hash_file(&p).with_context(|| format!("reading {}", p.display()))?;
        grids_hash.push_str(&format!("{f} {n} {h};"));
    }
    let job = job_key(
        Kind::Features,
        &[
            ("spec", set.spec().to_string()),
            ("haf_count", defs.haf_count.to_string()),
            ("compat", defs.haf_grasping_compat.to_string()),
            ("grids", grids_hash),
            ("format", format!("{format:?}")),
        ],
    );
    let part = owned_rows(ds, shard);
    if !part.is_empty() {
        let features = set
            .extract_dataset(&part)
            .with_context(|| format!("extracting features of {}", dir.display()))?;
        files::write_features(out, &features, &part.sources, format)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    ShardSidecar::new(Kind::Features, shard, ds.len(), job).write(out)?;
    eprintln!(
        "shard {shard}: wrote {} of {} rows x {} features ({}) to {} (+ {}, {})",
        part.len(),
        ds.len(),
        set.len(),
        set.spec(),
        out.display(),
        files::meta_path(out).display(),
        ShardSidecar::path_of(Kind::Features, out).display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Reads a grid from `.csv` (one line per row), `.json` (as `topograsp grid --format json`
/// writes it) or a 2-D `.npy` (float32 or float64): by the extension, else by the content (the
/// `.npy` magic, a JSON object, else csv). Every cell must hold a finite height.
fn read_grid(path: &Path) -> Result<HeightGrid> {
    let bytes = std::fs::read(path).with_context(|| format!("reading grid {}", path.display()))?;
    let format = GridFileFormat::from_extension(path).unwrap_or(GridFileFormat::sniff(&bytes));
    let grid = parse_grid(&bytes, &path.display().to_string(), format, 0.01)?;
    let hint = match format {
        GridFileFormat::Json => " (null: an empty cell of a `topograsp grid --fill nan` grid)",
        _ => "",
    };
    check_finite(grid, path, hint)
}

fn check_finite(grid: HeightGrid, path: &Path, hint: &str) -> Result<HeightGrid> {
    if let Some(k) = grid.cells.iter().position(|v| !v.is_finite()) {
        bail!(
            "{}: cell row {}, column {} is {}{hint}; features need a finite height in every \
             cell (make the grid with --fill zero, min or a height)",
            path.display(),
            k / grid.cols.max(1),
            k % grid.cols.max(1),
            grid.cells[k]
        );
    }
    Ok(grid)
}

fn generate(a: GenerateArgs) -> Result<ExitCode> {
    let ds = GridDataset::read(&a.grids)
        .with_context(|| format!("reading grid dataset {}", a.grids.display()))?;
    if !(a.max_corr > 0.0 && a.max_corr <= 1.0) {
        bail!("--max-corr {}: expected a number in (0, 1]", a.max_corr);
    }
    let cfg = GenerateConfig {
        count: a.count,
        max_abs_corr: a.max_corr,
        ..GenerateConfig::default()
    };
    let t = std::time::Instant::now();
    let g = generate_hafs(ds.rows, ds.cols, &ds.grids, &ds.labels, &cfg)
        .with_context(|| format!("ranking HAF candidates on {}", a.grids.display()))?;
    let n_pos = ds.labels.iter().filter(|&&l| l > 0).count();
    let description = format!(
        "{} HAFs selected by `topograsp features generate --count {} --max-corr {}` from {} \
         candidates by F-score on {} grids ({} positive, {} negative) of {}",
        g.features.len(),
        a.count,
        a.max_corr,
        g.n_candidates,
        ds.len(),
        n_pos,
        ds.len() - n_pos,
        a.grids.file_name().map_or_else(
            || a.grids.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        )
    );
    let text = to_toml(&g.features, &description);
    topograsp_io::write_bytes_atomic(&a.output, text.as_bytes())
        .with_context(|| format!("writing {}", a.output.display()))?;
    if let Some(p) = &a.shaf {
        let text = to_toml(
            &shaf_strips(),
            "21 SHAF strips made by rule (topograsp_features::generate::shaf_strips)",
        );
        topograsp_io::write_bytes_atomic(p, text.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    writeln!(w, "name\tfscore\tregions")?;
    for (f, s) in g.features.iter().zip(&g.fscores) {
        writeln!(w, "{}\t{s:.6}\t{}", f.name, describe(&f.def))?;
    }
    w.flush()?;
    eprintln!(
        "ranked {} candidates on {} grids in {:.1} s; kept {} (skipped {} near-duplicates); wrote {}",
        g.n_candidates,
        ds.len(),
        t.elapsed().as_secs_f64(),
        g.features.len(),
        g.n_skipped_correlated,
        a.output.display()
    );
    if g.features.len() < a.count {
        eprintln!(
            "warning: only {} candidates with a positive F-score and no near-duplicate (asked for {})",
            g.features.len(),
            a.count
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn describe(def: &FeatureDef) -> String {
    let regions = |rs: &[topograsp_features::Region]| {
        rs.iter()
            .map(|r| format!("{}*[{}..{},{}..{}]", r.weight, r.x1, r.x2, r.y1, r.y2))
            .collect::<Vec<_>>()
            .join(" ")
    };
    match def {
        FeatureDef::Haf { regions: rs } => format!("haf {}", regions(rs)),
        FeatureDef::Shaf { regions: rs } => format!("shaf {}", regions(rs)),
        FeatureDef::Cf { radius } => format!("cf r={radius}"),
        FeatureDef::Dicf { radius } => format!("dicf r={radius}"),
        FeatureDef::Bcf { radius } => format!("bcf r={radius}"),
    }
}

fn list(a: ListArgs) -> Result<ExitCode> {
    let set = DefsArgs {
        defs: a.spec,
        haf_count: a.haf_count,
        haf_grasping_compat: a.haf_grasping_compat,
    }
    .set()?;
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    for f in set.features() {
        if a.long {
            writeln!(w, "{}\t{}", f.name, describe(&f.def))?;
        } else {
            writeln!(w, "{}", f.name)?;
        }
    }
    w.flush()?;
    Ok(ExitCode::SUCCESS)
}
