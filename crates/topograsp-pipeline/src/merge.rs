//! Shards of the stand-alone commands (`synth`, `grids`, `features extract` with `--shard K/N`)
//! and their merge (`topograsp merge KIND OUT SHARD...`) into the bytes one process writes.
//!
//! A shard's output is an ordinary output of its command (a synth dataset folder, a grid
//! dataset folder, a feature file with its sidecar) holding the units the shard owns
//! ([`crate::shard`]: round robin over synth scene indices, over the grid batch's scenes, over a
//! grid dataset's rows), plus a [`ShardSidecar`] (`shard.json` in the folder, `OUT.shard.json`
//! beside a feature file) saying which shard it is, of which job (a key of the command's inputs
//! and parameters) and, for grids, how many grids each owned scene gave. The merge checks that
//! the shards are all the N shards of one job, puts every unit back at its position and writes
//! the result with the format's own writer (atomically).
//!
//! A synth shard's manifest deals chunks 1-5 among its own scenes; the merge deals them again
//! over all scenes in index order, as one process does, so use a merged synth dataset (not a
//! shard of it) as the input of `grids --dataset`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use topograsp_features::files::{self, Format};
use topograsp_grid::batch::SceneItem;
use topograsp_grid::dataset::GridDataset;
use topograsp_learn::Dataset;
use topograsp_synth::dataset::ChunkDealer;
use topograsp_synth::Manifest;

use crate::cache::KeyBuilder;
use crate::error::{PipelineError, Result};
use crate::shard::Shard;

/// The sidecar's file name inside a synth or grid dataset shard folder.
pub const SIDECAR: &str = "shard.json";

const SIDECAR_FORMAT: &str = "topograsp-shard-1";

/// What a stand-alone shard is a shard of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// `topograsp synth --shard`: a synth dataset folder (`train/`, `test/`).
    Synth,
    /// `topograsp grids --shard`: a grid dataset folder.
    Grids,
    /// `topograsp features extract --grids --shard`: a feature file and its sidecar.
    Features,
}

impl Kind {
    /// `synth`, `grids`, `features`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Synth => "synth",
            Kind::Grids => "grids",
            Kind::Features => "features",
        }
    }
}

/// Which shard of which job an output is (`shard.json`, `OUT.shard.json`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSidecar {
    /// Always `topograsp-shard-1`.
    pub format: String,
    /// The command.
    pub kind: Kind,
    /// K of N.
    pub shard: Shard,
    /// Units of the whole job (scenes of all splits, scenes of the batch, rows of the dataset).
    pub units: usize,
    /// A key of the job's inputs and parameters: the same for every shard of one job.
    pub job: String,
    /// Grids only: the grids each owned scene gave, in order (0 = skipped, 4 with flips).
    #[serde(default)]
    pub rows: Vec<usize>,
}

impl ShardSidecar {
    /// A sidecar for shard `shard` of a job of `units` units whose inputs `job` names
    /// ([`job_key`]).
    pub fn new(kind: Kind, shard: Shard, units: usize, job: String) -> Self {
        ShardSidecar {
            format: SIDECAR_FORMAT.into(),
            kind,
            shard,
            units,
            job,
            rows: Vec::new(),
        }
    }

    /// Where the sidecar of a shard output lives: `DIR/shard.json` for folders,
    /// `OUT.shard.json` for feature files.
    pub fn path_of(kind: Kind, output: &Path) -> PathBuf {
        match kind {
            Kind::Features => {
                let mut s = output.as_os_str().to_os_string();
                s.push(".shard.json");
                PathBuf::from(s)
            }
            _ => output.join(SIDECAR),
        }
    }

    /// Writes the sidecar of `output` (atomically).
    pub fn write(&self, output: &Path) -> Result<()> {
        let p = Self::path_of(self.kind, output);
        let text = serde_json::to_vec_pretty(self).expect("the sidecar serialises");
        topograsp_io::write_bytes_atomic(&p, &text).map_err(|e| PipelineError::io(&p, e))
    }

    /// Reads the sidecar of the `kind` shard output `output`; the error names the file and
    /// says what it should be.
    pub fn read(kind: Kind, output: &Path) -> Result<ShardSidecar> {
        let p = Self::path_of(kind, output);
        let bytes = std::fs::read(&p).map_err(|e| {
            PipelineError::stage(
                "merge",
                output.display().to_string(),
                format!(
                    "{}: {e}; a {} shard is the output of `topograsp {} ... --shard K/N`",
                    p.display(),
                    kind.as_str(),
                    match kind {
                        Kind::Features => "features extract",
                        k => k.as_str(),
                    }
                ),
            )
        })?;
        let s: ShardSidecar = serde_json::from_slice(&bytes)
            .map_err(|e| PipelineError::stage("merge", p.display().to_string(), e))?;
        if s.format != SIDECAR_FORMAT || s.kind != kind {
            return Err(PipelineError::stage(
                "merge",
                p.display().to_string(),
                format!(
                    "a {} shard of format {}, expected a {} shard of format {SIDECAR_FORMAT}",
                    s.kind.as_str(),
                    s.format,
                    kind.as_str()
                ),
            ));
        }
        Ok(s)
    }
}

/// A job key from the named inputs and parameters of a command (everything that changes its
/// output except `--shard` and the output path).
pub fn job_key(kind: Kind, parts: &[(&str, String)]) -> String {
    let mut kb = KeyBuilder::new(kind.as_str(), 1).text("tool", env!("CARGO_PKG_VERSION"));
    for (name, value) in parts {
        kb = kb.text(name, value);
    }
    kb.finish().0
}

/// The scenes of a grid batch that `shard` owns, in order.
pub fn owned_items(items: &[SceneItem], shard: Shard) -> Vec<SceneItem> {
    shard
        .positions(items.len())
        .map(|p| items[p].clone())
        .collect()
}

/// How many grids each of `items` gave in `ds` (built from them, in order; a skipped scene
/// gave 0): the `rows` of a grids [`ShardSidecar`].
pub fn rows_per_item(items: &[SceneItem], ds: &GridDataset) -> Vec<usize> {
    let mut at = 0;
    items
        .iter()
        .map(|it| {
            let source = it.path.display().to_string();
            let start = at;
            while at < ds.sources.len() && ds.sources[at] == source {
                at += 1;
            }
            at - start
        })
        .collect()
}

/// The rows of `ds` that `shard` owns (round robin over row positions), as a dataset.
pub fn owned_rows(ds: &GridDataset, shard: Shard) -> GridDataset {
    let cells = ds.rows * ds.cols;
    let mut out = GridDataset::new(ds.rows, ds.cols, ds.resolution_m);
    out.chunks = ds.chunks.as_ref().map(|_| Vec::new());
    for k in shard.positions(ds.len()) {
        out.grids
            .extend_from_slice(&ds.grids[k * cells..(k + 1) * cells]);
        out.labels.push(ds.labels[k]);
        out.groups.push(ds.groups[k]);
        if let (Some(o), Some(c)) = (&mut out.chunks, &ds.chunks) {
            o.push(c[k]);
        }
        out.sources.push(ds.sources[k].clone());
        out.flips.push(ds.flips[k]);
    }
    out
}

fn merge_error(out: &Path, message: impl Into<String>) -> PipelineError {
    PipelineError::stage("merge", out.display().to_string(), message.into())
}

/// Reads the sidecars of `shards` and checks they are every shard 1..N of one job, each once;
/// returns them in shard order with their outputs.
pub fn check_shards(
    kind: Kind,
    out: &Path,
    shards: &[PathBuf],
) -> Result<Vec<(ShardSidecar, PathBuf)>> {
    if shards.is_empty() {
        return Err(merge_error(out, "no shard given"));
    }
    let mut read = Vec::new();
    for p in shards {
        read.push((ShardSidecar::read(kind, p)?, p.clone()));
    }
    let (first, first_path) = (&read[0].0, &read[0].1);
    let n = first.shard.count;
    for (s, p) in &read[1..] {
        if s.job != first.job || s.shard.count != n || s.units != first.units {
            return Err(merge_error(
                out,
                format!(
                    "{} (shard {}) and {} (shard {}) are shards of different jobs: merge the \
                     shards of one command run with the same inputs and options, and one N",
                    first_path.display(),
                    first.shard,
                    p.display(),
                    s.shard
                ),
            ));
        }
    }
    let mut by_k: Vec<Option<usize>> = vec![None; n];
    for (i, (s, p)) in read.iter().enumerate() {
        let slot = &mut by_k[s.shard.index - 1];
        if let Some(j) = *slot {
            return Err(merge_error(
                out,
                format!(
                    "shard {} is given twice: {} and {}",
                    s.shard,
                    read[j].1.display(),
                    p.display()
                ),
            ));
        }
        *slot = Some(i);
    }
    let missing: Vec<String> = by_k
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| format!("{}/{n}", k + 1))
        .collect();
    if !missing.is_empty() {
        return Err(merge_error(
            out,
            format!(
                "shard {} of this {} job {} missing (given: {}); run it with --shard and give \
                 its output too",
                missing.join(", "),
                kind.as_str(),
                if missing.len() == 1 { "is" } else { "are" },
                read.iter()
                    .map(|(s, p)| format!("{} = {}", s.shard, p.display()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    Ok(by_k
        .into_iter()
        .map(|i| read[i.expect("checked")].clone())
        .collect())
}

/// Merges synth shards (`synth --shard K/N -o SHARD`) into the dataset `synth` writes in one
/// process: scene files copied, each split's manifest with every scene in index order and
/// chunks dealt over them all. Returns the number of scenes per split.
pub fn merge_synth(out: &Path, shards: &[PathBuf]) -> Result<Vec<(String, usize)>> {
    let shards = check_shards(Kind::Synth, out, shards)?;
    let mut counts = Vec::new();
    for (split, _) in topograsp_synth::dataset::SPLITS {
        let parts: Vec<PathBuf> = shards.iter().map(|(_, d)| d.join(split)).collect();
        let present = parts
            .iter()
            .any(|d| d.join(topograsp_synth::manifest::MANIFEST_FILE).is_file());
        if present {
            let n = assemble_split(&out.join(split), &parts, out, false)?;
            counts.push((split.to_string(), n));
        }
    }
    Ok(counts)
}

/// Writes the split folder `dest` from split folders `parts` that together hold every scene
/// of the split once (shards or blocks of one generation): scene files copied, the manifest
/// with every scene in index order and chunks dealt over them all, as the generator writes
/// it. `what` names the output in errors. With `link`, scene files are hard links to the parts'
/// where the file system allows (the cache, whose files are never changed in place), else
/// copies. Returns the number of scenes.
pub fn assemble_split(dest: &Path, parts: &[PathBuf], what: &Path, link: bool) -> Result<usize> {
    let split = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let manifest_path = dest.join(topograsp_synth::manifest::MANIFEST_FILE);
    // the manifest marks a complete folder: away first, written last
    match std::fs::remove_file(&manifest_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(PipelineError::io(&manifest_path, e));
        }
        _ => {}
    }
    let mut records = Vec::new();
    let mut config = None;
    let mut seed = 0;
    let mut name = split.clone();
    for d in parts {
        let m = Manifest::read(d).map_err(|e| merge_error(what, e.to_string()))?;
        match &config {
            None => {
                config = Some(m.config);
                seed = m.seed;
                name = m.split.clone();
            }
            Some(c) if *c != m.config || seed != m.seed => {
                return Err(merge_error(
                    what,
                    format!(
                        "{}: generated with other parameters than {}'s",
                        Manifest::file_in(d).display(),
                        parts[0].display()
                    ),
                ));
            }
            _ => {}
        }
        for r in m.scenes {
            records.push((r, d.clone()));
        }
    }
    let Some(config) = config else {
        return Err(merge_error(what, "no part to assemble"));
    };
    let n = if name == "train" {
        config.train_scenes
    } else {
        config.test_scenes
    };
    records.sort_by_key(|(r, _)| r.index);
    for (i, (r, dir)) in records.iter().enumerate() {
        if r.index != i as u64 {
            return Err(merge_error(
                what,
                format!(
                    "{split}: scene {i} is in no part (found scene {} in {} instead)",
                    r.index,
                    dir.display()
                ),
            ));
        }
    }
    if records.len() != n {
        return Err(merge_error(
            what,
            format!(
                "{split}: the parts hold {} scenes, the generator's parameters {n}",
                records.len()
            ),
        ));
    }
    for sub in ["positive", "negative"] {
        let d = dest.join(sub);
        std::fs::create_dir_all(&d).map_err(|e| PipelineError::io(&d, e))?;
    }
    let mut dealer = ChunkDealer::default();
    let mut scenes = Vec::with_capacity(n);
    for (mut r, dir) in records {
        let src = Manifest::scene_path(&dir, &r);
        let to = Manifest::scene_path(dest, &r);
        let linked = link && {
            let _ = std::fs::remove_file(&to);
            std::fs::hard_link(&src, &to).is_ok()
        };
        if !linked {
            let bytes = std::fs::read(&src).map_err(|e| PipelineError::io(&src, e))?;
            topograsp_io::write_bytes_atomic(&to, &bytes).map_err(|e| PipelineError::io(&to, e))?;
        }
        r.chunk = dealer.next(r.label);
        scenes.push(r);
    }
    remove_stale_scenes(dest, &scenes)?;
    Manifest::new(seed, &name, config, scenes)
        .write(dest)
        .map_err(|e| merge_error(what, e.to_string()))?;
    Ok(n)
}

/// Removes `scene_*.pcd` files under `dir/positive` and `dir/negative` that `scenes` does not
/// list (an earlier dataset's), so the folder matches its manifest.
fn remove_stale_scenes(dir: &Path, scenes: &[topograsp_synth::SceneRecord]) -> Result<()> {
    let mut keep: Vec<&str> = scenes.iter().map(|s| s.file.as_str()).collect();
    keep.sort_unstable();
    for sub in ["positive", "negative"] {
        let d = dir.join(sub);
        let entries = std::fs::read_dir(&d).map_err(|e| PipelineError::io(&d, e))?;
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("scene_") && name.ends_with(".pcd") {
                let rel = format!("{sub}/{name}");
                if keep.binary_search(&rel.as_str()).is_err() {
                    let p = e.path();
                    std::fs::remove_file(&p).map_err(|e| PipelineError::io(&p, e))?;
                }
            }
        }
    }
    Ok(())
}

/// Merges grid dataset shards (`grids --shard K/N -o SHARD`) into the dataset `grids` writes in
/// one process. Returns the number of grids.
pub fn merge_grids(out: &Path, shards: &[PathBuf]) -> Result<usize> {
    let shards = check_shards(Kind::Grids, out, shards)?;
    let n = shards[0].0.shard.count;
    let units = shards[0].0.units;
    let mut parts = Vec::new();
    let mut fill = None;
    for (s, dir) in &shards {
        if s.rows.len() != s.shard.len_of(units) {
            return Err(merge_error(
                out,
                format!(
                    "{}: lists {} scenes, shard {} of {units} scenes owns {}",
                    ShardSidecar::path_of(Kind::Grids, dir).display(),
                    s.rows.len(),
                    s.shard,
                    s.shard.len_of(units)
                ),
            ));
        }
        if s.rows.iter().sum::<usize>() == 0 {
            parts.push(None);
            continue;
        }
        let meta = GridDataset::read_meta(dir).map_err(|e| merge_error(out, e.to_string()))?;
        fill = fill.or(meta.fill);
        let ds = GridDataset::read(dir).map_err(|e| merge_error(out, e.to_string()))?;
        if ds.len() != s.rows.iter().sum::<usize>() {
            return Err(merge_error(
                out,
                format!(
                    "{}: {} grids, its shard.json says {}",
                    dir.display(),
                    ds.len(),
                    s.rows.iter().sum::<usize>()
                ),
            ));
        }
        parts.push(Some(ds));
    }
    let Some(like) = parts.iter().flatten().next() else {
        return Err(merge_error(
            out,
            "no shard holds a grid (every scene was skipped)",
        ));
    };
    let mut merged = GridDataset::new(like.rows, like.cols, like.resolution_m);
    merged.chunks = like.chunks.as_ref().map(|_| Vec::new());
    for p in parts.iter().flatten() {
        if (p.rows, p.cols, p.resolution_m, p.chunks.is_some())
            != (
                like.rows,
                like.cols,
                like.resolution_m,
                like.chunks.is_some(),
            )
        {
            return Err(merge_error(
                out,
                "the shards' grids differ in size, resolution or chunks: they are not of one job",
            ));
        }
    }
    let cells = like.rows * like.cols;
    let mut next_unit = vec![0usize; n];
    let mut next_row = vec![0usize; n];
    for pos in 0..units {
        let k = Shard::owner_of(pos, n).index - 1;
        let rows = shards[k].0.rows[next_unit[k]];
        next_unit[k] += 1;
        let Some(ds) = &parts[k] else { continue };
        for r in next_row[k]..next_row[k] + rows {
            merged
                .grids
                .extend_from_slice(&ds.grids[r * cells..(r + 1) * cells]);
            merged.labels.push(ds.labels[r]);
            merged.groups.push(ds.groups[r]);
            if let (Some(m), Some(c)) = (&mut merged.chunks, &ds.chunks) {
                m.push(c[r]);
            }
            merged.sources.push(ds.sources[r].clone());
            merged.flips.push(ds.flips[r]);
        }
        next_row[k] += rows;
    }
    merged
        .write_with_fill(out, fill)
        .map_err(|e| merge_error(out, e.to_string()))?;
    Ok(merged.len())
}

/// Merges feature file shards (`features extract --grids DATASET --shard K/N -o SHARD.svm`)
/// into the file (and sidecar) one process writes, in the format of `out`'s extension.
/// Returns the number of rows.
pub fn merge_features(out: &Path, shards: &[PathBuf]) -> Result<usize> {
    let shards = check_shards(Kind::Features, out, shards)?;
    let n = shards[0].0.shard.count;
    let units = shards[0].0.units;
    let mut parts = Vec::new();
    for (s, f) in &shards {
        if s.shard.len_of(units) == 0 {
            parts.push(None);
            continue;
        }
        let ff = files::read_features(f).map_err(|e| merge_error(out, e.to_string()))?;
        if ff.dataset.n_rows() != s.shard.len_of(units) {
            return Err(merge_error(
                out,
                format!(
                    "{}: {} rows, shard {} of {units} rows owns {}",
                    f.display(),
                    ff.dataset.n_rows(),
                    s.shard,
                    s.shard.len_of(units)
                ),
            ));
        }
        parts.push(Some(ff));
    }
    let Some(like) = parts.iter().flatten().next() else {
        return Err(merge_error(out, "no shard holds a row"));
    };
    let names = like.dataset.feature_names.clone();
    let d = like.dataset.n_features();
    let has_chunks = like.dataset.chunks.is_some();
    for p in parts.iter().flatten() {
        if p.dataset.feature_names != names || p.dataset.chunks.is_some() != has_chunks {
            return Err(merge_error(
                out,
                "the shards' feature files differ in attributes or chunks: they are not of one job",
            ));
        }
    }
    let mut x = Vec::with_capacity(units * d);
    let mut labels = Vec::with_capacity(units);
    let mut groups = Vec::with_capacity(units);
    let mut chunks = Vec::new();
    let mut sources = Vec::with_capacity(units);
    for pos in 0..units {
        let k = Shard::owner_of(pos, n).index - 1;
        let i = pos / n;
        let f = parts[k].as_ref().expect("a shard owning a row holds rows");
        x.extend_from_slice(f.dataset.row(i));
        labels.push(f.dataset.labels()[i]);
        groups.push(f.dataset.groups[i]);
        if let Some(c) = &f.dataset.chunks {
            chunks.push(c[i]);
        }
        sources.push(f.sources.get(i).cloned().unwrap_or_default());
    }
    let ds = Dataset::new(x, d, labels)
        .and_then(|ds| ds.with_groups(groups))
        .and_then(|ds| ds.with_chunks(has_chunks.then_some(chunks)))
        .and_then(|ds| ds.with_feature_names(names))
        .map_err(|e| merge_error(out, e.to_string()))?;
    files::write_features(out, &ds, &sources, Format::from_path(out))
        .map_err(|e| merge_error(out, e.to_string()))?;
    Ok(ds.n_rows())
}
