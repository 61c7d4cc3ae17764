//! Helpers shared by the subcommands: parsing of comma lists, output formats, progress bars.

use std::io::IsTerminal;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

/// True when `err` (or a cause) is a broken pipe: the reader of stdout went away.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The causes of `err` that the error printer shows under its message, in order, each once
/// (`topograsp_io::causes`, as the other front ends print them).
pub fn causes_to_print(err: &anyhow::Error) -> Vec<String> {
    topograsp_io::causes::causes(err.as_ref())
}

/// Whether the error (or one of its causes) is a full disk or an exhausted quota.
pub fn is_disk_full(err: &anyhow::Error) -> bool {
    err.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|e| {
            matches!(
                e.kind(),
                std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
            )
        })
    })
}

/// Parses `N` comma-separated numbers, e.g. `"0.1,0,-0.2"`; `what` names the option in errors.
pub fn parse_floats<const N: usize>(text: &str, what: &str) -> Result<[f64; N]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!(
            "{what}: expected {N} comma-separated numbers, got {} in {text:?}",
            parts.len()
        );
    }
    let mut out = [0.0; N];
    for (k, p) in parts.iter().enumerate() {
        out[k] = p.parse::<f64>().with_context(|| {
            format!(
                "{what}: {p:?} (value {} of {text:?}) is not a number",
                k + 1
            )
        })?;
        if !out[k].is_finite() {
            bail!("{what}: {p:?} is not a finite number");
        }
    }
    Ok(out)
}

/// A clap value parser for `X,Y,Z`.
pub fn vec3(text: &str) -> Result<[f64; 3], String> {
    parse_floats::<3>(text, "expected X,Y,Z").map_err(|e| format!("{e:#}"))
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub fn progress(len: u64, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({eta} left)")
            .expect("static template is valid")
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// The clap value parser of `--shard K/N` (1-based shard K of N; the message says what is
/// expected).
pub fn parse_shard(s: &str) -> Result<topograsp_pipeline::shard::Shard, String> {
    s.parse::<topograsp_pipeline::shard::Shard>()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_already_in_the_message_is_not_printed_again() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let reason = io.to_string();
        let read = topograsp_cloud::CloudError::Io {
            file: "f.pcd".into(),
            action: "cannot read",
            source: io,
        };
        // the chain is: the context, the cloud error (which holds the reason), the reason
        let err = anyhow::Error::new(read).context("the scene");
        assert_eq!(err.chain().count(), 3);
        assert_eq!(
            causes_to_print(&err),
            vec![format!("f.pcd: cannot read: {reason}")]
        );
        // a cause of its own is printed
        let err = anyhow::Error::new(std::io::Error::other("disk on fire")).context("writing x");
        assert_eq!(causes_to_print(&err), vec!["disk on fire".to_string()]);
    }

    #[test]
    fn parse_floats_reports_what_is_wrong() {
        assert_eq!(
            parse_floats::<3>("1, 2,3", "--center").unwrap(),
            [1.0, 2.0, 3.0]
        );
        let e = parse_floats::<3>("1,2", "--center")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--center: expected 3 comma-separated numbers, got 2 in \"1,2\""
        );
        let e = format!("{:#}", parse_floats::<2>("1,x", "--at").unwrap_err());
        assert!(
            e.starts_with("--at: \"x\" (value 2 of \"1,x\") is not a number"),
            "{e}"
        );
    }
}
