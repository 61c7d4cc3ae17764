//! Feature files: exact round trips in every format, groups and sources kept, and errors that
//! name the file and line.

use std::path::Path;

use topograsp_features::files::{meta_path, read_features, write_features, Format};
use topograsp_learn::Dataset;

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
        err(&p, "+1 1:0.5\n0 1:2\n"),
        format!("{name}:2: label \"0\" is not +1 or -1 (expected +1 = grasp succeeds, -1 = fails)")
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
        err(&c, "a,b\n1,2\n"),
        format!(
            "{cname}:1: the header must be `label,<attribute names>` with at least one attribute"
        )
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
