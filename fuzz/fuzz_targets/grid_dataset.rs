//! A grid dataset folder (`meta.json`, `index.csv`, `grids.npy`, separated in the input by
//! `topograsp_fuzz::SPLIT`): a dataset that reads is consistent (`GridDataset::check`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put, split};
use topograsp_grid::dataset::GridDataset;

fuzz_target!(|data: &[u8]| {
    let parts = split(data, 3);
    let dir = fresh_dir("ds");
    put(&dir, "meta.json", parts[0]);
    put(&dir, "index.csv", parts[1]);
    put(&dir, "grids.npy", parts[2]);
    let _ = GridDataset::read_meta(&dir);
    let Ok(ds) = GridDataset::read(&dir) else {
        return;
    };
    ds.check().expect("a dataset that reads is consistent");
    for k in 0..ds.len().min(4) {
        let _ = ds.grid(k);
    }
});
