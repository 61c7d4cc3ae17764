//! Stage 2: the grid dataset of each role (train, test), from clouds or a saved grid dataset.

use super::*;

/// Metadata of a grid artifact (`info.json` beside the grid dataset).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct GridInfo {
    pub(super) skipped: Vec<(String, String)>,
}

/// Stage 2: the grid dataset of one role, the unit at `position` of the stage (its role's
/// index).
pub(super) fn grids_stage(
    ctx: &mut Ctx<'_>,
    position: usize,
    role: &str,
    src: &Source,
    src_key: &Key,
    dir: Option<&Path>,
) -> Result<Key> {
    let exp = ctx.exp;
    let key = KeyBuilder::new("grids", GRIDS_FORMAT)
        .key("source", src_key)
        .json("rows", &exp.grid_rows)
        .json("cols", &exp.grid_cols)
        .json("resolution_m", &exp.grid_resolution_m)
        .json("flips", &exp.augment_flips)
        .finish();
    if !ctx.handles(Stage::Grids, position) {
        return Ok(key);
    }
    if let Some(p) = match ctx.find("grids", role, &key) {
        Ok(p) => Some(p),
        Err(_) if !ctx.may_compute(Stage::Grids, position, role) => None,
        Err(status) => {
            let (data, skipped) = match src {
                Source::Grids { dir } => {
                    // A saved grid dataset: copied into the cache as it is.
                    let data = adapters::grids_read(dir)
                        .map_err(|e| PipelineError::stage("grids", dir.display().to_string(), e))?;
                    ctx.cache.store("grids", &key, |tmp| {
                        adapters::grids_write(&data, tmp)
                            .map_err(|e| PipelineError::stage("grids", role.to_string(), e))?;
                        write_json(&tmp.join("info.json"), &GridInfo { skipped: vec![] })
                    })?;
                    ctx.event("grids", role, &key, status);
                    return Ok(key);
                }
                Source::Cornell { dir: folder } => {
                    ctx.check_cancelled()?;
                    let total = adapters::cornell_images(folder);
                    ctx.progress.stage(&format!("grids {role}"), total as u64);
                    let done = std::sync::atomic::AtomicU64::new(0);
                    let total = fmt_count(total as u64);
                    let tick = |n: u64| {
                        let d = done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n;
                        ctx.progress.tick(n);
                        ctx.progress
                            .item(&format!("grids {role}: {} / {total} images", fmt_count(d)));
                    };
                    let (data, skipped, notes) = adapters::cornell_grids(
                        folder,
                        exp.grid_rows,
                        exp.grid_cols,
                        exp.grid_resolution_m,
                        exp.augment_flips,
                        &tick,
                    )
                    .map_err(|e| PipelineError::stage("grids", describe_source(src, dir), e))?;
                    for n in &notes {
                        ctx.progress.warn(n);
                    }
                    (data, skipped)
                }
                _ => {
                    let items = adapters::scene_items(src, dir)
                        .map_err(|e| PipelineError::stage("grids", describe_source(src, dir), e))?;
                    ctx.check_cancelled()?;
                    ctx.progress
                        .stage(&format!("grids {role}"), items.len() as u64);
                    let done = std::sync::atomic::AtomicU64::new(0);
                    let total = fmt_count(items.len() as u64);
                    let tick = |n: u64| {
                        let d = done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n;
                        ctx.progress.tick(n);
                        ctx.progress
                            .item(&format!("grids {role}: {} / {total} clouds", fmt_count(d)));
                    };
                    adapters::build_grids(
                        &items,
                        exp.grid_rows,
                        exp.grid_cols,
                        exp.grid_resolution_m,
                        exp.augment_flips,
                        &tick,
                    )
                    .map_err(|e| PipelineError::stage("grids", describe_source(src, dir), e))?
                }
            };
            for (path, err) in &skipped {
                ctx.progress.warn(&format!("skipped {path}: {err}"));
            }
            if adapters::grids_len(&data) == 0 {
                return Err(PipelineError::stage(
                    "grids",
                    describe_source(src, dir),
                    format!("no readable point clouds ({} skipped)", skipped.len()),
                ));
            }
            ctx.cache.store("grids", &key, |tmp| {
                adapters::grids_write(&data, tmp)
                    .map_err(|e| PipelineError::stage("grids", role.to_string(), e))?;
                write_json(&tmp.join("info.json"), &GridInfo { skipped })
            })?;
            ctx.event("grids", role, &key, status);
            None
        }
    } {
        let _ = p;
        ctx.event("grids", role, &key, CacheStatus::Reused);
    }
    Ok(key)
}

pub(super) fn describe_source(src: &Source, dir: Option<&Path>) -> String {
    match (src, dir) {
        (
            Source::Folders {
                positive, negative, ..
            },
            _,
        ) => {
            format!("{} + {}", positive.display(), negative.display())
        }
        (_, Some(d)) => d.display().to_string(),
        (s, None) => format!("{s:?}"),
    }
}
