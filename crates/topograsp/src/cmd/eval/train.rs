//! `train`, `evaluate` and `predict`: one model, fitted on a feature file or scoring one.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use topograsp_features::files::{read_feature_rows, read_features, FeatureFile, Format};
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::metrics::Metrics;
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::params::split_pair;
use topograsp_learn::protocol::{self, labels_of};
use topograsp_learn::scale;
use topograsp_learn::{Dataset, MatRef, Model};

use super::args::{EvaluateArgs, OutFormat, PredictArgs, TrainArgs};
use super::render::{evaluation_json, metrics_text, write_stdout};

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

/// The model's scores on a scaled copy of `data`, with the scoring time.
pub(super) fn score(mf: &ModelFile, data: &Dataset, what: &Path) -> Result<(Vec<f64>, f64)> {
    score_rows(
        mf,
        data.features().data,
        data.n_features(),
        &data.feature_names,
        what,
    )
}

/// The model's scores on a scaled copy of the row-major `x` (`n_features` columns named
/// `names`), with the scoring time.
///
/// An svmlight file without sidecar names no width: its rows are as wide as its highest index,
/// so trailing zero attributes are missing. Such rows are padded with zeros to the model's
/// width, as libsvm reads them; any other width mismatch is an error.
fn score_rows(
    mf: &ModelFile,
    x: &[f64],
    n_features: usize,
    names: &[String],
    what: &Path,
) -> Result<(Vec<f64>, f64)> {
    let expected = mf.model.n_features();
    // A file without names (svmlight or .npy without sidecar) reads as f1, f2, ...
    let unnamed = names
        .iter()
        .enumerate()
        .all(|(k, n)| *n == format!("f{}", k + 1));
    let svmlight = Format::from_path(what) == Format::Svmlight;
    let mut x = x.to_vec();
    if unnamed && svmlight && n_features < expected && n_features > 0 {
        x = x
            .chunks_exact(n_features)
            .flat_map(|row| {
                row.iter()
                    .copied()
                    .chain(std::iter::repeat_n(0.0, expected - n_features))
            })
            .collect();
    } else if n_features != expected {
        bail!(
            "{} has {} features but the model was trained on {expected} ({})",
            what.display(),
            n_features,
            if mf.feature_spec.is_empty() {
                "unknown spec".to_string()
            } else {
                format!("feature spec {:?}", mf.feature_spec)
            }
        );
    }
    let n_features = expected;
    if !unnamed && mf.feature_names.len() == n_features && mf.feature_names != names {
        let k = mf
            .feature_names
            .iter()
            .zip(names)
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        eprintln!(
            "warning: {}: feature {} is named {:?} but the model's is {:?}",
            what.display(),
            k + 1,
            names[k],
            mf.feature_names[k]
        );
    }
    mf.scaler.check_features(n_features)?;
    mf.scaler.transform_in_place(&mut x, n_features);
    let t0 = Instant::now();
    let scores = mf.model.decision_function(MatRef::new(&x, n_features)?)?;
    Ok((scores, t0.elapsed().as_secs_f64()))
}

/// `train`: fit scaling and learner, save the model file.
pub fn train(a: TrainArgs) -> Result<ExitCode> {
    let spec = LearnerSpec::parse(&a.learner, &parse_pairs(&a.params)?)?;
    let data = load_features(&a.features)?.dataset;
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
    let (scores, _) = score_rows(
        &mf,
        &rows.x,
        rows.n_features,
        &rows.feature_names,
        &a.features,
    )?;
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
