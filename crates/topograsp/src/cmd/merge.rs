//! `topograsp merge KIND OUT SHARD...`: the outputs of `synth`, `grids` or `features extract`
//! run with `--shard K/N`, assembled into the bytes one process writes
//! (`topograsp_pipeline::merge`).
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use topograsp_pipeline::merge::{merge_features, merge_grids, merge_synth};

/// What the shards are outputs of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MergeKind {
    /// `topograsp synth --shard K/N -o DIR`: synth dataset folders.
    Synth,
    /// `topograsp grids --shard K/N -o DIR`: grid dataset folders.
    Grids,
    /// `topograsp features extract --grids DATASET --shard K/N -o FILE`: feature files.
    Features,
}

/// Assemble the outputs of a command run with `--shard K/N` for every K.
///
/// Checks that the shards are the N shards of one job (the same command, inputs and options;
/// each shard's `shard.json` or `FILE.shard.json` says which it is), each given once, and
/// names a missing one; then writes OUT exactly as one process would have (synth: scene files
/// and manifests, chunks dealt over all scenes; grids: grids.npy, index.csv, meta.json;
/// features: the file in OUT's format, and OUT.meta.json), atomically.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// synth, grids or features.
    #[arg(value_enum)]
    kind: MergeKind,
    /// The merged output: a folder (synth, grids) or a feature file (.svm, .csv, .npy).
    out: PathBuf,
    /// The shard outputs, in any order.
    #[arg(required = true, value_name = "SHARD")]
    shards: Vec<PathBuf>,
}

pub fn merge(a: MergeArgs) -> Result<ExitCode> {
    let what = match a.kind {
        MergeKind::Synth => {
            let counts = merge_synth(&a.out, &a.shards)?;
            counts
                .iter()
                .map(|(split, n)| format!("{split}: {n} scenes"))
                .collect::<Vec<_>>()
                .join(", ")
        }
        MergeKind::Grids => format!("{} grids", merge_grids(&a.out, &a.shards)?),
        MergeKind::Features => format!("{} rows", merge_features(&a.out, &a.shards)?),
    };
    println!(
        "{}: merged {} shards ({what})",
        a.out.display(),
        a.shards.len()
    );
    Ok(ExitCode::SUCCESS)
}
