//! `train`, `evaluate` and `predict`: one model, fitted on a feature file or scoring one.

use anyhow::{Context, Result};
use std::path::Path;
use std::process::ExitCode;
use topograsp_features::files::{read_feature_rows, read_features, FeatureFile};
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::metrics::Metrics;
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::params::split_pair;
use topograsp_learn::protocol::{self, labels_of};
use topograsp_learn::scale;
use topograsp_learn::Dataset;
use topograsp_pipeline::evaluate::{self, evaluation_json};

use super::args::{EvaluateArgs, OutFormat, PredictArgs, TrainArgs};
use super::render::{metrics_text, write_stdout};

pub(super) fn parse_pairs(params: &[String]) -> Result<Vec<(String, String)>> {
    params
        .iter()
        .map(|p| split_pair(p).map_err(anyhow::Error::from))
        .collect()
}

pub(super) fn load_features(path: &Path) -> Result<FeatureFile> {
    read_features(path).with_context(|| format!("reading feature file {}", path.display()))
}

pub(super) fn load_model(path: &Path) -> Result<ModelFile> {
    ModelFile::load(path).with_context(|| format!("reading model {}", path.display()))
}

/// The model's scores on a scaled copy of `data`, with the scoring time (warnings to stderr).
pub(super) fn score(mf: &ModelFile, data: &Dataset, what: &Path) -> Result<(Vec<f64>, f64)> {
    let s = evaluate::score(mf, data, what)?;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok((s.scores, s.predict_seconds))
}

/// `train`: fit scaling and learner, save the model file.
pub fn train(a: TrainArgs) -> Result<ExitCode> {
    let spec = LearnerSpec::parse(&a.learner, &parse_pairs(&a.params)?)?;
    // Reading is timed beside fitting: on big svmlight files it used to dominate (issue 21).
    let read_start = std::time::Instant::now();
    let data = load_features(&a.features)?.dataset;
    let read_seconds = read_start.elapsed().as_secs_f64();
    let file_mb = std::fs::metadata(&a.features).map_or(0.0, |m| m.len() as f64 / 1e6);
    let scaling = a.scale.scaling(data.n_features())?;
    let t = protocol::fit_scaled(&spec, &scaling, &data)
        .with_context(|| format!("training {} on {}", spec.name(), a.features.display()))?;
    if let Some(p) = &a.save_range {
        scale::write_range_file(p, &t.scaler)?;
    }
    let build_seconds = t.build_seconds;
    let mf = ModelFile::new(
        &spec,
        t.model,
        t.scaler,
        &a.feature_spec,
        &data,
        build_seconds,
    );
    mf.save(&a.output)?;
    eprintln!(
        "trained {} on {} rows x {} features in {build_seconds:.3} s (scaling {}); wrote {}",
        spec.name(),
        data.n_rows(),
        data.n_features(),
        mf.scaler.describe(),
        a.output.display()
    );
    eprintln!(
        "read {} ({file_mb:.1} MB) in {read_seconds:.3} s ({:.0} MB/s)",
        a.features.display(),
        file_mb / read_seconds.max(1e-9)
    );
    Ok(ExitCode::SUCCESS)
}

/// `evaluate`: every metric of a model on a labelled file.
pub fn evaluate(a: EvaluateArgs) -> Result<ExitCode> {
    let mf = load_model(&a.model)?;
    let data = load_features(&a.features)?.dataset;
    let (scores, predict_seconds) = score(&mf, &data, &a.features)?;
    let m = Metrics::compute(data.labels(), &labels_of(&scores), &scores)?;
    match a.format {
        OutFormat::Json => {
            write_stdout(&format!("{}\n", evaluation_json(&m, &mf, predict_seconds)))?
        }
        OutFormat::Text => {
            let params: Vec<String> = mf.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
            let mut s = format!(
                "model      {} ({}; {})\n",
                a.model.display(),
                mf.learner,
                params.join(" ")
            );
            s += &format!(
                "test set   {} ({} instances)\n",
                a.features.display(),
                m.n_instances
            );
            s += &metrics_text(&m);
            s += &format!(
                "  build      {:.3} s\n  predict    {predict_seconds:.3} s ({:.2} us per instance)\n",
                mf.build_seconds,
                1e6 * predict_seconds / m.n_instances.max(1) as f64
            );
            write_stdout(&s)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `predict`: label and score per instance, labelled or unlabelled (label 0) rows alike.
pub fn predict(a: PredictArgs) -> Result<ExitCode> {
    let mf = load_model(&a.model)?;
    let rows = read_feature_rows(&a.features)
        .with_context(|| format!("reading feature file {}", a.features.display()))?;
    let scored = evaluate::score_rows(
        &mf,
        &rows.x,
        rows.n_features,
        &rows.feature_names,
        &a.features,
    )?;
    for w in &scored.warnings {
        eprintln!("warning: {w}");
    }
    let scores = scored.scores;
    let mut out = String::with_capacity(scores.len() * 24);
    for (s, t) in scores.iter().zip(&rows.labels) {
        let label = if *s > 0.0 { "+1" } else { "-1" };
        if a.truth {
            let truth = match t {
                1 => "+1",
                -1 => "-1",
                _ => "0",
            };
            out += &format!("{truth} {label} {s}\n");
        } else {
            out += &format!("{label} {s}\n");
        }
    }
    write_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}
