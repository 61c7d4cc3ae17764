//! Stage 4: the folds of the protocol ([`topograsp_learn::protocol`]) and one model per
//! (feature set, learner, fold).

use super::*;

/// Metadata of a model artifact (`info.json` beside `model.bin`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct ModelInfo {
    pub(super) run: String,
    pub(super) fold: usize,
    pub(super) n_train: usize,
    pub(super) build_seconds: f64,
    pub(super) params: Vec<(String, String)>,
}

/// One fold: training rows and test rows. For a separate test set: all training rows and
/// all test rows (indices into the test matrix).
pub(super) type Fold = Split;

pub(super) fn folds_of(
    exp: &Experiment,
    train: &FeatureMeta,
    test: Option<&FeatureMeta>,
) -> Result<Vec<Fold>> {
    let n = train.labels.len();
    let folds = match &exp.protocol {
        Protocol::Separate => vec![Fold {
            train: (0..n).collect(),
            test: (0..test.map_or(0, |t| t.labels.len())).collect(),
        }],
        p => {
            let chunks = match p {
                Protocol::LeaveOneChunkOut => Some(chunks_of(exp, train)?),
                _ => None,
            };
            let rows = SplitRows {
                labels: &train.labels,
                groups: &train.groups,
                chunks: chunks.as_deref(),
            };
            p.splits(&rows, exp.seed)
                .map_err(|e| PipelineError::stage("models", "split", e))?
        }
    };
    Ok(folds)
}

/// The chunk of every row of the data's feature matrix `meta`, for leave-one-chunk-out: the
/// chunks its grid dataset holds (a synth source's scenes, or a saved grid dataset made from
/// a synth split). Without them the error names the key and what to do.
pub(super) fn chunks_of(exp: &Experiment, meta: &FeatureMeta) -> Result<Vec<u8>> {
    if let Some(c) = &meta.chunks {
        return Ok(c.clone());
    }
    let message = match &exp.data {
        Source::Grids { dir } => format!(
            "protocol \"leave-one-chunk-out\" in `test.protocol` needs each grid's chunk, but \
             the grid dataset {} in `data.grids` has none (its index.csv has no chunk ids: it \
             was made from folders of clouds, or by a topograsp before grid dataset format 2); \
             make it with `topograsp grids --dataset SYNTH_DIR`, use `data.synth` or \
             `data.dataset`, or protocol \"grouped-kfold\"",
            dir.display()
        ),
        Source::Folders { .. } => crate::config::NO_CHUNKS_IN_FOLDERS.into(),
        _ => "protocol \"leave-one-chunk-out\" in `test.protocol`: the saved feature matrix of \
              [data] records no chunks; run with --from pcd to rebuild it"
            .into(),
    };
    Err(PipelineError::Config {
        path: exp.file.clone(),
        message,
    })
}

/// Stage 4: one model per (feature set, learner, fold).
pub(super) fn models_stage(
    ctx: &mut Ctx<'_>,
    runs: &[RunSpec],
    feat_keys: &BTreeMap<String, Key>,
    folds: &[Fold],
    fold_key: &Key,
    out: &mut BTreeMap<String, Vec<Key>>,
) -> Result<()> {
    let exp = ctx.exp;
    let total = ctx.owned_count(Stage::Models, runs.len() * folds.len());
    let mut done = 0;
    ctx.progress.stage("models", total as u64);
    let mut loaded: Option<(usize, Dataset)> = None;
    for (ri, r) in runs.iter().enumerate() {
        let set = &exp.feature_sets[r.set];
        let l = &exp.learners[r.learner];
        let fk = &feat_keys[&format!("train/{}", set.name)];
        let mut keys = Vec::new();
        for (f, fold) in folds.iter().enumerate() {
            let item = format!("{} fold {}", r.id, f + 1);
            let position = ri * folds.len() + f;
            let key = KeyBuilder::new("models", MODELS_FORMAT)
                .key("features", fk)
                .key("folds", fold_key)
                .json("fold", &f)
                .text("learner", &l.name)
                .json("params", &r.params)
                .text("scale", exp.scale.name())
                .json("seed", &exp.seed)
                .text("learn", adapters::LEARN_VERSION)
                .finish();
            if !ctx.handles(Stage::Models, position) {
                keys.push(key);
                continue;
            }
            ctx.check_cancelled()?;
            done += 1;
            ctx.progress
                .item(&format!("models: {item} ({done} / {total})"));
            match ctx.find("models", &item, &key) {
                Ok(_) => ctx.event("models", &item, &key, CacheStatus::Reused),
                Err(_) if !ctx.may_compute(Stage::Models, position, &item) => {}
                Err(status) => {
                    if loaded.as_ref().map(|(s, _)| *s) != Some(r.set) {
                        loaded = Some((
                            r.set,
                            read_features(&ctx.cache, fk, &format!("train/{}", set.name))?,
                        ));
                    }
                    let all = &loaded.as_ref().expect("loaded").1;
                    let train = if fold.train.len() == all.n_rows() {
                        all.clone()
                    } else {
                        all.subset(&fold.train)
                    };
                    let t = Instant::now();
                    let model = adapters::fit(&l.name, &r.params, exp.scale, &set.spec, &train)
                        .map_err(|e| PipelineError::stage("models", item.clone(), e))?;
                    let build_seconds = t.elapsed().as_secs_f64();
                    let info = ModelInfo {
                        run: r.id.clone(),
                        fold: f,
                        n_train: train.n_rows(),
                        build_seconds,
                        params: r.params.clone(),
                    };
                    ctx.cache.store("models", &key, |tmp| {
                        adapters::model_save(&model, &tmp.join("model.bin"))
                            .map_err(|e| PipelineError::stage("models", item.clone(), e))?;
                        write_json(&tmp.join("info.json"), &info)
                    })?;
                    ctx.event("models", &item, &key, status);
                }
            }
            keys.push(key);
            ctx.progress.tick(1);
        }
        out.insert(r.id.clone(), keys);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synth folder's manifest with `n` scenes: scene `i` has label +1 for even `i` and
    /// chunk `i % 5 + 1`, like `topograsp synth`'s round robin.
    fn write_manifest(dir: &Path, n: u64) {
        let scenes = (0..n)
            .map(|i| topograsp_synth::SceneRecord {
                index: i,
                file: format!("positive/scene_{i:05}.pcd"),
                label: if i % 2 == 0 { 1 } else { -1 },
                chunk: (i % 5 + 1) as u8,
                camera: topograsp_cloud::frames::CameraPose {
                    translation_m: [0.0; 3],
                    roll_rad: 0.0,
                    pitch_rad: 0.0,
                    yaw_rad: 0.0,
                },
                cause: "graspable".into(),
                centre_object: None,
                width_m: None,
                depth_m: None,
                points: 0,
                objects: vec![],
            })
            .collect();
        topograsp_synth::Manifest::new(3, "train", Default::default(), scenes)
            .write(dir)
            .unwrap();
    }

    fn meta(groups: Vec<u64>, sources: Vec<String>, chunks: Option<Vec<u8>>) -> FeatureMeta {
        let sources = if sources.is_empty() {
            vec![String::new(); groups.len()]
        } else {
            sources
        };
        FeatureMeta {
            feature_set: "CF".into(),
            spec: "cf".into(),
            names: vec![],
            labels: groups
                .iter()
                .map(|g| if g % 2 == 0 { 1 } else { -1 })
                .collect(),
            groups,
            sources,
            chunks,
            skipped: 0,
            extract_seconds: None,
        }
    }

    fn experiment(dir: &Path, data: &str) -> Experiment {
        let text = format!(
            "[data]\n{data}\n[test]\nprotocol = \"leave-one-chunk-out\"\n\
             [features]\nsets = [\"cf\"]\n[[learner]]\nname = \"tree\"\n"
        );
        Experiment::parse(&text, &dir.join("exp.toml")).unwrap()
    }

    #[test]
    fn leave_one_chunk_out_tests_each_chunk_once_with_its_scenes_and_their_flips() {
        let dir = tempfile::tempdir().unwrap();
        let n_scenes = 12;
        write_manifest(dir.path(), n_scenes);
        // the scenes as the grids stage takes them: group = scene, chunk = the manifest's
        let items = crate::scenes::synth_items(dir.path()).unwrap();
        assert_eq!(items.len(), 12);
        // four grids per scene (the original and its flips), in scene order
        let mut groups = Vec::new();
        let mut chunks = Vec::new();
        for it in &items {
            for _ in 0..4 {
                groups.push(it.group);
                chunks.push(it.chunk.unwrap());
            }
        }
        let expected: Vec<u8> = groups.iter().map(|&g| (g % 5 + 1) as u8).collect();
        assert_eq!(chunks, expected);
        let exp = experiment(dir.path(), &format!("dataset = {:?}", dir.path()));
        let folds = folds_of(&exp, &meta(groups.clone(), vec![], Some(chunks)), None).unwrap();
        // one fold per chunk 1..=5, testing exactly that chunk's rows
        assert_eq!(folds.len(), 5);
        for (f, fold) in folds.iter().enumerate() {
            let chunk = f as u64 + 1;
            let rows: Vec<usize> = (0..groups.len())
                .filter(|&r| groups[r] % 5 + 1 == chunk)
                .collect();
            assert_eq!(fold.test, rows, "fold {}", f + 1);
            let train: Vec<usize> = (0..groups.len()).filter(|r| !rows.contains(r)).collect();
            assert_eq!(fold.train, train);
            for &r in &fold.test {
                assert!(fold.train.iter().all(|&t| groups[t] != groups[r]));
            }
        }
        // scenes 0, 5 and 10 are chunk 1
        assert_eq!(folds[0].test, [0, 1, 2, 3, 20, 21, 22, 23, 40, 41, 42, 43]);
    }

    #[test]
    fn leave_one_chunk_out_needs_chunks_and_says_where_to_get_them() {
        let dir = tempfile::tempdir().unwrap();
        // a grid dataset without chunks (folders of clouds, or format 1): the key and the fix
        let exp = experiment(dir.path(), &format!("grids = {:?}", dir.path()));
        let m = meta(vec![0, 0, 1, 1, 2, 2], vec![], None);
        let e = folds_of(&exp, &m, None).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{}: protocol \"leave-one-chunk-out\" in `test.protocol` needs each grid's \
                 chunk, but the grid dataset {} in `data.grids` has none (its index.csv has no \
                 chunk ids: it was made from folders of clouds, or by a topograsp before grid \
                 dataset format 2); make it with `topograsp grids --dataset SYNTH_DIR`, use \
                 `data.synth` or `data.dataset`, or protocol \"grouped-kfold\"",
                dir.path().join("exp.toml").display(),
                dir.path().display()
            )
        );
        // with chunks (a format 2 dataset made from a synth split): one fold per chunk
        let m = meta(vec![0, 0, 1, 1, 2, 2], vec![], Some(vec![1, 1, 2, 2, 1, 1]));
        let folds = folds_of(&exp, &m, None).unwrap();
        assert_eq!(folds[0].test, [0, 1, 4, 5]);
        assert_eq!(folds[1].test, [2, 3]);
    }
}
