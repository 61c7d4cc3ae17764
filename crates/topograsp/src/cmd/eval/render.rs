//! Text and JSON renderings shared by the evaluation subcommands.

use std::io::Write;

use anyhow::Result;
use serde_json::{json, Value};
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::metrics::{Metrics, Summary};
use topograsp_learn::protocol::{FoldResult, FoldSummary, Protocol, STD_CONVENTION};
use topograsp_learn::Dataset;

use super::args::CvArgs;

pub(super) fn params_object(params: &[(String, String)]) -> Value {
    let map: serde_json::Map<String, Value> = params
        .iter()
        .map(|(k, v)| (k.clone(), Value::String(v.clone())))
        .collect();
    Value::Object(map)
}

pub(super) fn write_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

pub(super) fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("undefined".to_string(), |v| format!("{v:.4}"))
}

pub(super) fn metrics_text(m: &Metrics) -> String {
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

/// `cv --format json`: one object with the protocol, every fold and the summary.
pub(super) fn cv_json(
    a: &CvArgs,
    spec: &LearnerSpec,
    protocol: &Protocol,
    scaling: &str,
    data: &Dataset,
    folds: &[FoldResult],
    summary: &FoldSummary,
) -> String {
    let times = |f: fn(&FoldResult) -> f64| Summary::of(&folds.iter().map(f).collect::<Vec<_>>());
    let v = json!({
        "protocol": protocol.describe(),
        "seed": a.seed,
        "learner": spec.name(),
        "params": params_object(&spec.values()),
        "scaling": scaling,
        "n_instances": data.n_rows(),
        "folds": folds,
        "summary": summary,
        "build_seconds": times(|f| f.build_seconds),
        "predict_seconds": times(|f| f.predict_seconds),
        "std": STD_CONVENTION,
    });
    format!("{v}\n")
}

/// `cv --format text`: a table of folds, mean ± std and the pooled confusion matrix.
pub(super) fn cv_text(
    a: &CvArgs,
    spec: &LearnerSpec,
    protocol: &Protocol,
    scaling: &str,
    data: &Dataset,
    folds: &[FoldResult],
    summary: &FoldSummary,
) -> String {
    let params: Vec<String> = spec
        .values()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    let mut s = format!(
        "{} ({}) on {} ({} instances), {}, seed {}, scaling {scaling}\n",
        spec.name(),
        params.join(" "),
        a.features.display(),
        data.n_rows(),
        protocol.describe(),
        a.seed
    );
    s += "fold   train   test  precision  recall      f1  accuracy   auroc  build s  predict s\n";
    for f in folds {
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
    s
}
