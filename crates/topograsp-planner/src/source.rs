//! Where the planner's model comes from: the built-in model, a topograsp model file, or
//! haf_grasping's libsvm model with its feature definitions and range file. Every front end
//! (`topograsp grasp` and `bench grasps`, the ROS nodes, the Python binding, `serve`'s grasp
//! page, the pipeline's grasp stage) loads through [`ModelSource`], so they accept the same
//! inputs and refuse the same mistakes with the same messages; each keeps only its option
//! parsing and how it spells the options ([`OptionNames`]).

use std::io::Read;
use std::path::{Path, PathBuf};

use topograsp_features::{parse_spec, SpecOptions};
use topograsp_learn::libsvm_model::read_libsvm_model;
use topograsp_learn::model_file::{ModelFile, MAGIC};
use topograsp_learn::scale::read_range_file;
use topograsp_learn::Scaler;

use crate::model::GraspModel;
use crate::{PlannerError, Result};

/// A model to plan with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSource {
    /// The model built into topograsp ([`GraspModel::builtin`]: the demo's planner pick).
    BuiltIn,
    /// A topograsp model file (`.tgm`, from `topograsp train`, `run` or `demo`), which carries
    /// its own feature spec and scaling.
    File(PathBuf),
    /// A libsvm model file (as haf_grasping's `svm-predict` reads it), scored on `features`
    /// (a spec such as `haf,shaf`, or a feature file such as haf_grasping's Features.txt)
    /// scaled by svm-scale's `range` file (none: unscaled).
    Libsvm {
        /// The libsvm model file.
        model: PathBuf,
        /// The feature definitions the model was trained on.
        features: String,
        /// svm-scale's range file.
        range: Option<PathBuf>,
    },
}

/// How a front end spells its model options, for the errors that name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptionNames {
    /// The model file option (`--model`).
    pub model: &'static str,
    /// The libsvm model's feature definitions (`--features`).
    pub features: &'static str,
    /// The libsvm model's range file (`--range`).
    pub range: &'static str,
    /// haf_grasping's exact search (`--haf-grasping-compat`).
    pub compat: &'static str,
}

impl OptionNames {
    /// The command line's names (`topograsp grasp`, `topograsp-ros`).
    pub const CLI: OptionNames = OptionNames {
        model: "--model",
        features: "--features",
        range: "--range",
        compat: "--haf-grasping-compat",
    };
}

impl ModelSource {
    /// The model a front end's options name, by the rules every front end shares: no model
    /// file is the built-in model, which takes neither libsvm options nor haf_grasping's mode
    /// (that needs haf_grasping's model); a topograsp model file carries its own features and
    /// scaling, so it takes no libsvm options; any other file is a libsvm model and needs its
    /// feature definitions (and usually its range file). The file's first bytes tell the two
    /// kinds apart, so a missing or unreadable file is an error here.
    pub fn from_options(
        model: Option<&Path>,
        features: Option<&str>,
        range: Option<&Path>,
        haf_grasping_compat: bool,
        names: &OptionNames,
    ) -> Result<ModelSource> {
        let n = names;
        let Some(path) = model else {
            if haf_grasping_compat || features.is_some() || range.is_some() {
                return Err(PlannerError::Options(format!(
                    "{}, {} and {} need {} (a libsvm model file)",
                    n.compat, n.range, n.features, n.model
                )));
            }
            return Ok(ModelSource::BuiltIn);
        };
        if starts_with_magic(path)? {
            if features.is_some() || range.is_some() {
                return Err(PlannerError::Options(format!(
                    "{} is a topograsp model file, which carries its own scaling and features: \
                     drop {} and {}",
                    path.display(),
                    n.range,
                    n.features
                )));
            }
            return Ok(ModelSource::File(path.to_path_buf()));
        }
        let Some(spec) = features else {
            return Err(PlannerError::Options(format!(
                "{} is not a topograsp model file; as a libsvm model it needs {} (e.g. \
                 Features.txt) and usually {}",
                path.display(),
                n.features,
                n.range
            )));
        };
        Ok(ModelSource::Libsvm {
            model: path.to_path_buf(),
            features: spec.to_string(),
            range: range.map(Path::to_path_buf),
        })
    }

    /// The model the options name, loaded: [`ModelSource::from_options`] then
    /// [`ModelSource::load`] in the same haf_grasping mode, as every front end does.
    pub fn load_options(
        model: Option<&Path>,
        features: Option<&str>,
        range: Option<&Path>,
        haf_grasping_compat: bool,
        names: &OptionNames,
    ) -> Result<GraspModel> {
        ModelSource::from_options(model, features, range, haf_grasping_compat, names)?
            .load(haf_grasping_compat)
    }

    /// Loads the model, its features read as haf_grasping reads them with
    /// `haf_grasping_compat` (the planner's `haf_grasping_quirks` needs that). Errors name the
    /// file and what was expected: [`PlannerError::Read`] when a file cannot be read,
    /// [`PlannerError::Learn`] when it is not a valid model or range file,
    /// [`PlannerError::Load`] when its parts do not fit together.
    pub fn load(&self, haf_grasping_compat: bool) -> Result<GraspModel> {
        match self {
            ModelSource::BuiltIn if haf_grasping_compat => Err(PlannerError::Options(
                "the built-in model is topograsp's own; haf_grasping's exact search needs \
                 haf_grasping's libsvm model with its feature definitions"
                    .into(),
            )),
            ModelSource::BuiltIn => GraspModel::builtin()
                .map_err(|e| load_error("the built-in default model".into(), e)),
            ModelSource::File(path) => {
                let bytes = std::fs::read(path).map_err(|source| PlannerError::Read {
                    path: path.clone(),
                    source,
                })?;
                let file = ModelFile::from_bytes(&bytes, path)?;
                GraspModel::from_model_file(file, haf_grasping_compat)
                    .map_err(|e| load_error(format!("model {}", path.display()), e))
            }
            ModelSource::Libsvm {
                model,
                features,
                range,
            } => {
                let opts = SpecOptions {
                    haf_grasping_compat,
                    ..SpecOptions::default()
                };
                let set = parse_spec(features, &opts)
                    .map_err(|e| load_error(format!("feature definitions {features}"), e.into()))?;
                let scaler = match range {
                    Some(r) => read_range_file(r)?.padded_to(set.len()).map_err(|e| {
                        load_error(
                            format!(
                                "range file {} does not fit the {} features of {features}",
                                r.display(),
                                set.len()
                            ),
                            e.into(),
                        )
                    })?,
                    None => Scaler::None,
                };
                let lib = read_libsvm_model(model, Some(set.len()))?;
                let desc = format!("libsvm model {} on {features}", model.display());
                GraspModel::from_libsvm(set, scaler, lib, desc)
                    .map_err(|e| load_error(format!("model {}", model.display()), e))
            }
        }
    }
}

fn load_error(what: String, source: PlannerError) -> PlannerError {
    PlannerError::Load {
        what,
        source: Box::new(source),
    }
}

/// Whether the file starts with a topograsp model file's magic bytes.
fn starts_with_magic(path: &Path) -> Result<bool> {
    let read = |path: &Path| -> std::io::Result<Vec<u8>> {
        let mut head = Vec::with_capacity(MAGIC.len());
        std::fs::File::open(path)?
            .take(MAGIC.len() as u64)
            .read_to_end(&mut head)?;
        Ok(head)
    };
    let head = read(path).map_err(|source| PlannerError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(head == MAGIC)
}

#[cfg(test)]
mod tests {
    use topograsp_learn::learners::AnyModel;
    use topograsp_learn::libsvm_model::write_libsvm_linear;
    use topograsp_learn::Model;

    use super::*;
    use crate::model::{DEFAULT_MODEL_BYTES, HAF_SHAF_SVM_MODEL_BYTES};

    const CLI: &OptionNames = &OptionNames::CLI;

    fn options(
        model: Option<&Path>,
        features: Option<&str>,
        range: Option<&Path>,
        compat: bool,
    ) -> Result<ModelSource> {
        ModelSource::from_options(model, features, range, compat, CLI)
    }

    /// The built-in HAF+SHAF linear SVM as a libsvm model file in `dir`, and its feature spec.
    fn libsvm_file(dir: &Path) -> (PathBuf, String) {
        let file = ModelFile::from_bytes(HAF_SHAF_SVM_MODEL_BYTES, Path::new("svm.tgm")).unwrap();
        let AnyModel::SvmLinear(m) = file.model else {
            panic!("expected svm-linear, got {}", file.learner);
        };
        let path = dir.join("haf.model");
        write_libsvm_linear(&path, &m).unwrap();
        (path, file.feature_spec)
    }

    #[test]
    fn the_built_in_model_is_the_default_and_refuses_haf_grasping_s_mode() {
        assert_eq!(
            options(None, None, None, false).unwrap(),
            ModelSource::BuiltIn
        );
        let m = ModelSource::BuiltIn.load(false).unwrap();
        assert_eq!(
            m.description(),
            GraspModel::builtin().unwrap().description()
        );
        assert!(m
            .description()
            .starts_with("built-in default: forest on bcf ("));
        assert_eq!(
            ModelSource::BuiltIn.load(true).unwrap_err().to_string(),
            "the built-in model is topograsp's own; haf_grasping's exact search needs \
             haf_grasping's libsvm model with its feature definitions"
        );
        for (features, range, compat) in [
            (Some("haf"), None, false),
            (None, Some(Path::new("range")), false),
            (None, None, true),
        ] {
            assert_eq!(
                options(None, features, range, compat)
                    .unwrap_err()
                    .to_string(),
                "--haf-grasping-compat, --range and --features need --model (a libsvm model file)"
            );
        }
    }

    #[test]
    fn a_topograsp_model_file_loads_as_the_built_in_model_it_holds() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("default.tgm");
        std::fs::write(&path, DEFAULT_MODEL_BYTES).unwrap();
        let source = options(Some(&path), None, None, false).unwrap();
        assert_eq!(source, ModelSource::File(path.clone()));
        // haf_grasping's mode reads a model file's features its way; the file is the same.
        assert_eq!(options(Some(&path), None, None, true).unwrap(), source);
        let m = source.load(false).unwrap();
        assert_eq!(
            format!("built-in default: {}", m.description()),
            GraspModel::builtin().unwrap().description()
        );
        for (features, range) in [(Some("haf"), None), (None, Some(Path::new("range")))] {
            assert_eq!(
                options(Some(&path), features, range, false)
                    .unwrap_err()
                    .to_string(),
                format!(
                    "{} is a topograsp model file, which carries its own scaling and features: \
                     drop --range and --features",
                    path.display()
                )
            );
        }
    }

    #[test]
    fn a_missing_file_is_a_read_error_naming_it() {
        let path = Path::new("/nonexistent/model.tgm");
        let sources = [
            options(Some(path), None, None, false).unwrap_err(),
            ModelSource::File(path.into()).load(false).unwrap_err(),
        ];
        for e in sources {
            assert_eq!(e.to_string(), "reading /nonexistent/model.tgm");
            let PlannerError::Read { path: p, source } = e else {
                panic!("expected a read error, got {e:?}");
            };
            assert_eq!(p, path);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
    }

    #[test]
    fn a_file_that_is_not_a_model_says_what_was_expected() {
        let dir = tempfile::tempdir().unwrap();
        let junk = dir.path().join("junk.model");
        std::fs::write(&junk, "not a model").unwrap();
        assert_eq!(
            options(Some(&junk), None, None, false)
                .unwrap_err()
                .to_string(),
            format!(
                "{} is not a topograsp model file; as a libsvm model it needs --features (e.g. \
                 Features.txt) and usually --range",
                junk.display()
            )
        );
        // Given as a topograsp model file: the model file reader's own message.
        assert_eq!(
            ModelSource::File(junk.clone())
                .load(false)
                .unwrap_err()
                .to_string(),
            format!(
                "{}: not a topograsp model file (it starts with \"not a mo\", expected \
                 \"TGMODEL\\n\")",
                junk.display()
            )
        );
        // Given as a libsvm model: the libsvm reader names the file.
        let e = ModelSource::Libsvm {
            model: junk.clone(),
            features: "haf".into(),
            range: None,
        }
        .load(false)
        .unwrap_err()
        .to_string();
        assert!(e.starts_with(&junk.display().to_string()), "{e}");
        // An empty file is no model either (shorter than the magic bytes).
        let empty = dir.path().join("empty.tgm");
        std::fs::write(&empty, "").unwrap();
        assert!(matches!(
            options(Some(&empty), None, None, false),
            Err(PlannerError::Options(_))
        ));
    }

    #[test]
    fn a_libsvm_model_loads_with_its_features_and_range_file() {
        let dir = tempfile::tempdir().unwrap();
        let (path, spec) = libsvm_file(dir.path());
        let source = options(Some(&path), Some(&spec), None, false).unwrap();
        assert_eq!(
            source,
            ModelSource::Libsvm {
                model: path.clone(),
                features: spec.clone(),
                range: None
            }
        );
        let m = source.load(false).unwrap();
        let n = GraspModel::builtin_haf_shaf_svm().unwrap().features().len();
        assert_eq!(m.features().len(), n);
        assert_eq!(m.model().n_features(), n);
        assert_eq!(m.scaler(), &Scaler::None);
        assert_eq!(
            m.description(),
            format!("libsvm model {} on {spec}", path.display())
        );
        // svm-scale's range file: features it leaves out are padded as skipped (0..0).
        let range = dir.path().join("range");
        std::fs::write(&range, "x\n-1 1\n1 0 2\n3 -1 1\n").unwrap();
        let source = options(Some(&path), Some(&spec), Some(&range), false).unwrap();
        let m = source.load(false).unwrap();
        let mut mins = vec![0.0; n];
        let mut maxs = vec![0.0; n];
        (mins[2], maxs[0], maxs[2]) = (-1.0, 2.0, 1.0);
        assert_eq!(
            m.scaler(),
            &Scaler::MinMax {
                lower: -1.0,
                upper: 1.0,
                mins,
                maxs
            }
        );
        // A range file listing more features than the definitions give.
        std::fs::write(&range, format!("x\n-1 1\n{} 0 1\n", n + 1)).unwrap();
        let e = ModelSource::Libsvm {
            model: path.clone(),
            features: spec.clone(),
            range: Some(range.clone()),
        }
        .load(false)
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "range file {} does not fit the {n} features of {spec}",
                range.display()
            )
        );
        assert!(matches!(e, PlannerError::Load { .. }), "{e:?}");
        // Feature definitions that do not parse.
        let e = ModelSource::Libsvm {
            model: path,
            features: "no-such-family".into(),
            range: None,
        }
        .load(false)
        .unwrap_err();
        assert_eq!(e.to_string(), "feature definitions no-such-family");
    }
}
