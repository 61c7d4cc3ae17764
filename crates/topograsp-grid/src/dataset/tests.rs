//! Tests of the grid dataset: round trips through its files, the errors that name the file and
//! line, chunks, the older format, and the checks on what is pushed.

use super::*;

fn sample() -> GridDataset {
    let mut ds = GridDataset::new(2, 3, 0.01);
    let mut g = HeightGrid::zeros(2, 3, 0.01);
    g.cells = vec![0.0, 0.1, 0.2, 0.3, 0.4, f32::NAN];
    ds.push(&g, 1, 7, "a/b c.pcd", Flip::None).unwrap();
    ds.push(&g.flipped(Flip::MirrorJ), 1, 7, "a/b c.pcd", Flip::MirrorJ)
        .unwrap();
    ds.push(&g, -1, 8, "odd, \"name\".pcd", Flip::Both).unwrap();
    ds
}

fn same(a: &GridDataset, b: &GridDataset) {
    assert_eq!(
        (a.rows, a.cols, a.resolution_m),
        (b.rows, b.cols, b.resolution_m)
    );
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.groups, b.groups);
    assert_eq!(a.chunks, b.chunks);
    assert_eq!(a.sources, b.sources);
    assert_eq!(a.flips, b.flips);
    let bits = |d: &GridDataset| d.grids.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a), bits(b));
}

#[test]
fn round_trip_and_files_python_can_read() {
    let dir = tempfile::tempdir().unwrap();
    let ds = sample();
    ds.write_with_fill(dir.path(), Some(Fill::Nan)).unwrap();
    let back = GridDataset::read(dir.path()).unwrap();
    same(&ds, &back);
    let npy = std::fs::read(dir.path().join("grids.npy")).unwrap();
    assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    let header = std::str::from_utf8(&npy[10..10 + hlen]).unwrap();
    assert!(
        header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2, 3), }"),
        "{header}"
    );
    assert_eq!(npy.len(), 10 + hlen + 3 * 6 * 4);
    let index = std::fs::read_to_string(dir.path().join("index.csv")).unwrap();
    assert_eq!(
        index,
        "index,label,group,chunk,flip,source\n0,1,7,,none,a/b c.pcd\n1,1,7,,mirror_j,a/b c.pcd\n\
         2,-1,8,,both,\"odd, \"\"name\"\".pcd\"\n"
    );
    let meta = GridDataset::read_meta(dir.path()).unwrap();
    assert_eq!(meta.fill, Some(Fill::Nan));
    assert_eq!(
        (meta.count, meta.positives, meta.negatives, meta.groups),
        (3, 2, 1, 2)
    );
    assert_eq!(meta.flips.get("mirror_j"), Some(&1));
    let json = std::fs::read_to_string(dir.path().join("meta.json")).unwrap();
    assert!(json.contains("\"fill\": \"nan\""), "{json}");
}

#[test]
fn reading_names_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    sample().write(dir.path()).unwrap();
    let index = dir.path().join("index.csv");
    let good = std::fs::read_to_string(&index).unwrap();
    let cases = [
        (
            good.replace("0,1,7,,none", "0,2,7,,none"),
            "line 2: label \"2\", expected 1 or -1",
        ),
        (
            good.replace("1,1,7,,mirror_j", "1,1,x,,mirror_j"),
            "line 3: group \"x\"",
        ),
        (
            good.replace("1,1,7,,mirror_j", "1,1,7,300,mirror_j"),
            "line 3: chunk \"300\", expected a whole number 0..=255 or nothing",
        ),
        (
            good.replace("1,1,7,,mirror_j", "1,1,7,2,mirror_j"),
            "line 3: chunk \"2\", but grid 0 has none: every grid has a chunk, or none has",
        ),
        (
            good.replace("mirror_j", "sideways"),
            "line 3: flip \"sideways\"",
        ),
        (
            good.replace("1,1,7,,mirror_j", "5,1,7,,mirror_j"),
            "line 3: index \"5\", expected 1",
        ),
        (good.replace("index,", "idx,"), "line 1: header"),
        (
            good.replace("2,-1,8,,both,\"odd, \"\"name\"\".pcd\"\n", ""),
            "2 grids listed, but meta.json and grids.npy hold 3",
        ),
        (
            good.replace("0,1,7,,none,", "0,1,7,"),
            "line 2: 4 fields, expected 6",
        ),
    ];
    for (text, want) in cases {
        std::fs::write(&index, text).unwrap();
        let e = GridDataset::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("index.csv") && e.contains(want), "{e} / {want}");
    }
    std::fs::write(&index, good).unwrap();
    assert!(GridDataset::read(dir.path()).is_ok());
    // grids.npy of a different shape
    topograsp_io::npy::write(&dir.path().join("grids.npy"), &[2, 2, 3], &[0.0f32; 12]).unwrap();
    let e = GridDataset::read(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("grids.npy: shape [2, 2, 3], but meta.json says 3 grids of 2x3"),
        "{e}"
    );
    // meta.json broken or of another version
    let meta = dir.path().join("meta.json");
    std::fs::write(&meta, "{\"format_version\": 9").unwrap();
    let e = GridDataset::read(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("meta.json, line 1: not a grid dataset's meta.json"),
        "{e}"
    );
    let mut m = sample().meta(None);
    m.format_version = 9;
    std::fs::write(&meta, serde_json::to_string(&m).unwrap()).unwrap();
    let e = GridDataset::read(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains(
            "format_version 9 (this program reads versions 1 to 2; a newer topograsp wrote it)"
        ),
        "{e}"
    );
    let e = GridDataset::read(&dir.path().join("missing"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing/meta.json"), "{e}");
}

#[test]
fn chunks_round_trip_beside_groups() {
    let dir = tempfile::tempdir().unwrap();
    let mut ds = GridDataset::new(2, 3, 0.01);
    let g = HeightGrid::zeros(2, 3, 0.01);
    ds.push_in_chunk(&g, 1, 0, Some(3), "s0.pcd", Flip::None)
        .unwrap();
    ds.push_in_chunk(&g, -1, 1, Some(3), "s1.pcd", Flip::None)
        .unwrap();
    ds.push_in_chunk(&g, -1, 2, Some(1), "s2.pcd", Flip::None)
        .unwrap();
    assert!(ds.push(&g, 1, 3, "s3.pcd", Flip::None).is_err());
    ds.write(dir.path()).unwrap();
    let index = std::fs::read_to_string(dir.path().join("index.csv")).unwrap();
    assert_eq!(
        index,
        "index,label,group,chunk,flip,source\n0,1,0,3,none,s0.pcd\n1,-1,1,3,none,s1.pcd\n\
         2,-1,2,1,none,s2.pcd\n"
    );
    let back = GridDataset::read(dir.path()).unwrap();
    same(&ds, &back);
    assert_eq!(back.chunks, Some(vec![3, 3, 1]));
    let meta = GridDataset::read_meta(dir.path()).unwrap();
    assert_eq!(
        (meta.format_version, meta.groups, meta.chunks),
        (2, 3, Some(2))
    );
    let r = ds.with_reproductions(0.0, &[2.0]);
    assert_eq!(r.chunks, Some(vec![3, 3, 3, 3, 1, 1]));
}

/// A dataset written by `topograsp grids --dataset` before chunks had a column (format 1,
/// committed as the old code wrote it): it reads, with its stored ids as groups and no
/// chunks.
#[test]
fn format_version_1_still_reads_without_chunks() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/grids-v1");
    let ds = GridDataset::read(&dir).unwrap();
    assert_eq!(ds.len(), 48);
    assert_eq!(ds.chunks, None);
    assert_eq!(&ds.groups[..8], &[1, 1, 1, 1, 2, 2, 2, 2]);
    assert_eq!(GridDataset::read_meta(&dir).unwrap().format_version, 1);
    // rewritten, it is a version 2 dataset with the same grids
    let out = tempfile::tempdir().unwrap();
    ds.write(out.path()).unwrap();
    same(&ds, &GridDataset::read(out.path()).unwrap());
}

#[test]
fn push_and_check_refuse_inconsistent_data() {
    let mut ds = GridDataset::new(2, 2, 0.01);
    let e = ds
        .push(&HeightGrid::zeros(3, 2, 0.01), 1, 0, "x", Flip::None)
        .unwrap_err();
    assert!(e
        .to_string()
        .contains("3x2 cells pushed into a dataset of 2x2"));
    assert!(ds
        .push(&HeightGrid::zeros(2, 2, 0.01), 0, 0, "x", Flip::None)
        .is_err());
    ds.push(&HeightGrid::zeros(2, 2, 0.01), -1, 0, "x", Flip::None)
        .unwrap();
    ds.sources.clear();
    let e = ds.write(tempfile::tempdir().unwrap().path()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "bad grid configuration: dataset sources has 0 entries, expected 1"
    );
}

#[test]
fn reproductions_follow_their_original() {
    let ds = sample();
    let r = ds.with_reproductions(0.0, &[2.0]);
    assert_eq!(r.len(), 6);
    assert_eq!(r.cells(1)[1], 0.2);
    assert_eq!(r.sources[1], "a/b c.pcd#height*2");
    assert_eq!(r.groups, vec![7, 7, 7, 7, 8, 8]);
    assert_eq!(r.flips[5], Flip::Both);
}
