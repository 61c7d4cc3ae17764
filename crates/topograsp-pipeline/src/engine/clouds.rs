//! Stage 1: the point clouds of each source exist (a synth preset is generated into the
//! cache, whole or, in a shard run, by blocks of scenes assembled later), and the key of their
//! contents.

use super::*;

/// Stage 1: makes sure the point clouds exist; returns the source's key and, for synth
/// sources, the generated folder.
pub(super) fn clouds_stage(
    ctx: &mut Ctx<'_>,
    role: &str,
    src: &Source,
) -> Result<(Key, Option<PathBuf>)> {
    match src {
        Source::Synth {
            preset,
            seed,
            scenes,
            test_scenes,
            part,
        } => {
            let key = KeyBuilder::new("clouds", CLOUDS_FORMAT)
                .text("preset", preset)
                .json("seed", seed)
                .json("scenes", scenes)
                .json("test_scenes", test_scenes)
                .text("generator", adapters::SYNTH_VERSION)
                .finish();
            let item = format!("synth {preset} seed {seed}");
            let part_key = KeyBuilder::new("clouds-part", CLOUDS_FORMAT)
                .key("clouds", &key)
                .text("part", part)
                .finish();
            let cfg = adapters::synth_config(preset, *seed, *scenes, *test_scenes)
                .map_err(|e| PipelineError::stage("clouds", item.clone(), e))?;
            let dir = synth_clouds(ctx, &key, &item, &cfg)?;
            // the part (train or test) is its own source
            Ok((part_key, Some(dir.join(part))))
        }
        Source::Manifest { dir } => {
            let key = hash_folder("clouds", dir)?;
            ctx.event("clouds", role, &key, CacheStatus::Loaded);
            Ok((key, Some(dir.clone())))
        }
        Source::Folders {
            positive,
            negative,
            camera,
        } => {
            let kp = hash_folder("clouds", positive)?;
            let kn = hash_folder("clouds", negative)?;
            let key = KeyBuilder::new("clouds", CLOUDS_FORMAT)
                .key("positive", &kp)
                .key("negative", &kn)
                .json("camera", camera)
                .finish();
            ctx.event("clouds", role, &key, CacheStatus::Loaded);
            Ok((key, None))
        }
        Source::Grids { dir } => {
            let key = hash_folder("grids-input", dir)?;
            Ok((key, Some(dir.clone())))
        }
        Source::Cornell { dir } => {
            let folder = hash_folder("clouds", dir)?;
            let key = KeyBuilder::new("clouds", CLOUDS_FORMAT)
                .key("cornell", &folder)
                .text("importer", adapters::IMPORT_VERSION)
                .finish();
            ctx.event("clouds", role, &key, CacheStatus::Loaded);
            Ok((key, Some(dir.clone())))
        }
    }
}

/// Scenes per unit of a sharded synth generation: the data stage's units are blocks of this
/// many scenes of each split (train, then test), generated into `cache/clouds-blocks/` and
/// assembled into the dataset's artifact by the first run that needs it whole.
pub const SYNTH_BLOCK_SCENES: usize = 32;

/// The blocks of a synth generation: (split, scene range), train first.
fn synth_blocks(cfg: &topograsp_synth::SynthConfig) -> Vec<(&'static str, std::ops::Range<usize>)> {
    let mut blocks = Vec::new();
    for (split, n) in [("train", cfg.train_scenes), ("test", cfg.test_scenes)] {
        for start in (0..n).step_by(SYNTH_BLOCK_SCENES) {
            blocks.push((split, start..(start + SYNTH_BLOCK_SCENES).min(n)));
        }
    }
    blocks
}

/// The synth dataset `key` in the cache: reused when there; else generated whole (a whole
/// run), its owned blocks generated (a shard of the data stage), or assembled from its blocks
/// (a later stage's shard, a merge; missing blocks are reported as missing units).
fn synth_clouds(
    ctx: &mut Ctx<'_>,
    key: &Key,
    item: &str,
    cfg: &topograsp_synth::SynthConfig,
) -> Result<PathBuf> {
    let blocks = synth_blocks(cfg);
    // the positions of this dataset's blocks among the stage's units
    let whole = ctx.cache.dir("clouds", key);
    let first = match ctx.data_keys.iter().position(|(k, _)| k == key) {
        // met before in this run (train and a separate test set of one preset): done then
        Some(_) => return Ok(whole),
        None => {
            let first = ctx.data_keys.last().map_or(0, |(_, f)| *f) + ctx.data_last_len;
            ctx.data_keys.push((key.clone(), first));
            ctx.data_last_len = blocks.len();
            first
        }
    };
    let shard_of_data = matches!(
        ctx.plan,
        Plan::Shard {
            stage: Stage::Data,
            ..
        }
    );
    if shard_of_data && !(0..blocks.len()).any(|b| ctx.handles(Stage::Data, first + b)) {
        return Ok(whole);
    }
    let status = match ctx.find("clouds", item, key) {
        Ok(dir) => {
            if !ctx
                .events
                .iter()
                .any(|e| e.stage == "clouds" && e.key == key.0)
            {
                ctx.event("clouds", item, key, CacheStatus::Reused);
            }
            return Ok(dir);
        }
        Err(status) => status,
    };
    let block_key = |split: &str, r: &std::ops::Range<usize>| {
        KeyBuilder::new("clouds-block", CLOUDS_FORMAT)
            .key("clouds", key)
            .text("split", split)
            .json("scenes", &[r.start, r.end])
            .finish()
    };
    let block_item = |split: &str, r: &std::ops::Range<usize>| {
        format!("{item} {split} scenes {}-{}", r.start, r.end - 1)
    };
    let progress = ctx.progress;
    let done = std::sync::atomic::AtomicU64::new(0);
    match ctx.plan {
        Plan::Full => {
            ctx.check_cancelled()?;
            let total = (cfg.train_scenes + cfg.test_scenes) as u64;
            ctx.progress.stage("synth", total);
            let total = fmt_count(total);
            let tick = || {
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress.tick(1);
                progress.item(&format!("synth: {} / {total} scenes", fmt_count(d)));
            };
            let dir = ctx.cache.store("clouds", key, |tmp| {
                adapters::synth_generate(cfg, tmp, &tick)
                    .map_err(|e| PipelineError::stage("clouds", item.to_string(), e))
            })?;
            ctx.event("clouds", item, key, status);
            Ok(dir)
        }
        Plan::Shard {
            stage: Stage::Data, ..
        } => {
            let owned: Vec<usize> = (0..blocks.len())
                .filter(|b| ctx.handles(Stage::Data, first + b))
                .collect();
            let total: usize = owned.iter().map(|&b| blocks[b].1.len()).sum();
            ctx.progress.stage("synth", total as u64);
            let total = fmt_count(total as u64);
            for b in owned {
                let (split, r) = &blocks[b];
                let (bk, bi) = (block_key(split, r), block_item(split, r));
                match ctx.find("clouds-blocks", &bi, &bk) {
                    Ok(_) => ctx.event("clouds", &bi, &bk, CacheStatus::Reused),
                    Err(status) => {
                        ctx.check_cancelled()?;
                        let tick = || {
                            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                            progress.tick(1);
                            progress.item(&format!("synth: {} / {total} scenes", fmt_count(d)));
                        };
                        ctx.cache.store("clouds-blocks", &bk, |tmp| {
                            adapters::synth_generate_block(cfg, split, r.clone(), tmp, &tick)
                                .map_err(|e| PipelineError::stage("clouds", bi.clone(), e))
                        })?;
                        ctx.event("clouds", &bi, &bk, status);
                    }
                }
            }
            Ok(whole)
        }
        _ => {
            // assemble the blocks the data stage's shards made
            let mut dirs = Vec::new();
            for (b, (split, r)) in blocks.iter().enumerate() {
                let (bk, bi) = (block_key(split, r), block_item(split, r));
                match ctx.find("clouds-blocks", &bi, &bk) {
                    Ok(d) => dirs.push((*split, d.join(split))),
                    Err(_) => {
                        ctx.may_compute(Stage::Data, first + b, &bi);
                    }
                }
            }
            if dirs.len() < blocks.len() {
                return Ok(whole);
            }
            ctx.progress.item(&format!(
                "synth: assembling {item} from {} blocks",
                blocks.len()
            ));
            let dir = ctx.cache.store("clouds", key, |tmp| {
                for split in ["train", "test"] {
                    let parts: Vec<PathBuf> = dirs
                        .iter()
                        .filter(|(s, _)| *s == split)
                        .map(|(_, d)| d.clone())
                        .collect();
                    if !parts.is_empty() {
                        crate::merge::assemble_split(&tmp.join(split), &parts, tmp, true)?;
                    }
                }
                Ok(())
            })?;
            ctx.event("clouds", item, key, status);
            Ok(dir)
        }
    }
}

/// A key over the names and contents of every file below `dir` (sorted).
pub(super) fn hash_folder(stage: &str, dir: &Path) -> Result<Key> {
    let mut files = Vec::new();
    collect(dir, dir, &mut files)
        .map_err(|e| PipelineError::stage("clouds", dir.display().to_string(), e))?;
    files.sort();
    let mut kb = KeyBuilder::new(stage, CLOUDS_FORMAT);
    for rel in &files {
        let p = dir.join(rel);
        let (n, h) = hash_file(&p)
            .map_err(|e| PipelineError::stage("clouds", p.display().to_string(), e))?;
        kb = kb.text("file", rel).json("bytes", &n).text("blake3", &h);
    }
    Ok(kb.finish())
}

pub(super) fn collect(root: &Path, dir: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let p = e.path();
        if e.file_type()?.is_dir() {
            collect(root, &p, out)?;
        } else {
            let rel = p.strip_prefix(root).expect("below root");
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
    Ok(())
}
