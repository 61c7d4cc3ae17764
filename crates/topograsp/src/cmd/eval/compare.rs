//! `topograsp compare`: McNemar's exact test between two models on one test set, or
//! Dietterich's 5x2cv paired t-test between two learners on one dataset.

use std::process::ExitCode;

use anyhow::{bail, Result};
use serde_json::json;
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::protocol::{self, labels_of, Scaling};
use topograsp_learn::stats;

use super::args::{CompareArgs, OutFormat};
use super::render::write_stdout;
use super::train::{load_features, load_model, score};
use crate::cmd::common::progress;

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
    let la = LearnerSpec::parse_text(&a.learners[0])?;
    let lb = LearnerSpec::parse_text(&a.learners[1])?;
    let data = load_features(&a.features)?.dataset;
    let scaling = Scaling::Fit(a.scale.0);
    let pb = progress(10, "5x2cv");
    let (t, diffs) =
        protocol::five_by_two_cv(&la, &lb, &scaling, &data, a.grouped, a.seed, || pb.inc(1))?;
    pb.finish_and_clear();
    match a.format {
        OutFormat::Json => {
            // the library's form of the test: an infinite t is "+inf" / "-inf", not null
            let test = serde_json::to_value(t)?;
            write_stdout(&format!(
                "{}\n",
                json!({
                    "test": "paired_t_5x2cv",
                    "learner_a": a.learners[0], "learner_b": a.learners[1],
                    "error_rate_differences": diffs,
                    "t": test["t"], "df": test["df"], "p_value": test["p_value"],
                })
            ))?
        }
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
