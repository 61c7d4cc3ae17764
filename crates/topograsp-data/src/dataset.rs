//! A labelled feature matrix and a borrowed view of a matrix: what features produce and
//! learners consume.

use crate::{DataError, Result};

/// A borrowed dense row-major matrix.
#[derive(Debug, Clone, Copy)]
pub struct MatRef<'a> {
    /// `n_rows * n_cols` values, row-major.
    pub data: &'a [f64],
    /// Number of columns (features).
    pub n_cols: usize,
}

impl<'a> MatRef<'a> {
    /// A view of `data` with `n_cols` columns; `data.len()` must be a multiple of `n_cols`.
    pub fn new(data: &'a [f64], n_cols: usize) -> Result<Self> {
        if n_cols == 0 || !data.len().is_multiple_of(n_cols) {
            return Err(DataError::Shape(format!(
                "{} values do not form rows of {n_cols} columns",
                data.len()
            )));
        }
        Ok(Self { data, n_cols })
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.data.len().checked_div(self.n_cols).unwrap_or(0)
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.n_cols..(i + 1) * self.n_cols]
    }

    /// Iterator over the rows.
    pub fn rows(&self) -> std::slice::ChunksExact<'a, f64> {
        self.data.chunks_exact(self.n_cols)
    }

    /// Checks that every value is finite.
    pub fn check_finite(&self) -> Result<()> {
        for (k, &v) in self.data.iter().enumerate() {
            if !v.is_finite() {
                return Err(DataError::NonFinite {
                    row: k / self.n_cols,
                    col: k % self.n_cols,
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// Checks that the matrix has `expected` columns.
    pub fn check_cols(&self, expected: usize) -> Result<()> {
        if self.n_cols != expected {
            return Err(DataError::FeatureCount {
                expected,
                got: self.n_cols,
            });
        }
        Ok(())
    }
}

/// A labelled dataset: features (row-major), labels (+1 / -1), group ids, feature names.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    x: Vec<f64>,
    n_features: usize,
    y: Vec<i8>,
    /// Group id per row: rows sharing an id (an original and its flips) stay on one side of a split.
    pub groups: Vec<u64>,
    /// Chunk id per row (the thesis's 5 disjoint chunks of scenes, for leave-one-chunk-out),
    /// when the data records one; `None` otherwise. Independent of `groups`: a chunk holds many
    /// scenes.
    pub chunks: Option<Vec<u8>>,
    /// Name of each feature (attribute); `f1`, `f2`, ... when unknown.
    pub feature_names: Vec<String>,
}

impl Dataset {
    /// A dataset of `x` (row-major, `n_features` columns) and labels `y`; every row is its own
    /// group and features are named `f1..fd`. Labels must be +1 or -1.
    pub fn new(x: Vec<f64>, n_features: usize, y: Vec<i8>) -> Result<Self> {
        if n_features == 0 {
            return Err(DataError::Shape(
                "a dataset needs at least one feature".into(),
            ));
        }
        if x.len() != y.len() * n_features {
            return Err(DataError::Shape(format!(
                "{} values for {} rows of {n_features} features (expected {})",
                x.len(),
                y.len(),
                y.len() * n_features
            )));
        }
        for (row, &label) in y.iter().enumerate() {
            if label != 1 && label != -1 {
                return Err(DataError::BadLabel {
                    row,
                    label: label as i64,
                });
            }
        }
        let groups = (0..y.len() as u64).collect();
        let feature_names = (1..=n_features).map(|k| format!("f{k}")).collect();
        Ok(Self {
            x,
            n_features,
            y,
            groups,
            chunks: None,
            feature_names,
        })
    }

    /// Sets the group ids (one per row).
    pub fn with_groups(mut self, groups: Vec<u64>) -> Result<Self> {
        if groups.len() != self.y.len() {
            return Err(DataError::Shape(format!(
                "{} group ids for {} rows",
                groups.len(),
                self.y.len()
            )));
        }
        self.groups = groups;
        Ok(self)
    }

    /// Sets the chunk ids (one per row), or none.
    pub fn with_chunks(mut self, chunks: Option<Vec<u8>>) -> Result<Self> {
        if let Some(c) = &chunks {
            if c.len() != self.y.len() {
                return Err(DataError::Shape(format!(
                    "{} chunk ids for {} rows",
                    c.len(),
                    self.y.len()
                )));
            }
        }
        self.chunks = chunks;
        Ok(self)
    }

    /// Sets the feature names (one per column).
    pub fn with_feature_names(mut self, names: Vec<String>) -> Result<Self> {
        if names.len() != self.n_features {
            return Err(DataError::Shape(format!(
                "{} feature names for {} features",
                names.len(),
                self.n_features
            )));
        }
        self.feature_names = names;
        Ok(self)
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.y.len()
    }

    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// The features as a matrix view.
    pub fn features(&self) -> MatRef<'_> {
        MatRef {
            data: &self.x,
            n_cols: self.n_features,
        }
    }

    /// Mutable access to the raw feature values (row-major), e.g. for scaling in place.
    pub fn features_mut(&mut self) -> &mut [f64] {
        &mut self.x
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.n_features..(i + 1) * self.n_features]
    }

    /// The labels (+1 / -1).
    pub fn labels(&self) -> &[i8] {
        &self.y
    }

    /// The rows at `indices`, in that order, with their labels, groups, chunks and the same
    /// names.
    pub fn subset(&self, indices: &[usize]) -> Dataset {
        let mut x = Vec::with_capacity(indices.len() * self.n_features);
        for &i in indices {
            x.extend_from_slice(self.row(i));
        }
        Dataset {
            x,
            n_features: self.n_features,
            y: indices.iter().map(|&i| self.y[i]).collect(),
            groups: indices.iter().map(|&i| self.groups[i]).collect(),
            chunks: self
                .chunks
                .as_ref()
                .map(|c| indices.iter().map(|&i| c[i]).collect()),
            feature_names: self.feature_names.clone(),
        }
    }

    /// Checks what every learner needs before fitting: rows, finite values, both classes.
    pub fn check_trainable(&self) -> Result<()> {
        if self.y.is_empty() {
            return Err(DataError::Empty);
        }
        self.features().check_finite()?;
        let first = self.y[0];
        if self.y.iter().all(|&l| l == first) {
            return Err(DataError::OneClass { label: first });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_errors_name_the_problem() {
        assert!(matches!(
            Dataset::new(vec![1.0; 3], 2, vec![1, -1]),
            Err(DataError::Shape(_))
        ));
        let e = Dataset::new(vec![1.0; 4], 2, vec![1, 0]).unwrap_err();
        assert_eq!(e.to_string(), "label of row 1 is 0 (expected +1 or -1)");
        let one = Dataset::new(vec![1.0; 4], 2, vec![1, 1]).unwrap();
        assert_eq!(
            one.check_trainable().unwrap_err().to_string(),
            "the training data holds only one class (+1); a classifier needs both +1 and -1"
        );
        let nan = Dataset::new(vec![1.0, f64::NAN, 0.0, 0.0], 2, vec![1, -1]).unwrap();
        assert_eq!(
            nan.check_trainable().unwrap_err().to_string(),
            "feature 1 of row 0 is NaN (features must be finite)"
        );
        let empty = Dataset::new(vec![], 2, vec![]).unwrap();
        assert!(matches!(empty.check_trainable(), Err(DataError::Empty)));
    }

    #[test]
    fn subset_keeps_rows_labels_groups() {
        let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 2, vec![1, -1, 1])
            .unwrap()
            .with_groups(vec![7, 8, 9])
            .unwrap()
            .with_chunks(Some(vec![1, 2, 3]))
            .unwrap();
        let s = d.subset(&[2, 0]);
        assert_eq!(s.features().data, &[4.0, 5.0, 0.0, 1.0]);
        assert_eq!(s.labels(), &[1, 1]);
        assert_eq!(s.groups, vec![9, 7]);
        assert_eq!(s.chunks, Some(vec![3, 1]));
        assert_eq!(
            d.with_chunks(Some(vec![1])).unwrap_err().to_string(),
            "1 chunk ids for 3 rows"
        );
    }
}
