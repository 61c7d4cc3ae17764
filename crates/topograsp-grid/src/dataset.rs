//! Many labelled height grids on disk ([`GridDataset`]); the batch that builds them from clouds
//! is [`crate::batch`].
//!
//! # On disk (format version 2), a folder with
//! * `grids.npy`: `float32`, shape `(n, rows, cols)`, C order (`numpy.load` reads it);
//! * `index.csv`: header `index,label,group,chunk,flip,source`, then one line per grid in the
//!   order of `grids.npy`: its index (0-based), label `1` or `-1`, group id (always the scene:
//!   an original and its flips share one), chunk id (the synth scene's chunk 1-5, for
//!   leave-one-chunk-out; empty when the source has none), flip (`none`, `mirror_j`,
//!   `mirror_i`, `both`), and the source cloud's path (RFC 4180 quoting when it holds a comma,
//!   a quote or a line break);
//! * `meta.json`: `format_version`, `rows`, `cols`, `resolution_m`, `fill`, `count`,
//!   `positives`, `negatives`, `groups`, `chunks` (distinct ids, `null` when none), `flips`
//!   (count per flip), `tool`.
//!
//! **Version 1** (before chunks had a column) still reads: header `index,label,group,flip,source`,
//! no chunks. Its `group` is read as the group, but `topograsp grids --dataset` then stored the
//! synth *chunk* there, so such a dataset has no scene groups and no chunks: rebuild it to get
//! both (the pipeline's leave-one-chunk-out says so).
//!
//! Each file is written atomically (temp file + rename), `meta.json` last, after the temporary
//! files a killed writer left in the folder are removed; reading checks that the three agree
//! and names the file and line of any disagreement.
//!
//! In Python: `g = numpy.load("D/grids.npy"); idx = pandas.read_csv("D/index.csv")`.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Fill, Flip, GridError, HeightGrid, Result};

/// The on-disk format version this crate writes (it reads this one and version 1).
pub const FORMAT_VERSION: u32 = 2;

const INDEX_HEADER: &str = "index,label,group,chunk,flip,source";
/// The header of format version 1, without chunks.
const INDEX_HEADER_V1: &str = "index,label,group,flip,source";

/// Labelled grids, all of one size: grid `k` is `grids[k*rows*cols..(k+1)*rows*cols]`
/// (row-major), with `labels[k]` (+1 grasp succeeds / -1 fails), `groups[k]` (the scene),
/// `chunks[k]` (when the source has chunks), `sources[k]` and `flips[k]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridDataset {
    /// Rows of every grid.
    pub rows: usize,
    /// Columns of every grid.
    pub cols: usize,
    /// Cell edge, metres.
    pub resolution_m: f64,
    /// `n * rows * cols` heights.
    pub grids: Vec<f32>,
    /// +1 or -1 per grid.
    pub labels: Vec<i8>,
    /// Group id per grid: the scene (an original and its flips share one; splits keep groups
    /// together).
    pub groups: Vec<u64>,
    /// Chunk id per grid (a synth scene's chunk 1-5: many scenes share one), when the source
    /// has chunks; `None` otherwise.
    pub chunks: Option<Vec<u8>>,
    /// The cloud each grid came from.
    pub sources: Vec<String>,
    /// The mirror applied to each grid.
    pub flips: Vec<Flip>,
}

/// What `meta.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetMeta {
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// Rows of every grid.
    pub rows: usize,
    /// Columns of every grid.
    pub cols: usize,
    /// Cell edge, metres.
    pub resolution_m: f64,
    /// The fill policy of empty cells, when the writer knew it.
    pub fill: Option<Fill>,
    /// Number of grids.
    pub count: usize,
    /// Grids labelled +1.
    pub positives: usize,
    /// Grids labelled -1.
    pub negatives: usize,
    /// Distinct group ids.
    pub groups: usize,
    /// Distinct chunk ids, `None` when the grids have no chunks (and in version 1).
    #[serde(default)]
    pub chunks: Option<usize>,
    /// Grids per flip name.
    pub flips: BTreeMap<String, usize>,
    /// The program that wrote it.
    pub tool: String,
}

impl GridDataset {
    /// An empty dataset of `rows x cols` grids.
    pub fn new(rows: usize, cols: usize, resolution_m: f64) -> Self {
        Self {
            rows,
            cols,
            resolution_m,
            ..Self::default()
        }
    }

    /// Number of grids.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// True when there is no grid.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// The cells of grid `k`, row-major.
    pub fn cells(&self, k: usize) -> &[f32] {
        let n = self.rows * self.cols;
        &self.grids[k * n..(k + 1) * n]
    }

    /// Grid `k` as a [`HeightGrid`].
    pub fn grid(&self, k: usize) -> HeightGrid {
        HeightGrid {
            rows: self.rows,
            cols: self.cols,
            resolution_m: self.resolution_m,
            cells: self.cells(k).to_vec(),
        }
    }

    /// Appends one grid without a chunk; it must have this dataset's size and the label must be
    /// +1 or -1.
    pub fn push(
        &mut self,
        grid: &HeightGrid,
        label: i8,
        group: u64,
        source: &str,
        flip: Flip,
    ) -> Result<()> {
        self.push_in_chunk(grid, label, group, None, source, flip)
    }

    /// Appends one grid of `chunk` (every grid of a dataset has a chunk, or none has).
    pub fn push_in_chunk(
        &mut self,
        grid: &HeightGrid,
        label: i8,
        group: u64,
        chunk: Option<u8>,
        source: &str,
        flip: Flip,
    ) -> Result<()> {
        if self.is_empty() && chunk.is_some() && self.chunks.is_none() {
            self.chunks = Some(Vec::new());
        }
        match (&mut self.chunks, chunk) {
            (Some(c), Some(id)) => c.push(id),
            (None, None) => {}
            _ => {
                return Err(GridError::Config(
                    "every grid of a dataset has a chunk, or none has".into(),
                ))
            }
        }
        if grid.rows != self.rows || grid.cols != self.cols {
            return Err(GridError::Config(format!(
                "grid of {}x{} cells pushed into a dataset of {}x{} grids",
                grid.rows, grid.cols, self.rows, self.cols
            )));
        }
        check_label(label)?;
        self.grids.extend_from_slice(&grid.cells);
        self.labels.push(label);
        self.groups.push(group);
        self.sources.push(source.to_string());
        self.flips.push(flip);
        Ok(())
    }

    /// Checks that every per-grid list has one entry per grid and every label is +1 or -1.
    pub fn check(&self) -> Result<()> {
        let n = self.labels.len();
        let cells = self.rows * self.cols;
        let bad = |what: &str, len: usize, want: usize| {
            GridError::Config(format!("dataset {what} has {len} entries, expected {want}"))
        };
        if self.grids.len() != n * cells {
            return Err(bad("grids", self.grids.len(), n * cells));
        }
        for (what, len) in [
            ("groups", self.groups.len()),
            ("chunks", self.chunks.as_ref().map_or(n, Vec::len)),
            ("sources", self.sources.len()),
            ("flips", self.flips.len()),
        ] {
            if len != n {
                return Err(bad(what, len, n));
            }
        }
        self.labels.iter().try_for_each(|&l| check_label(l))
    }

    /// The summary `meta.json` holds.
    pub fn meta(&self, fill: Option<Fill>) -> DatasetMeta {
        let mut flips = BTreeMap::new();
        for f in &self.flips {
            *flips.entry(f.name().to_string()).or_insert(0) += 1;
        }
        let mut groups = self.groups.clone();
        groups.sort_unstable();
        groups.dedup();
        let chunks = self.chunks.as_ref().map(|c| {
            let mut c = c.clone();
            c.sort_unstable();
            c.dedup();
            c.len()
        });
        DatasetMeta {
            format_version: FORMAT_VERSION,
            rows: self.rows,
            cols: self.cols,
            resolution_m: self.resolution_m,
            fill,
            count: self.len(),
            positives: self.labels.iter().filter(|l| **l > 0).count(),
            negatives: self.labels.iter().filter(|l| **l < 0).count(),
            groups: groups.len(),
            chunks,
            flips,
            tool: format!("topograsp-grid {}", env!("CARGO_PKG_VERSION")),
        }
    }

    /// Writes the dataset into folder `dir` (created if missing); `meta.json` records no fill.
    pub fn write(&self, dir: &Path) -> Result<()> {
        self.write_with_fill(dir, None)
    }

    /// Writes the dataset into folder `dir`, recording the fill policy in `meta.json`. The
    /// temporary files a killed writer left in `dir` go first: give each writer its own folder.
    pub fn write_with_fill(&self, dir: &Path, fill: Option<Fill>) -> Result<()> {
        self.check()?;
        std::fs::create_dir_all(dir).map_err(|source| GridError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        // meta.json, written last, marks a complete dataset: an older one must not stay while
        // grids.npy and index.csv are replaced (a run stopped midway leaves none instead).
        let meta_path = dir.join("meta.json");
        match std::fs::remove_file(&meta_path) {
            Err(source) if source.kind() != std::io::ErrorKind::NotFound => {
                return Err(GridError::Io {
                    path: meta_path,
                    source,
                })
            }
            _ => {}
        }
        topograsp_io::remove_temporaries(dir).map_err(|source| GridError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        topograsp_io::npy::write(
            &dir.join("grids.npy"),
            &[self.len(), self.rows, self.cols],
            &self.grids,
        )?;
        let index = dir.join("index.csv");
        topograsp_io::write_atomic(&index, |w| {
            writeln!(w, "{INDEX_HEADER}")?;
            for k in 0..self.len() {
                let chunk = self
                    .chunks
                    .as_ref()
                    .map_or(String::new(), |c| c[k].to_string());
                writeln!(
                    w,
                    "{k},{},{},{chunk},{},{}",
                    self.labels[k],
                    self.groups[k],
                    self.flips[k].name(),
                    csv_field(&self.sources[k])
                )?;
            }
            Ok(())
        })
        .map_err(|source| GridError::Io {
            path: index,
            source,
        })?;
        let text = serde_json::to_string_pretty(&self.meta(fill)).expect("meta serialises");
        topograsp_io::write_bytes_atomic(&meta_path, format!("{text}\n").as_bytes()).map_err(
            |source| GridError::Io {
                path: meta_path,
                source,
            },
        )
    }

    /// Reads `meta.json` of the dataset in `dir`.
    pub fn read_meta(dir: &Path) -> Result<DatasetMeta> {
        let path = dir.join("meta.json");
        let text = std::fs::read_to_string(&path).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound && dir.join("grids.npy").exists() {
                GridError::Format {
                    path: path.clone(),
                    line: None,
                    reason: "missing: an incomplete grid dataset (meta.json is written last; \
                             a run that was stopped leaves none): write it again"
                        .into(),
                }
            } else {
                GridError::Io {
                    path: path.clone(),
                    source,
                }
            }
        })?;
        let meta: DatasetMeta = serde_json::from_str(&text).map_err(|e| GridError::Format {
            path: path.clone(),
            line: Some(e.line()),
            reason: format!("not a grid dataset's meta.json: {e}"),
        })?;
        if !(1..=FORMAT_VERSION).contains(&meta.format_version) {
            return Err(GridError::Format {
                path,
                line: None,
                reason: format!(
                    "format_version {} (this program reads versions 1 to {FORMAT_VERSION}; a \
                     newer topograsp wrote it)",
                    meta.format_version
                ),
            });
        }
        // Grids of no cells would let `count` claim any number of grids in zero bytes.
        if meta.rows == 0
            || meta.cols == 0
            || !(meta.resolution_m.is_finite() && meta.resolution_m > 0.0)
        {
            return Err(GridError::Format {
                path,
                line: None,
                reason: format!(
                    "grids of {} x {} cells of {} m (expected at least 1 x 1 cells of a \
                     resolution > 0)",
                    meta.rows, meta.cols, meta.resolution_m
                ),
            });
        }
        Ok(meta)
    }

    /// Reads the dataset in `dir`, checking that `meta.json`, `grids.npy` and `index.csv` agree.
    pub fn read(dir: &Path) -> Result<GridDataset> {
        let meta = Self::read_meta(dir)?;
        let npy_path = dir.join("grids.npy");
        let arr = topograsp_io::npy::read::<f32>(&npy_path)?;
        let want = [meta.count, meta.rows, meta.cols];
        if arr.shape != want {
            return Err(GridError::Format {
                path: npy_path,
                line: None,
                reason: format!(
                    "shape {:?}, but meta.json says {} grids of {}x{} (expected {want:?})",
                    arr.shape, meta.count, meta.rows, meta.cols
                ),
            });
        }
        let mut ds = GridDataset::new(meta.rows, meta.cols, meta.resolution_m);
        ds.grids = arr.data;
        read_index(
            &dir.join("index.csv"),
            meta.count,
            meta.format_version,
            &mut ds,
        )?;
        Ok(ds)
    }

    /// Fischinger's reproduction over a whole dataset: each grid is followed by one copy per
    /// factor with its heights above `table_m` scaled (see [`HeightGrid::heights_scaled`]); the
    /// copies keep the label, group, chunk, flip and source (suffixed `#height*FACTOR`).
    pub fn with_reproductions(&self, table_m: f32, factors: &[f32]) -> GridDataset {
        let mut out = GridDataset::new(self.rows, self.cols, self.resolution_m);
        for k in 0..self.len() {
            let g = self.grid(k);
            out.grids.extend_from_slice(&g.cells);
            out.labels.push(self.labels[k]);
            out.groups.push(self.groups[k]);
            out.sources.push(self.sources[k].clone());
            out.flips.push(self.flips[k]);
            let chunk = self.chunks.as_ref().map(|c| c[k]);
            if let (Some(c), Some(id)) = (&mut out.chunks, chunk) {
                c.extend(std::iter::repeat_n(id, 1 + factors.len()));
            } else if let Some(id) = chunk {
                out.chunks = Some(vec![id; 1 + factors.len()]);
            }
            for &f in factors {
                out.grids
                    .extend_from_slice(&g.heights_scaled(table_m, f).cells);
                out.labels.push(self.labels[k]);
                out.groups.push(self.groups[k]);
                out.sources.push(format!("{}#height*{f}", self.sources[k]));
                out.flips.push(self.flips[k]);
            }
        }
        out
    }
}

pub(crate) fn check_label(label: i8) -> Result<()> {
    if label == 1 || label == -1 {
        Ok(())
    } else {
        Err(GridError::Config(format!(
            "label {label}: expected +1 (grasp succeeds) or -1"
        )))
    }
}

/// A CSV field, quoted when needed (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) || s.starts_with(' ') || s.ends_with(' ') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Splits CSV text into records of fields (RFC 4180 quotes), each with its 1-based first line.
fn csv_records(text: &str) -> std::result::Result<Vec<(usize, Vec<String>)>, (usize, String)> {
    let mut out = Vec::new();
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut line = 1usize;
    let mut start_line = 1usize;
    let mut chars = text.chars().peekable();
    let mut in_quotes = false;
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if in_quotes {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() => in_quotes = true,
            ',' => fields.push(std::mem::take(&mut field)),
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                fields.push(std::mem::take(&mut field));
                out.push((start_line, std::mem::take(&mut fields)));
                line += 1;
                start_line = line;
                any = false;
            }
            _ => field.push(c),
        }
    }
    if in_quotes {
        return Err((start_line, "a quoted field is not closed".into()));
    }
    if any {
        fields.push(field);
        out.push((start_line, fields));
    }
    Ok(out)
}

fn read_index(path: &Path, count: usize, version: u32, ds: &mut GridDataset) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let err = |line: usize, reason: String| GridError::Format {
        path: path.to_path_buf(),
        line: Some(line),
        reason,
    };
    let records = csv_records(&text).map_err(|(l, r)| err(l, r))?;
    let mut it = records.into_iter();
    let header = if version == 1 {
        INDEX_HEADER_V1
    } else {
        INDEX_HEADER
    };
    let n_fields = header.split(',').count();
    match it.next() {
        Some((_, h)) if h.join(",") == header => {}
        Some((l, h)) => {
            return Err(err(
                l,
                format!(
                    "header {:?}, expected {header:?} (format version {version})",
                    h.join(",")
                ),
            ))
        }
        None => {
            return Err(err(
                1,
                format!("empty file, expected the header {header:?}"),
            ))
        }
    }
    for (line, rec) in it {
        if rec.len() == 1 && rec[0].is_empty() {
            continue;
        }
        let k = ds.labels.len();
        if rec.len() != n_fields {
            return Err(err(
                line,
                format!("{} fields, expected {n_fields} ({header})", rec.len()),
            ));
        }
        if rec[0].trim().parse::<usize>().ok() != Some(k) {
            return Err(err(line, format!("index {:?}, expected {k}", rec[0])));
        }
        let label = match rec[1].trim() {
            "1" | "+1" => 1,
            "-1" => -1,
            other => return Err(err(line, format!("label {other:?}, expected 1 or -1"))),
        };
        let group = rec[2].trim().parse::<u64>().map_err(|_| {
            err(
                line,
                format!("group {:?}, expected a whole number >= 0", rec[2]),
            )
        })?;
        // version 2: `chunk` between group and flip (empty when the dataset has none)
        let (chunk, rest) = if n_fields == 6 {
            let c = rec[3].trim();
            let chunk = match c {
                "" => None,
                _ => Some(c.parse::<u8>().map_err(|_| {
                    err(
                        line,
                        format!("chunk {c:?}, expected a whole number 0..=255 or nothing"),
                    )
                })?),
            };
            if k > 0 && chunk.is_some() != ds.chunks.is_some() {
                return Err(err(
                    line,
                    format!(
                        "chunk {c:?}, but grid 0 has {}: every grid has a chunk, or none has",
                        if ds.chunks.is_some() { "one" } else { "none" }
                    ),
                ));
            }
            (chunk, &rec[4..])
        } else {
            (None, &rec[3..])
        };
        let flip = rest[0]
            .parse::<Flip>()
            .map_err(|e| err(line, e.to_string()))?;
        if let Some(c) = chunk {
            ds.chunks.get_or_insert_with(Vec::new).push(c);
        }
        ds.labels.push(label);
        ds.groups.push(group);
        ds.flips.push(flip);
        ds.sources.push(rest[1].clone());
    }
    if ds.labels.len() != count {
        return Err(GridError::Format {
            path: path.to_path_buf(),
            line: None,
            reason: format!(
                "{} grids listed, but meta.json and grids.npy hold {count}",
                ds.labels.len()
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests;
