//! Writing a dataset: `DIR/train/` and `DIR/test/`, each with `positive/`, `negative/` and
//! `manifest.json`.
//!
//! Scene `i` of a split draws every random choice from its own stream, derived from
//! `(seed, split, i)`, so the output does not depend on the number of threads; scenes are
//! generated in parallel (rayon) and collected in index order; the manifest is written last.

use std::path::{Path, PathBuf};

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use topograsp_cloud::pcd::{try_encode_pcd, PcdEncoding};
use topograsp_cloud::Cloud;

use crate::config::SynthConfig;
use crate::error::{Result, SynthError};
use crate::files::write_scene_file;
use crate::generate::generate_scene;
use crate::label::Cause;
use crate::manifest::{Manifest, SceneRecord};

/// The splits a dataset has: name and random-stream id.
pub const SPLITS: [(&str, u64); 2] = [("train", 1), ("test", 2)];

/// Counts for one split.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitSummary {
    /// `train` or `test`.
    pub name: String,
    /// The split's folder.
    pub dir: PathBuf,
    /// Number of scenes.
    pub scenes: usize,
    /// Graspable scenes.
    pub positives: usize,
    /// Failed scenes.
    pub negatives: usize,
    /// Scenes per verdict, in the order of [`Cause::ALL`] (zeros included).
    pub by_cause: Vec<(Cause, usize)>,
    /// Per chunk 1..=5: (negatives, positives).
    pub by_chunk: [(usize, usize); 5],
    /// Scenes whose verdict missed the verdict they were drawn for.
    pub off_target: usize,
    /// Points written, all scenes together.
    pub points: usize,
}

/// Counts for a whole dataset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// One entry per split written (splits with zero scenes are skipped).
    pub splits: Vec<SplitSummary>,
}

/// The target verdict of every scene of a split: exactly `round(n * positive_fraction)`
/// graspable scenes, the rest split among the failure causes by their shares (largest
/// remainder), shuffled with the split's own stream.
pub fn targets(cfg: &SynthConfig, split_id: u64, n: usize) -> Vec<Cause> {
    let positives = ((n as f64) * cfg.positive_fraction).round() as usize;
    let positives = positives.min(n);
    let negatives = n - positives;
    let shares = cfg.cause_shares.as_array();
    let total: f64 = shares.iter().sum();
    let exact: Vec<f64> = shares
        .iter()
        .map(|s| s / total * negatives as f64)
        .collect();
    let mut counts: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut left = negatives - counts.iter().sum::<usize>();
    let mut order: Vec<usize> = (0..shares.len()).collect();
    // largest remainder first; ties by position (stable sort)
    order.sort_by(|&a, &b| {
        let ra = exact[a] - exact[a].floor();
        let rb = exact[b] - exact[b].floor();
        rb.total_cmp(&ra)
    });
    for &k in order.iter().cycle() {
        if left == 0 {
            break;
        }
        if shares[k] > 0.0 {
            counts[k] += 1;
            left -= 1;
        }
    }
    let mut out = vec![Cause::Graspable; positives];
    for (k, &c) in counts.iter().enumerate() {
        out.extend(std::iter::repeat_n(Cause::FAILURES[k], c));
    }
    let mut rng = scene_rng(cfg.seed, split_id, u32::MAX as u64);
    out.shuffle(&mut rng);
    out
}

/// The random stream of scene `index` of split `split_id`.
pub fn scene_rng(seed: u64, split_id: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((split_id << 40) ^ index);
    rng
}

/// The file of a scene, relative to its split folder.
pub fn scene_file(label: i8, index: u64) -> String {
    let folder = if label > 0 { "positive" } else { "negative" };
    format!("{folder}/scene_{index:05}.pcd")
}

/// Generates the whole dataset into `out_dir` (`train/` and `test/`), calling `progress`
/// once per finished scene. Existing `scene_*.pcd` files in the split folders that this run
/// does not write are removed, so a folder always matches its manifest.
pub fn generate(
    cfg: &SynthConfig,
    out_dir: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<Summary> {
    cfg.validate()?;
    let planned: Vec<(&str, u64, usize)> = SPLITS
        .iter()
        .map(|&(name, id)| {
            let n = if name == "train" {
                cfg.train_scenes
            } else {
                cfg.test_scenes
            };
            (name, id, n)
        })
        .filter(|&(_, _, n)| n > 0)
        .collect();
    // A folder with a manifest is complete: no split keeps its manifest while its files change
    // (a run that is stopped leaves none, not an old one over new scenes).
    for &(name, _, _) in &planned {
        remove_manifest(&out_dir.join(name))?;
    }
    let mut splits = Vec::new();
    for (name, id, n) in planned {
        splits.push(generate_split(
            cfg,
            name,
            id,
            n,
            &out_dir.join(name),
            progress,
        )?);
    }
    Ok(Summary { splits })
}

/// Scene `index` of split `split_id` drawn for verdict `target` (one of [`targets`]), from its
/// own random stream: its manifest record (chunk 0, for [`ChunkDealer`] to set) and its points
/// in the camera frame, the same as [`generate_split`] writes, without a file. Front ends that
/// want scenes in memory (the Python package's `synth.scenes`) call this in index order.
pub fn split_scene(
    cfg: &SynthConfig,
    split_id: u64,
    index: u64,
    target: Cause,
) -> (SceneRecord, Vec<[f32; 3]>, Cause) {
    let mut rng = scene_rng(cfg.seed, split_id, index);
    let g = generate_scene(&mut rng, target, cfg);
    let label = g.verdict.label();
    let record = SceneRecord {
        index,
        file: scene_file(label, index),
        label,
        chunk: 0,
        camera: g.camera,
        cause: g.verdict.cause.as_str().to_string(),
        centre_object: g.verdict.centre_object,
        width_m: g.verdict.width_m,
        depth_m: g.verdict.depth_m,
        points: g.points_in_camera.len(),
        objects: g.scene.objects,
    };
    (record, g.points_in_camera, g.target)
}

/// Deals the cross-validation chunks 1-5: round robin within each label, in index order (call
/// [`ChunkDealer::next`] once per scene, in index order).
#[derive(Debug, Clone, Default)]
pub struct ChunkDealer {
    rank: [usize; 2],
}

impl ChunkDealer {
    /// The chunk of the next scene, whose label is `label`.
    pub fn next(&mut self, label: i8) -> u8 {
        let k = usize::from(label > 0);
        let chunk = (self.rank[k] % 5 + 1) as u8;
        self.rank[k] += 1;
        chunk
    }
}

/// Generates one split of `n` scenes into `dir`.
pub fn generate_split(
    cfg: &SynthConfig,
    name: &str,
    split_id: u64,
    n: usize,
    dir: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<SplitSummary> {
    generate_split_part(cfg, name, split_id, n, &|_| true, dir, progress)
}

/// Generates the whole dataset like [`generate`], but only the scenes whose index `owns`
/// accepts (one shard of a sharded generation): each written scene is byte for byte the one
/// [`generate`] writes, and each split's manifest lists the written scenes in index order,
/// with the chunks dealt among them alone (the merge of all shards deals them again over
/// every scene, as [`generate`] does).
pub fn generate_part(
    cfg: &SynthConfig,
    out_dir: &Path,
    owns: &(dyn Fn(u64) -> bool + Sync),
    progress: &(dyn Fn() + Sync),
) -> Result<Summary> {
    cfg.validate()?;
    let mut splits = Vec::new();
    for &(name, id) in &SPLITS {
        let n = if name == "train" {
            cfg.train_scenes
        } else {
            cfg.test_scenes
        };
        if n == 0 {
            continue;
        }
        remove_manifest(&out_dir.join(name))?;
        splits.push(generate_split_part(
            cfg,
            name,
            id,
            n,
            owns,
            &out_dir.join(name),
            progress,
        )?);
    }
    Ok(Summary { splits })
}

/// [`generate_split`] for the scenes of `0..n` that `owns` accepts (one block or shard of a
/// split; see [`generate_part`]).
pub fn generate_split_part(
    cfg: &SynthConfig,
    name: &str,
    split_id: u64,
    n: usize,
    owns: &(dyn Fn(u64) -> bool + Sync),
    dir: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<SplitSummary> {
    cfg.validate()?;
    remove_manifest(dir)?;
    for sub in ["positive", "negative"] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).map_err(|source| SynthError::Io { path: d, source })?;
    }
    let targets = targets(cfg, split_id, n);
    let owned: Vec<usize> = (0..n).filter(|&i| owns(i as u64)).collect();
    let records: Vec<Result<(SceneRecord, Cause)>> = owned
        .into_par_iter()
        .map(|i| {
            let (rec, points, target) = split_scene(cfg, split_id, i as u64, targets[i]);
            let path = dir.join(&rec.file);
            let cloud = Cloud::from_points(points);
            let bytes = try_encode_pcd(&cloud, PcdEncoding::BinaryCompressed).map_err(|e| {
                SynthError::Cloud {
                    path: path.clone(),
                    message: e.to_string(),
                }
            })?;
            write_scene_file(&path, &bytes).map_err(|source| SynthError::Io { path, source })?;
            progress();
            Ok((rec, target))
        })
        .collect();
    let mut scenes = Vec::with_capacity(records.len());
    let mut off_target = 0;
    let mut chunks = ChunkDealer::default();
    for r in records {
        let (mut rec, target) = r?;
        off_target += usize::from(rec.cause != target.as_str());
        rec.chunk = chunks.next(rec.label);
        scenes.push(rec);
    }
    remove_stale(dir, &scenes)?;
    let manifest = Manifest::new(cfg.seed, name, *cfg, scenes);
    manifest.write(dir)?;
    Ok(summarise(name, dir, &manifest, off_target))
}

/// Removes `dir/manifest.json` if it is there, before anything in `dir` changes: the manifest
/// is written last and marks a complete folder, so a run that is stopped midway must not leave
/// an older one describing files it has begun to replace.
pub(crate) fn remove_manifest(dir: &Path) -> Result<()> {
    let path = dir.join(crate::manifest::MANIFEST_FILE);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(SynthError::Io { path, source: e })
        }
        _ => Ok(()),
    }
}

/// Removes the temporary files that killed runs left in `dir` (not below it): those of
/// `topograsp_io::write_atomic` and of [`write_scene_file`], which names them the same way.
pub(crate) fn remove_temporaries(dir: &Path) -> Result<()> {
    topograsp_io::remove_temporaries(dir)
        .map(drop)
        .map_err(|source| SynthError::Io {
            path: dir.to_path_buf(),
            source,
        })
}

/// Removes `scene_*.pcd` files under `positive/` and `negative/` that the manifest does not
/// list, and temporary files left by killed runs.
fn remove_stale(dir: &Path, scenes: &[SceneRecord]) -> Result<()> {
    let mut keep: Vec<&str> = scenes.iter().map(|s| s.file.as_str()).collect();
    keep.sort_unstable();
    remove_temporaries(dir)?;
    for sub in ["positive", "negative"] {
        let d = dir.join(sub);
        let entries = std::fs::read_dir(&d).map_err(|source| SynthError::Io {
            path: d.clone(),
            source,
        })?;
        for e in entries {
            let e = e.map_err(|source| SynthError::Io {
                path: d.clone(),
                source,
            })?;
            let name = e.file_name().to_string_lossy().into_owned();
            if topograsp_io::is_temporary(&name) {
                let p = e.path();
                std::fs::remove_file(&p).map_err(|source| SynthError::Io { path: p, source })?;
            } else if name.starts_with("scene_") && name.ends_with(".pcd") {
                let rel = format!("{sub}/{name}");
                if keep.binary_search(&rel.as_str()).is_err() {
                    let p = e.path();
                    std::fs::remove_file(&p)
                        .map_err(|source| SynthError::Io { path: p, source })?;
                }
            }
        }
    }
    Ok(())
}

/// Counts labels, causes and chunks of a manifest.
pub fn summarise(name: &str, dir: &Path, m: &Manifest, off_target: usize) -> SplitSummary {
    let mut by_cause: Vec<(Cause, usize)> = Cause::ALL.iter().map(|&c| (c, 0)).collect();
    let mut by_chunk = [(0, 0); 5];
    let mut positives = 0;
    let mut points = 0;
    for s in &m.scenes {
        if let Some(e) = by_cause.iter_mut().find(|e| e.0.as_str() == s.cause) {
            e.1 += 1;
        }
        let c = &mut by_chunk[(s.chunk as usize).clamp(1, 5) - 1];
        if s.label > 0 {
            positives += 1;
            c.1 += 1;
        } else {
            c.0 += 1;
        }
        points += s.points;
    }
    SplitSummary {
        name: name.to_string(),
        dir: dir.to_path_buf(),
        scenes: m.scenes.len(),
        positives,
        negatives: m.scenes.len() - positives,
        by_cause,
        by_chunk,
        off_target,
        points,
    }
}

impl std::fmt::Display for SplitSummary {
    /// A short table: labels, causes, chunks.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pct = |k: usize| {
            if self.scenes == 0 {
                0.0
            } else {
                100.0 * k as f64 / self.scenes as f64
            }
        };
        writeln!(
            f,
            "{}: {} scenes ({} instances once flipped 4 ways) in {}",
            self.name,
            self.scenes,
            4 * self.scenes,
            self.dir.display()
        )?;
        writeln!(
            f,
            "  label  +1 (graspable) {:>6}  {:5.1} %",
            self.positives,
            pct(self.positives)
        )?;
        writeln!(
            f,
            "  label  -1 (failure)   {:>6}  {:5.1} %",
            self.negatives,
            pct(self.negatives)
        )?;
        writeln!(f, "  cause")?;
        for (c, k) in &self.by_cause {
            writeln!(f, "    {:<22}{:>6}  {:5.1} %", c.as_str(), k, pct(*k))?;
        }
        writeln!(f, "  chunk     -1     +1")?;
        for (k, (neg, pos)) in self.by_chunk.iter().enumerate() {
            writeln!(f, "    {}   {:>6} {:>6}", k + 1, neg, pos)?;
        }
        if self.off_target > 0 {
            writeln!(
                f,
                "  {} scenes missed the cause they were drawn for (labelled by the rule all the same)",
                self.off_target
            )?;
        }
        Ok(())
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for s in &self.splits {
            write!(f, "{s}")?;
        }
        Ok(())
    }
}
