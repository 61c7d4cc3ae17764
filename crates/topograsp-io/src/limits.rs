//! The sizes a reader accepts from a file, shared by every topograsp reader so that one
//! documented limit (docs/formats.md, "Limits") holds everywhere.
//!
//! A count read from a file is checked against the bytes actually present wherever the format
//! allows it (a PCD's `POINTS`, an `.npy` shape, a PLY element count, a model file's payload
//! length). Where a small file can legitimately describe a large object — sparse formats that
//! omit zeros, where one line `1 4294967295:1` names feature 4,294,967,295 — these fixed limits
//! apply instead, before anything is allocated for the count.

/// The most features (columns) a feature file, a range file or a model may have: 2^20 =
/// 1,048,576 (the thesis uses 343; `features generate` ranks about 70,000 candidates).
pub const MAX_FEATURES: usize = 1 << 20;

/// The most values of a dense matrix built from a sparse file (svmlight rows x features, a
/// libsvm model's support vectors x features): 2^25 = 33,554,432 values, 256 MiB of `f64`.
pub const MAX_DENSE_VALUES: usize = 1 << 25;
