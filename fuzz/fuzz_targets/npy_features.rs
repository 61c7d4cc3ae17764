//! Feature files in .npy, read without a sidecar, as `train` and `predict` read them.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_features::files::{read_feature_rows, read_features};
use topograsp_fuzz::{fresh_dir, put};

fuzz_target!(|data: &[u8]| {
    let dir = fresh_dir("f");
    let path = put(&dir, "f.npy", data);
    topograsp_fuzz::features::check(read_feature_rows(&path), read_features(&path));
});
