//! Feature files: svmlight/libsvm text, CSV and `.npy`, each with a JSON sidecar
//! `<file>.meta.json` that keeps the attribute names, labels, group ids, chunk ids and sources,
//! so that later splits keep groups together and leave-one-chunk-out finds the chunks.
//!
//! The sidecar is version 2: `chunks` (one id per row, or `null` when the rows have none) is
//! new. A version 1 sidecar still reads, without chunks; its `groups` are read as groups (but
//! rows extracted from a version 1 grid dataset made by `grids --dataset` carry the synth chunk
//! there: extract them again from a rebuilt dataset to get scene groups and chunks).
//!
//! * **svmlight** (`label index:value ...`): as libsvm and scikit-learn's `load_svmlight_file`
//!   read it: label `+1` (grasp succeeds) or `-1` (fails), 1-based increasing indices, zeros
//!   omitted as libsvm does.
//! * **csv**: a header `label,<attribute names>`, then one line per instance.
//! * **npy**: an `n x d` float64 matrix (`numpy.load`); the labels are in the sidecar.
//!
//! Label `0` marks an *unlabelled* row (the features of a grid nobody labelled, as
//! [`write_unlabelled`] writes them): in svmlight and csv it is the label field, in the sidecar
//! the row's entry of `labels`; a csv whose header has no `label` column and an `.npy` without
//! a sidecar hold unlabelled rows only. [`read_features`] wants labelled rows (it is what
//! training and evaluation read) and names the file and line of an unlabelled one;
//! [`read_feature_rows`] takes both, for prediction.
//!
//! Values are written as the shortest decimal text that reads back to the same `f64`, so a
//! round trip is exact. Readers name the file and line of a problem and what was expected.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use topograsp_data::Dataset;
use topograsp_io::limits::MAX_FEATURES;

use crate::files_text::{read_csv, read_svmlight, Parsed};
use crate::{FeatureError, Result};

/// A feature file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `label index:value ...` (libsvm).
    Svmlight,
    /// Header of names, one line per instance.
    Csv,
    /// NumPy `.npy` float64 matrix.
    Npy,
}

impl Format {
    /// The format a path's extension suggests: `.csv`, `.npy`, else svmlight.
    pub fn from_path(path: &Path) -> Format {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref()
        {
            Some("csv") => Format::Csv,
            Some("npy") => Format::Npy,
            _ => Format::Svmlight,
        }
    }

    /// The format called `name` (`svmlight`, `libsvm`, `csv`, `npy`).
    pub fn from_name(name: &str) -> Option<Format> {
        match name {
            "svmlight" | "libsvm" => Some(Format::Svmlight),
            "csv" => Some(Format::Csv),
            "npy" => Some(Format::Npy),
            _ => None,
        }
    }
}

/// A feature file read back: the dataset (labels, groups, names) and each row's source.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureFile {
    /// Features, labels, group ids and attribute names.
    pub dataset: Dataset,
    /// Where each row came from (empty strings when unknown).
    pub sources: Vec<String>,
}

/// The rows of a feature file as written, labelled or not: what [`read_feature_rows`] returns.
///
/// A row's label is `+1`, `-1` or `0` (unlabelled). [`FeatureRows::into_labelled`] turns the
/// rows into a [`FeatureFile`] when every row is labelled.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureRows {
    /// The file, as its path displays (for messages).
    pub file: String,
    /// The values, row-major, `n_features` per row.
    pub x: Vec<f64>,
    /// Number of attributes (columns).
    pub n_features: usize,
    /// Label of each row: +1, -1, or 0 = unlabelled.
    pub labels: Vec<i8>,
    /// Attribute names (`f1`, `f2`, ... when the file names none).
    pub feature_names: Vec<String>,
    /// Group id of each row (the row number when there is no sidecar).
    pub groups: Vec<u64>,
    /// Chunk id of each row, when the sidecar records chunks.
    pub chunks: Option<Vec<u8>>,
    /// Where each row came from (empty strings when unknown).
    pub sources: Vec<String>,
    /// The 1-based line of each row in a text file; empty for `.npy`.
    pub lines: Vec<usize>,
    /// Why every row is unlabelled when the file has no labels at all (a csv header without
    /// `label`, an `.npy` without sidecar); `None` when labels were read.
    no_labels: Option<String>,
}

impl FeatureRows {
    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.labels.len()
    }

    /// Number of unlabelled rows (label 0).
    pub fn n_unlabelled(&self) -> usize {
        self.labels.iter().filter(|&&l| l == 0).count()
    }

    /// Row `i`'s values.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.n_features..(i + 1) * self.n_features]
    }

    /// `file:line` of row `i` (`file, row N` for `.npy`).
    pub fn place(&self, i: usize) -> String {
        match self.lines.get(i) {
            Some(line) => format!("{}:{line}", self.file),
            None => format!("{}, row {}", self.file, i + 1),
        }
    }

    /// The labelled dataset of these rows; no rows, or an unlabelled row (label 0), is an error
    /// naming the file (and the line of the first unlabelled row, saying that only prediction
    /// takes unlabelled rows).
    pub fn into_labelled(self) -> Result<FeatureFile> {
        if self.n_rows() == 0 {
            return Err(FeatureError::file(
                &self.file,
                "no rows: train, evaluate, cv and compare need labelled rows (+1 = grasp \
                 succeeds, -1 = fails)",
            ));
        }
        if let Some(first) = self.labels.iter().position(|&l| l == 0) {
            let (n, k) = (self.n_rows(), self.n_unlabelled());
            let rows = if n == 1 {
                "1 row".to_string()
            } else {
                format!("{n} rows")
            };
            let why = match &self.no_labels {
                Some(why) => format!("{why}, so every row is unlabelled ({rows})"),
                None if k == n => format!("label 0: every row is unlabelled ({rows})"),
                None => format!(
                    "label 0: row {} is unlabelled ({k} of {rows} are)",
                    first + 1
                ),
            };
            return Err(FeatureError::file(
                self.place(first),
                format!(
                    "{why}; the file holds unlabelled rows (e.g. the features of a grid from \
                     `features extract --grid`), which only `topograsp predict` takes; train, \
                     evaluate, cv and compare need labels +1 (grasp succeeds) or -1 (fails)"
                ),
            ));
        }
        let ds = Dataset::new(self.x, self.n_features, self.labels)?
            .with_groups(self.groups)?
            .with_chunks(self.chunks)?
            .with_feature_names(self.feature_names)?;
        Ok(FeatureFile {
            dataset: ds,
            sources: self.sources,
        })
    }
}

/// The sidecar of a feature file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// Always `"topograsp-feature-meta"`.
    pub format: String,
    /// Sidecar version ([`META_VERSION`]; version 1 still reads, without chunks).
    pub version: u32,
    /// Number of rows of the feature file.
    pub n_rows: usize,
    /// Attribute names, one per column.
    pub feature_names: Vec<String>,
    /// Label of each row: +1, -1, or 0 = unlabelled.
    pub labels: Vec<i8>,
    /// Group id of each row.
    pub groups: Vec<u64>,
    /// Chunk id of each row, or `None` when the rows have none (and in version 1).
    #[serde(default)]
    pub chunks: Option<Vec<u8>>,
    /// Source of each row.
    pub sources: Vec<String>,
}

const META_FORMAT: &str = "topograsp-feature-meta";

/// The sidecar version written (2: `chunks`); version 1 reads as rows without chunks.
pub const META_VERSION: u32 = 2;

/// The sidecar path of a feature file: `<file>.meta.json`.
pub fn meta_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".meta.json");
    PathBuf::from(s)
}

/// Formats `v` as the shortest text that parses back to the same `f64`.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Writes `ds` (and `sources`, one per row or none) to `path` in `format`, plus the sidecar
/// `<path>.meta.json`; both atomically.
pub fn write_features(path: &Path, ds: &Dataset, sources: &[String], format: Format) -> Result<()> {
    let n = ds.n_rows();
    if !sources.is_empty() && sources.len() != n {
        return Err(FeatureError::Shape(format!(
            "{} sources for {n} rows",
            sources.len()
        )));
    }
    let io = |e| FeatureError::io(path, e);
    match format {
        Format::Npy => {
            topograsp_io::npy::write(path, &[n, ds.n_features()], ds.features().data)
                .map_err(|e| FeatureError::file(path.display().to_string(), e.to_string()))?;
        }
        _ => topograsp_io::write_atomic(path, |w| write_labelled_to(w, ds, format)).map_err(io)?,
    }
    write_meta(
        path,
        &ds.feature_names,
        ds.labels().to_vec(),
        ds.groups.clone(),
        ds.chunks.clone(),
        sources,
    )
}

/// Writes the sidecar of `path` (atomically); `sources` is one per row or empty.
fn write_meta(
    path: &Path,
    names: &[String],
    labels: Vec<i8>,
    groups: Vec<u64>,
    chunks: Option<Vec<u8>>,
    sources: &[String],
) -> Result<()> {
    let n = labels.len();
    let meta = Meta {
        format: META_FORMAT.into(),
        version: META_VERSION,
        n_rows: n,
        feature_names: names.to_vec(),
        labels,
        groups,
        chunks,
        sources: if sources.is_empty() {
            vec![String::new(); n]
        } else {
            sources.to_vec()
        },
    };
    let mp = meta_path(path);
    let text = serde_json::to_string(&meta).expect("the sidecar serialises");
    topograsp_io::write_bytes_atomic(&mp, text.as_bytes()).map_err(|e| FeatureError::io(&mp, e))?;
    Ok(())
}

/// Writes `ds` as svmlight or CSV text to `w` (no sidecar; `.npy` is not text and is refused).
pub fn write_labelled_to(w: &mut dyn Write, ds: &Dataset, format: Format) -> std::io::Result<()> {
    let x = ds.features();
    let labels = ds.labels();
    let mut line = String::new();
    match format {
        Format::Svmlight => {
            for i in 0..ds.n_rows() {
                line.clear();
                line.push_str(if labels[i] > 0 { "+1" } else { "-1" });
                for (k, &v) in x.row(i).iter().enumerate() {
                    if v != 0.0 {
                        line.push(' ');
                        line.push_str(&(k + 1).to_string());
                        line.push(':');
                        line.push_str(&fmt_value(v));
                    }
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
        }
        Format::Csv => {
            writeln!(w, "label,{}", ds.feature_names.join(","))?;
            for i in 0..ds.n_rows() {
                line.clear();
                line.push_str(if labels[i] > 0 { "1" } else { "-1" });
                for &v in x.row(i) {
                    line.push(',');
                    line.push_str(&fmt_value(v));
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
        }
        Format::Npy => {
            return Err(std::io::Error::other(
                "an .npy feature file cannot be written as text; give an output file",
            ))
        }
    }
    Ok(())
}

/// Writes unlabelled feature rows (e.g. the windows of one grid): svmlight with label `0`, CSV
/// with a header of names only, or an `n x d` `.npy`. No sidecar.
pub fn write_unlabelled(path: &Path, names: &[String], data: &[f64], format: Format) -> Result<()> {
    let d = names.len();
    if d == 0 || !data.len().is_multiple_of(d) {
        return Err(FeatureError::Shape(format!(
            "{} values do not form rows of {d} features",
            data.len()
        )));
    }
    let io = |e| FeatureError::io(path, e);
    match format {
        Format::Npy => topograsp_io::npy::write(path, &[data.len() / d, d], data)
            .map_err(|e| FeatureError::file(path.display().to_string(), e.to_string()))?,
        _ => topograsp_io::write_atomic(path, |w| write_unlabelled_to(w, names, data, format))
            .map_err(io)?,
    }
    Ok(())
}

/// Writes unlabelled feature rows like [`write_unlabelled`] plus the sidecar `<path>.meta.json`
/// (the names; label 0, its own group and its `sources` entry for every row; `sources` is one
/// per row or empty), so that [`read_feature_rows`] reads the names back in every format,
/// `.npy` included.
pub fn write_unlabelled_features(
    path: &Path,
    names: &[String],
    data: &[f64],
    sources: &[String],
    format: Format,
) -> Result<()> {
    write_unlabelled(path, names, data, format)?;
    let n = data.len() / names.len();
    if !sources.is_empty() && sources.len() != n {
        return Err(FeatureError::Shape(format!(
            "{} sources for {n} rows",
            sources.len()
        )));
    }
    write_meta(
        path,
        names,
        vec![0; n],
        (0..n as u64).collect(),
        None,
        sources,
    )
}

/// Writes unlabelled rows as text (svmlight with label `0`, or CSV with a header of names) to `w`.
pub fn write_unlabelled_to(
    w: &mut dyn Write,
    names: &[String],
    data: &[f64],
    format: Format,
) -> std::io::Result<()> {
    let d = names.len().max(1);
    if format == Format::Csv {
        writeln!(w, "{}", names.join(","))?;
    }
    let mut line = String::new();
    for row in data.chunks_exact(d) {
        line.clear();
        if format == Format::Csv {
            for (k, &v) in row.iter().enumerate() {
                if k > 0 {
                    line.push(',');
                }
                line.push_str(&fmt_value(v));
            }
        } else {
            line.push('0');
            for (k, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    line.push_str(&format!(" {}:{}", k + 1, fmt_value(v)));
                }
            }
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

fn read_meta(path: &Path) -> Result<Option<Meta>> {
    let mp = meta_path(path);
    let text = match std::fs::read_to_string(&mp) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(FeatureError::io(&mp, e)),
    };
    let meta: Meta = serde_json::from_str(&text).map_err(|e| {
        FeatureError::file(
            format!("{}:{}", mp.display(), e.line()),
            format!("not a feature-file sidecar: {e}"),
        )
    })?;
    let place = mp.display().to_string();
    if meta.format != META_FORMAT || !(1..=META_VERSION).contains(&meta.version) {
        return Err(FeatureError::file(
            place,
            format!(
                "format {:?} version {} (expected {META_FORMAT:?} version 1 to {META_VERSION})",
                meta.format, meta.version
            ),
        ));
    }
    if let Some(k) = meta.labels.iter().position(|l| !(-1..=1).contains(l)) {
        return Err(FeatureError::file(
            place,
            format!(
                "labels[{k}] is {} (expected +1, -1 or 0 = unlabelled)",
                meta.labels[k]
            ),
        ));
    }
    if meta.labels.len() != meta.n_rows
        || meta.groups.len() != meta.n_rows
        || meta.sources.len() != meta.n_rows
        || meta.chunks.as_ref().is_some_and(|c| c.len() != meta.n_rows)
    {
        return Err(FeatureError::file(
            place,
            format!(
                "{} labels, {} groups, {} chunks and {} sources for n_rows = {} (expected one of \
                 each per row; chunks may be null)",
                meta.labels.len(),
                meta.groups.len(),
                meta.chunks
                    .as_ref()
                    .map_or("no".to_string(), |c| c.len().to_string()),
                meta.sources.len(),
                meta.n_rows
            ),
        ));
    }
    Ok(Some(meta))
}

/// Reads a feature file written by [`write_features`] (or any svmlight / CSV file with labels
/// +1/-1); the format comes from the extension (`.csv`, `.npy`, anything else svmlight). The
/// sidecar, when present, supplies names, groups and sources (and the labels of `.npy`).
///
/// Every row must be labelled: a row with label 0 (see [`read_feature_rows`] for files that
/// may hold such rows) is an error naming the file and line.
pub fn read_features(path: &Path) -> Result<FeatureFile> {
    let (rows, has_meta) = read_rows(path)?;
    if !has_meta && Format::from_path(path) == Format::Npy {
        return Err(FeatureError::file(
            &rows.file,
            format!(
                "an .npy feature file needs its sidecar {} for the labels (without one it holds \
                 unlabelled rows, which only `topograsp predict` takes)",
                meta_path(path).display()
            ),
        ));
    }
    rows.into_labelled()
}

/// Reads a feature file like [`read_features`], but keeps unlabelled rows (label 0): the rows a
/// prediction takes. Besides label 0 in svmlight, csv and the sidecar, a csv whose header has
/// no `label` column (`<names>` only) and an `.npy` without a sidecar are read as unlabelled
/// rows.
///
/// ```
/// use topograsp_features::files::{read_feature_rows, read_features};
///
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("grid.svm");
/// std::fs::write(&p, "0 1:0.5 2:2\n+1 2:1\n").unwrap();
/// let rows = read_feature_rows(&p).unwrap();
/// assert_eq!(rows.labels, vec![0, 1]);
/// assert_eq!(rows.row(0), &[0.5, 2.0]);
/// assert_eq!(rows.n_unlabelled(), 1);
/// // Training data must be labelled: read_features names the line of the unlabelled row.
/// let e = read_features(&p).unwrap_err().to_string();
/// assert!(e.starts_with(&format!("{}:1: label 0", p.display())), "{e}");
/// ```
pub fn read_feature_rows(path: &Path) -> Result<FeatureRows> {
    Ok(read_rows(path)?.0)
}

/// The rows of `path` and whether it has a sidecar.
fn read_rows(path: &Path) -> Result<(FeatureRows, bool)> {
    let name = path.display().to_string();
    let meta = read_meta(path)?;
    let has_meta = meta.is_some();
    let format = Format::from_path(path);
    let parsed = match format {
        Format::Npy => {
            let a = topograsp_io::npy::read::<f64>(path)
                .map_err(|e| FeatureError::file(&name, e.to_string()))?;
            if a.shape.len() != 2 || a.shape[1] == 0 {
                return Err(FeatureError::file(
                    &name,
                    format!(
                        "array of shape {:?} (expected rows x features, at least one feature)",
                        a.shape
                    ),
                ));
            }
            // A shape (0, 2^64 - 1) holds no data bytes: bound the width before naming columns.
            if a.shape[1] > MAX_FEATURES {
                return Err(FeatureError::file(
                    &name,
                    format!(
                        "array of shape {:?}: {} features are above the limit of {MAX_FEATURES}",
                        a.shape, a.shape[1]
                    ),
                ));
            }
            let n = a.shape[0];
            if let Some(k) = a.data.iter().position(|v| !v.is_finite()) {
                return Err(FeatureError::file(
                    format!("{name}, row {}", k / a.shape[1] + 1),
                    format!(
                        "column {} is {} (features must be finite numbers)",
                        k % a.shape[1] + 1,
                        a.data[k]
                    ),
                ));
            }
            let (labels, no_labels) = match &meta {
                Some(m) => (m.labels.clone(), None),
                None => (
                    vec![0; n],
                    Some("an .npy feature file without a sidecar has no labels".to_string()),
                ),
            };
            Parsed {
                x: a.data,
                n_features: a.shape[1],
                labels,
                names: None,
                lines: Vec::new(),
                no_labels,
            }
        }
        Format::Csv => read_csv(path, &name)?,
        Format::Svmlight => {
            read_svmlight(path, &name, meta.as_ref().map(|m| m.feature_names.len()))?
        }
    };
    let Parsed {
        x,
        n_features,
        labels,
        mut names,
        lines,
        no_labels,
    } = parsed;
    let n = labels.len();
    if x.len() != n * n_features {
        // Only an .npy can get here: its labels come from the sidecar.
        return Err(FeatureError::file(
            meta_path(path).display().to_string(),
            format!(
                "the sidecar lists {n} rows but {name} holds {} (was the feature file replaced \
                 without its sidecar?)",
                x.len() / n_features.max(1)
            ),
        ));
    }
    let mut groups: Vec<u64> = (0..n as u64).collect();
    let mut chunks = None;
    let mut sources = vec![String::new(); n];
    if let Some(m) = meta {
        let mp = meta_path(path).display().to_string();
        if m.n_rows != n || m.labels != labels {
            return Err(FeatureError::file(
                mp,
                format!(
                    "the sidecar describes {} rows with other labels than the {n} rows of {name} \
                     (was the feature file replaced without its sidecar?)",
                    m.n_rows
                ),
            ));
        }
        if m.feature_names.len() != n_features {
            return Err(FeatureError::file(
                mp,
                format!(
                    "{} attribute names for {n_features} features in {name}",
                    m.feature_names.len()
                ),
            ));
        }
        if let Some(header) = &names {
            if *header != m.feature_names {
                return Err(FeatureError::file(
                    mp,
                    format!("the attribute names differ from the header of {name}"),
                ));
            }
        }
        names = Some(m.feature_names);
        groups = m.groups;
        chunks = m.chunks;
        sources = m.sources;
    }
    let feature_names =
        names.unwrap_or_else(|| (1..=n_features).map(|k| format!("f{k}")).collect());
    Ok((
        FeatureRows {
            file: name,
            x,
            n_features,
            labels,
            feature_names,
            groups,
            chunks,
            sources,
            lines,
            no_labels,
        },
        has_meta,
    ))
}
