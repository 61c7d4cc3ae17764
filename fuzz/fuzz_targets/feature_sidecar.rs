//! A feature file with its sidecar (`f.EXT.meta.json`): the input holds the format (first
//! byte: svmlight, csv or npy), the file and the sidecar, separated by `topograsp_fuzz::SPLIT`.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_features::files::{meta_path, read_feature_rows, read_features};
use topograsp_fuzz::{fresh_dir, put, split};

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    let ext = ["svm", "csv", "npy"][usize::from(kind % 3)];
    let parts = split(rest, 2);
    let dir = fresh_dir("f");
    let path = put(&dir, &format!("f.{ext}"), parts[0]);
    std::fs::write(meta_path(&path), parts[1]).unwrap();
    topograsp_fuzz::features::check(read_feature_rows(&path), read_features(&path));
});
