//! `topograsp learners`: every learner with its parameters, defaults, ranges and meanings.
use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use topograsp_learn::learners::{learner_table, LearnerInfo};

/// Output format of `topograsp learners`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LearnersFormat {
    /// One block per learner: name, summary, then a line per parameter.
    Text,
    /// A JSON array of `{name, summary, params: [{name, default, range, meaning}]}`.
    Json,
}

/// Arguments of `topograsp learners`.
///
/// Parameters are set elsewhere as `--param name=value` (CLI) or in an experiment file. The
/// ensembles `vote` and `stack` take their members as one parameter:
/// `learners=svm-rbf:C=10,gamma=0.01;knn:k=5;forest`.
#[derive(Debug, clap::Args)]
pub struct LearnersArgs {
    /// Show only these learners (default: all).
    #[arg(value_name = "LEARNER")]
    pub names: Vec<String>,
    /// Output format: text (aligned, for reading) or json (for programs).
    #[arg(long, value_enum, default_value_t = LearnersFormat::Text)]
    pub format: LearnersFormat,
}

fn text(learners: &[LearnerInfo]) -> String {
    let mut out = String::new();
    for (i, l) in learners.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&format!("{}: {}\n", l.name, l.summary));
        let w_name = l.params.iter().map(|p| p.name.len()).max().unwrap_or(0);
        let w_def = l.params.iter().map(|p| p.default.len()).max().unwrap_or(0);
        let w_range = l.params.iter().map(|p| p.range.len()).max().unwrap_or(0);
        for p in &l.params {
            out.push_str(&format!(
                "  {:<w_name$}  {:<w_def$}  {:<w_range$}  {}\n",
                p.name, p.default, p.range, p.meaning
            ));
        }
    }
    out
}

/// Runs `topograsp learners`.
pub fn learners(args: LearnersArgs) -> anyhow::Result<ExitCode> {
    let chosen = learner_table(&args.names)?;
    let body = match args.format {
        LearnersFormat::Text => text(&chosen),
        LearnersFormat::Json => {
            let mut s = serde_json::to_string_pretty(&chosen).context("encoding the list")?;
            s.push('\n');
            s
        }
    };
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(body.as_bytes())
        .and_then(|()| stdout.flush())
        .context("writing to stdout")?;
    Ok(ExitCode::SUCCESS)
}
