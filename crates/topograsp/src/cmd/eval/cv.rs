//! `topograsp cv`: one learner under one protocol of [`topograsp_learn::protocol`] on a feature
//! file, the folds and their summary as `topograsp run` computes them.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use topograsp_features::files::FeatureFile;
use topograsp_learn::learners::LearnerSpec;
use topograsp_learn::protocol::{self, Protocol, SplitRows};

use super::args::{CvArgs, OutFormat};
use super::render::{cv_json, cv_text, write_stdout};
use super::train::{load_features, parse_pairs};
use crate::cmd::common::progress;

/// The protocol the options name.
pub(super) fn protocol_of(a: &CvArgs) -> Result<Protocol> {
    if let Some(name) = &a.protocol {
        if name == "separate" {
            bail!("--protocol separate has no split: use `topograsp evaluate` on the test set");
        }
        return Ok(Protocol::from_name(name, a.test_portion)?);
    }
    if a.chunks.is_some() {
        return Ok(Protocol::LeaveOneChunkOut);
    }
    let grouped = if a.grouped { "grouped-" } else { "" };
    Ok(match (a.folds, a.test_portion) {
        (Some(k), _) if a.grouped => Protocol::GroupedKfold { k },
        (Some(k), _) => Protocol::Kfold { k },
        (None, Some(p)) if a.holdout => Protocol::from_name(&format!("{grouped}holdout"), Some(p))?,
        (None, Some(p)) => Protocol::from_name(&format!("{grouped}kfold"), Some(p))?,
        (None, None) => bail!("give --folds K, --test-portion P or --chunks FILE"),
    })
}

/// Chunk id per row: the feature file's own (its sidecar's `chunks`, which `features extract`
/// takes from the grid dataset) without FILE, else from `--chunks FILE`.
fn read_chunks(path: Option<&Path>, file: &FeatureFile) -> Result<Vec<u8>> {
    let n = file.dataset.n_rows();
    let Some(path) = path else {
        return file.dataset.chunks.clone().ok_or_else(|| {
            anyhow::anyhow!(
                "--chunks without a file uses the chunk ids of the feature file's sidecar, but it \
                 records none (the rows come from folders of clouds, a file without sidecar, or a \
                 version 1 sidecar); extract the features from a grid dataset made by `topograsp \
                 grids --dataset SYNTH_DIR`, or give --chunks FILE (a synth manifest.json or one \
                 chunk id per row)"
            )
        });
    };
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        || path.is_dir();
    if is_json {
        let manifest = topograsp_synth::manifest::Manifest::read(path)
            .with_context(|| format!("reading synth manifest {}", path.display()))?;
        let by_file: BTreeMap<String, u8> = manifest
            .scenes
            .iter()
            .map(|s| (s.file.replace('\\', "/"), s.chunk))
            .collect();
        let mut out = Vec::with_capacity(n);
        for (row, src) in file.sources.iter().enumerate() {
            let src = src.replace('\\', "/");
            let hit = by_file
                .iter()
                .find(|(f, _)| src == **f || src.ends_with(&format!("/{f}")));
            match hit {
                Some((_, &c)) => out.push(c),
                None => bail!(
                    "row {} of the feature file has source {src:?}, which names no scene of {}",
                    row + 1,
                    path.display()
                ),
            }
        }
        return Ok(out);
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading chunk file {}", path.display()))?;
    let mut out = Vec::with_capacity(n);
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let c: u8 = t.parse().with_context(|| {
            format!(
                "{}:{}: {t:?} is not a chunk id (expected an integer 0..=255)",
                path.display(),
                i + 1
            )
        })?;
        out.push(c);
    }
    if out.len() != n {
        bail!(
            "{} holds {} chunk ids but the feature file has {n} rows",
            path.display(),
            out.len()
        );
    }
    Ok(out)
}

/// `cv`: hold-out, grouped hold-out, k-fold, grouped k-fold or leave-one-chunk-out.
pub fn cv(a: CvArgs) -> Result<ExitCode> {
    let spec = LearnerSpec::parse_seeded(&a.learner, &parse_pairs(&a.params)?, a.seed)?;
    let file = load_features(&a.features)?;
    let protocol = protocol_of(&a)?;
    let mut data = file.dataset.clone();
    if protocol == Protocol::LeaveOneChunkOut {
        let path = a.chunks.as_ref().and_then(|p| p.as_deref());
        data.chunks = Some(read_chunks(path, &file)?);
    }
    let n_folds = protocol.splits(&SplitRows::of(&data), a.seed)?.len();
    let scaling = a.scale.scaling(data.n_features())?;
    let pb = progress(n_folds as u64, "folds");
    let (folds, summary) =
        protocol::cross_validate(&spec, &scaling, &data, &protocol, a.seed, |_| {
            pb.inc(1);
            Ok(())
        })
        .with_context(|| format!("cross-validating {} ({})", spec.name(), protocol.describe()))?;
    pb.finish_and_clear();
    let text = match a.format {
        OutFormat::Json => cv_json(
            &a,
            &spec,
            &protocol,
            scaling.name(),
            &data,
            &folds,
            &summary,
        ),
        OutFormat::Text => cv_text(
            &a,
            &spec,
            &protocol,
            scaling.name(),
            &data,
            &folds,
            &summary,
        ),
    };
    write_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
