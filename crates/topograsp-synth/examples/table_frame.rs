//! Writes one scene of a synth split in the table frame (for pictures and inspection).
//!
//! `cargo run -p topograsp-synth --example table_frame -- SPLIT_DIR INDEX OUT.pcd`

use std::path::PathBuf;

use topograsp_cloud::pcd::{write_pcd, PcdEncoding};
use topograsp_cloud::read_cloud;
use topograsp_synth::Manifest;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(dir), Some(index), Some(out)) = (args.get(1), args.get(2), args.get(3)) else {
        eprintln!("usage: table_frame SPLIT_DIR INDEX OUT.pcd");
        std::process::exit(2);
    };
    let dir = PathBuf::from(dir);
    let index: u64 = index.parse().expect("INDEX is a number");
    let m = Manifest::read(&dir).unwrap_or_else(|e| panic!("{e}"));
    let rec = m
        .scenes
        .iter()
        .find(|s| s.index == index)
        .unwrap_or_else(|| panic!("no scene {index} in {}", dir.display()));
    let cloud = read_cloud(&Manifest::folder_of(&dir).join(&rec.file))
        .unwrap_or_else(|e| panic!("{e}"))
        .cloud;
    let table = cloud.transformed(&rec.camera.table_from_camera());
    write_pcd(&PathBuf::from(out), &table, PcdEncoding::BinaryCompressed)
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "scene {index}: label {}, cause {}, {} points, {} objects",
        rec.label,
        rec.cause,
        table.len(),
        rec.objects.len()
    );
}
