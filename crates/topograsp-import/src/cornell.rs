//! The Cornell grasping dataset's layout: folders (`01` ... `10` as it unpacks, or any) of
//! `pcdNNNN.txt` clouds (PCD-like, millimetres, an `index` column giving each point's pixel
//! of the 640 x 480 image) with `pcdNNNNcpos.txt` (+1) and `pcdNNNNcneg.txt` (-1) rectangle
//! files, and `z.txt`, which gives each image's object.
//!
//! `z.txt` (in the dataset's `processedData.zip`, so `DIR/processedData/z.txt` once unpacked
//! beside the folders; `DIR/z.txt` is looked for first) has one line per rectangle,
//! `image object description background` (e.g. `0100 5 bowl pcdb_0002`): the first two values
//! are read, the image id matched by number (`0100` = image 100).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::batch::{import_images, ImageJob, ImportOptions, Imported, RectFile};
use crate::error::{ImportError, Result};
use crate::files::{read_text, MAX_TEXT_BYTES};
use crate::rect::RectFormat;
use crate::report::Problem;

/// Where each image's object comes from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Objects {
    /// `DIR/z.txt`, else `DIR/processedData/z.txt`; the absence of both is an error saying
    /// what to do.
    #[default]
    InFolder,
    /// This mapping file.
    File(PathBuf),
    /// None: each image is its own object (chunks are then folds of images: image-wise).
    PerImage,
}

/// The image -> object mapping of a `z.txt`-style file. Errors name the file and line.
pub fn read_objects(path: &Path) -> Result<BTreeMap<u64, u64>> {
    let text = read_text(path, MAX_TEXT_BYTES, "an image -> object mapping (z.txt)").map_err(
        |reason| ImportError::Format {
            file: path.to_path_buf(),
            line: None,
            reason,
        },
    )?;
    let mut map: BTreeMap<u64, (u64, usize)> = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let tokens: Vec<&str> = line.split_ascii_whitespace().collect();
        if tokens.is_empty() || tokens[0].starts_with('#') {
            continue;
        }
        let err = |reason: String| ImportError::Format {
            file: path.to_path_buf(),
            line: Some(n),
            reason,
        };
        let id = |t: Option<&&str>, what: &str| -> Result<u64> {
            let t = t.copied().unwrap_or("");
            t.parse::<u64>().map_err(|_| {
                err(format!(
                    "{what} {:?}: expected `image object description background` with whole \
                     numbers for the image (e.g. 0100) and the object (e.g. 5)",
                    t.chars().take(40).collect::<String>()
                ))
            })
        };
        let image = id(tokens.first(), "image")?;
        let object = id(tokens.get(1), "object")?;
        match map.get(&image) {
            Some(&(o, first)) if o != object => {
                return Err(err(format!(
                    "image {image:04} is object {object} here but object {o} on line {first}: \
                     expected one object per image"
                )))
            }
            Some(_) => {}
            None => {
                map.insert(image, (object, n));
            }
        }
    }
    Ok(map.into_iter().map(|(k, (o, _))| (k, o)).collect())
}

/// The kind of a Cornell file name: `pcdNNNN.txt`, `pcdNNNNcpos.txt`, `pcdNNNNcneg.txt`.
fn classify(name: &str) -> Option<(u64, Kind)> {
    let rest = name.strip_prefix("pcd")?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 || digits > 9 {
        return None;
    }
    let id = rest[..digits].parse().ok()?;
    let kind = match &rest[digits..] {
        ".txt" => Kind::Cloud,
        "cpos.txt" => Kind::Positive,
        "cneg.txt" => Kind::Negative,
        _ => return None,
    };
    Some((id, kind))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Cloud,
    Positive,
    Negative,
}

fn relative(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir)
        .unwrap_or(p)
        .to_string_lossy()
        .replace('\\', "/")
}

/// The files of each image found in `dir` and its subfolders (one level), by image id.
fn scan(dir: &Path) -> Result<BTreeMap<u64, BTreeMap<Kind, Vec<PathBuf>>>> {
    let mut folders = vec![dir.to_path_buf()];
    let read = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v = Vec::new();
        for e in std::fs::read_dir(d).map_err(|e| ImportError::io(d, e))? {
            v.push(e.map_err(|e| ImportError::io(d, e))?.path());
        }
        v.sort();
        Ok(v)
    };
    let top = read(dir)?;
    folders.extend(top.iter().filter(|p| p.is_dir()).cloned());
    let mut found: BTreeMap<u64, BTreeMap<Kind, Vec<PathBuf>>> = BTreeMap::new();
    for f in &folders {
        let entries = if f == dir { top.clone() } else { read(f)? };
        for p in entries {
            let Some(name) = p.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            if let Some((id, kind)) = classify(name) {
                if p.is_file() {
                    found
                        .entry(id)
                        .or_default()
                        .entry(kind)
                        .or_default()
                        .push(p);
                }
            }
        }
    }
    Ok(found)
}

/// The images of a Cornell folder as import jobs, and the problems of the layout (an image
/// whose files are in two places, a missing cloud, an image without an object) and notes
/// (a cloud without rectangle files).
pub fn cornell_jobs(
    dir: &Path,
    objects: &Objects,
) -> Result<(Vec<ImageJob>, Vec<Problem>, Vec<String>)> {
    if !dir.is_dir() {
        return Err(ImportError::Layout {
            dir: dir.to_path_buf(),
            reason:
                "not a folder: expected the Cornell grasping dataset's folder (holding 01 ... 10)"
                    .into(),
        });
    }
    let found = scan(dir)?;
    if !found.values().any(|k| k.contains_key(&Kind::Cloud))
        || !found
            .values()
            .any(|k| k.contains_key(&Kind::Positive) || k.contains_key(&Kind::Negative))
    {
        return Err(ImportError::Layout {
            dir: dir.to_path_buf(),
            reason: "not a Cornell grasping folder: no pcdNNNN.txt clouds with pcdNNNNcpos.txt / \
                     pcdNNNNcneg.txt rectangle files in it or in its subfolders (expected the \
                     folders 01 ... 10 as the dataset unpacks)"
                .into(),
        });
    }
    let mapping = match objects {
        Objects::PerImage => None,
        Objects::File(p) => Some((read_objects(p)?, p.clone())),
        Objects::InFolder => {
            let Some(p) = [dir.join("z.txt"), dir.join("processedData").join("z.txt")]
                .into_iter()
                .find(|p| p.is_file())
            else {
                return Err(ImportError::Layout {
                    dir: dir.to_path_buf(),
                    reason: "no z.txt (nor processedData/z.txt): object-wise splits need each image's object (z.txt from \
                             the dataset's processed data: one line `image object description \
                             background` per rectangle); put it there, give another mapping \
                             file, or make each image its own object (image-wise chunks)"
                        .into(),
                });
            };
            Some((read_objects(&p)?, p))
        }
    };
    let mut jobs = Vec::new();
    let mut problems = Vec::new();
    let mut notes = Vec::new();
    for (id, kinds) in found {
        let rel = |p: &PathBuf| relative(dir, p);
        if let Some((kind, paths)) = kinds.iter().find(|(_, v)| v.len() > 1) {
            let _ = kind;
            problems.push(Problem {
                file: rel(&paths[0]),
                message: format!(
                    "image {id:04} has this file in {} places ({}): expected one; the image is left out",
                    paths.len(),
                    paths.iter().map(rel).collect::<Vec<_>>().join(", ")
                ),
            });
            continue;
        }
        let one = |k: Kind| kinds.get(&k).map(|v| v[0].clone());
        let files: Vec<RectFile> = [(Kind::Positive, 1i8), (Kind::Negative, -1)]
            .into_iter()
            .filter_map(|(k, label)| {
                one(k).map(|path| RectFile {
                    source: rel(&path),
                    path,
                    label,
                    format: Some(RectFormat::Cornell),
                })
            })
            .collect();
        let Some(cloud) = one(Kind::Cloud) else {
            let names: Vec<&str> = files.iter().map(|f| f.source.as_str()).collect();
            problems.push(Problem {
                file: names.join(", "),
                message: format!(
                    "the cloud pcd{id:04}.txt is missing beside it: the image's rectangles are left out"
                ),
            });
            continue;
        };
        if files.is_empty() {
            notes.push(format!(
                "{}: no pcd{id:04}cpos.txt or pcd{id:04}cneg.txt beside it: the image has no rectangles",
                rel(&cloud)
            ));
            continue;
        }
        let object = match &mapping {
            None => None,
            Some((map, path)) => match map.get(&id) {
                Some(o) => Some(*o),
                None => {
                    problems.push(Problem {
                        file: rel(&cloud),
                        message: format!(
                            "image {id:04} has no object in {}: its rectangles are left out \
                             (object-wise splits need each image's object)",
                            path.display()
                        ),
                    });
                    continue;
                }
            },
        };
        jobs.push(ImageJob {
            image: id,
            object,
            cloud_name: rel(&cloud),
            cloud,
            files,
        });
    }
    Ok((jobs, problems, notes))
}

/// Imports a Cornell folder (see the module docs and [`import_images`]): the layout's
/// problems come first in the report.
pub fn import_cornell(
    dir: &Path,
    objects: &Objects,
    opts: &ImportOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Imported> {
    let (jobs, problems, notes) = cornell_jobs(dir, objects)?;
    let mut imported = import_images(&jobs, opts, progress)?;
    let r = &mut imported.report;
    r.images += problems.len() + notes.len();
    r.skipped_files.splice(0..0, problems);
    r.warnings.splice(0..0, notes);
    Ok(imported)
}

/// The number of images `dir` holds (for a progress bar before [`import_cornell`]).
pub fn count_images(dir: &Path) -> usize {
    scan(dir).map(|f| f.len()).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_classified() {
        assert_eq!(classify("pcd0100.txt"), Some((100, Kind::Cloud)));
        assert_eq!(classify("pcd0100cpos.txt"), Some((100, Kind::Positive)));
        assert_eq!(classify("pcd1034cneg.txt"), Some((1034, Kind::Negative)));
        assert_eq!(classify("pcd0100r.png"), None);
        assert_eq!(classify("pcdb_0002.png"), None);
        assert_eq!(classify("pcd.txt"), None);
    }

    #[test]
    fn z_txt_gives_one_object_per_image() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("z.txt");
        std::fs::write(
            &p,
            "0100 5 bowl pcdb_0002\n0100 5 bowl pcdb_0002\n\n0101 7 mug pcdb_0002\n",
        )
        .unwrap();
        let m = read_objects(&p).unwrap();
        assert_eq!(m, [(100, 5), (101, 7)].into_iter().collect());
        std::fs::write(&p, "0100 5 bowl x\n0100 6 bowl x\n").unwrap();
        let e = read_objects(&p).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{}: line 2: image 0100 is object 6 here but object 5 on line 1: expected one object per image",
                p.display()
            )
        );
        std::fs::write(&p, "0100 bowl\n").unwrap();
        let e = read_objects(&p).unwrap_err().to_string();
        assert!(
            e.contains(": line 1: object \"bowl\": expected `image object"),
            "{e}"
        );
    }
}
