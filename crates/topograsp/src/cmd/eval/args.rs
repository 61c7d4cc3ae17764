//! The clap arguments of `train`, `evaluate`, `cv`, `compare` and `predict`.

use std::path::PathBuf;
use std::sync::OnceLock;

use anyhow::{Context, Result};
use clap::builder::PossibleValue;
use topograsp_learn::protocol::Scaling;
use topograsp_learn::scale::{self, ScaleMethod};

/// The `--scale` choices: [`ScaleMethod`] as a clap value, its variants, names and help texts
/// taken from [`ScaleMethod::ALL`] (no second list of scalings).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScaleArg(pub ScaleMethod);

impl clap::ValueEnum for ScaleArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: OnceLock<Vec<ScaleArg>> = OnceLock::new();
        ALL.get_or_init(|| ScaleMethod::ALL.iter().map(|(m, _)| ScaleArg(*m)).collect())
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()).help(self.0.help()))
    }
}

impl std::fmt::Display for ScaleArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0.name())
    }
}

/// Output format of the evaluation commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutFormat {
    /// A readable table.
    Text,
    /// One JSON object.
    Json,
}

/// How to scale: the options shared by `train` and `cv`.
#[derive(Debug, clap::Args)]
pub struct ScaleOpts {
    /// Feature scaling, fitted on the training rows only and stored with the model.
    #[arg(long, value_enum, default_value_t = ScaleArg(ScaleMethod::MinMax))]
    pub scale: ScaleArg,
    /// Use this libsvm `svm-scale` range file (`x`, `lower upper`, `index min max` lines)
    /// instead of fitting a scaling; it is applied exactly as svm-scale applies it.
    #[arg(long, value_name = "FILE", conflicts_with = "scale")]
    pub range: Option<PathBuf>,
}

impl ScaleOpts {
    /// The scaling of `--range` (checked against `n_features` features) or of `--scale`.
    pub fn scaling(&self, n_features: usize) -> Result<Scaling> {
        match &self.range {
            None => Ok(Scaling::Fit(self.scale.0)),
            Some(p) => {
                let s = scale::read_range_file(p)?;
                let s = s.padded_to(n_features).with_context(|| {
                    format!("range file {} does not fit the feature file", p.display())
                })?;
                Ok(Scaling::Fixed(s))
            }
        }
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
#[command(group(clap::ArgGroup::new("how").required(true).multiple(true).args(["protocol", "folds", "test_portion", "chunks"])))]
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
    /// A protocol by its experiment-file name (separate excepted): holdout, grouped-holdout,
    /// kfold, grouped-kfold (with --test-portion P, default 0.5; k = floor(1/P)) or
    /// leave-one-chunk-out (the sidecar's chunks).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["folds", "holdout", "grouped", "chunks"])]
    pub protocol: Option<String>,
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
    /// the chunks are the sidecar's (features extracted from a grid dataset made by `topograsp
    /// grids --dataset` carry each synth scene's chunk 1-5); FILE is a synth `manifest.json`
    /// (each row's chunk is that of the scene its source names) or a text file of one chunk id
    /// per row.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["folds", "test_portion", "grouped"])]
    pub chunks: Option<Option<PathBuf>>,
    /// Seed of the splits, and of a learner that takes a seed unless --param seed=N sets its
    /// own (as an experiment file's `seed`).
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
    #[arg(long, value_enum, default_value_t = ScaleArg(ScaleMethod::MinMax))]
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
