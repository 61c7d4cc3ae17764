//! Stage 1: the point clouds of each source exist (a synth preset is generated into the
//! cache), and the key of their contents.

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
            let position = match ctx.data_keys.iter().position(|k| *k == key) {
                Some(p) => p,
                None => {
                    ctx.data_keys.push(key.clone());
                    ctx.data_keys.len() - 1
                }
            };
            let part_key = KeyBuilder::new("clouds-part", CLOUDS_FORMAT)
                .key("clouds", &key)
                .text("part", part)
                .finish();
            if !ctx.handles(Stage::Data, position) {
                return Ok((part_key, Some(ctx.cache.dir("clouds", &key).join(part))));
            }
            let dir = match ctx.find("clouds", &item, &key) {
                Ok(dir) => {
                    if !ctx
                        .events
                        .iter()
                        .any(|e| e.stage == "clouds" && e.key == key.0)
                    {
                        ctx.event("clouds", &item, &key, CacheStatus::Reused);
                    }
                    dir
                }
                Err(_) if !ctx.may_compute(Stage::Data, position, &item) => {
                    ctx.cache.dir("clouds", &key)
                }
                Err(status) => {
                    ctx.check_cancelled()?;
                    let total = adapters::synth_scenes(preset, *scenes, *test_scenes);
                    ctx.progress.stage("synth", total);
                    let progress = ctx.progress;
                    let done = std::sync::atomic::AtomicU64::new(0);
                    let total = fmt_count(total);
                    let tick = || {
                        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        progress.tick(1);
                        progress.item(&format!("synth: {} / {total} scenes", fmt_count(d)));
                    };
                    let dir = ctx.cache.store("clouds", &key, |tmp| {
                        adapters::synth_generate(preset, *seed, *scenes, *test_scenes, tmp, &tick)
                            .map_err(|e| PipelineError::stage("clouds", item.clone(), e))
                    })?;
                    ctx.event("clouds", &item, &key, status);
                    dir
                }
            };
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
