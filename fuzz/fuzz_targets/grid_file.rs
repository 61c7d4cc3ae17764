//! One grid file as `topograsp grid` writes it (csv, json or npy): the first byte picks the
//! format (csv, json, npy, or by content), the rest is the file. A grid that reads has
//! `rows x cols` cells.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_grid::file::{parse_grid, GridFileFormat};

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let format = match kind % 4 {
        0 => GridFileFormat::Csv,
        1 => GridFileFormat::Json,
        2 => GridFileFormat::Npy,
        _ => GridFileFormat::sniff(bytes),
    };
    let Ok(g) = parse_grid(bytes, "fuzz.grid", format, 0.01) else {
        return;
    };
    assert_eq!(g.cells.len(), g.rows * g.cols);
    assert!(g.rows > 0 && g.cols > 0);
});
