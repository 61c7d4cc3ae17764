//! Model files: a fitted model with everything needed to use it (scaling, feature spec and
//! names, the learner's parameters) in one versioned, checksummed, data-only file.
//!
//! ## Format (version 1)
//! | bytes      | content |
//! |------------|---------|
//! | 0..8       | magic `TGMODEL` followed by a newline byte (0x0A) |
//! | 8..12      | format version, u32 little-endian (this build writes and reads [`FORMAT_VERSION`]) |
//! | 12..20     | payload length in bytes, u64 little-endian |
//! | 20..24     | CRC-32 (IEEE, as zlib) of the payload, u32 little-endian |
//! | 24..       | payload: the [`ModelFile`] fields in declaration order, encoded by `postcard` (serde) |
//!
//! The payload is plain data (numbers, strings, enums of the learners' fitted parameters);
//! loading never runs code from the file. A file of another format version, a truncated file
//! (shorter than its header says), trailing bytes, or a payload whose checksum does not match
//! is refused with an error naming the file and what was found. So is a file whose checksum
//! matches but whose content is inconsistent: a learner name that is not the model's, a model
//! failing its structural check ([`AnyModel::check`]: shapes, indices, finite numbers, kernel
//! parameters), feature names or a scaler of another feature count than the model's, or
//! non-finite scaler numbers. Files are written atomically
//! (a temp file renamed into place), so a crash never leaves half a model.
//!
//! ```
//! use topograsp_learn::learners::LearnerSpec;
//! use topograsp_learn::model_file::ModelFile;
//! use topograsp_learn::{Dataset, Model, Scaler};
//! let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![-1, -1, 1, 1]).unwrap();
//! let spec = LearnerSpec::parse("tree", &[]).unwrap();
//! let file = ModelFile::new(&spec, spec.fit(&data).unwrap(), Scaler::None, "custom", &data, 0.0);
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("tree.model");
//! file.save(&path).unwrap();
//! let back = ModelFile::load(&path).unwrap();
//! assert_eq!(back.model.predict(data.features()).unwrap(), vec![-1, -1, 1, 1]);
//! ```

use crate::learners::{AnyModel, LearnerSpec};
use crate::{Dataset, LearnError, Model, Result, Scaler};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::path::Path;

/// The first 8 bytes of every model file.
pub const MAGIC: &[u8; 8] = b"TGMODEL\n";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const HEADER: usize = 24;

/// A fitted model with its context.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// Format version of the file ([`FORMAT_VERSION`] when written by this build).
    pub format_version: u32,
    /// Version of topograsp that wrote it.
    pub tool_version: String,
    /// Learner name (`svm-rbf`, `knn`, ...).
    pub learner: String,
    /// The learner's effective parameters as `name=value` text.
    pub params: Vec<(String, String)>,
    /// Scaling to apply to features before the model.
    pub scaler: Scaler,
    /// The feature specification the model was trained on (e.g. `haf`), as text.
    pub feature_spec: String,
    /// Names of the features, in column order.
    pub feature_names: Vec<String>,
    /// Seconds the fit took.
    pub build_seconds: f64,
    /// The fitted model.
    pub model: AnyModel,
}

impl ModelFile {
    /// A model file for `model` fitted by `spec` on `data` (for the feature names).
    pub fn new(
        spec: &LearnerSpec,
        model: AnyModel,
        scaler: Scaler,
        feature_spec: &str,
        data: &Dataset,
        build_seconds: f64,
    ) -> Self {
        Self {
            format_version: FORMAT_VERSION,
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            learner: spec.name().to_string(),
            params: spec.values(),
            scaler,
            feature_spec: feature_spec.to_string(),
            feature_names: data.feature_names.clone(),
            build_seconds,
            model,
        }
    }

    /// The file's bytes (header + payload).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let payload = postcard::to_stdvec(self)
            .map_err(|e| LearnError::Invalid(format!("the model could not be encoded: {e}")))?;
        let mut out = Vec::with_capacity(HEADER + payload.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        Ok(out)
    }

    /// Decodes a file's bytes; `path` names the file in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self> {
        let bad = |reason: String| LearnError::File {
            path: path.to_path_buf(),
            reason,
        };
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            let shown = String::from_utf8_lossy(&bytes[..bytes.len().min(8)]).into_owned();
            return Err(bad(format!(
                "not a topograsp model file (it starts with {shown:?}, expected \"TGMODEL\\n\")"
            )));
        }
        if bytes.len() < HEADER {
            return Err(bad(format!(
                "truncated: {} bytes, shorter than the {HEADER}-byte header",
                bytes.len()
            )));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(bad(format!(
                "model file format version {version}, but this topograsp ({}) reads version \
                 {FORMAT_VERSION}; retrain the model with this version",
                env!("CARGO_PKG_VERSION")
            )));
        }
        let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
        let have = (bytes.len() - HEADER) as u64;
        if have < len {
            return Err(bad(format!(
                "truncated: the header announces {len} payload bytes but only {have} follow"
            )));
        }
        if have > len {
            return Err(bad(format!(
                "{} unexpected bytes after the {len}-byte payload",
                have - len
            )));
        }
        let payload = &bytes[HEADER..];
        let stored = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
        let actual = crc32fast::hash(payload);
        if stored != actual {
            return Err(bad(format!(
                "checksum mismatch (stored {stored:08x}, computed {actual:08x}): the file is \
                 damaged or was modified"
            )));
        }
        let file: ModelFile = postcard::from_bytes(payload)
            .map_err(|e| bad(format!("the payload does not decode as a model: {e}")))?;
        if file.format_version != FORMAT_VERSION {
            return Err(bad(format!(
                "payload format version {} does not match the header's {FORMAT_VERSION}",
                file.format_version
            )));
        }
        file.check().map_err(bad)?;
        Ok(file)
    }

    /// Checks a decoded file: the learner name matches the model, the model is structurally
    /// sound ([`AnyModel::check`]), and the feature names and the scaler fit the model's
    /// feature count with finite numbers.
    fn check(&self) -> std::result::Result<(), String> {
        let learner = self.model.learner();
        if self.learner != learner {
            return Err(format!(
                "the file names learner {:?} but holds a {learner} model",
                self.learner
            ));
        }
        self.model
            .check()
            .map_err(|e| format!("the {learner} model is inconsistent: {e}"))?;
        let d = self.model.n_features();
        if !self.feature_names.is_empty() && self.feature_names.len() != d {
            return Err(format!(
                "the {learner} model takes {d} features but the file names {}",
                self.feature_names.len()
            ));
        }
        check_scaler(&self.scaler, d).map_err(|e| format!("the scaler is inconsistent: {e}"))
    }

    /// The model's decision values on the rows of `x` (row-major, `n_features` columns,
    /// unscaled): the file's scaling is applied to a copy of `x` (none is made when the file
    /// has no scaling), then the model scores it, as `topograsp evaluate` and `predict` do.
    /// Errors name the feature count the model expects (and its feature spec) when
    /// `n_features` differs, and non-finite values.
    pub fn decision_function_rows(&self, x: &[f64], n_features: usize) -> Result<Vec<f64>> {
        let rows = self.scaled_rows(x, n_features)?;
        self.model
            .decision_function(crate::MatRef::new(&rows, n_features)?)
    }

    /// The probability of +1 per row of `x` (scaled as for
    /// [`ModelFile::decision_function_rows`]), or `None` when the learner has no
    /// probabilities.
    pub fn predict_proba_rows(&self, x: &[f64], n_features: usize) -> Result<Option<Vec<f64>>> {
        let rows = self.scaled_rows(x, n_features)?;
        self.model
            .predict_proba(crate::MatRef::new(&rows, n_features)?)
    }

    fn scaled_rows<'a>(&self, x: &'a [f64], n_features: usize) -> Result<Cow<'a, [f64]>> {
        let expected = self.model.n_features();
        if n_features != expected {
            let spec = if self.feature_spec.is_empty() {
                "unknown spec".to_string()
            } else {
                format!("feature spec {:?}", self.feature_spec)
            };
            return Err(LearnError::Shape(format!(
                "the rows have {n_features} features but the model was trained on {expected} \
                 ({spec})"
            )));
        }
        let rows = crate::MatRef::new(x, n_features)?;
        if matches!(self.scaler, Scaler::None) {
            // Every learner checks the rows it scores (finite values): with no scaling those
            // are the caller's own, so a second pass over them here would only cost time.
            return Ok(Cow::Borrowed(x));
        }
        // Checked before scaling, so that an error shows the caller's value.
        rows.check_finite()?;
        self.scaler.check_features(n_features)?;
        let mut rows = x.to_vec();
        self.scaler.transform_in_place(&mut rows, n_features);
        Ok(Cow::Owned(rows))
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes()?;
        topograsp_io::write_bytes_atomic(path, &bytes).map_err(|source| LearnError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads and checks a file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| LearnError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }
}

/// The scaler of a model taking `d` features: one entry per feature in each of its lists,
/// finite numbers, standard deviations >= 0.
fn check_scaler(scaler: &Scaler, d: usize) -> std::result::Result<(), String> {
    let lists: Vec<(&str, &[f64])> = match scaler {
        Scaler::None => return Ok(()),
        Scaler::MinMax {
            lower,
            upper,
            mins,
            maxs,
        } => {
            if !(lower.is_finite() && upper.is_finite()) {
                return Err(format!("the target range [{lower}, {upper}] is not finite"));
            }
            vec![("min", mins), ("max", maxs)]
        }
        Scaler::Standard { means, stds } => {
            if let Some(i) = stds.iter().position(|&s| s < 0.0) {
                return Err(format!("std[{i}] is {} (expected >= 0)", stds[i]));
            }
            vec![("mean", means), ("std", stds)]
        }
    };
    for (name, values) in lists {
        if values.len() != d {
            return Err(format!(
                "{} {name} values for a model of {d} features (expected one per feature)",
                values.len()
            ));
        }
        crate::check::all_finite(name, values)?;
    }
    // A fitted (or svm-scale) range has min <= max; a reversed one scales rows far outside the
    // model's training range (found by the model_payload fuzz target).
    if let Scaler::MinMax { mins, maxs, .. } = scaler {
        if let Some(k) = (0..d).find(|&k| mins[k] > maxs[k]) {
            return Err(format!(
                "min[{k}] = {:?} is above max[{k}] = {:?} (expected min <= max)",
                mins[k], maxs[k]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_scored_with_the_files_scaling_and_left_unchanged() {
        let x = vec![0.0, 10.0, 1.0, 20.0, 2.0, 30.0, 3.0, 40.0];
        let data = Dataset::new(x.clone(), 2, vec![-1, -1, 1, 1]).unwrap();
        let spec = LearnerSpec::parse("knn", &[("k".into(), "1".into())]).unwrap();
        let scaler = Scaler::MinMax {
            lower: 0.0,
            upper: 1.0,
            mins: vec![0.0, 10.0],
            maxs: vec![3.0, 40.0],
        };
        let mut scaled = x.clone();
        scaler.transform_in_place(&mut scaled, 2);
        assert_eq!(scaled[2..4], [1.0 / 3.0, 1.0 / 3.0]);
        let scaled_data = Dataset::new(scaled, 2, vec![-1, -1, 1, 1]).unwrap();
        let model = spec.fit(&scaled_data).unwrap();
        let file = ModelFile::new(&spec, model.clone(), scaler, "custom", &data, 0.0);
        // k = 1 on its own training rows: the probability of +1 is each row's label.
        assert_eq!(
            file.predict_proba_rows(&x, 2).unwrap(),
            Some(vec![0.0, 0.0, 1.0, 1.0])
        );
        assert_eq!(
            file.decision_function_rows(&x, 2).unwrap(),
            vec![-0.5, -0.5, 0.5, 0.5]
        );
        assert_eq!(
            x[2..4],
            [1.0, 20.0],
            "the caller's rows are not scaled in place"
        );
        // A file without scaling scores the rows as given: (1/3, 1) is nearest to the third
        // training row (2/3, 2/3), a +1.
        let unscaled = ModelFile::new(&spec, model, Scaler::None, "custom", &data, 0.0);
        assert_eq!(
            unscaled
                .decision_function_rows(&[1.0 / 3.0, 1.0], 2)
                .unwrap(),
            vec![0.5]
        );
        let e = file.decision_function_rows(&x, 4).unwrap_err().to_string();
        assert_eq!(
            e,
            "the rows have 4 features but the model was trained on 2 (feature spec \"custom\")"
        );
        for f in [&file, &unscaled] {
            let e = f
                .predict_proba_rows(&[0.0, 0.0, f64::NAN, 0.0], 2)
                .unwrap_err();
            assert_eq!(
                e.to_string(),
                "feature 0 of row 1 is NaN (features must be finite)"
            );
        }
    }
}
