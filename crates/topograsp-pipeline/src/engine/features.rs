//! Stage 3: one feature matrix per (role, feature set), with its labels, groups and chunks.

use super::*;

/// Metadata of a feature artifact (`meta.json` beside `x.npy`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct FeatureMeta {
    pub(super) feature_set: String,
    pub(super) spec: String,
    pub(super) names: Vec<String>,
    pub(super) labels: Vec<i8>,
    pub(super) groups: Vec<u64>,
    pub(super) sources: Vec<String>,
    /// Each row's chunk (1-5), for sources that record one (synth scenes, grid datasets made
    /// from them); `None` in others.
    #[serde(default)]
    pub(super) chunks: Option<Vec<u8>>,
    pub(super) skipped: usize,
    /// Wall-clock seconds the extraction of this matrix took (`None` in artifacts from before
    /// it was recorded).
    #[serde(default)]
    pub(super) extract_seconds: Option<f64>,
}

impl FeatureMeta {
    /// Extraction seconds per instance, when recorded.
    pub(super) fn per_instance_seconds(&self) -> Option<f64> {
        let n = self.labels.len();
        self.extract_seconds.filter(|_| n > 0).map(|s| s / n as f64)
    }
}

/// The definition files a spec names, hashed into the features key so an edited file counts.
pub(super) fn spec_files_key(spec: &str) -> Result<Key> {
    let mut kb = KeyBuilder::new("feature-spec", FEATURES_FORMAT).text("spec", spec);
    for part in spec.split(',') {
        let p = Path::new(part);
        if p.is_file() {
            let (n, h) =
                hash_file(p).map_err(|e| PipelineError::stage("features", part.to_string(), e))?;
            kb = kb.text("file", part).json("bytes", &n).text("blake3", &h);
        } else if p.is_dir() {
            kb = kb.key("folder", &hash_folder("features", p)?);
        }
    }
    Ok(kb.finish())
}

/// Stage 3: one feature matrix per (role, feature set).
pub(super) fn features_stage(
    ctx: &mut Ctx<'_>,
    roles: &[&str],
    grid_keys: &BTreeMap<String, Key>,
    out: &mut BTreeMap<String, Key>,
) -> Result<()> {
    let exp = ctx.exp;
    let total = ctx.owned_count(Stage::Features, roles.len() * exp.feature_sets.len());
    ctx.progress.stage("features", total as u64);
    for (ri, role) in roles.iter().enumerate() {
        let gk = &grid_keys[*role];
        let mut grids: Option<(GridDataset, GridInfo)> = None;
        for (si, set) in exp.feature_sets.iter().enumerate() {
            ctx.check_cancelled()?;
            let item = format!("{role}/{}", set.name);
            let position = ri * exp.feature_sets.len() + si;
            if !ctx.handles(Stage::Features, position) {
                continue;
            }
            ctx.progress.item(&format!("features: {item}"));
            let key = KeyBuilder::new("features", FEATURES_FORMAT)
                .key("grids", gk)
                .key("spec", &spec_files_key(&set.spec)?)
                .text("name", &set.name)
                .json("haf_count", &exp.haf_count)
                .json("compat", &exp.haf_grasping_compat)
                .text("features", adapters::FEATURES_VERSION)
                .finish();
            match ctx.find("features", &item, &key) {
                Ok(_) => ctx.event("features", &item, &key, CacheStatus::Reused),
                Err(_) if !ctx.may_compute(Stage::Features, position, &item) => {}
                Err(status) => {
                    if grids.is_none() {
                        let dir = ctx.saved("grids", role, gk, Entry::Pcd)?;
                        let g = adapters::grids_read(&dir).map_err(|e| {
                            PipelineError::stage("features", dir.display().to_string(), e)
                        })?;
                        let info: GridInfo = read_json(&dir.join("info.json"), "features")?;
                        grids = Some((g, info));
                    }
                    let (g, info) = grids.as_ref().expect("loaded above");
                    let t = Instant::now();
                    let ds =
                        adapters::extract(&set.spec, exp.haf_count, exp.haf_grasping_compat, g)
                            .map_err(|e| {
                                PipelineError::stage(
                                    "features",
                                    format!("{item} ({})", set.spec),
                                    e,
                                )
                            })?;
                    let extract_seconds = t.elapsed().as_secs_f64();
                    let meta = FeatureMeta {
                        feature_set: set.name.clone(),
                        spec: set.spec.clone(),
                        names: ds.feature_names.clone(),
                        labels: ds.labels().to_vec(),
                        groups: ds.groups.clone(),
                        sources: adapters::grids_sources(g),
                        chunks: ds.chunks.clone(),
                        skipped: info.skipped.len(),
                        extract_seconds: Some(extract_seconds),
                    };
                    ctx.cache.store("features", &key, |tmp| {
                        let xp = tmp.join("x.npy");
                        topograsp_io::npy::write(
                            &xp,
                            &[ds.n_rows(), ds.n_features()],
                            ds.features().data,
                        )
                        .map_err(|e| PipelineError::stage("features", item.clone(), e))?;
                        write_json(&tmp.join("meta.json"), &meta)
                    })?;
                    ctx.event("features", &item, &key, status);
                }
            }
            out.insert(item, key);
            ctx.progress.tick(1);
        }
    }
    Ok(())
}

pub(super) fn read_meta(cache: &Cache, key: &Key) -> Result<FeatureMeta> {
    read_json(&cache.dir("features", key).join("meta.json"), "features")
}

pub(super) fn read_features(cache: &Cache, key: &Key, item: &str) -> Result<Dataset> {
    let dir = cache.dir("features", key);
    let meta = read_meta(cache, key)?;
    let arr = topograsp_io::npy::read::<f64>(&dir.join("x.npy"))
        .map_err(|e| PipelineError::stage("features", item.to_string(), e))?;
    let d = meta.names.len();
    Dataset::new(arr.data, d, meta.labels)
        .and_then(|ds| ds.with_groups(meta.groups))
        .and_then(|ds| ds.with_chunks(meta.chunks))
        .and_then(|ds| ds.with_feature_names(meta.names))
        .map_err(|e| PipelineError::stage("features", item.to_string(), e))
}
