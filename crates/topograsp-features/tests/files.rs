//! Feature files: exact round trips in every format, groups and sources kept, and errors that
//! name the file and line.

use std::path::Path;

use topograsp_data::Dataset;
use topograsp_features::files::{
    meta_path, read_feature_rows, read_features, write_features, write_unlabelled,
    write_unlabelled_features, Format,
};

fn sample() -> (Dataset, Vec<String>) {
    let values = [
        0.0,
        1.5,
        -2.25,
        0.1,
        1e-7,
        -3.3e20,
        123456.789,
        f64::MIN_POSITIVE,
        0.30000000000000004,
        -0.0,
        7.0,
        1.0 / 3.0,
    ];
    let x: Vec<f64> = values.to_vec();
    let ds = Dataset::new(x, 3, vec![1, -1, -1, 1])
        .unwrap()
        .with_groups(vec![7, 7, 9, 12])
        .unwrap()
        .with_feature_names(vec!["cf_r0".into(), "a_b".into(), "haf_001".into()])
        .unwrap();
    let sources = vec![
        "p/0.pcd".into(),
        "p/0.pcd".into(),
        "n/1 with space.pcd".into(),
        "x,\"y\".pcd".into(),
    ];
    (ds, sources)
}

#[test]
fn round_trips_are_exact_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let (ds, sources) = sample();
    for (name, format) in [
        ("f.svm", Format::Svmlight),
        ("f.csv", Format::Csv),
        ("f.npy", Format::Npy),
    ] {
        let p = dir.path().join(name);
        write_features(&p, &ds, &sources, format).unwrap();
        assert!(meta_path(&p).exists());
        let back = read_features(&p).unwrap();
        assert_eq!(back.dataset, ds, "{name}");
        assert_eq!(back.sources, sources, "{name}");
        for (a, b) in back.dataset.features().data.iter().zip(ds.features().data) {
            assert!(
                a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0),
                "{name}: {a} vs {b}"
            );
        }
    }
    let text = std::fs::read_to_string(dir.path().join("f.svm")).unwrap();
    // libsvm style: label +1/-1, 1-based indices, zeros omitted.
    assert_eq!(text.lines().next().unwrap(), "+1 2:1.5 3:-2.25");
    assert_eq!(text.lines().nth(1).unwrap(), "-1 1:0.1 2:1e-7 3:-3.3e20");
    let csv = std::fs::read_to_string(dir.path().join("f.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "label,cf_r0,a_b,haf_001");
    assert_eq!(csv.lines().nth(1).unwrap(), "1,0,1.5,-2.25");
}

#[test]
fn plain_svmlight_without_sidecar_reads() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("plain.txt");
    std::fs::write(&p, "1 1:0.5 3:2\n-1 2:1 # comment\n\n+1 qid:3 1:-1\n").unwrap();
    let f = read_features(&p).unwrap();
    assert_eq!(f.dataset.n_features(), 3);
    assert_eq!(f.dataset.labels(), &[1, -1, 1]);
    assert_eq!(
        f.dataset.features().data,
        &[0.5, 0.0, 2.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0]
    );
    assert_eq!(f.dataset.groups, vec![0, 1, 2]);
    assert_eq!(f.dataset.feature_names, vec!["f1", "f2", "f3"]);
}

fn err(p: &Path, text: &str) -> String {
    std::fs::write(p, text).unwrap();
    read_features(p).unwrap_err().to_string()
}

#[test]
fn readers_name_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.svm");
    let name = p.display().to_string();
    assert_eq!(
        err(&p, "+1 1:0.5\n2 1:2\n"),
        format!(
            "{name}:2: label \"2\" is not +1, -1 or 0 (expected +1 = grasp succeeds, -1 = fails, \
             0 = unlabelled)"
        )
    );
    assert_eq!(
        err(&p, "+1 2:0.5 1:1\n"),
        format!("{name}:1: index 1 after 2 (expected 1-based increasing indices)")
    );
    assert_eq!(
        err(&p, "+1 2=0.5\n"),
        format!("{name}:1: \"2=0.5\" is not index:value")
    );
    assert_eq!(
        err(&p, "-1 1:x\n"),
        format!("{name}:1: value of index 1: \"x\" is not a number")
    );
    let c = dir.path().join("bad.csv");
    let cname = c.display().to_string();
    assert_eq!(
        err(&c, "label,a,b\n1,2,3\n-1,2\n"),
        format!("{cname}:3: 2 fields (expected 3: the label and 2 attributes)")
    );
    assert_eq!(
        err(&c, "label\n1\n"),
        format!(
            "{cname}:1: the header must be `label,<attribute names>` with at least one attribute"
        )
    );
    assert_eq!(
        err(&c, "1,2\n1,2\n"),
        format!(
            "{cname}:1: header field 1 is \"1\", not an attribute name (expected a header \
             `label,<attribute names>`, or `<attribute names>` for unlabelled rows)"
        )
    );
    assert_eq!(
        err(&c, "a,b\n1,2\n3\n"),
        format!("{cname}:3: 1 fields (expected 2 attributes, as the header without `label` names)")
    );
    assert_eq!(
        err(&c, "label,a\n1,zz\n"),
        format!("{cname}:2: column 2 (a): \"zz\" is not a number")
    );
    // An .npy without its sidecar, and a sidecar that belongs to another file.
    let (ds, sources) = sample();
    let n = dir.path().join("m.npy");
    write_features(&n, &ds, &sources, Format::Npy).unwrap();
    std::fs::remove_file(meta_path(&n)).unwrap();
    let e = read_features(&n).unwrap_err().to_string();
    assert!(e.contains("needs its sidecar"), "{e}");
    let s = dir.path().join("s.svm");
    write_features(&s, &ds, &sources, Format::Svmlight).unwrap();
    std::fs::write(&s, "+1 1:1\n").unwrap();
    let e = read_features(&s).unwrap_err().to_string();
    assert!(
        e.contains("was the feature file replaced without its sidecar?"),
        "{e}"
    );
}

#[test]
fn extract_dataset_keeps_labels_groups_and_names() {
    let mut g = topograsp_grid::dataset::GridDataset::new(16, 16, 0.01);
    for k in 0..3 {
        g.grids
            .extend((0..256).map(|c| ((c * (k + 3)) % 17) as f32 * 0.01));
        g.labels.push(if k == 1 { -1 } else { 1 });
        g.groups.push(40 + k as u64 / 2);
        g.sources.push(format!("s{k}.pcd"));
        g.flips.push(topograsp_grid::Flip::None);
    }
    let set = topograsp_features::parse_spec("cf,shaf", &Default::default()).unwrap();
    let d = set.extract_dataset(&g).unwrap();
    assert_eq!(d.labels(), &[1, -1, 1]);
    assert_eq!(d.groups, vec![40, 40, 41]);
    assert_eq!(d.feature_names, set.names());
    // Row 1 is the centred window (rows 1..15, cols 1..15) of grid 1.
    let grid = g.grid(1);
    let mut want = vec![0.0; set.len()];
    set.extract_grid_window(&grid, 1, 1, &mut want).unwrap();
    assert_eq!(d.row(1), &want[..]);
}

const UNLABELLED: &str = "the file holds unlabelled rows (e.g. the features of a grid from \
                          `features extract --grid`), which only `topograsp predict` takes; \
                          train, evaluate, cv and compare need labels +1 (grasp succeeds) or -1 \
                          (fails)";

#[test]
fn unlabelled_rows_round_trip_in_every_format_and_training_readers_refuse_them() {
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> = vec!["bcf_r0".into(), "bcf_r1".into()];
    let data = [0.5, 0.0, -1.25, 1e-7, 0.0, 3.0];
    let sources: Vec<String> = (0..3).map(|k| format!("g.csv window 0,{k}")).collect();
    for (file, format) in [
        ("u.svm", Format::Svmlight),
        ("u.csv", Format::Csv),
        ("u.npy", Format::Npy),
    ] {
        let p = dir.path().join(file);
        write_unlabelled_features(&p, &names, &data, &sources, format).unwrap();
        let rows = read_feature_rows(&p).unwrap();
        assert_eq!(rows.labels, vec![0, 0, 0], "{file}");
        assert_eq!(rows.x, data, "{file}");
        assert_eq!(rows.n_features, 2, "{file}");
        assert_eq!(rows.feature_names, names, "{file}");
        assert_eq!(rows.sources, sources, "{file}");
        assert_eq!(rows.groups, vec![0, 1, 2], "{file}");
        assert_eq!(rows.n_unlabelled(), 3, "{file}");
        assert_eq!(rows.row(2), &[0.0, 3.0], "{file}");
        // svmlight rows start on line 1, csv rows after the header; npy rows are counted.
        let place = match format {
            Format::Svmlight => format!("{}:1", p.display()),
            Format::Csv => format!("{}:2", p.display()),
            Format::Npy => format!("{}, row 1", p.display()),
        };
        let csv_note = if format == Format::Csv {
            "the csv header has no `label` column, so every row is unlabelled (3 rows)"
        } else {
            "label 0: every row is unlabelled (3 rows)"
        };
        assert_eq!(
            read_features(&p).unwrap_err().to_string(),
            format!("{place}: {csv_note}; {UNLABELLED}"),
            "{file}"
        );
    }
    // The text is what `features extract --grid` has always written: label 0 / a header of names.
    let svm = std::fs::read_to_string(dir.path().join("u.svm")).unwrap();
    assert_eq!(svm, "0 1:0.5\n0 1:-1.25 2:1e-7\n0 2:3\n");
    let csv = std::fs::read_to_string(dir.path().join("u.csv")).unwrap();
    assert_eq!(csv, "bcf_r0,bcf_r1\n0.5,0\n-1.25,1e-7\n0,3\n");
}

#[test]
fn unlabelled_files_without_sidecar_read_as_unlabelled_rows() {
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> = vec!["a".into(), "b".into()];
    let data = [1.0, 2.0, 3.0, 4.0];
    for (file, format, want_names) in [
        ("p.svm", Format::Svmlight, ["f1", "f2"]),
        ("p.csv", Format::Csv, ["a", "b"]),
        ("p.npy", Format::Npy, ["f1", "f2"]),
    ] {
        let p = dir.path().join(file);
        write_unlabelled(&p, &names, &data, format).unwrap();
        assert!(!meta_path(&p).exists());
        let rows = read_feature_rows(&p).unwrap();
        assert_eq!(rows.labels, vec![0, 0], "{file}");
        assert_eq!(rows.x, data, "{file}");
        assert_eq!(rows.feature_names, want_names, "{file}");
        assert_eq!(rows.sources, vec!["", ""], "{file}");
    }
    let n = dir.path().join("p.npy");
    let e = read_features(&n).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: an .npy feature file needs its sidecar {} for the labels (without one it holds \
             unlabelled rows, which only `topograsp predict` takes)",
            n.display(),
            meta_path(&n).display()
        )
    );
}

#[test]
fn mixed_labels_keep_their_lines_and_the_first_unlabelled_row_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mixed.svm");
    std::fs::write(
        &p,
        "# scene 1\n+1 1:1\n\n0 1:2 # not labelled yet\n-1 2:3\n0 1:4\n",
    )
    .unwrap();
    let rows = read_feature_rows(&p).unwrap();
    assert_eq!(rows.labels, vec![1, 0, -1, 0]);
    assert_eq!(rows.lines, vec![2, 4, 5, 6]);
    assert_eq!(rows.x, vec![1.0, 0.0, 2.0, 0.0, 0.0, 3.0, 4.0, 0.0]);
    assert_eq!(rows.place(2), format!("{}:5", p.display()));
    assert_eq!(
        read_features(&p).unwrap_err().to_string(),
        format!(
            "{}:4: label 0: row 2 is unlabelled (2 of 4 rows are); {UNLABELLED}",
            p.display()
        )
    );
    // A labelled csv may hold label 0 too.
    let c = dir.path().join("mixed.csv");
    std::fs::write(&c, "label,x\n1,0.5\n0,0.25\n").unwrap();
    let rows = read_feature_rows(&c).unwrap();
    assert_eq!(rows.labels, vec![1, 0]);
    assert_eq!(rows.feature_names, vec!["x"]);
    let e = read_features(&c).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:3: label 0: row 2 is unlabelled (1 of 2 rows are)",
            c.display()
        )),
        "{e}"
    );
    // Labelled files read as before through both readers.
    let (ds, sources) = sample();
    let l = dir.path().join("l.npy");
    write_features(&l, &ds, &sources, Format::Npy).unwrap();
    let rows = read_feature_rows(&l).unwrap();
    assert_eq!(rows.labels, ds.labels());
    assert_eq!(rows.n_unlabelled(), 0);
    assert_eq!(rows.into_labelled().unwrap().dataset, ds);
}

#[test]
fn a_sidecar_label_other_than_plus_minus_one_or_zero_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (ds, sources) = sample();
    let p = dir.path().join("f.svm");
    write_features(&p, &ds, &sources, Format::Svmlight).unwrap();
    let mp = meta_path(&p);
    let text = std::fs::read_to_string(&mp).unwrap();
    std::fs::write(
        &mp,
        text.replace("\"labels\":[1,-1,-1,1]", "\"labels\":[1,-1,3,1]"),
    )
    .unwrap();
    assert_eq!(
        read_feature_rows(&p).unwrap_err().to_string(),
        format!(
            "{}: labels[2] is 3 (expected +1, -1 or 0 = unlabelled)",
            mp.display()
        )
    );
}

#[test]
fn chunks_round_trip_in_the_sidecar_beside_groups() {
    let dir = tempfile::tempdir().unwrap();
    let (ds, sources) = sample();
    let ds = ds.with_chunks(Some(vec![1, 1, 2, 5])).unwrap();
    for ext in ["svm", "csv", "npy"] {
        let p = dir.path().join(format!("f.{ext}"));
        write_features(&p, &ds, &sources, Format::from_path(&p)).unwrap();
        let back = read_features(&p).unwrap();
        assert_eq!(back.dataset.chunks, Some(vec![1, 1, 2, 5]), "{ext}");
        assert_eq!(back.dataset.groups, ds.groups, "{ext}");
        let side = std::fs::read_to_string(meta_path(&p)).unwrap();
        assert!(side.contains("\"version\":2"), "{side}");
        assert!(side.contains("\"chunks\":[1,1,2,5]"), "{side}");
    }
    // rows without chunks write `null`
    let (plain, _) = sample();
    let p = dir.path().join("plain.svm");
    write_features(&p, &plain, &[], Format::Svmlight).unwrap();
    assert!(std::fs::read_to_string(meta_path(&p))
        .unwrap()
        .contains("\"chunks\":null"));
    assert_eq!(read_features(&p).unwrap().dataset.chunks, None);
    // a chunk list of the wrong length names the sidecar
    let text = std::fs::read_to_string(meta_path(&dir.path().join("f.svm")))
        .unwrap()
        .replace("\"chunks\":[1,1,2,5]", "\"chunks\":[1]");
    std::fs::write(meta_path(&dir.path().join("f.svm")), text).unwrap();
    let e = read_features(&dir.path().join("f.svm"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("4 labels, 4 groups, 1 chunks and 4 sources for n_rows = 4"),
        "{e}"
    );
}

/// A feature file and sidecar as version 1 wrote them (`features extract --grids` of a grid
/// dataset made by `grids --dataset`, committed as the old code wrote it): it still reads,
/// with the stored ids as groups and no chunks.
#[test]
fn a_version_1_sidecar_still_reads_without_chunks() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/f-v1.svm");
    let f = read_features(&p).unwrap();
    assert_eq!(f.dataset.n_rows(), 48);
    assert_eq!(f.dataset.n_features(), 7);
    assert_eq!(f.dataset.chunks, None);
    assert_eq!(&f.dataset.groups[..5], &[1, 1, 1, 1, 2]);
    assert_eq!(f.dataset.feature_names[0], "cf_r0");
}
