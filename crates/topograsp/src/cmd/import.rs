//! `topograsp import cornell`, `import rectangles`: rectangle-labelled images (the Cornell
//! grasping dataset, or any cloud + rectangles in pixels) as grid datasets. The work is
//! `topograsp_import`'s; this module turns flags into its options and prints its report.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_import::table::TableOptions;
use topograsp_import::{
    cornell, generic, Corners, ImageSize, ImportOptions, Imported, Intrinsics, Negatives, Objects,
    PixelMapping,
};

use crate::cmd::common::{parse_floats, progress, vec3};
use crate::cmd::grid::{Augment, GridOptions};

/// The import subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum ImportCommand {
    /// The Cornell grasping dataset: its folders of pcdNNNN.txt clouds and pcdNNNNcpos.txt /
    /// pcdNNNNcneg.txt rectangles -> a grid dataset (group = image, chunk = object fold).
    Cornell(CornellArgs),
    /// Any clouds with grasp rectangles in image pixels, listed in a CSV of
    /// cloud,rectangles[,label][,object] pairs -> a grid dataset.
    Rectangles(RectanglesArgs),
}

/// Options shared by both imports.
#[derive(Debug, clap::Args)]
pub struct CommonImport {
    /// Output folder: grids.npy, index.csv, meta.json (the standard grid dataset) and
    /// rectangles.csv (each rectangle's centre, roll, opening).
    #[arg(short = 'o', long = "output", value_name = "DATASET")]
    pub output: PathBuf,
    /// Which edge of a rectangle is the opening: opening-first (p0 -> p1 along the closing
    /// direction, as GG-CNN and the other community readers take Cornell's files) or
    /// plate-first (p0 -> p1 along the gripper plate, the dataset README's wording).
    #[arg(long, default_value = "opening-first", value_name = "ORDER",
          value_parser = clap::builder::PossibleValuesParser::new(Corners::NAMES))]
    pub corners: String,
    /// The clouds' unit: mm, cm, m, or metres per unit as a number [default: mm for
    /// `import cornell` (the dataset's), m for `import rectangles`].
    #[arg(long, value_name = "UNIT")]
    pub units: Option<String>,
    /// Folds of objects (the dataset's chunks, for leave-one-chunk-out): 1..=255.
    #[arg(long, default_value_t = 5, value_name = "K")]
    pub chunks: usize,
    /// Add mirrored grids (in the original's group and chunk).
    #[arg(long, value_enum, default_value_t = Augment::None)]
    pub augment: Augment,
    #[command(flatten)]
    pub grid: GridOptions,
    /// A point within this distance of the table plane is on the table, metres.
    #[arg(long = "table-tolerance", default_value_t = 0.01, value_name = "M")]
    pub table_tolerance: f64,
    /// Seed of the table fit (RANSAC); the same seed gives the same dataset.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub seed: u64,
    /// The table normal's side in the clouds' frame when the points under the rectangles do
    /// not tell (objects stand on the table, so most off-table points under rectangles are
    /// above it).
    #[arg(long, value_parser = vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub up: Option<[f64; 3]>,
    /// Draw this rectangle (its source as index.csv names it, e.g. 01/pcd0100cpos.txt#1):
    /// the image around it, its patch in the grasp frame and its grid, side by side, into
    /// DATASET/pictures/. Repeat for more.
    #[arg(long = "picture", value_name = "SOURCE")]
    pub pictures: Vec<String>,
}

/// Arguments of `topograsp import cornell`.
///
/// Reads the Cornell grasping dataset as it unpacks (folders 01 ... 10, or any folders of
/// pcdNNNN.txt, pcdNNNNcpos.txt, pcdNNNNcneg.txt) and z.txt for each image's object. Each
/// rectangle becomes the 14 x 14 height grid of its grasp, built as `topograsp grid` builds
/// one: the table plane fitted from the cloud, the centre's 3D point, the closing direction on
/// the table as the grid's rows. Label +1 for cpos, -1 for cneg; group = the image; chunk = a
/// fold of objects, so leave-one-chunk-out splits by object. See docs/real-data.md.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Bad data is reported per file on stderr and left out: a missing or \
    unreadable cloud, a cloud with another header, an image without an object in z.txt (exit \
    status 1); rectangles with NaN corners, outside the image or over missing pixels (counted). \
    Then one summary line; stdout gets the one result line."
)]
pub struct CornellArgs {
    /// The dataset's folder (holding 01 ... 10 and z.txt).
    pub dir: PathBuf,
    /// The image -> object mapping (z.txt's format: `image object description background`);
    /// default DIR/z.txt, else DIR/processedData/z.txt (where the dataset's processedData.zip
    /// unpacks it).
    #[arg(long, value_name = "FILE", conflicts_with = "per_image")]
    pub objects: Option<PathBuf>,
    /// No mapping: each image is its own object (chunks are then folds of images, so
    /// leave-one-chunk-out is image-wise).
    #[arg(long = "per-image")]
    pub per_image: bool,
    #[command(flatten)]
    pub common: CommonImport,
}

/// Arguments of `topograsp import rectangles`.
///
/// LIST is a CSV file with a header: cloud,rectangles and optionally label (1, -1; empty: -1
/// when the rectangle file's name holds `cneg`, else +1) and object (a whole number; empty: the
/// image is its own object). Paths are relative to LIST. Rectangle files are Cornell's four
/// `x y` lines per rectangle or Jacquard's `x;y;theta;opening;jaw` lines (detected per file).
/// A cloud's pixels come from --index-field, --intrinsics, or (default) the cloud being
/// organised (WIDTH x HEIGHT = the image).
#[derive(Debug, clap::Args)]
pub struct RectanglesArgs {
    /// The list of cloud,rectangles pairs.
    pub list: PathBuf,
    /// The field that holds each point's pixel (row * width + column), as Cornell's `index`.
    #[arg(
        long = "index-field",
        value_name = "FIELD",
        requires = "image",
        conflicts_with = "intrinsics"
    )]
    pub index_field: Option<String>,
    /// Pinhole intrinsics FX,FY,CX,CY (pixels) of clouds in the camera's optical frame (z
    /// forward, x right, y down); each point is projected to its pixel, the nearest kept.
    #[arg(long, value_name = "FX,FY,CX,CY", requires = "image")]
    pub intrinsics: Option<String>,
    /// The image size WIDTHxHEIGHT, for --index-field and --intrinsics.
    #[arg(long, value_name = "WxH")]
    pub image: Option<String>,
    /// The negatives of positives-only (Jacquard) files: rotated (each positive turned by 90
    /// degrees about its centre, unless a positive covers the turned grasp within 30 degrees)
    /// or none.
    #[arg(long, default_value = "rotated", value_name = "KIND",
          value_parser = clap::builder::PossibleValuesParser::new(Negatives::NAMES))]
    pub negatives: String,
    #[command(flatten)]
    pub common: CommonImport,
}

fn units(text: Option<&str>, default: f64) -> Result<f64> {
    Ok(match text {
        None => default,
        Some("mm") => 0.001,
        Some("cm") => 0.01,
        Some("m") => 1.0,
        Some(t) => match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => v,
            _ => bail!("--units {t:?}: expected mm, cm, m or metres per unit (a number > 0)"),
        },
    })
}

fn options(
    c: &CommonImport,
    mapping: PixelMapping,
    metres_per_unit: f64,
    up: [f64; 3],
) -> Result<ImportOptions> {
    let opts = ImportOptions {
        grid: c.grid.config()?,
        flips: c.augment == Augment::Flips,
        corners: Corners::parse(&c.corners).map_err(anyhow::Error::msg)?,
        mapping,
        metres_per_unit,
        table: TableOptions {
            tolerance_m: c.table_tolerance,
            seed: c.seed,
            ..TableOptions::default()
        },
        up: c.up.unwrap_or(up),
        chunks: c.chunks,
        pictures: c.pictures.clone(),
        ..ImportOptions::default()
    };
    opts.validate()?;
    Ok(opts)
}

/// `topograsp import ...`.
pub fn import(c: ImportCommand) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    match c {
        ImportCommand::Cornell(a) => {
            let opts = options(
                &a.common,
                PixelMapping::cornell(),
                units(a.common.units.as_deref(), 0.001)?,
                [0.0, 0.0, 1.0],
            )?;
            let objects = match (&a.objects, a.per_image) {
                (Some(f), _) => Objects::File(f.clone()),
                (None, true) => Objects::PerImage,
                (None, false) => Objects::InFolder,
            };
            let pb = progress(cornell::count_images(&a.dir) as u64, "images");
            let out = cornell::import_cornell(&a.dir, &objects, &opts, &|| pb.inc(1))
                .map_err(|e| match e {
                    topograsp_import::ImportError::Layout { .. }
                        if matches!(objects, Objects::InFolder) =>
                    {
                        anyhow::Error::new(e).context(
                            "give --objects FILE or --per-image when there is no DIR/z.txt or DIR/processedData/z.txt",
                        )
                    }
                    e => anyhow::Error::new(e),
                })
                .with_context(|| format!("importing the Cornell folder {}", a.dir.display()))?;
            pb.finish_and_clear();
            finish(&out, &a.common.output, started)
        }
        ImportCommand::Rectangles(a) => {
            let size = a
                .image
                .as_deref()
                .map(ImageSize::parse)
                .transpose()
                .map_err(anyhow::Error::msg)
                .context("--image")?;
            let (mapping, up) = match (&a.index_field, &a.intrinsics, size) {
                (Some(f), None, Some(size)) => (PixelMapping::IndexField { field: f.clone(), size }, [0.0, 0.0, 1.0]),
                (None, Some(t), Some(size)) => {
                    let [fx, fy, cx, cy] = parse_floats::<4>(t, "--intrinsics")?;
                    if fx <= 0.0 || fy <= 0.0 {
                        bail!("--intrinsics {t:?}: expected focal lengths FX, FY > 0 pixels");
                    }
                    // the optical frame looks along +z: the table's up faces the camera
                    (PixelMapping::Intrinsics { intrinsics: Intrinsics { fx, fy, cx, cy }, size }, [0.0, 0.0, -1.0])
                }
                (None, None, None) => (PixelMapping::Organised, [0.0, 0.0, 1.0]),
                (None, None, Some(_)) => bail!("--image is for --index-field or --intrinsics (an organised cloud gives its own size)"),
                _ => bail!("give --index-field FIELD or --intrinsics FX,FY,CX,CY (with --image WxH), or neither for organised clouds"),
            };
            let mut opts = options(
                &a.common,
                mapping,
                units(a.common.units.as_deref(), 1.0)?,
                up,
            )?;
            opts.negatives = Negatives::parse(&a.negatives).map_err(anyhow::Error::msg)?;
            let jobs = generic::read_pairs(&a.list)?;
            let pb = progress(jobs.len() as u64, "images");
            let out = topograsp_import::import_images(&jobs, &opts, &|| pb.inc(1))?;
            pb.finish_and_clear();
            finish(&out, &a.common.output, started)
        }
    }
}

fn finish(
    out: &Imported,
    output: &std::path::Path,
    started: std::time::Instant,
) -> Result<ExitCode> {
    for line in out.report.lines() {
        eprintln!("{line}");
    }
    eprintln!("{}", out.report.summary());
    if out.dataset.is_empty() {
        bail!(
            "no rectangle became a grid: nothing written to {}",
            output.display()
        );
    }
    out.write(output)
        .with_context(|| format!("writing the grid dataset {}", output.display()))?;
    let meta = out.dataset.meta(Some(out.fill));
    let n = |k: usize, one: &str, many: &str| topograsp_import::report::plural(k, one, many);
    println!(
        "{}: {} of {}x{} ({} of {}{}), {} positive, {} negative, {}, {}; {} skipped; {:.2} s",
        output.display(),
        n(meta.count, "grid", "grids"),
        meta.rows,
        meta.cols,
        n(out.report.used, "rectangle", "rectangles"),
        n(out.report.images_used, "image", "images"),
        if meta.count > out.report.used {
            " x 4 flips"
        } else {
            ""
        },
        meta.positives,
        meta.negatives,
        n(meta.groups, "group", "groups"),
        n(meta.chunks.unwrap_or(0), "chunk", "chunks"),
        n(out.report.skipped_files.len(), "file", "files"),
        started.elapsed().as_secs_f64()
    );
    for (source, _) in &out.pictures {
        eprintln!(
            "picture of {source}: {}",
            output
                .join("pictures")
                .join(topograsp_import::picture::picture_name(source))
                .display()
        );
    }
    Ok(if out.report.skipped_files.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
