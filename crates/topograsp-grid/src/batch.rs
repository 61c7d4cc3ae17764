//! The parallel batch that turns labelled clouds into a grid dataset: one cloud per thread in
//! memory, output in input order whatever the thread count, unreadable clouds listed and left
//! out.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use topograsp_cloud::{Cloud, RigidTransform};

use crate::dataset::{check_label, GridDataset};
use crate::{build_grid_transformed, flip::flip_cells, Flip, GridConfig};

/// One cloud of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneItem {
    /// The cloud file (PCD or PLY).
    pub path: PathBuf,
    /// +1 (grasp succeeds) or -1.
    pub label: i8,
    /// Group id: the scene, shared by the original and its flips.
    pub group: u64,
    /// The scene's chunk (a synth scene's 1-5), when the source has chunks.
    pub chunk: Option<u8>,
    /// Camera to table frame; the grid is built in the table frame, centred on its origin.
    pub table_from_camera: RigidTransform,
}

/// A cloud the batch could not use.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The file.
    pub path: PathBuf,
    /// Why, with the place in the file when the reader knows it.
    pub error: String,
}

/// Builds the grid dataset of `items` in parallel, reading each cloud with
/// `topograsp_cloud::read_cloud`. See [`build_dataset_with`].
pub fn build_dataset(
    items: &[SceneItem],
    cfg: &GridConfig,
    augment_flips: bool,
    progress: &(dyn Fn() + Sync),
) -> (GridDataset, Vec<Skipped>) {
    build_dataset_with(items, cfg, augment_flips, progress, |p| {
        topograsp_cloud::read_cloud(p)
            .map(|l| l.cloud)
            .map_err(|e| e.to_string())
    })
}

/// Builds the grid dataset of `items` with `read` loading each cloud.
///
/// Each cloud is transformed by its `table_from_camera` and binned (fused, see
/// [`build_grid_transformed`]); with `augment_flips` each original is followed by its
/// [`Flip::MirrorJ`], [`Flip::MirrorI`] and [`Flip::Both`] mirrors (grid flips), all with the
/// item's group and chunk (the dataset has chunks when every item has one). A cloud that cannot be read (or an item whose label is not +1/-1) is listed in
/// the returned [`Skipped`] and left out. Runs on rayon's pool; the output is in input order
/// whatever the thread count. Only one cloud per thread is in memory at a time. `progress` is
/// called once per item.
pub fn build_dataset_with<R>(
    items: &[SceneItem],
    cfg: &GridConfig,
    augment_flips: bool,
    progress: &(dyn Fn() + Sync),
    read: R,
) -> (GridDataset, Vec<Skipped>)
where
    R: Fn(&Path) -> std::result::Result<Cloud, String> + Sync,
{
    let results: Vec<std::result::Result<Vec<f32>, Skipped>> = items
        .par_iter()
        .map(|item| {
            let r = grids_of(item, cfg, augment_flips, &read);
            progress();
            r
        })
        .collect();
    let mut ds = GridDataset::new(cfg.rows, cfg.cols, cfg.resolution_m);
    let chunked = !items.is_empty() && items.iter().all(|it| it.chunk.is_some());
    if chunked {
        ds.chunks = Some(Vec::new());
    }
    let mut skipped = Vec::new();
    let flips: &[Flip] = if augment_flips {
        &Flip::ALL
    } else {
        &Flip::ALL[..1]
    };
    for (item, r) in items.iter().zip(results) {
        match r {
            Ok(cells) => {
                ds.grids.extend_from_slice(&cells);
                for &f in flips {
                    if let (Some(c), Some(id)) = (&mut ds.chunks, item.chunk) {
                        c.push(id);
                    }
                    ds.labels.push(item.label);
                    ds.groups.push(item.group);
                    ds.sources.push(item.path.display().to_string());
                    ds.flips.push(f);
                }
            }
            Err(s) => skipped.push(s),
        }
    }
    (ds, skipped)
}

fn grids_of<R>(
    item: &SceneItem,
    cfg: &GridConfig,
    augment_flips: bool,
    read: &R,
) -> std::result::Result<Vec<f32>, Skipped>
where
    R: Fn(&Path) -> std::result::Result<Cloud, String>,
{
    let skip = |error: String| Skipped {
        path: item.path.clone(),
        error,
    };
    check_label(item.label).map_err(|e| skip(e.to_string()))?;
    let cloud = read(&item.path).map_err(skip)?;
    let g = build_grid_transformed(&cloud.points, &item.table_from_camera, cfg);
    drop(cloud);
    if !augment_flips {
        return Ok(g.cells);
    }
    let n = g.cells.len();
    let mut out = vec![0.0f32; 4 * n];
    for (k, f) in Flip::ALL.into_iter().enumerate() {
        flip_cells(&g.cells, g.rows, g.cols, f, &mut out[k * n..(k + 1) * n]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn items(n: usize) -> Vec<SceneItem> {
        (0..n)
            .map(|k| SceneItem {
                path: PathBuf::from(format!("cloud{k}.pcd")),
                label: if k % 2 == 0 { 1 } else { -1 },
                group: k as u64 / 2,
                chunk: Some((k % 3) as u8 + 1),
                table_from_camera: RigidTransform::translation([0.0, 0.0, -1.0]),
            })
            .collect()
    }

    /// A cloud whose grid holds its number in cell (k % 4, k / 4 % 4) (camera at z = 1 above).
    fn fake_read(p: &Path) -> std::result::Result<Cloud, String> {
        let name = p.to_str().unwrap();
        let k: usize = name
            .trim_start_matches("cloud")
            .trim_end_matches(".pcd")
            .parse()
            .unwrap();
        if k % 5 == 3 {
            return Err(format!("{name}: line 4: bad token"));
        }
        let x = (k % 4) as f32 * 0.25 - 0.375;
        let y = (k / 4 % 4) as f32 * 0.25 - 0.375;
        Ok(Cloud::from_points(vec![
            [x, y, 1.0 + k as f32 * 0.01],
            [x, y, 1.0],
        ]))
    }

    #[test]
    fn batch_skips_bad_files_keeps_order_and_groups() {
        let cfg = GridConfig::square(4, 0.25);
        let count = std::sync::atomic::AtomicUsize::new(0);
        let its = items(12);
        let (ds, skipped) = build_dataset_with(
            &its,
            &cfg,
            true,
            &|| {
                count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            },
            fake_read,
        );
        assert_eq!(count.into_inner(), 12);
        let bad: Vec<_> = skipped
            .iter()
            .map(|s| s.path.display().to_string())
            .collect();
        assert_eq!(bad, vec!["cloud3.pcd", "cloud8.pcd"]);
        assert_eq!(skipped[0].error, "cloud3.pcd: line 4: bad token");
        assert_eq!(ds.len(), 40);
        let mut k = 0;
        for (n, item) in its.iter().enumerate() {
            if n % 5 == 3 {
                continue;
            }
            let orig = ds.grid(k);
            let h = (n as f32 * 0.01 + 1.0) - 1.0;
            assert!((orig.get(n % 4, n / 4 % 4) - h).abs() < 1e-6);
            assert_eq!(
                orig.cells.iter().filter(|v| **v != 0.0).count(),
                (n > 0) as usize
            );
            for (f, flip) in Flip::ALL.into_iter().enumerate() {
                assert_eq!(ds.grid(k + f), orig.flipped(flip));
                assert_eq!(ds.flips[k + f], flip);
                assert_eq!(ds.groups[k + f], item.group);
                assert_eq!(ds.chunks.as_ref().unwrap()[k + f], item.chunk.unwrap());
                assert_eq!(ds.labels[k + f], item.label);
                assert_eq!(ds.sources[k + f], item.path.display().to_string());
            }
            k += 4;
        }
        // Same output on one thread; no flips gives the originals only.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (one, _) = pool.install(|| build_dataset_with(&its, &cfg, true, &|| {}, fake_read));
        assert_eq!(one, ds);
        let (plain, _) = build_dataset_with(&its, &cfg, false, &|| {}, fake_read);
        assert_eq!(plain.len(), 10);
        assert_eq!(plain.grid(1), ds.grid(4));
    }

    #[test]
    fn batch_rejects_bad_labels() {
        let mut its = items(2);
        its[1].label = 0;
        let (ds, skipped) =
            build_dataset_with(&its, &GridConfig::square(4, 0.25), false, &|| {}, fake_read);
        assert_eq!(ds.len(), 1);
        assert!(
            skipped[0].error.contains("label 0: expected +1"),
            "{}",
            skipped[0].error
        );
    }

    #[test]
    fn batch_reads_pcd_files_and_reports_a_bad_one() {
        use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.pcd");
        // Camera 1 m above the table looking down: table z = camera z - 1 (identity rotation).
        let cloud = Cloud::from_points(vec![[0.1, -0.2, 1.3], [0.1, -0.2, 1.1]]);
        write_pcd(&good, &cloud, PcdEncoding::Binary).unwrap();
        let bad = dir.path().join("bad.pcd");
        std::fs::write(&bad, "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0.1 zz 1\n").unwrap();
        let item = |path: &Path, group| SceneItem {
            path: path.to_path_buf(),
            label: 1,
            group,
            chunk: None,
            table_from_camera: RigidTransform::translation([0.0, 0.0, -1.0]),
        };
        let cfg = GridConfig::square(4, 0.25);
        let (ds, skipped) = build_dataset(&[item(&bad, 0), item(&good, 1)], &cfg, false, &|| {});
        assert_eq!(skipped.len(), 1);
        assert_eq!(skipped[0].path, bad);
        assert!(skipped[0].error.contains("bad.pcd"), "{}", skipped[0].error);
        assert_eq!(ds.len(), 1);
        assert_eq!(ds.groups, vec![1]);
        assert_eq!(
            ds.chunks, None,
            "items without chunks give a dataset without chunks"
        );
        // x = 0.1 -> row 2, y = -0.2 -> column 1, highest z = 0.3 m.
        assert!((ds.grid(0).get(2, 1) - 0.3).abs() < 1e-6);
        assert_eq!(ds.grid(0).cells.iter().filter(|v| **v != 0.0).count(), 1);
    }
}
