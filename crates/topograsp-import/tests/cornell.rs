//! The Cornell importer on a synthetic Cornell-format folder whose true geometry is known
//! (`topograsp_import::synthetic`): centre points, rolls, openings, grids, labels, groups,
//! chunks, and every kind of bad data, reported per file.

use std::path::Path;

use topograsp_cloud::frames::GraspFrame;
use topograsp_grid::build_grid_transformed;
use topograsp_import::pixels::read_pixel_cloud;
use topograsp_import::rect::RectSkip;
use topograsp_import::synthetic::{write_cornell_fixture, Fixture};
use topograsp_import::{import_cornell, Corners, ImportOptions, Imported, Objects, PixelMapping};

fn import(dir: &Path, objects: &Objects, opts: &ImportOptions) -> Imported {
    import_cornell(dir, objects, opts, &|| {}).unwrap()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

/// The grid the truth gives: the true table frame, centre and roll, `topograsp grid`'s frame.
fn true_grid(dir: &Path, fx: &Fixture, k: usize, opts: &ImportOptions) -> Vec<f32> {
    let r = &fx.rects[k];
    let img = fx.images.iter().find(|i| i.image == r.image).unwrap();
    let cloud = read_pixel_cloud(&dir.join(&img.cloud), &PixelMapping::cornell(), 0.001).unwrap();
    let frame = GraspFrame {
        centre_m: [r.centre_table_m[0], r.centre_table_m[1], 0.0],
        approach: [0.0, 0.0, 1.0],
        z_offset_m: 0.0,
        roll_rad: r.roll_rad,
    };
    let t = frame.grasp_from_input().after(&img.table_from_cloud_m);
    build_grid_transformed(&cloud.points_m, &t, &opts.grid).cells
}

#[test]
fn fixture_centres_rolls_grids_and_labels_match_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let fx = write_cornell_fixture(dir.path(), Corners::OpeningFirst).unwrap();
    let opts = ImportOptions::default();
    let out = import(dir.path(), &Objects::InFolder, &opts);
    let r = &out.report;
    assert_eq!(
        (r.images, r.images_used, r.rectangles, r.used),
        (11, 10, 43, 40)
    );
    assert_eq!(
        r.summary(),
        "of 11 images (43 rectangles): 40 rectangles used; rectangles skipped: 1 with NaN \
         corners, 1 outside the image, 1 over missing pixels; 1 file skipped"
    );
    assert_eq!(
        r.lines(),
        vec![
            "skipped 02/pcd0110cpos.txt: the cloud pcd0110.txt is missing beside it: the image's \
             rectangles are left out",
            "skipped 01/pcd0100cpos.txt: rectangle 1 (lines 1-4): a corner is NaN",
            "skipped 01/pcd0101cneg.txt: rectangle 1 (lines 1-4): corner 2 (660, 100) is outside \
             the 640 x 480 image",
            "skipped 01/pcd0102cneg.txt: rectangle 1 (lines 1-4): 0 valid pixels under it, 0 in \
             its central part (expected at least 6 and 3)",
        ]
    );
    assert_eq!(r.count(RectSkip::MissingPixels), 1);

    let ds = &out.dataset;
    assert_eq!(ds.len(), 40);
    assert_eq!(fx.rects.len(), 40);
    for (k, t) in fx.rects.iter().enumerate() {
        assert_eq!(ds.sources[k], t.source);
        assert_eq!(ds.labels[k], t.label, "{}", t.source);
        assert_eq!(ds.groups[k], t.image);
        // five objects of two images each, four grids per image: one object per chunk
        let object = (t.image - 100) / 2 + 1;
        assert_eq!(ds.chunks.as_ref().unwrap()[k], object as u8);
        let g = &out.rectangles[k];
        assert_eq!(
            (g.row, g.image, g.object, g.label),
            (k, t.image, Some(object), t.label)
        );
        let geo = &g.geometry;
        for a in 0..2 {
            assert!(
                (geo.centre_table_m[a] - t.centre_table_m[a]).abs() < 1e-6,
                "{}: centre {:?}, true {:?}",
                t.source,
                geo.centre_table_m,
                t.centre_table_m
            );
        }
        assert!(
            (geo.height_m - t.height_m).abs() < 1e-6,
            "{}: {}",
            t.source,
            geo.height_m
        );
        assert!(
            angle_diff(geo.roll_rad, t.roll_rad) < 1e-6,
            "{}: roll {} true {}",
            t.source,
            geo.roll_rad,
            t.roll_rad
        );
        assert!((0.0..std::f64::consts::PI).contains(&geo.roll_rad));
        assert!(
            (geo.opening_m - t.opening_m).abs() < 1e-6,
            "{}",
            geo.opening_m
        );
        assert!((geo.jaw_m - 0.02).abs() < 1e-6);
        // the grid equals the truth's grid, and its centre cells hold the centre's height
        let grid = ds.cells(k);
        let truth = true_grid(dir.path(), &fx, k, &opts);
        let worst = grid
            .iter()
            .zip(&truth)
            .map(|(a, b)| (a - b).abs())
            .fold(0f32, f32::max);
        assert!(worst < 1e-4, "{}: cells differ by {worst}", t.source);
        for (i, j) in [(6, 6), (6, 7), (7, 6), (7, 7)] {
            assert!(
                (ds.grid(k).get(i, j) as f64 - t.height_m).abs() < 1e-4,
                "{} cell {i},{j}",
                t.source
            );
        }
    }
    // positives close across the box: the box top spans the centre row; along the closing
    // rows it ends within the opening (row 0 and 13 are the table)
    let g = ds.grid(0);
    assert!(
        g.get(0, 7).abs() < 1e-4 && g.get(13, 7).abs() < 1e-4,
        "{:?}",
        g.row(7)
    );

    // written out: the standard dataset and rectangles.csv
    let outdir = dir.path().join("grids");
    out.write(&outdir).unwrap();
    let back = topograsp_grid::dataset::GridDataset::read(&outdir).unwrap();
    assert_eq!(&back, ds);
    let csv = std::fs::read_to_string(outdir.join("rectangles.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], topograsp_import::report::RECTANGLES_HEADER);
    assert_eq!(lines.len(), 41);
    assert!(
        lines[1].starts_with("0,100,1,1,1,01/pcd0100cpos.txt#2,"),
        "{}",
        lines[1]
    );
}

#[test]
fn both_corner_orders_and_their_flag() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let fx = write_cornell_fixture(a.path(), Corners::OpeningFirst).unwrap();
    write_cornell_fixture(b.path(), Corners::PlateFirst).unwrap();
    let opening = import(a.path(), &Objects::InFolder, &ImportOptions::default());
    let plate_opts = ImportOptions {
        corners: Corners::PlateFirst,
        ..ImportOptions::default()
    };
    let plate = import(b.path(), &Objects::InFolder, &plate_opts);
    assert_eq!(plate.dataset.labels, opening.dataset.labels);
    let worst = plate
        .dataset
        .grids
        .iter()
        .zip(&opening.dataset.grids)
        .map(|(x, y)| (x - y).abs())
        .fold(0f32, f32::max);
    assert!(worst < 1e-5, "{worst}");
    // plate-first files read as opening-first: the jaw is taken for the opening, 90 degrees off
    let wrong = import(b.path(), &Objects::InFolder, &ImportOptions::default());
    for (g, t) in wrong.rectangles.iter().zip(&fx.rects) {
        let d = angle_diff(g.geometry.roll_rad, t.roll_rad);
        assert!(
            (d - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{}",
            t.source
        );
        assert!((g.geometry.opening_m - 0.02).abs() < 1e-6);
    }
}

#[test]
fn flips_seeds_and_image_wise_chunks() {
    let dir = tempfile::tempdir().unwrap();
    write_cornell_fixture(dir.path(), Corners::OpeningFirst).unwrap();
    let plain = import(dir.path(), &Objects::InFolder, &ImportOptions::default());
    let flipped = import(
        dir.path(),
        &Objects::InFolder,
        &ImportOptions {
            flips: true,
            ..ImportOptions::default()
        },
    );
    let (p, f) = (&plain.dataset, &flipped.dataset);
    assert_eq!(f.len(), 4 * p.len());
    for k in 0..p.len() {
        for (m, flip) in topograsp_grid::Flip::ALL.into_iter().enumerate() {
            let row = 4 * k + m;
            assert_eq!(f.grid(row), p.grid(k).flipped(flip));
            assert_eq!(f.groups[row], p.groups[k]);
            assert_eq!(
                f.chunks.as_ref().unwrap()[row],
                p.chunks.as_ref().unwrap()[k]
            );
            assert_eq!(f.flips[row], flip);
        }
        assert_eq!(flipped.rectangles[k].row, 4 * k);
    }
    // one thread or two: the same dataset
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let one = pool.install(|| import(dir.path(), &Objects::InFolder, &ImportOptions::default()));
    assert_eq!(one.dataset, plain.dataset);
    // each image its own object: chunks are folds of images (10 images, 4 grids each: 2 per chunk)
    let per_image = import(dir.path(), &Objects::PerImage, &ImportOptions::default());
    let chunks = per_image.dataset.chunks.unwrap();
    let by_image: Vec<(u64, u8)> = per_image
        .dataset
        .groups
        .iter()
        .zip(&chunks)
        .step_by(4)
        .map(|(g, c)| (*g, *c))
        .collect();
    assert_eq!(
        by_image,
        vec![
            (100, 1),
            (101, 2),
            (102, 3),
            (103, 4),
            (104, 5),
            (105, 1),
            (106, 2),
            (107, 3),
            (108, 4),
            (109, 5)
        ]
    );
}

#[test]
fn bad_folders_and_clouds_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let e = import_cornell(
        &dir.path().join("nope"),
        &Objects::InFolder,
        &ImportOptions::default(),
        &|| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.ends_with("nope: not a folder: expected the Cornell grasping dataset's folder (holding 01 ... 10)"), "{e}");
    std::fs::write(dir.path().join("notes.txt"), "hello").unwrap();
    let e = import_cornell(
        dir.path(),
        &Objects::InFolder,
        &ImportOptions::default(),
        &|| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(": not a Cornell grasping folder: no pcdNNNN.txt clouds"),
        "{e}"
    );
    write_cornell_fixture(dir.path(), Corners::OpeningFirst).unwrap();
    std::fs::remove_file(dir.path().join("z.txt")).unwrap();
    let e = import_cornell(
        dir.path(),
        &Objects::InFolder,
        &ImportOptions::default(),
        &|| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            ": no z.txt (nor processedData/z.txt): object-wise splits need each image's object"
        ),
        "{e}"
    );
    // where the dataset's processedData.zip unpacks it
    std::fs::create_dir(dir.path().join("processedData")).unwrap();
    std::fs::write(
        dir.path().join("processedData/z.txt"),
        "0100 1 a x\n0101 1 a x\n0102 2 b x\n0103 2 b x\n0104 2 b x\n",
    )
    .unwrap();
    let out = import(dir.path(), &Objects::InFolder, &ImportOptions::default());
    assert_eq!(out.report.images_used, 5);
    assert_eq!(out.dataset.chunks.as_ref().unwrap().iter().max(), Some(&2));
    std::fs::remove_dir_all(dir.path().join("processedData")).unwrap();
    // a mapping that misses an image, and a cloud with another header
    let z = dir.path().join("objects.txt");
    let mut text = String::new();
    for i in 100..109 {
        text.push_str(&format!("{i:04} {}\n", i % 3));
    }
    std::fs::write(&z, text).unwrap();
    std::fs::write(
        dir.path().join("01/pcd0103.txt"),
        "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nPOINTS 1\nDATA ascii\n1 2 3 0\n",
    )
    .unwrap();
    let out = import(dir.path(), &Objects::File(z), &ImportOptions::default());
    let lines = out.report.lines();
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("skipped 02/pcd0109.txt: image 0109 has no object in ")),
        "{lines:#?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("skipped 01/pcd0103.txt: ")
                && l.contains("FIELDS x y z rgb: no field \"index\"")
                && l.ends_with("(its 4 rectangles left out)")),
        "{lines:#?}"
    );
    assert_eq!(out.report.skipped_files.len(), 3);
    assert_eq!(out.dataset.len(), 32);
}

#[test]
fn a_picture_shows_the_rectangle_its_patch_and_its_grid() {
    let dir = tempfile::tempdir().unwrap();
    write_cornell_fixture(dir.path(), Corners::OpeningFirst).unwrap();
    let source = "01/pcd0103cpos.txt#1";
    let opts = ImportOptions {
        pictures: vec![source.into(), "01/nope.txt#1".into()],
        ..ImportOptions::default()
    };
    let out = import(dir.path(), &Objects::InFolder, &opts);
    assert_eq!(out.pictures.len(), 1);
    let (name, pic) = &out.pictures[0];
    assert_eq!(name, source);
    assert!(out.report.warnings.iter().any(|w| w
        == "no picture of 01/nope.txt#1: no rectangle of that name became a grid (names are \
            index.csv's sources, e.g. 01/pcd0100cpos.txt#1)"));
    let row = out
        .dataset
        .sources
        .iter()
        .position(|s| s == source)
        .unwrap();
    let grid = out.dataset.grid(row);
    // the grid panel is `topograsp show`'s height map of that grid, pasted whole
    let map = topograsp_grid::picture::height_map(
        &grid,
        &topograsp_grid::picture::PictureOptions {
            title: "grid 14 x 14".into(),
            cell_px: Some(16),
        },
    );
    let (gx, gy) = (10 + 224 + 16 + 224 + 16 - 10, 10 + 12 + 4);
    for y in 0..map.height {
        for x in 0..map.width {
            assert_eq!(pic.pixel(gx + x, gy + y), map.pixel(x, y), "({x}, {y})");
        }
    }
    // the image panel's centre is the rectangle's centre, on the box top (the grid's highest
    // colour); its finger plates are red
    let (ax, ay) = (10, 2 * (10 + 12 + 4));
    let top = topograsp_grid::picture::colour(1.0);
    assert_eq!(pic.pixel(ax + 112, ay + 112), top);
    let red = (0..224)
        .flat_map(|y| (0..224).map(move |x| (x, y)))
        .filter(|&(x, y)| pic.pixel(ax + x, ay + y) == [230, 20, 20])
        .count();
    assert!(red > 40, "{red} red pixels");
    // the patch panel's centre: a bright point of the box top, under the rectangle
    assert_eq!(pic.pixel(10 + 224 + 16 + 112, ay + 112), top);
    // written as a PNG beside the dataset
    let grids = dir.path().join("grids");
    out.write(&grids).unwrap();
    let png = std::fs::read(grids.join("pictures/01_pcd0103cpos.txt_1.png")).unwrap();
    assert_eq!(png, pic.encode_png());
}
