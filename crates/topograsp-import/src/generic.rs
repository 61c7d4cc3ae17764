//! Any "cloud + rectangles in pixels" dataset, listed in a CSV file of pairs:
//!
//! ```text
//! cloud,rectangles,label,object
//! scenes/a.pcd,scenes/a_grasps.txt,,3
//! scenes/a.pcd,scenes/a_bad.txt,-1,3
//! scenes/b.pcd,scenes/b_grasps.txt,,4
//! ```
//!
//! `cloud` and `rectangles` are required (paths relative to the list file; no commas in
//! them); `label` (`1`, `+1`, `-1`; empty = -1 when the rectangle file's name holds `cneg`,
//! else +1) and `object` (a whole number; empty = the image is its own object) are optional
//! columns. Rows with the same cloud are one image; images are numbered from 0 in order of
//! appearance (the dataset's group). A rectangle file is Cornell's four-line format or
//! Jacquard's `x;y;theta;opening;jaw`, detected per file; the cloud's pixels come from
//! [`crate::pixels::PixelMapping`] (organised, an index field, or intrinsics).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::batch::{import_images, ImageJob, ImportOptions, Imported, RectFile};
use crate::error::{ImportError, Result};
use crate::files::{read_text, MAX_TEXT_BYTES};

/// The images of a list of pairs. Errors name the list file and line.
pub fn read_pairs(list: &Path) -> Result<Vec<ImageJob>> {
    let text =
        read_text(list, MAX_TEXT_BYTES, "a list of cloud,rectangles pairs").map_err(|reason| {
            ImportError::Format {
                file: list.to_path_buf(),
                line: None,
                reason,
            }
        })?;
    let base = list.parent().unwrap_or(Path::new("."));
    let err = |line: usize, reason: String| ImportError::Format {
        file: list.to_path_buf(),
        line: Some(line),
        reason,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((h, header)) = lines.next() else {
        return Err(err(
            1,
            "empty: expected a header `cloud,rectangles[,label][,object]`".into(),
        ));
    };
    let columns: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let col = |name: &str| columns.iter().position(|c| c == name);
    let (Some(cc), Some(rc)) = (col("cloud"), col("rectangles")) else {
        return Err(err(
            h + 1,
            format!(
                "header {:?}: expected the columns cloud and rectangles (and optionally label, object)",
                header.trim()
            ),
        ));
    };
    if let Some(c) = columns
        .iter()
        .find(|c| !["cloud", "rectangles", "label", "object"].contains(&c.as_str()))
    {
        return Err(err(
            h + 1,
            format!("unknown column {c:?}: expected cloud, rectangles, label, object"),
        ));
    }
    let (lc, oc) = (col("label"), col("object"));
    let mut jobs: Vec<ImageJob> = Vec::new();
    let mut by_cloud: BTreeMap<PathBuf, usize> = BTreeMap::new();
    for (i, line) in lines {
        let n = i + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return Err(err(
                n,
                format!(
                    "{} fields: expected {} ({})",
                    fields.len(),
                    columns.len(),
                    columns.join(",")
                ),
            ));
        }
        let (cloud, rects) = (fields[cc], fields[rc]);
        if cloud.is_empty() || rects.is_empty() {
            return Err(err(
                n,
                "an empty cloud or rectangles path: expected both".into(),
            ));
        }
        let label = match lc.map(|k| fields[k]).unwrap_or("") {
            "" if rects.contains("cneg") => -1,
            "" => 1,
            "1" | "+1" => 1,
            "-1" => -1,
            other => {
                return Err(err(
                    n,
                    format!("label {other:?}: expected 1, +1, -1 or nothing"),
                ))
            }
        };
        let object = match oc.map(|k| fields[k]).unwrap_or("") {
            "" => None,
            t => Some(t.parse::<u64>().map_err(|_| {
                err(
                    n,
                    format!("object {t:?}: expected a whole number or nothing"),
                )
            })?),
        };
        let cloud_path = base.join(cloud);
        let k = *by_cloud.entry(cloud_path.clone()).or_insert_with(|| {
            jobs.push(ImageJob {
                image: jobs.len() as u64,
                object,
                cloud: cloud_path.clone(),
                cloud_name: cloud.to_string(),
                files: Vec::new(),
            });
            jobs.len() - 1
        });
        if jobs[k].object != object {
            let shown = |o: Option<u64>| o.map_or("none".to_string(), |o| o.to_string());
            return Err(err(
                n,
                format!(
                    "object {} for {cloud}, but an earlier line gives it {}: expected one \
                     object per cloud",
                    shown(object),
                    shown(jobs[k].object)
                ),
            ));
        }
        jobs[k].files.push(RectFile {
            path: base.join(rects),
            source: rects.to_string(),
            label,
            format: None,
        });
    }
    if jobs.is_empty() {
        return Err(err(
            h + 1,
            "no pair after the header: expected one line per cloud,rectangles pair".into(),
        ));
    }
    Ok(jobs)
}

/// Imports the pairs listed in `list` ([`read_pairs`], [`import_images`]).
pub fn import_pairs(
    list: &Path,
    opts: &ImportOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Imported> {
    let jobs = read_pairs(list)?;
    import_images(&jobs, opts, progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_group_by_cloud_with_labels_and_objects() {
        let dir = tempfile::tempdir().unwrap();
        let list = dir.path().join("pairs.csv");
        std::fs::write(
            &list,
            "cloud,rectangles,label,object\n# a comment\na.pcd,a_grasps.txt,,3\n\
             a.pcd,a_bad.txt,-1,3\nb.pcd,pcd0001cneg.txt,,\n",
        )
        .unwrap();
        let jobs = read_pairs(&list).unwrap();
        assert_eq!(jobs.len(), 2);
        assert_eq!(jobs[0].image, 0);
        assert_eq!(jobs[0].object, Some(3));
        assert_eq!(jobs[0].cloud, dir.path().join("a.pcd"));
        assert_eq!(
            jobs[0]
                .files
                .iter()
                .map(|f| (f.source.as_str(), f.label))
                .collect::<Vec<_>>(),
            vec![("a_grasps.txt", 1), ("a_bad.txt", -1)]
        );
        assert_eq!(
            (jobs[1].image, jobs[1].object, jobs[1].files[0].label),
            (1, None, -1)
        );
        std::fs::write(&list, "cloud,rects\n").unwrap();
        let e = read_pairs(&list).unwrap_err().to_string();
        assert!(e.ends_with(": line 1: header \"cloud,rects\": expected the columns cloud and rectangles (and optionally label, object)"), "{e}");
        std::fs::write(&list, "cloud,rectangles,label\na.pcd,a.txt,2\n").unwrap();
        let e = read_pairs(&list).unwrap_err().to_string();
        assert!(
            e.ends_with(": line 2: label \"2\": expected 1, +1, -1 or nothing"),
            "{e}"
        );
        std::fs::write(
            &list,
            "cloud,rectangles,object\na.pcd,a.txt,1\na.pcd,b.txt,2\n",
        )
        .unwrap();
        let e = read_pairs(&list).unwrap_err().to_string();
        assert!(
            e.ends_with(
                ": line 3: object 2 for a.pcd, but an earlier line gives it 1: expected one \
                 object per cloud"
            ),
            "{e}"
        );
    }
}
