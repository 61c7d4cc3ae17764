//! Writes seed inputs for every fuzz target into `OUT/<target>/`, made by the project's own
//! writers (clouds, feature files, grid datasets, model files of every learner, ...).
//!
//! `gen-corpus OUT` writes the small committed seeds (`fuzz/seeds`); `gen-corpus OUT --shared
//! DIR` instead turns the reference files in `DIR` (`../shared/haf`: the haf_grasping clouds,
//! Features.txt, the range file, the start of its libsvm model) into inputs, read in place and
//! never committed.

use std::path::{Path, PathBuf};

use topograsp_cloud::pcd::{FieldKind, PcdCloud, PcdEncoding, PcdField, PcdHeader};
use topograsp_cloud::ply::{encode_ply, PlyFormat};
use topograsp_cloud::{pcd, Cloud};
use topograsp_features::files::{meta_path, write_features, write_unlabelled_features, Format};
use topograsp_features::tomldefs::to_toml;
use topograsp_fuzz::join;
use topograsp_grid::dataset::GridDataset;
use topograsp_grid::{Flip, HeightGrid};
use topograsp_learn::learners::{learner_names, LearnerSpec};
use topograsp_learn::libsvm_model::{encode_linear, encode_rbf};
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::scale::format_range;
use topograsp_learn::{Dataset, Scaler};

struct Out {
    root: PathBuf,
}

impl Out {
    fn put(&self, target: &str, name: &str, bytes: &[u8]) {
        let dir = self.root.join(target);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), bytes).unwrap();
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = Out {
        root: PathBuf::from(args.get(1).expect("usage: gen-corpus OUT [--shared DIR]")),
    };
    match (args.get(2).map(String::as_str), args.get(3)) {
        (Some("--shared"), Some(dir)) => shared(&out, Path::new(dir)),
        (None, _) => own(&out),
        _ => panic!("usage: gen-corpus OUT [--shared DIR]"),
    }
}

/// Inputs from the reference files, read in place.
fn shared(out: &Out, dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let bytes = std::fs::read(&p).unwrap_or_default();
        if name.ends_with(".pcd") && bytes.len() <= 1 << 20 {
            out.put("pcd", &name, &bytes);
            out.put("pcd_header", &name, &bytes);
        }
    }
    if let Ok(t) = std::fs::read(dir.join("Features.txt")) {
        let mut b = vec![1u8, 0x2e, 0x01]; // compat, 302 HAF lines
        b.extend_from_slice(&t);
        out.put("fischinger", "Features.txt", &b);
    }
    if let Ok(t) = std::fs::read(dir.join("range21062012_allfeatures")) {
        out.put("range", "range21062012_allfeatures", &t);
    }
    // The model is 3.4 MB: its header and first support vectors.
    if let Ok(t) = std::fs::read_to_string(dir.join("compat/model_lin.model")) {
        let head: Vec<&str> = t.lines().take(14).collect();
        let mut b = vec![0u8];
        b.extend_from_slice(head.join("\n").as_bytes());
        out.put("libsvm_model", "model_lin_head", &b);
    }
}

/// A Cornell-style image small enough for a seed: a 16 x 16 pixel window of a table 0.7 m
/// below the robot base (2 mm a pixel, millimetres, `FIELDS x y z rgb index`, no VERSION) with
/// a 8 x 4 pixel box 5 cm high, and rectangles across and along it.
fn cornell(out: &Out) {
    let mut points = String::new();
    let mut n = 0;
    for row in 232..248usize {
        for col in 312..328usize {
            let on_box = (316..324).contains(&col) && (238..242).contains(&row);
            let z = if on_box { -650.0 } else { -700.0 };
            let (x, y) = (
                1000.0 + (row as f64 - 240.0) * 2.0,
                -(col as f64 - 320.0) * 2.0,
            );
            points.push_str(&format!("{x} {y} {z} 0 {}\n", row * 640 + col));
            n += 1;
        }
    }
    let cloud = format!(
        "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\n\
         TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n\
         POINTS {n}\nDATA ascii\n{points}"
    );
    out.put("cornell_cloud", "pcd_window", cloud.as_bytes());
    let rects = "314 240\n326 240\n326 243\n314 243\nNaN NaN\n320 236\n322 236\nNaN NaN\n";
    let jacquard = "320;240;0;12;3\n320;240;90.5;10;3\n";
    let mut image = cloud.into_bytes();
    image.extend_from_slice(topograsp_fuzz::SPLIT);
    image.extend_from_slice(rects.as_bytes());
    out.put("cornell_image", "box", &image);
    let mut jimage = image[..image.len() - rects.len()].to_vec();
    jimage.extend_from_slice(jacquard.as_bytes());
    out.put("cornell_image", "box_jacquard", &jimage);
    let with_kind = |k: u8, text: &str| {
        let mut b = vec![k];
        b.extend_from_slice(text.as_bytes());
        b
    };
    out.put("rect_files", "cornell", &with_kind(0, rects));
    out.put("rect_files", "jacquard", &with_kind(1, jacquard));
    out.put(
        "rect_files",
        "z_txt",
        &with_kind(
            2,
            "0100 5 bowl pcdb_0002\n0100 5 bowl pcdb_0002\n0101 7 mug pcdb_0002\n",
        ),
    );
    out.put(
        "rect_files",
        "pairs",
        &with_kind(
            3,
            "cloud,rectangles,label,object\na.pcd,a_grasps.txt,,3\na.pcd,a_cneg.txt,-1,3\nb.pcd,b.txt,,\n",
        ),
    );
}

fn cloud() -> Cloud {
    Cloud::from_points(vec![
        [0.0, 0.0, 0.1],
        [0.01, -0.02, 0.15],
        [-0.5, 0.25, 0.0],
        [1e-3, 2e-3, 3e-3],
    ])
}

/// A labelled dataset of 20 rows and 3 features, two classes apart on the first feature.
fn dataset() -> Dataset {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..20 {
        let label = if i % 2 == 0 { 1 } else { -1 };
        x.extend_from_slice(&[label as f64 + (i as f64) * 0.05, (i % 3) as f64, 0.5]);
        y.push(label);
    }
    let mut ds = Dataset::new(x, 3, y).unwrap();
    ds.feature_names = vec!["a".into(), "b".into(), "c".into()];
    ds
}

fn own(out: &Out) {
    clouds(out);
    features(out);
    grids(out);
    models(out);
    cornell(out);
    web_requests(out);
    python_arrays(out);
    let tmp = tempfile::tempdir().unwrap();
    // A synth split of two scenes.
    let mut cfg = topograsp_synth::Preset::Small.config();
    cfg.train_scenes = 2;
    cfg.test_scenes = 0;
    topograsp_synth::dataset::generate_split(&cfg, "train", 0, 2, tmp.path(), &|| {}).unwrap();
    out.put(
        "synth_manifest",
        "manifest.json",
        &std::fs::read(tmp.path().join("manifest.json")).unwrap(),
    );
    // A table folder of two tables.
    let tables = tmp.path().join("tables");
    let tcfg = topograsp_synth::TableConfig {
        tables: 2,
        ..topograsp_synth::TableConfig::bench()
    };
    topograsp_synth::generate_tables(&tcfg, &tables, &|| {}).unwrap();
    out.put(
        "table_manifest",
        "manifest.json",
        &std::fs::read(tables.join("manifest.json")).unwrap(),
    );
    // A cache artifact of one file.
    let cache = topograsp_pipeline::cache::Cache::new(tmp.path().join("cache"));
    let key = topograsp_pipeline::cache::Key("k0".into());
    let dir = cache
        .store("features", &key, |d| {
            std::fs::write(d.join("x.npy"), b"abc").unwrap();
            Ok(())
        })
        .unwrap();
    out.put(
        "cache_manifest",
        "manifest.json",
        &std::fs::read(dir.join("manifest.json")).unwrap(),
    );
    out.put(
        "experiment",
        "example.toml",
        topograsp_pipeline::config::EXAMPLE.as_bytes(),
    );
}

fn clouds(out: &Out) {
    for enc in PcdEncoding::ALL {
        let b = pcd::encode_pcd(&cloud(), enc);
        out.put("pcd", &format!("xyz_{}", enc.keyword()), &b);
        out.put("pcd_header", &format!("xyz_{}", enc.keyword()), &b);
    }
    // Every field kind and size, organized 2 x 2.
    let fields = vec![
        PcdField::new("x", 4, FieldKind::Float),
        PcdField::new("y", 8, FieldKind::Float),
        PcdField::new("z", 2, FieldKind::Unsigned),
        PcdField::new("rgb", 4, FieldKind::Float),
        PcdField::new("i", 1, FieldKind::Signed),
    ];
    let mut header = PcdHeader::unorganized(fields, 4, PcdEncoding::Binary);
    header.width = 2;
    header.height = 2;
    let records: Vec<u8> = (0..4 * header.point_size())
        .map(|k| (k * 7) as u8)
        .collect();
    let full = PcdCloud { header, records };
    for enc in PcdEncoding::ALL {
        let b = full.encode(enc).unwrap();
        out.put("pcd", &format!("fields_{}", enc.keyword()), &b);
        out.put("pcd_header", &format!("fields_{}", enc.keyword()), &b);
    }
    for (f, name) in [
        (PlyFormat::Ascii, "ascii"),
        (PlyFormat::BinaryLittleEndian, "le"),
        (PlyFormat::BinaryBigEndian, "be"),
    ] {
        out.put("ply", name, &encode_ply(&cloud(), f));
    }
    // An element before the vertices, a list property and a double coordinate (hand-made).
    out.put(
        "ply",
        "elements",
        b"ply\nformat ascii 1.0\ncomment made by hand\nelement face 1\nproperty list uchar int \
          vertex_indices\nelement vertex 2\nproperty double x\nproperty float y\nproperty float z\n\
          property uchar red\nend_header\n3 0 1 1\n0.5 1 2 255\n-1 0 0 0\n",
    );
    let data = b"aaaaaaaaaaaaaaaaaaaaaaaabcabcabcabc0123456789";
    let packed = topograsp_cloud::lzf::compress(data);
    let mut b = (data.len() as u16).to_le_bytes().to_vec();
    b.extend_from_slice(&packed);
    out.put("lzf", "stream", &b);
}

fn features(out: &Out) {
    let tmp = tempfile::tempdir().unwrap();
    let ds = dataset();
    let sources: Vec<String> = (0..ds.n_rows()).map(|i| format!("c/{i}.pcd")).collect();
    for (format, ext, target) in [
        (Format::Svmlight, "svm", "svmlight"),
        (Format::Csv, "csv", "csv_features"),
        (Format::Npy, "npy", "npy_features"),
    ] {
        let p = tmp.path().join(format!("f.{ext}"));
        write_features(&p, &ds, &sources, format).unwrap();
        let file = std::fs::read(&p).unwrap();
        let meta = std::fs::read(meta_path(&p)).unwrap();
        out.put(target, "labelled", &file);
        let kind = [Format::Svmlight, Format::Csv, Format::Npy]
            .iter()
            .position(|f| *f == format)
            .unwrap() as u8;
        let mut b = vec![kind];
        b.extend_from_slice(&join(&[&file, &meta]));
        out.put("feature_sidecar", &format!("labelled_{ext}"), &b);
        let u = tmp.path().join(format!("u.{ext}"));
        let names = vec!["a".to_string(), "b".to_string()];
        write_unlabelled_features(&u, &names, &[0.5, 1.0, -2.0, 1e-300], &[], format).unwrap();
        let file = std::fs::read(&u).unwrap();
        let meta = std::fs::read(meta_path(&u)).unwrap();
        out.put(target, "unlabelled", &file);
        let mut b = vec![kind];
        b.extend_from_slice(&join(&[&file, &meta]));
        out.put("feature_sidecar", &format!("unlabelled_{ext}"), &b);
    }
    for family in ["haf", "shaf", "cf", "dicf", "bcf"] {
        let defs = topograsp_features::set::builtin(family).unwrap();
        let few: Vec<_> = defs.into_iter().take(3).collect();
        out.put("toml_defs", family, to_toml(&few, "seed").as_bytes());
    }
    // Two lines of Fischinger's format (20 tab-separated values: a HAF and a SHAF).
    out.put(
        "fischinger",
        "two_lines",
        b"\x00\x01\x00\
        5\t8\t0\t4\t5\t8\t3\t7\t0\t0\t0\t0\t0\t0\t0\t0\t-1\t1\t0\t0\n\
        4\t9\t0\t13\t4\t9\t0\t6\t4\t9\t7\t13\t0\t0\t0\t0\t-2\t1\t1\t0\n",
    );
    let s = Scaler::MinMax {
        lower: -1.0,
        upper: 1.0,
        mins: vec![0.0, 2.0, -3.5],
        maxs: vec![4.0, 2.0, 1e10],
    };
    out.put("range", "minmax", format_range(&s).unwrap().as_bytes());
}

fn grid(rows: usize, cols: usize) -> HeightGrid {
    let mut g = HeightGrid::zeros(rows, cols, 0.01);
    for (k, c) in g.cells.iter_mut().enumerate() {
        *c = (k % 5) as f32 * 0.01;
    }
    g
}

fn grids(out: &Out) {
    let g = grid(3, 4);
    let csv: String = (0..g.rows)
        .map(|i| {
            let r: Vec<String> = g.row(i).iter().map(|v| format!("{v:.6}")).collect();
            r.join(",") + "\n"
        })
        .collect();
    let mut b = vec![0u8];
    b.extend_from_slice(csv.as_bytes());
    out.put("grid_file", "csv", &b);
    let rows: Vec<String> = (0..g.rows)
        .map(|i| {
            let r: Vec<String> = g.row(i).iter().map(|v| v.to_string()).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    let json = format!(
        "{{\"rows\": 3, \"cols\": 4, \"resolution_m\": 0.01, \"cells\": [{}, [null, 0, 0, 0]]}}",
        rows[..2].join(", ")
    );
    let mut b = vec![1u8];
    b.extend_from_slice(json.as_bytes());
    out.put("grid_file", "json", &b);
    let mut b = vec![2u8];
    b.extend_from_slice(&topograsp_io::npy::encode(&[g.rows, g.cols], &g.cells));
    out.put("grid_file", "npy", &b);
    let mut b = vec![3u8];
    b.extend_from_slice(&topograsp_io::npy::encode(
        &[2, 2],
        &[0.0f64, 1.0, 2.0, 3.0],
    ));
    out.put("grid_file", "npy64_sniffed", &b);
    out.put(
        "npy_features",
        "f32_3d",
        &topograsp_io::npy::encode(&[1, 2, 2], &[0.0f32; 4]),
    );

    let tmp = tempfile::tempdir().unwrap();
    let mut ds = GridDataset::new(3, 4, 0.01);
    ds.push(&grid(3, 4), 1, 0, "p/a.pcd", Flip::None).unwrap();
    ds.push(&grid(3, 4), 1, 0, "p/a,\"b\".pcd", Flip::MirrorJ)
        .unwrap();
    ds.push(&g, -1, 1, "n/b.pcd", Flip::None).unwrap();
    ds.write(tmp.path()).unwrap();
    let part = |n: &str| std::fs::read(tmp.path().join(n)).unwrap();
    out.put(
        "grid_dataset",
        "three",
        &join(&[&part("meta.json"), &part("index.csv"), &part("grids.npy")]),
    );
}

fn models(out: &Out) {
    let ds = dataset();
    for name in learner_names() {
        let pairs: Vec<(String, String)> = match name {
            "svm-rbf" => vec![("probability".into(), "true".into())],
            "vote" => vec![("learners".into(), "tree;knn;logistic".into())],
            "stack" => vec![("learners".into(), "tree;knn".into())],
            _ => Vec::new(),
        };
        let spec = LearnerSpec::parse(name, &pairs).unwrap();
        let model = spec.fit(&ds).unwrap();
        let scalers = [
            Scaler::None,
            topograsp_learn::scale::fit_minmax(&ds, 0.0, 1.0).unwrap(),
        ];
        for (k, scaler) in scalers.into_iter().enumerate() {
            let file = ModelFile::new(&spec, model.clone(), scaler, "custom", &ds, 0.25);
            let bytes = file.to_bytes().unwrap();
            out.put("model_file", &format!("{name}_{k}"), &bytes);
            out.put("model_payload", &format!("{name}_{k}"), &bytes[24..]);
        }
        if let topograsp_learn::learners::AnyModel::SvmLinear(m) = &model {
            let mut b = vec![3u8];
            b.extend_from_slice(encode_linear(m).as_bytes());
            out.put("libsvm_model", "linear", &b);
        }
        if let topograsp_learn::learners::AnyModel::SvmRbf(m) = &model {
            let mut b = vec![0u8];
            b.extend_from_slice(encode_rbf(m).as_bytes());
            out.put("libsvm_model", "rbf", &b);
        }
    }
}

/// One JSON body per route of `topograsp serve` (the first byte picks the route, as
/// `topograsp_web::requests::JSON_ROUTES` orders them).
fn web_requests(out: &Out) {
    use serde_json::json;
    let bodies = [
        (
            "learner_check",
            "/api/learners/check",
            json!({"name": "svm-rbf", "params": [["c", "2"], ["gamma", "0.5"]]}),
        ),
        (
            "experiment_check",
            "/api/experiments/check",
            json!({"toml": topograsp_pipeline::config::EXAMPLE, "path": "exp/e.toml"}),
        ),
        (
            "run",
            "/api/runs",
            json!({"toml": topograsp_pipeline::config::EXAMPLE, "from": "grids"}),
        ),
        (
            "evaluate",
            "/api/evaluate",
            json!({"model": "m.tgm", "features": "test.svm"}),
        ),
        (
            "grasp",
            "/api/grasp",
            json!({"scene": "s.pcd", "model": "builtin", "center": [0.1, -0.2, 0.0],
                   "area_cm": [18, 30], "roll_step_deg": 15, "top": 5,
                   "max_opening_cm": 8.5, "min_distance_cm": 2}),
        ),
    ];
    for (name, route, body) in bodies {
        let at = topograsp_web::requests::JSON_ROUTES
            .iter()
            .position(|r| *r == route)
            .unwrap();
        let mut bytes = vec![at as u8];
        bytes.extend(serde_json::to_vec_pretty(&body).unwrap());
        out.put("web_requests", name, &bytes);
    }
}

/// Arrays as the `python_arrays` target reads them: element type and dimensions, dtype
/// string, length and byte stride per dimension, offset, buffer.
fn python_arrays(out: &Out) {
    fn array(
        elem: u8,
        fixed3: bool,
        dtype: &str,
        dims: &[(u32, i32)],
        offset: u16,
        buf: &[u8],
    ) -> Vec<u8> {
        let pick = elem | if fixed3 { 8 } else { 0 } | ((dims.len() as u8) << 4);
        let mut b = vec![pick, dtype.len() as u8];
        b.extend(dtype.as_bytes());
        for &(n, s) in dims {
            b.extend(n.to_le_bytes());
            b.extend(s.to_le_bytes());
        }
        b.extend(offset.to_le_bytes());
        b.extend(buf);
        b
    }
    let f32s: Vec<u8> = (0..6)
        .flat_map(|i| (i as f32 * 0.5).to_le_bytes())
        .collect();
    let f64s: Vec<u8> = [1.5f64, f64::NAN, -0.0]
        .iter()
        .flat_map(|x| x.to_be_bytes())
        .collect();
    let u64s: Vec<u8> = [7u64, u64::MAX]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let seeds = [
        (
            "points_c",
            array(0, true, "<f4", &[(2, 12), (3, 4)], 0, &f32s),
        ),
        (
            "points_fortran",
            array(0, true, "<f4", &[(2, 4), (3, 8)], 0, &f32s),
        ),
        (
            "rows_reversed",
            array(0, false, "<f4", &[(2, -12), (3, 4)], 12, &f32s),
        ),
        (
            "empty_points",
            array(0, true, "<f4", &[(0, 12), (3, 4)], 0, &[]),
        ),
        (
            "broadcast",
            array(0, true, "<f4", &[(1 << 30, 0), (3, 4)], 0, &f32s[..12]),
        ),
        (
            "big_endian_f64",
            array(1, false, ">f8", &[(3, 8)], 0, &f64s),
        ),
        (
            "labels_i8",
            array(2, false, "|i1", &[(4, 1)], 0, &[1, 255, 1, 255]),
        ),
        (
            "chunks_u8",
            array(
                3,
                false,
                "|u1",
                &[(2, 4), (1, 2), (2, 1)],
                0,
                &[0, 1, 2, 3, 4, 5, 6, 7],
            ),
        ),
        ("groups_u64", array(4, false, "<u8", &[(2, 8)], 0, &u64s)),
    ];
    for (name, bytes) in seeds {
        out.put("python_arrays", name, &bytes);
    }
}
