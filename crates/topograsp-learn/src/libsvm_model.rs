//! libsvm's model text format (`svm-train` / `svm_save_model` output) for the two SVM
//! learners, so that haf_grasping's libsvm models load here and topograsp's SVMs run in
//! libsvm (`svm-predict`).
//!
//! The format: header lines `svm_type c_svc`, `kernel_type linear|rbf`, `gamma g` (rbf),
//! `nr_class 2`, `total_sv n`, `rho r`, `label l1 l2`, optional `probA a` / `probB b`,
//! `nr_sv n1 n2`, then `SV` and one line per support vector: `coef index:value ...`
//! (1-based indices, zeros omitted), the vectors of the first label first.
//!
//! libsvm's decision value `sum coef_k K(sv_k, x) - rho` is positive for the **first** label
//! of the `label` line. topograsp's decision value is positive for +1, so a file with
//! `label -1 1` is read with coefficients and `rho` negated (and `probB`, since libsvm's
//! sigmoid gives the probability of the first label). Files are written with `label 1 -1`.
//!
//! Reading checks the file as it goes and names the line of what is wrong: unknown or repeated
//! header keys, numbers that are not finite (a `gamma` that is not > 0), `nr_sv` counts that do
//! not add up to `total_sv` or disagree with the signs of the coefficients (the first label's
//! support vectors have coefficients > 0), a `probA` without `probB`, fewer or more support
//! vectors than `total_sv`, feature indices not increasing or above [`MAX_FEATURES`].
//!
//! A linear-kernel model is read by summing its support vectors into one weight vector; it is
//! written as one support vector (the weights) with coefficient 1, which libsvm evaluates to
//! the same `w . x - rho`.
//!
//! ```
//! use topograsp_learn::libsvm_model::{encode_linear, parse_libsvm_model, LibsvmModel};
//! use topograsp_learn::svm_linear::SvmLinearModel;
//! let m = SvmLinearModel { w: vec![0.5, 0.0, -2.0], intercept: 0.25, prob_ab: None, passes: 1, converged: true };
//! let text = encode_linear(&m);
//! assert!(text.contains("kernel_type linear\n") && text.contains("rho -0.25\n"));
//! let LibsvmModel::Linear(back) = parse_libsvm_model(&text, "m.model", Some(3)).unwrap() else { panic!() };
//! assert_eq!(back.w, m.w);
//! assert_eq!(back.intercept, m.intercept);
//! ```

use crate::svm::row_norms;
use crate::svm_linear::SvmLinearModel;
use crate::svm_rbf::SvmRbfModel;
use crate::{LearnError, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A model read from a libsvm model file.
#[derive(Debug, Clone, PartialEq)]
pub enum LibsvmModel {
    /// `kernel_type linear`.
    Linear(SvmLinearModel),
    /// `kernel_type rbf`.
    Rbf(SvmRbfModel),
}

/// The most features a libsvm model may use (feature indices above this are refused before
/// any memory is reserved for them): [`topograsp_io::limits::MAX_FEATURES`].
pub const MAX_FEATURES: usize = topograsp_io::limits::MAX_FEATURES;

/// The most support-vector values (support vectors x features) an RBF model may hold:
/// [`topograsp_io::limits::MAX_DENSE_VALUES`].
pub const MAX_SV_VALUES: usize = topograsp_io::limits::MAX_DENSE_VALUES;

fn err(path: &str, reason: String) -> LearnError {
    LearnError::File {
        path: PathBuf::from(path),
        reason,
    }
}

/// Reads a libsvm model file. `n_features` is the number of features of the data the model
/// will score (libsvm files do not store it; `None` takes the largest index used).
pub fn read_libsvm_model(path: &Path, n_features: Option<usize>) -> Result<LibsvmModel> {
    let text = std::fs::read_to_string(path).map_err(|source| LearnError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_libsvm_model(&text, &path.display().to_string(), n_features)
}

/// Parses the text of a libsvm model; `name` is used in error messages.
pub fn parse_libsvm_model(
    text: &str,
    name: &str,
    n_features: Option<usize>,
) -> Result<LibsvmModel> {
    let mut lines = text.lines().enumerate();
    let (mut kernel, mut gamma, mut nr_class, mut total_sv) = (None, None, None, None);
    let (mut rho, mut label, mut prob_a, mut prob_b, mut nr_sv) = (None, None, None, None, None);
    let mut saw_sv = false;
    let mut seen: Vec<(&str, usize)> = Vec::new();
    let num = |line: usize, key: &str, v: &str| -> Result<f64> {
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                err(
                    name,
                    format!("line {line}: {key} {v:?} is not a finite number"),
                )
            })
    };
    let ints = |line: usize, key: &str, vals: &[&str]| -> Result<Vec<i64>> {
        vals.iter()
            .map(|v| {
                v.parse::<i64>().map_err(|_| {
                    err(
                        name,
                        format!("line {line}: {key} value {v:?} is not an integer"),
                    )
                })
            })
            .collect()
    };
    for (k, raw) in lines.by_ref() {
        let line = k + 1;
        let mut it = raw.split_whitespace();
        let Some(key) = it.next() else { continue };
        let vals: Vec<&str> = it.collect();
        if let Some(&(_, first)) = seen.iter().find(|(k, _)| *k == key) {
            return Err(err(
                name,
                format!("line {line}: {key} is given a second time (first on line {first})"),
            ));
        }
        seen.push((key, line));
        let one = |vals: &[&str]| -> Result<String> {
            match vals {
                [v] => Ok(v.to_string()),
                _ => Err(err(
                    name,
                    format!("line {line}: {key} needs one value, got {}", vals.len()),
                )),
            }
        };
        match key {
            "svm_type" => {
                let v = one(&vals)?;
                if v != "c_svc" {
                    return Err(err(
                        name,
                        format!("line {line}: svm_type {v} is not supported (expected c_svc)"),
                    ));
                }
            }
            "kernel_type" => {
                let v = one(&vals)?;
                if v != "linear" && v != "rbf" {
                    return Err(err(
                        name,
                        format!("line {line}: kernel_type {v} is not supported (expected linear or rbf)"),
                    ));
                }
                kernel = Some(v);
            }
            "gamma" => {
                let g = num(line, key, &one(&vals)?)?;
                if g <= 0.0 {
                    return Err(err(
                        name,
                        format!("line {line}: gamma {g} is not valid (expected a number > 0)"),
                    ));
                }
                gamma = Some(g);
            }
            "degree" | "coef0" => {}
            "nr_class" => nr_class = Some(ints(line, key, &vals)?),
            "total_sv" => total_sv = Some((line, ints(line, key, &vals)?)),
            "rho" => {
                let v: Vec<f64> = vals
                    .iter()
                    .map(|v| num(line, key, v))
                    .collect::<Result<_>>()?;
                rho = Some((line, v));
            }
            "label" => label = Some((line, ints(line, key, &vals)?)),
            "probA" => prob_a = Some((line, num(line, key, &one(&vals)?)?)),
            "probB" => prob_b = Some((line, num(line, key, &one(&vals)?)?)),
            "nr_sv" => nr_sv = Some((line, ints(line, key, &vals)?)),
            "SV" => {
                saw_sv = true;
                break;
            }
            _ => {
                return Err(err(
                    name,
                    format!("line {line}: unknown header key {key:?} (expected svm_type, kernel_type, gamma, nr_class, total_sv, rho, label, probA, probB, nr_sv or SV)"),
                ))
            }
        }
    }
    let missing = |what: &str| err(name, format!("the header has no {what} line"));
    if !saw_sv {
        return Err(missing("SV"));
    }
    let kernel = kernel.ok_or_else(|| missing("kernel_type"))?;
    if nr_class.as_deref() != Some(&[2][..]) {
        return Err(err(
            name,
            format!("nr_class is {nr_class:?}; only two-class models are supported (expected nr_class 2)"),
        ));
    }
    let total = match total_sv {
        None => return Err(missing("total_sv")),
        Some((_, t)) if t.len() == 1 && t[0] >= 0 => t[0] as usize,
        Some((l, t)) => {
            return Err(err(
                name,
                format!("line {l}: total_sv {t:?} is not valid (expected one whole number >= 0)"),
            ))
        }
    };
    let (rho_line, rho) = rho.ok_or_else(|| missing("rho"))?;
    let rho = match rho[..] {
        [r] => r,
        _ => {
            return Err(err(
                name,
                format!("line {rho_line}: rho needs one value for two classes"),
            ))
        }
    };
    let (label_line, label) = label.ok_or_else(|| missing("label"))?;
    let first_positive = match label[..] {
        [1, -1] => true,
        [-1, 1] => false,
        _ => {
            return Err(err(
                name,
                format!("line {label_line}: labels {label:?} are not +1 and -1"),
            ))
        }
    };
    if let (Some((l, n)), true) = (&nr_sv, true) {
        if n.len() != 2 || n.iter().any(|&v| v < 0) || n.iter().sum::<i64>() != total as i64 {
            return Err(err(
                name,
                format!("line {l}: nr_sv {n:?} does not add up to total_sv {total}"),
            ));
        }
    }
    if let Some(d) = n_features {
        if d == 0 || d > MAX_FEATURES {
            return Err(err(
                name,
                format!("the data has {d} features (expected 1..={MAX_FEATURES})"),
            ));
        }
    }
    // Rows of the first label come first and have coefficients y alpha > 0 (libsvm's order).
    let first_label_rows = nr_sv.as_ref().map(|(l, n)| (*l, n[0] as usize));
    let sign = if first_positive { 1.0 } else { -1.0 };
    // Support vectors (capacity bounded: total_sv is not trusted before the rows are read).
    let mut coef = Vec::with_capacity(total.min(1 << 16));
    let mut sparse: Vec<Vec<(usize, f64)>> = Vec::with_capacity(total.min(1 << 16));
    let mut max_index = 0usize;
    for (k, raw) in lines {
        let line = k + 1;
        let mut it = raw.split_whitespace();
        let Some(c) = it.next() else { continue };
        if coef.len() == total {
            return Err(err(
                name,
                format!("line {line}: more support vectors than total_sv {total}"),
            ));
        }
        let raw_coef = num(line, "coefficient", c)?;
        if let Some((nr_line, n_first)) = first_label_rows {
            let first = coef.len() < n_first;
            if raw_coef == 0.0 || (raw_coef > 0.0) != first {
                let (which, want) = if first {
                    ("first", "> 0")
                } else {
                    ("second", "< 0")
                };
                return Err(err(
                    name,
                    format!(
                        "line {line}: coefficient {raw_coef} of support vector {} is not {want} \
                         (nr_sv on line {nr_line} puts it under the {which} label)",
                        coef.len() + 1
                    ),
                ));
            }
        }
        coef.push(sign * raw_coef);
        let mut row = Vec::new();
        let mut last = 0usize;
        for tok in it {
            let bad = || {
                err(
                    name,
                    format!("line {line}: {tok:?} is not index:value with index >= 1 increasing"),
                )
            };
            let (i, v) = tok.split_once(':').ok_or_else(bad)?;
            let i: usize = i.parse().map_err(|_| bad())?;
            if i == 0 || i <= last {
                return Err(bad());
            }
            if i > MAX_FEATURES {
                return Err(err(
                    name,
                    format!("line {line}: feature index {i} is above the limit of {MAX_FEATURES} features"),
                ));
            }
            last = i;
            let v = num(line, "feature value", v)?;
            max_index = max_index.max(i);
            row.push((i - 1, v));
        }
        sparse.push(row);
    }
    if coef.len() != total {
        return Err(err(
            name,
            format!(
                "the file ends after {} of total_sv {total} support vectors (truncated?)",
                coef.len()
            ),
        ));
    }
    let d = match n_features {
        Some(d) if d < max_index => {
            return Err(err(
                name,
                format!("a support vector uses feature {max_index} but the data has {d} features"),
            ))
        }
        Some(d) => d,
        None => max_index.max(1),
    };
    let prob_ab = match (prob_a, prob_b) {
        (Some((_, a)), Some((_, b))) => Some((a, sign * b)),
        (None, None) => None,
        (Some((l, _)), None) => {
            return Err(err(
                name,
                format!("line {l}: probA without a probB line (the sigmoid needs both)"),
            ))
        }
        (None, Some((l, _))) => {
            return Err(err(
                name,
                format!("line {l}: probB without a probA line (the sigmoid needs both)"),
            ))
        }
    };
    if kernel == "linear" {
        let mut w = vec![0.0; d];
        for (c, row) in coef.iter().zip(&sparse) {
            for &(i, v) in row {
                w[i] += c * v;
            }
        }
        let m = SvmLinearModel {
            w,
            intercept: -sign * rho,
            prob_ab,
            passes: 0,
            converged: true,
        };
        m.check()
            .map_err(|e| err(name, format!("the linear model is inconsistent: {e}")))?;
        Ok(LibsvmModel::Linear(m))
    } else {
        let gamma = gamma.ok_or_else(|| missing("gamma (needed by kernel_type rbf)"))?;
        if total.checked_mul(d).is_none_or(|v| v > MAX_SV_VALUES) {
            return Err(err(
                name,
                format!(
                    "{total} support vectors of {d} features are more than {MAX_SV_VALUES} values"
                ),
            ));
        }
        let mut sv = vec![0.0; total * d];
        for (k, row) in sparse.iter().enumerate() {
            for &(i, v) in row {
                sv[k * d + i] = v;
            }
        }
        let sv_norms = row_norms(&sv, d);
        let m = SvmRbfModel {
            n_features: d,
            gamma,
            rho: sign * rho,
            sv,
            sv_norms,
            coef,
            support: Vec::new(),
            prob_ab,
            iterations: 0,
            converged: true,
        };
        m.check()
            .map_err(|e| err(name, format!("the rbf model is inconsistent: {e}")))?;
        Ok(LibsvmModel::Rbf(m))
    }
}

/// A number as libsvm reads it back exactly (shortest round-trip form).
fn num_text(v: f64) -> String {
    if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn write_sv(out: &mut String, coef: f64, row: &[f64]) {
    out.push_str(&num_text(coef));
    for (j, &v) in row.iter().enumerate() {
        if v != 0.0 {
            let _ = write!(out, " {}:{}", j + 1, num_text(v));
        }
    }
    out.push('\n');
}

fn header(out: &mut String, kernel: &str, gamma: Option<f64>, total: usize, rho: f64) {
    out.push_str("svm_type c_svc\n");
    let _ = writeln!(out, "kernel_type {kernel}");
    if let Some(g) = gamma {
        let _ = writeln!(out, "gamma {}", num_text(g));
    }
    out.push_str("nr_class 2\n");
    let _ = writeln!(out, "total_sv {total}");
    let _ = writeln!(out, "rho {}", num_text(rho));
    out.push_str("label 1 -1\n");
}

fn prob_lines(out: &mut String, prob_ab: Option<(f64, f64)>) {
    if let Some((a, b)) = prob_ab {
        let _ = writeln!(out, "probA {}", num_text(a));
        let _ = writeln!(out, "probB {}", num_text(b));
    }
}

/// The libsvm text of a linear model: one support vector `w` with coefficient 1.
pub fn encode_linear(m: &SvmLinearModel) -> String {
    let mut out = String::new();
    header(&mut out, "linear", None, 1, -m.intercept);
    prob_lines(&mut out, m.prob_ab);
    out.push_str("nr_sv 1 0\nSV\n");
    write_sv(&mut out, 1.0, &m.w);
    out
}

/// The libsvm text of an RBF model (support vectors of +1 first, as `label 1 -1` needs).
pub fn encode_rbf(m: &SvmRbfModel) -> String {
    let d = m.n_features;
    let mut out = String::new();
    header(&mut out, "rbf", Some(m.gamma), m.coef.len(), m.rho);
    prob_lines(&mut out, m.prob_ab);
    let pos = m.coef.iter().filter(|&&c| c > 0.0).count();
    let _ = writeln!(out, "nr_sv {pos} {}", m.coef.len() - pos);
    out.push_str("SV\n");
    for positive in [true, false] {
        for (k, &c) in m.coef.iter().enumerate() {
            if (c > 0.0) == positive {
                write_sv(&mut out, c, &m.sv[k * d..(k + 1) * d]);
            }
        }
    }
    out
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    topograsp_io::write_atomic(path, |w| w.write_all(text.as_bytes())).map_err(|source| {
        LearnError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// Writes a linear model as a libsvm model file (atomically).
pub fn write_libsvm_linear(path: &Path, m: &SvmLinearModel) -> Result<()> {
    write_text(path, &encode_linear(m))
}

/// Writes an RBF model as a libsvm model file (atomically).
pub fn write_libsvm_rbf(path: &Path, m: &SvmRbfModel) -> Result<()> {
    write_text(path, &encode_rbf(m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MatRef;
    use crate::Model;

    fn rbf_text(label: &str) -> String {
        format!(
            "svm_type c_svc\nkernel_type rbf\ngamma 0.5\nnr_class 2\ntotal_sv 2\nrho 0.25\nlabel {label}\nprobA -2\nprobB 0.5\nnr_sv 1 1\nSV\n1 1:1 2:0.5\n-1 2:-1\n"
        )
    }

    #[test]
    fn label_order_decides_the_sign() {
        let x = MatRef::new(&[1.0, 0.0, 0.0, -1.0], 2).unwrap();
        let LibsvmModel::Rbf(a) = parse_libsvm_model(&rbf_text("1 -1"), "a", None).unwrap() else {
            panic!()
        };
        let LibsvmModel::Rbf(b) = parse_libsvm_model(&rbf_text("-1 1"), "b", None).unwrap() else {
            panic!()
        };
        let da = a.decision_function(x).unwrap();
        let db = b.decision_function(x).unwrap();
        // Hand value at (1, 0): exp(-0.5 * 0.25) - exp(-0.5 * 2) - 0.25.
        let want = (-0.125f64).exp() - (-1.0f64).exp() - 0.25;
        assert!((da[0] - want).abs() < 1e-12);
        assert_eq!(db, da.iter().map(|v| -v).collect::<Vec<_>>());
        // P(+1) of b equals P(-1) of a.
        let pa = a.predict_proba(x).unwrap().unwrap();
        let pb = b.predict_proba(x).unwrap().unwrap();
        for (p, q) in pa.iter().zip(&pb) {
            assert!((p + q - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_files_name_line_and_expectation() {
        let e = |t: &str| {
            parse_libsvm_model(t, "m.model", None)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(&rbf_text("1 -1").replace("rbf", "poly")),
            "m.model: line 2: kernel_type poly is not supported (expected linear or rbf)"
        );
        assert_eq!(
            e(&rbf_text("1 2")),
            "m.model: line 7: labels [1, 2] are not +1 and -1"
        );
        let text = rbf_text("1 -1");
        assert_eq!(
            e(&text[..text.len() - 8]),
            "m.model: the file ends after 1 of total_sv 2 support vectors (truncated?)"
        );
        assert_eq!(
            e(&text.replace("2:-1", "2:x")),
            "m.model: line 13: feature value \"x\" is not a finite number"
        );
        assert_eq!(
            e(&text.replace("1:1 2:0.5", "2:1 1:0.5")),
            "m.model: line 12: \"1:0.5\" is not index:value with index >= 1 increasing"
        );
        assert_eq!(
            e(&text.replace("nr_sv 1 1", "nr_sv 1 2")),
            "m.model: line 10: nr_sv [1, 2] does not add up to total_sv 2"
        );
        assert_eq!(e("svm_type c_svc\n"), "m.model: the header has no SV line");
        let e3 = parse_libsvm_model(&text, "m.model", Some(1))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e3,
            "m.model: a support vector uses feature 2 but the data has 1 features"
        );
    }

    #[test]
    fn inconsistent_headers_and_rows_name_the_line() {
        let e = |t: &str| {
            parse_libsvm_model(t, "m.model", None)
                .unwrap_err()
                .to_string()
        };
        let text = rbf_text("1 -1");
        assert_eq!(
            e(&text.replace("gamma 0.5", "gamma 0")),
            "m.model: line 3: gamma 0 is not valid (expected a number > 0)"
        );
        assert_eq!(
            e(&text.replace("gamma 0.5", "gamma -0.5")),
            "m.model: line 3: gamma -0.5 is not valid (expected a number > 0)"
        );
        assert_eq!(
            e(&text.replace("rho 0.25\n", "rho 0.25\nrho 1\n")),
            "m.model: line 7: rho is given a second time (first on line 6)"
        );
        assert_eq!(
            e(&text.replace("probB 0.5\n", "")),
            "m.model: line 8: probA without a probB line (the sigmoid needs both)"
        );
        assert_eq!(
            e(&text.replace("probA -2\n", "")),
            "m.model: line 8: probB without a probA line (the sigmoid needs both)"
        );
        assert_eq!(
            e(&text.replace("total_sv 2", "total_sv -2")),
            "m.model: line 5: total_sv [-2] is not valid (expected one whole number >= 0)"
        );
        // nr_sv 1 1 puts row 1 under the first label (coefficient > 0), row 2 under the second.
        assert_eq!(
            e(&text.replace("-1 2:-1", "1 2:-1")),
            "m.model: line 13: coefficient 1 of support vector 2 is not < 0 (nr_sv on line 10 \
             puts it under the second label)"
        );
        assert_eq!(
            e(&text.replace("1 1:1 2:0.5", "-1 1:1 2:0.5")),
            "m.model: line 12: coefficient -1 of support vector 1 is not > 0 (nr_sv on line 10 \
             puts it under the first label)"
        );
        assert_eq!(
            e(&text.replace("2:0.5", "99999999:0.5")),
            "m.model: line 12: feature index 99999999 is above the limit of 1048576 features"
        );
        let e0 = parse_libsvm_model(&text, "m.model", Some(0))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e0,
            "m.model: the data has 0 features (expected 1..=1048576)"
        );
        // A huge total_sv is not trusted for memory: the rows that are there are counted.
        let huge = text
            .replace("total_sv 2", "total_sv 1000000000000")
            .replace("nr_sv 1 1\n", "");
        assert_eq!(
            e(&huge),
            "m.model: the file ends after 2 of total_sv 1000000000000 support vectors (truncated?)"
        );
        let mut wide = text
            .replace("total_sv 2", "total_sv 17")
            .replace("nr_sv 1 1\n", "");
        wide.truncate(wide.find("SV\n").unwrap() + 3);
        wide.push_str(&"1 1048576:1\n".repeat(17));
        wide = wide.replace("total_sv 17", "total_sv 33");
        wide.push_str(&"1 1048576:1\n".repeat(16));
        assert_eq!(
            e(&wide),
            "m.model: 33 support vectors of 1048576 features are more than 33554432 values"
        );
    }

    #[test]
    fn written_models_parse_back_to_the_same_decisions() {
        let LibsvmModel::Rbf(a) = parse_libsvm_model(&rbf_text("-1 1"), "a", Some(3)).unwrap()
        else {
            panic!()
        };
        let text = encode_rbf(&a);
        assert!(text.contains("label 1 -1\n") && text.contains("nr_sv 1 1\n"));
        let LibsvmModel::Rbf(b) = parse_libsvm_model(&text, "b", Some(3)).unwrap() else {
            panic!()
        };
        let x = MatRef::new(&[1.0, 0.0, 2.0, 0.0, -1.0, 0.5], 3).unwrap();
        assert_eq!(
            a.decision_function(x).unwrap(),
            b.decision_function(x).unwrap()
        );
        assert_eq!(a.prob_ab, b.prob_ab);
        assert_eq!(num_text(1e-7), "1e-7");
        assert_eq!(num_text(-0.125), "-0.125");
    }
}
