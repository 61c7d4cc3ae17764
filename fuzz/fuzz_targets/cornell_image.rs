//! One Cornell image end to end: the input is its cloud and its positive rectangle file
//! (separated by `\n--8<--\n`), imported with the defaults. Whatever the numbers, every
//! rectangle read is used or skipped with a reason (or its files are skipped), each used one
//! is one grid, and no cell is NaN (empty cells are 0).
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put, split};
use topograsp_import::{import_images, ImageJob, ImportOptions, RectFile};

fuzz_target!(|data: &[u8]| {
    let parts = split(data, 2);
    let dir = fresh_dir("cornell");
    let cloud = put(&dir, "pcd0100.txt", parts[0]);
    let rects = put(&dir, "pcd0100cpos.txt", parts[1]);
    let job = ImageJob {
        image: 100,
        object: Some(1),
        cloud_name: "pcd0100.txt".into(),
        cloud,
        files: vec![RectFile {
            path: rects,
            source: "pcd0100cpos.txt".into(),
            label: 1,
            format: None,
        }],
    };
    let out = import_images(&[job], &ImportOptions::default(), &|| {}).expect("default options");
    let r = &out.report;
    assert_eq!(out.dataset.len(), r.used);
    assert_eq!(out.rectangles.len(), r.used);
    if r.skipped_files.is_empty() {
        assert_eq!(r.used + r.skipped_rectangles.len(), r.rectangles);
    }
    assert!(out.dataset.grids.iter().all(|v| !v.is_nan()));
});
