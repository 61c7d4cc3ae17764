//! Issue 16: a grid dataset whose meta.json claims a huge count, or grids of no cells, is
//! refused at once, naming the file, before anything is allocated for the claim.

use topograsp_grid::dataset::GridDataset;
use topograsp_grid::{Flip, HeightGrid};

fn dataset_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut ds = GridDataset::new(2, 2, 0.01);
    ds.push(&HeightGrid::zeros(2, 2, 0.01), 1, 0, "a.pcd", Flip::None)
        .unwrap();
    ds.write(dir.path()).unwrap();
    dir
}

fn edit_meta(dir: &std::path::Path, from: &str, to: &str) {
    let p = dir.join("meta.json");
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains(from), "{text}");
    std::fs::write(&p, text.replace(from, to)).unwrap();
}

#[test]
fn issue_16_a_dataset_count_must_match_the_bytes_of_grids_npy() {
    let dir = dataset_dir();
    assert_eq!(GridDataset::read(dir.path()).unwrap().len(), 1);
    edit_meta(
        dir.path(),
        "\"count\": 1",
        "\"count\": 18446744073709551615",
    );
    let e = GridDataset::read(dir.path()).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: shape [1, 2, 2], but meta.json says 18446744073709551615 grids of 2x2 \
             (expected [18446744073709551615, 2, 2])",
            dir.path().join("grids.npy").display()
        )
    );
}

#[test]
fn issue_16_grids_of_no_cells_are_refused() {
    let dir = dataset_dir();
    edit_meta(dir.path(), "\"rows\": 2", "\"rows\": 0");
    let e = GridDataset::read(dir.path()).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: grids of 0 x 2 cells of 0.01 m (expected at least 1 x 1 cells of a resolution > 0)",
            dir.path().join("meta.json").display()
        )
    );
}
