//! Stage 5: each run's results (its models scored on their test rows, pooled over folds), the
//! McNemar table of the best run, and the planner pick's model file.

use super::*;

/// A results artifact (`result.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct ResultArtifact {
    pub(super) run: RunResult,
    /// Per test instance (in test order): whether the run's prediction was right.
    pub(super) correct: Vec<bool>,
}

/// Picks the planner's run ([`PlannerPick::of`]) and copies its model file to
/// `out/planner-model.tgm`. Protocols with more than one fold have no single model: then
/// nothing is saved and an earlier run's `planner-model.tgm` is removed, so the folder never
/// holds a model the results do not name.
pub(super) fn save_planner_model(
    cache: &Cache,
    out: &Path,
    runs: &[RunResult],
    model_keys: &BTreeMap<String, Vec<Key>>,
    folds: &[Fold],
) -> Result<Option<PlannerPick>> {
    let dest = out.join(PLANNER_MODEL_FILE);
    let single = folds.len() == 1;
    let pick = PlannerPick::of(runs, single.then(|| PLANNER_MODEL_FILE.to_string()));
    match pick.as_ref().filter(|p| p.model_file.is_some()) {
        Some(p) => {
            let key = &model_keys[&p.run][0];
            let src = cache.dir("models", key).join("model.bin");
            let bytes = std::fs::read(&src).map_err(|e| PipelineError::io(&src, e))?;
            topograsp_io::write_bytes_atomic(&dest, &bytes)
                .map_err(|e| PipelineError::io(&dest, e))?;
        }
        None => match std::fs::remove_file(&dest) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(PipelineError::io(&dest, e));
            }
            _ => {}
        },
    }
    Ok(pick)
}

/// Stage 5: the results of one run (predictions of its model(s) on its test rows).
pub(super) fn results_stage(
    ctx: &mut Ctx<'_>,
    r: &RunSpec,
    feat_keys: &BTreeMap<String, Key>,
    model_keys: &[Key],
    folds: &[Fold],
    fold_key: &Key,
) -> Result<(RunResult, Vec<bool>)> {
    let exp = ctx.exp;
    let set = &exp.feature_sets[r.set];
    let l = &exp.learners[r.learner];
    let separate = exp.separate_test().is_some();
    let test_role = if separate { "test" } else { "train" };
    let tk = &feat_keys[&format!("{test_role}/{}", set.name)];
    let mut kb = KeyBuilder::new("results", RESULTS_FORMAT)
        .key("test", tk)
        .key("folds", fold_key)
        .text("id", &r.id);
    for k in model_keys {
        kb = kb.key("model", k);
    }
    let key = kb.finish();
    // Taken from the feature artifact in every case, so a reused result reports the time
    // stored with the matrix it was computed from.
    let feature_per_instance_seconds = read_meta(&ctx.cache, tk)?.per_instance_seconds();
    match ctx.find("results", &r.id, &key) {
        Ok(dir) => {
            let mut a: ResultArtifact = read_json(&dir.join("result.json"), "results")?;
            ctx.event("results", &r.id, &key, CacheStatus::Reused);
            a.run.feature_per_instance_seconds = feature_per_instance_seconds;
            Ok((a.run, a.correct))
        }
        Err(status) => {
            let test_all = read_features(&ctx.cache, tk, &format!("{test_role}/{}", set.name))?;
            let n_total = test_all.n_rows();
            // pooled over folds, in test-row order
            let mut scores = vec![f64::NAN; n_total];
            let mut scored = vec![false; n_total];
            let mut per_fold = Vec::new();
            let mut build_seconds = 0.0;
            let mut predict_seconds = 0.0;
            let mut n_train = 0;
            let mut selections = Vec::new();
            for (f, (fold, mk)) in folds.iter().zip(model_keys).enumerate() {
                let mdir = ctx.saved(
                    "models",
                    &format!("{} fold {}", r.id, f + 1),
                    mk,
                    Entry::Model,
                )?;
                let info: ModelInfo = read_json(&mdir.join("info.json"), "results")?;
                build_seconds += info.build_seconds;
                selections.extend(info.selection);
                n_train = n_train.max(info.n_train);
                let model = adapters::model_load(&mdir.join("model.bin"))
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                let test = if fold.test.len() == n_total {
                    test_all.clone()
                } else {
                    test_all.subset(&fold.test)
                };
                let t = Instant::now();
                let s = adapters::scores(&model, &test)
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                predict_seconds += t.elapsed().as_secs_f64();
                let truth = test.labels();
                let pred: Vec<i8> = s.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect();
                let fs = adapters::metrics(truth, &pred, &s)
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                per_fold.push(fs);
                for (i, &row) in fold.test.iter().enumerate() {
                    scores[row] = s[i];
                    scored[row] = true;
                }
            }
            // rows never in a test fold (hold-out's training rows) are not scored
            let rows: Vec<usize> = (0..n_total).filter(|&i| scored[i]).collect();
            let truth: Vec<i8> = rows.iter().map(|&i| test_all.labels()[i]).collect();
            let s: Vec<f64> = rows.iter().map(|&i| scores[i]).collect();
            let pred: Vec<i8> = s.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect();
            let pooled = adapters::metrics(&truth, &pred, &s)
                .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
            let scores_all = Scores::of(&pooled);
            let roc = pooled.roc;
            let correct: Vec<bool> = truth.iter().zip(&pred).map(|(a, b)| a == b).collect();
            let fold_summary = match folds.len() {
                1 => None,
                _ => Some(
                    FoldSummary::of(&per_fold)
                        .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?,
                ),
            };
            let per_fold: Vec<Scores> = match fold_summary {
                Some(_) => per_fold.iter().map(Scores::of).collect(),
                None => Vec::new(),
            };
            let n_test = rows.len();
            let inner_cv = match (&exp.inner_cv, r.candidates.is_empty()) {
                (Some(cv), false) => Some(InnerCvScores {
                    metric: cv.metric.name().into(),
                    folds: cv.folds,
                    sets: r.candidates.iter().map(|(n, _)| n.clone()).collect(),
                    scores: selections.iter().map(|s| s.scores.clone()).collect(),
                    chosen: selections.iter().map(|s| s.chosen).collect(),
                }),
                _ => None,
            };
            // the parameters of the first fold's model (each fold's under inner_cv: `inner_cv`)
            let params = match selections.first() {
                Some(s) => r.candidates[s.chosen].1.clone(),
                None => r.params.clone(),
            };
            let run = RunResult {
                id: r.id.clone(),
                feature_set: set.name.clone(),
                feature_spec: set.spec.clone(),
                n_features: test_all.n_features(),
                learner: l.name.clone(),
                label: r.label.clone(),
                params,
                scale: exp.scale.name().into(),
                protocol: exp.protocol.describe(),
                n_train,
                n_test,
                scores: scores_all,
                roc: thin_roc(roc),
                folds: fold_summary,
                per_fold,
                build_seconds,
                predict_seconds,
                predict_per_instance_seconds: if n_test > 0 {
                    predict_seconds / n_test as f64
                } else {
                    0.0
                },
                feature_per_instance_seconds,
                model_keys: model_keys.iter().map(|k| k.0.clone()).collect(),
                result_key: key.0.clone(),
                grasps: None,
                grid_of: r.grid_of.clone(),
                inner_cv,
            };
            let a = ResultArtifact { run, correct };
            ctx.cache.store("results", &key, |tmp| {
                write_json(&tmp.join("result.json"), &a)
            })?;
            ctx.event("results", &r.id, &key, status);
            Ok((a.run, a.correct))
        }
    }
}

/// Keeps the ROC curve's corners only (drops collinear points), so the report stays small.
pub(super) fn thin_roc(roc: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(roc.len());
    for p in roc {
        if out.len() >= 2 {
            let a = out[out.len() - 2];
            let b = out[out.len() - 1];
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if cross.abs() < 1e-12 {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

/// The best run: highest accuracy, then F1, then AUROC, then first.
pub(super) fn best_index(runs: &[RunResult]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, r) in runs.iter().enumerate() {
        let better = match best {
            None => true,
            Some(b) => {
                let (x, y) = (&r.scores, &runs[b].scores);
                (x.accuracy, x.f1, x.auroc.unwrap_or(-1.0))
                    > (y.accuracy, y.f1, y.auroc.unwrap_or(-1.0))
            }
        };
        if better {
            best = Some(i);
        }
    }
    best
}

pub(super) fn mcnemar_table(runs: &[RunResult], correct: &[Vec<bool>]) -> Option<McNemarTable> {
    let b = best_index(runs)?;
    let mut rows = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        if i == b || correct[i].len() != correct[b].len() {
            continue;
        }
        let (mut only_best, mut only_other) = (0u64, 0u64);
        for (x, y) in correct[b].iter().zip(&correct[i]) {
            match (x, y) {
                (true, false) => only_best += 1,
                (false, true) => only_other += 1,
                _ => {}
            }
        }
        rows.push(McNemarRow {
            other: r.id.clone(),
            best_only_right: only_best,
            other_only_right: only_other,
            p_value: adapters::mcnemar(only_best, only_other),
        });
    }
    Some(McNemarTable {
        best: runs[b].id.clone(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_roc_keeps_corners() {
        let roc = vec![[0.0, 0.0], [0.0, 0.5], [0.0, 1.0], [0.5, 1.0], [1.0, 1.0]];
        assert_eq!(thin_roc(roc), vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]);
        let roc = vec![[0.0, 0.0], [0.25, 0.5], [1.0, 1.0]];
        assert_eq!(thin_roc(roc.clone()), roc);
    }
}
