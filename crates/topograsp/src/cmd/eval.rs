//! `topograsp train`, `evaluate`, `cv`, `compare`, `predict`: the evaluation protocols.
//!
//! Metrics follow `topograsp_learn::metrics` (positive class +1 "the grasp succeeds",
//! confusion matrix `[[TN, FP], [FN, TP]]`, scikit-learn's zero-division rule); scaling is
//! fitted on the training rows only and stored in the model file. Labels are derived from the
//! model's scores (`score > 0` => +1, the `Model` contract), so the one timed call per test set
//! is `decision_function`.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde::Serialize;
use serde_json::{json, Value};
use topograsp_features::files::{read_feature_rows, read_features, FeatureFile, Format};
use topograsp_learn::learners::{AnyModel, LearnerSpec};
use topograsp_learn::metrics::{CvSummary, Metrics, Summary};
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::params::split_pair;
use topograsp_learn::scale::{self, ScaleMethod};
use topograsp_learn::split::{self, Split};
use topograsp_learn::{stats, Dataset, MatRef, Model, Scaler};

use crate::cmd::common::progress;

/// Output format of the evaluation commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutFormat {
    /// A readable table.
    Text,
    /// One JSON object.
    Json,
}

/// The `--scale` choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ScaleArg {
    /// Min-max to [0, 1], fitted on the training rows (the thesis).
    Minmax,
    /// Min-max to [-1, 1], fitted on the training rows (libsvm's svm-scale, haf_grasping).
    MinmaxSym,
    /// Mean 0, population standard deviation 1, fitted on the training rows.
    Standard,
    /// No scaling.
    None,
}

impl ScaleArg {
    fn method(self) -> ScaleMethod {
        match self {
            ScaleArg::Minmax => ScaleMethod::MinMax,
            ScaleArg::MinmaxSym => ScaleMethod::MinMaxSym,
            ScaleArg::Standard => ScaleMethod::Standard,
            ScaleArg::None => ScaleMethod::None,
        }
    }
}

/// How to scale: the options shared by `train` and `cv`.
#[derive(Debug, clap::Args)]
pub struct ScaleOpts {
    /// Feature scaling, fitted on the training rows only and stored with the model:
    /// minmax = [0, 1] (the thesis), minmax-sym = [-1, 1] (libsvm / haf_grasping),
    /// standard = mean 0 / std 1, none.
    #[arg(long, value_enum, default_value_t = ScaleArg::Minmax)]
    pub scale: ScaleArg,
    /// Use this libsvm `svm-scale` range file (`x`, `lower upper`, `index min max` lines)
    /// instead of fitting a scaling; it is applied exactly as svm-scale applies it.
    #[arg(long, value_name = "FILE", conflicts_with = "scale")]
    pub range: Option<PathBuf>,
}

impl ScaleOpts {
    /// The fixed scaler of `--range`, if given, for data of `n_features` features.
    fn fixed(&self, n_features: usize) -> Result<Option<Scaler>> {
        match &self.range {
            None => Ok(None),
            Some(p) => {
                let s = scale::read_range_file(p)?;
                let s = s.padded_to(n_features).with_context(|| {
                    format!("range file {} does not fit the feature file", p.display())
                })?;
                Ok(Some(s))
            }
        }
    }

    /// The scaler for training rows `train` (fitted, or the fixed one).
    fn scaler_for(&self, fixed: &Option<Scaler>, train: &Dataset) -> Result<Scaler> {
        Ok(match fixed {
            Some(s) => s.clone(),
            None => self.scale.method().fit(train)?,
        })
    }
}

/// Arguments of `topograsp train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// Labelled feature file (svmlight / .csv / .npy with its sidecar), from `features extract
    /// --grids`: every row +1 or -1 (unlabelled rows, label 0, are for `predict` only).
    #[arg(long, value_name = "FILE")]
    pub features: PathBuf,
    /// Learner name (see `topograsp learners`), e.g. svm-rbf, knn, tree, forest.
    #[arg(long, value_name = "NAME")]
    pub learner: String,
    /// A learner parameter as NAME=VALUE (repeatable), e.g. --param C=10 --param gamma=0.01.
    #[arg(long = "param", value_name = "K=V")]
    pub params: Vec<String>,
    #[command(flatten)]
    pub scale: ScaleOpts,
    /// The feature specification the file was extracted with (e.g. `all`), stored in the model
    /// so that planners compute the same features.
    #[arg(long, value_name = "SPEC", default_value = "custom")]
    pub feature_spec: String,
    /// Also write the fitted min-max scaling as a libsvm range file.
    #[arg(long, value_name = "FILE")]
    pub save_range: Option<PathBuf>,
    /// The model file to write.
    #[arg(short = 'o', long = "output", value_name = "MODEL")]
    pub output: PathBuf,
}

/// Arguments of `topograsp evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// Model file written by `topograsp train`.
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Labelled feature file to test on (same features as the model's).
    #[arg(long, value_name = "FILE")]
    pub features: PathBuf,
    /// text: a readable table; json: one object with precision, recall, f1, accuracy, auroc,
    /// confusion_matrix ([[TN, FP], [FN, TP]]), roc ([fpr, tpr] points), n_instances,
    /// predict_seconds, build_seconds, learner, params.
    #[arg(long, value_enum, default_value_t = OutFormat::Text)]
    pub format: OutFormat,
}

/// Arguments of `topograsp cv`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("protocol").required(true).args(["folds", "test_portion", "chunks"])))]
pub struct CvArgs {
    /// Labelled feature file.
    #[arg(long, value_name = "FILE")]
    pub features: PathBuf,
    /// Learner name (see `topograsp learners`).
    #[arg(long, value_name = "NAME")]
    pub learner: String,
    /// A learner parameter as NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "K=V")]
    pub params: Vec<String>,
    /// k-fold cross-validation with K folds (stratified by class).
    #[arg(long, value_name = "K", conflicts_with = "test_portion")]
    pub folds: Option<usize>,
    /// Test portion P as in the thesis: k-fold with k = floor(1/P) folds, or with --holdout a
    /// single stratified hold-out with a fraction P of the rows for testing.
    #[arg(long, value_name = "P")]
    pub test_portion: Option<f64>,
    /// With --test-portion: one hold-out split instead of floor(1/P) folds.
    #[arg(long, requires = "test_portion")]
    pub holdout: bool,
    /// Keep rows sharing a group id (an original scene and its flips) on one side of every
    /// split; group ids come from the feature file's sidecar.
    #[arg(long)]
    pub grouped: bool,
    /// Leave-one-chunk-out: one fold per chunk (the thesis's 5 disjoint chunks). Without FILE
    /// the chunk of a row is its group id (what `topograsp grids --dataset` stores for synth
    /// scenes: the chunk 1-5); FILE is a synth `manifest.json` (each row's chunk is that of the
    /// scene its source names) or a text file of one chunk id per row.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["folds", "test_portion", "grouped"])]
    pub chunks: Option<Option<PathBuf>>,
    /// Seed of the splits.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub scale: ScaleOpts,
    /// text: a table of folds and mean ± std; json: one object with every fold and the summary.
    #[arg(long, value_enum, default_value_t = OutFormat::Text)]
    pub format: OutFormat,
}

/// Arguments of `topograsp compare`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["models", "learners"])))]
pub struct CompareArgs {
    /// Two model files to compare on one test set by McNemar's exact test (give twice).
    #[arg(
        long = "model",
        value_name = "MODEL",
        num_args = 1,
        conflicts_with = "learners"
    )]
    pub models: Vec<PathBuf>,
    /// Two learners to compare on one dataset by Dietterich's 5x2cv paired t-test on the error
    /// rate (give twice), as NAME or NAME:K=V,K=V, e.g. --learner knn --learner svm-rbf:C=10.
    #[arg(long = "learner", value_name = "SPEC", num_args = 1)]
    pub learners: Vec<String>,
    /// Labelled feature file: the test set (McNemar) or the dataset (5x2cv).
    #[arg(long, value_name = "FILE")]
    pub features: PathBuf,
    /// 5x2cv: keep group ids together in the 2-fold splits.
    #[arg(long)]
    pub grouped: bool,
    /// 5x2cv: seed of the first replication (the others use seed+1 .. seed+4).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// 5x2cv: scaling fitted on each training half.
    #[arg(long, value_enum, default_value_t = ScaleArg::Minmax)]
    pub scale: ScaleArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = OutFormat::Text)]
    pub format: OutFormat,
}

/// Arguments of `topograsp predict`.
#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// Model file written by `topograsp train`.
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Feature file to predict: labelled rows or unlabelled ones (label 0, a csv without a
    /// label column, an .npy without sidecar), e.g. from `features extract --grid`. Its labels
    /// are ignored unless --truth.
    #[arg(long, value_name = "FILE")]
    pub features: PathBuf,
    /// Start each line with the file's label: `truth label score` (truth 0 = unlabelled row).
    #[arg(long)]
    pub truth: bool,
}

fn parse_pairs(params: &[String]) -> Result<Vec<(String, String)>> {
    params
        .iter()
        .map(|p| split_pair(p).map_err(anyhow::Error::from))
        .collect()
}

fn load_features(path: &Path) -> Result<FeatureFile> {
    read_features(path).with_context(|| format!("reading feature file {}", path.display()))
}

fn load_model(path: &Path) -> Result<ModelFile> {
    ModelFile::load(path).with_context(|| format!("reading model {}", path.display()))
}

/// The model's scores on a scaled copy of `data`, with the scoring time.
fn score(mf: &ModelFile, data: &Dataset, what: &Path) -> Result<(Vec<f64>, f64)> {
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

fn labels_of(scores: &[f64]) -> Vec<i8> {
    scores
        .iter()
        .map(|&s| if s > 0.0 { 1 } else { -1 })
        .collect()
}

fn params_object(params: &[(String, String)]) -> Value {
    let map: serde_json::Map<String, Value> = params
        .iter()
        .map(|(k, v)| (k.clone(), Value::String(v.clone())))
        .collect();
    Value::Object(map)
}

fn write_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("undefined".to_string(), |v| format!("{v:.4}"))
}

/// `train`: fit scaling and learner, save the model file.
pub fn train(a: TrainArgs) -> Result<ExitCode> {
    let spec = LearnerSpec::parse(&a.learner, &parse_pairs(&a.params)?)?;
    let file = load_features(&a.features)?;
    let mut data = file.dataset;
    let fixed = a.scale.fixed(data.n_features())?;
    let scaler = a.scale.scaler_for(&fixed, &data)?;
    scaler.transform_dataset(&mut data)?;
    let t0 = Instant::now();
    let model = spec
        .fit(&data)
        .with_context(|| format!("training {} on {}", spec.name(), a.features.display()))?;
    let build_seconds = t0.elapsed().as_secs_f64();
    if let Some(p) = &a.save_range {
        scale::write_range_file(p, &scaler)?;
    }
    let mf = ModelFile::new(&spec, model, scaler, &a.feature_spec, &data, build_seconds);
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

/// The JSON object of one evaluation.
fn evaluation_json(m: &Metrics, mf: &ModelFile, predict_seconds: f64) -> Value {
    let n = m.n_instances.max(1) as f64;
    json!({
        "precision": m.precision,
        "recall": m.recall,
        "f1": m.f1,
        "accuracy": m.accuracy,
        "auroc": m.auroc,
        "confusion_matrix": m.confusion_matrix,
        "roc": m.roc,
        "n_instances": m.n_instances,
        "predict_seconds": predict_seconds,
        "predict_seconds_per_instance": predict_seconds / n,
        "build_seconds": mf.build_seconds,
        "learner": mf.learner,
        "params": params_object(&mf.params),
        "scaling": mf.scaler.describe(),
        "zero_division": m.zero_division,
    })
}

fn metrics_text(m: &Metrics) -> String {
    let [[tn, fp], [fn_, tp]] = m.confusion_matrix;
    let mut s = String::new();
    s += &format!("  precision  {:.4}\n", m.precision);
    s += &format!("  recall     {:.4}\n", m.recall);
    s += &format!("  f1         {:.4}\n", m.f1);
    s += &format!("  accuracy   {:.4}\n", m.accuracy);
    s += &format!("  auroc      {}\n", fmt_opt(m.auroc));
    s += "  confusion matrix (rows = truth, columns = predicted; -1 first):\n";
    let w = [tn, fp, fn_, tp]
        .iter()
        .map(|v| v.to_string().len())
        .max()
        .unwrap_or(1);
    s += &format!("            -1 {tn:>w$}  {fp:>w$}   [TN FP]\n");
    s += &format!("            +1 {fn_:>w$}  {tp:>w$}   [FN TP]\n");
    if !m.zero_division.is_empty() {
        s += &format!(
            "  note: {} undefined (zero division), reported as 0 / undefined\n",
            m.zero_division.join(", ")
        );
    }
    s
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

/// One fold's results.
#[derive(Debug, Serialize)]
struct FoldResult {
    fold: usize,
    n_train: usize,
    n_test: usize,
    build_seconds: f64,
    predict_seconds: f64,
    #[serde(flatten)]
    metrics: Metrics,
}

/// Trains `spec` on `split.train` (with scaling fitted there) and tests on `split.test`.
fn run_split(
    spec: &LearnerSpec,
    data: &Dataset,
    split: &Split,
    scaler_of: &dyn Fn(&Dataset) -> Result<Scaler>,
) -> Result<(Metrics, f64, f64, AnyModel)> {
    let mut train = data.subset(&split.train);
    let mut test = data.subset(&split.test);
    let scaler = scaler_of(&train)?;
    scaler.transform_dataset(&mut train)?;
    scaler.transform_dataset(&mut test)?;
    let t0 = Instant::now();
    let model = spec.fit(&train)?;
    let build = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let scores = model.decision_function(test.features())?;
    let predict = t1.elapsed().as_secs_f64();
    let m = Metrics::compute(test.labels(), &labels_of(&scores), &scores)?;
    Ok((m, build, predict, model))
}

/// Chunk id per row from `--chunks FILE`.
fn read_chunks(path: Option<&Path>, file: &FeatureFile) -> Result<Vec<u8>> {
    let n = file.dataset.n_rows();
    let Some(path) = path else {
        let groups = &file.dataset.groups;
        let mut distinct: Vec<u64> = groups.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() > 20 || distinct.last().is_some_and(|&g| g > 255) {
            bail!(
                "--chunks without a file uses the group ids as chunks, but the feature file has {} \
                 distinct group ids (up to {}): they are not chunk ids; give --chunks FILE",
                distinct.len(),
                distinct.last().copied().unwrap_or(0)
            );
        }
        return Ok(groups.iter().map(|&g| g as u8).collect());
    };
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        || path.is_dir();
    if is_json {
        let manifest = topograsp_synth::manifest::Manifest::read(path)
            .with_context(|| format!("reading synth manifest {}", path.display()))?;
        let by_file: BTreeMap<String, u8> = manifest
            .scenes
            .iter()
            .map(|s| (s.file.replace('\\', "/"), s.chunk))
            .collect();
        let mut out = Vec::with_capacity(n);
        for (row, src) in file.sources.iter().enumerate() {
            let src = src.replace('\\', "/");
            let hit = by_file
                .iter()
                .find(|(f, _)| src == **f || src.ends_with(&format!("/{f}")));
            match hit {
                Some((_, &c)) => out.push(c),
                None => bail!(
                    "row {} of the feature file has source {src:?}, which names no scene of {}",
                    row + 1,
                    path.display()
                ),
            }
        }
        return Ok(out);
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading chunk file {}", path.display()))?;
    let mut out = Vec::with_capacity(n);
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let c: u8 = t.parse().with_context(|| {
            format!(
                "{}:{}: {t:?} is not a chunk id (expected an integer 0..=255)",
                path.display(),
                i + 1
            )
        })?;
        out.push(c);
    }
    if out.len() != n {
        bail!(
            "{} holds {} chunk ids but the feature file has {n} rows",
            path.display(),
            out.len()
        );
    }
    Ok(out)
}

/// `cv`: hold-out, k-fold, grouped k-fold or leave-one-chunk-out.
pub fn cv(a: CvArgs) -> Result<ExitCode> {
    let spec = LearnerSpec::parse(&a.learner, &parse_pairs(&a.params)?)?;
    let file = load_features(&a.features)?;
    let data = &file.dataset;
    let labels = data.labels();
    let groups = &data.groups;
    let (splits, protocol): (Vec<Split>, String) = if let Some(path) = &a.chunks {
        let chunks = read_chunks(path.as_deref(), &file)?;
        (
            split::leave_one_chunk_out(&chunks)?,
            "leave-one-chunk-out".to_string(),
        )
    } else if a.holdout {
        let p = a.test_portion.unwrap_or(0.5);
        let s = if a.grouped {
            split::grouped_holdout(labels, groups, p, a.seed)?
        } else {
            split::holdout(labels, p, a.seed)?
        };
        (
            vec![s],
            format!(
                "{}hold-out, test portion {p}",
                if a.grouped { "grouped " } else { "stratified " }
            ),
        )
    } else {
        let k = match (a.folds, a.test_portion) {
            (Some(k), _) => k,
            (None, Some(p)) => split::folds_for_portion(p)?,
            (None, None) => bail!("give --folds K, --test-portion P or --chunks FILE"),
        };
        let s = if a.grouped {
            split::grouped_kfold(labels, groups, k, a.seed)?
        } else {
            split::kfold(labels, k, a.seed)?
        };
        (
            s,
            format!(
                "{}{k}-fold",
                if a.grouped { "grouped " } else { "stratified " }
            ),
        )
    };
    let fixed = a.scale.fixed(data.n_features())?;
    let scaler_of = |train: &Dataset| a.scale.scaler_for(&fixed, train);
    let pb = progress(splits.len() as u64, "folds");
    let mut folds = Vec::with_capacity(splits.len());
    for (i, s) in splits.iter().enumerate() {
        let (metrics, build_seconds, predict_seconds, _) = run_split(&spec, data, s, &scaler_of)
            .with_context(|| format!("fold {} of {protocol}", i + 1))?;
        folds.push(FoldResult {
            fold: i + 1,
            n_train: s.train.len(),
            n_test: s.test.len(),
            build_seconds,
            predict_seconds,
            metrics,
        });
        pb.inc(1);
    }
    pb.finish_and_clear();
    let per_fold: Vec<Metrics> = folds.iter().map(|f| f.metrics.clone()).collect();
    let summary = CvSummary::of(&per_fold)?;
    let times = |f: fn(&FoldResult) -> f64| Summary::of(&folds.iter().map(f).collect::<Vec<_>>());
    let scaling = if a.scale.range.is_some() {
        "range file".to_string()
    } else {
        a.scale.scale.method().name().to_string()
    };
    match a.format {
        OutFormat::Json => {
            let v = json!({
                "protocol": protocol,
                "seed": a.seed,
                "learner": spec.name(),
                "params": params_object(&spec.values()),
                "scaling": scaling,
                "n_instances": data.n_rows(),
                "folds": folds,
                "summary": summary,
                "build_seconds": times(|f| f.build_seconds),
                "predict_seconds": times(|f| f.predict_seconds),
                "std": "population (divisor k, as numpy.std)",
            });
            write_stdout(&format!("{v}\n"))?;
        }
        OutFormat::Text => {
            let params: Vec<String> = spec
                .values()
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            let mut s = format!(
                "{} ({}) on {} ({} instances), {protocol}, seed {}, scaling {scaling}\n",
                spec.name(),
                params.join(" "),
                a.features.display(),
                data.n_rows(),
                a.seed
            );
            s += "fold   train   test  precision  recall      f1  accuracy   auroc  build s  predict s\n";
            for f in &folds {
                let m = &f.metrics;
                s += &format!(
                    "{:>4} {:>7} {:>6} {:>10.4} {:>7.4} {:>7.4} {:>9.4} {:>7} {:>8.3} {:>10.3}\n",
                    f.fold,
                    f.n_train,
                    f.n_test,
                    m.precision,
                    m.recall,
                    m.f1,
                    m.accuracy,
                    fmt_opt(m.auroc),
                    f.build_seconds,
                    f.predict_seconds
                );
            }
            let pm = |x: &Summary| format!("{:.4} ± {:.4}", x.mean, x.std);
            s += &format!(
                "mean ± std (population) over {} folds: precision {}, recall {}, f1 {}, accuracy {}, auroc {}\n",
                summary.folds,
                pm(&summary.precision),
                pm(&summary.recall),
                pm(&summary.f1),
                pm(&summary.accuracy),
                summary.auroc.as_ref().map_or("undefined".into(), pm)
            );
            if folds.len() == 1 {
                s += &metrics_text(&folds[0].metrics);
            } else {
                let [[tn, fp], [fn_, tp]] = summary.confusion_matrix;
                s += &format!(
                    "pooled confusion matrix [[TN, FP], [FN, TP]] = [[{tn}, {fp}], [{fn_}, {tp}]]\n"
                );
            }
            write_stdout(&s)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `NAME` or `NAME:K=V,K=V`.
fn parse_learner_spec(text: &str) -> Result<LearnerSpec> {
    let (name, rest) = text.split_once(':').unwrap_or((text, ""));
    let pairs: Vec<String> = rest
        .split(',')
        .filter(|p| !p.trim().is_empty())
        .map(str::to_string)
        .collect();
    Ok(LearnerSpec::parse(name.trim(), &parse_pairs(&pairs)?)?)
}

/// `compare`: McNemar between two models, or 5x2cv between two learners. Exits 0 whatever the
/// outcome (a p-value is a measurement, not a check).
pub fn compare(a: CompareArgs) -> Result<ExitCode> {
    if !a.models.is_empty() {
        if a.models.len() != 2 {
            bail!(
                "--model must be given exactly twice (got {})",
                a.models.len()
            );
        }
        let data = load_features(&a.features)?.dataset;
        let ma = load_model(&a.models[0])?;
        let mb = load_model(&a.models[1])?;
        let (sa, _) = score(&ma, &data, &a.features)?;
        let (sb, _) = score(&mb, &data, &a.features)?;
        let (pa, pb) = (labels_of(&sa), labels_of(&sb));
        let r = stats::mcnemar_exact(data.labels(), &pa, &pb)?;
        let acc = |p: &[i8]| {
            p.iter().zip(data.labels()).filter(|(x, y)| x == y).count() as f64
                / data.n_rows().max(1) as f64
        };
        match a.format {
            OutFormat::Json => write_stdout(&format!(
                "{}\n",
                json!({
                    "test": "mcnemar_exact",
                    "model_a": a.models[0], "model_b": a.models[1],
                    "accuracy_a": acc(&pa), "accuracy_b": acc(&pb),
                    "n_instances": data.n_rows(),
                    "a_right_b_wrong": r.a_right_b_wrong,
                    "a_wrong_b_right": r.a_wrong_b_right,
                    "p_value": r.p_value,
                })
            ))?,
            OutFormat::Text => write_stdout(&format!(
                "McNemar's exact test on {} ({} instances)\n  A = {} ({}), accuracy {:.4}\n  B = {} ({}), accuracy {:.4}\n  A right, B wrong: {}\n  A wrong, B right: {}\n  p-value (two-sided): {:.6}\n",
                a.features.display(),
                data.n_rows(),
                a.models[0].display(),
                ma.learner,
                acc(&pa),
                a.models[1].display(),
                mb.learner,
                acc(&pb),
                r.a_right_b_wrong,
                r.a_wrong_b_right,
                r.p_value
            ))?,
        }
        return Ok(ExitCode::SUCCESS);
    }
    if a.learners.len() != 2 {
        bail!(
            "--learner must be given exactly twice for the 5x2cv test (got {})",
            a.learners.len()
        );
    }
    let la = parse_learner_spec(&a.learners[0])?;
    let lb = parse_learner_spec(&a.learners[1])?;
    let data = load_features(&a.features)?.dataset;
    let method = a.scale.method();
    let scaler_of = |train: &Dataset| Ok(method.fit(train)?);
    let groups = a.grouped.then_some(data.groups.as_slice());
    let pb = progress(10, "5x2cv");
    let (t, diffs) = stats::five_by_two_cv(data.labels(), groups, a.seed, |s| {
        let err = |spec: &LearnerSpec| -> topograsp_learn::Result<f64> {
            let (m, ..) = run_split(spec, &data, s, &scaler_of)
                .map_err(|e| topograsp_learn::LearnError::Invalid(format!("{e:#}")))?;
            Ok(1.0 - m.accuracy)
        };
        let r = (err(&la)?, err(&lb)?);
        pb.inc(1);
        Ok(r)
    })?;
    pb.finish_and_clear();
    match a.format {
        OutFormat::Json => write_stdout(&format!(
            "{}\n",
            json!({
                "test": "paired_t_5x2cv",
                "learner_a": a.learners[0], "learner_b": a.learners[1],
                "error_rate_differences": diffs,
                "t": t.t, "df": t.df, "p_value": t.p_value,
            })
        ))?,
        OutFormat::Text => {
            let mut s = format!(
                "Dietterich's 5x2cv paired t-test on {} ({} instances), error rate of A minus B\n  A = {}\n  B = {}\n",
                a.features.display(),
                data.n_rows(),
                a.learners[0],
                a.learners[1]
            );
            for (i, d) in diffs.iter().enumerate() {
                s += &format!("  replication {}: {:+.4} {:+.4}\n", i + 1, d[0], d[1]);
            }
            s += &format!(
                "  t = {:.4} ({} df), p-value (two-sided) = {:.6}\n",
                t.t, t.df, t.p_value
            );
            write_stdout(&s)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
