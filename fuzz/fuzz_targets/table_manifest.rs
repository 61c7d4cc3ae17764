//! The manifest of a `topograsp synth --preset bench` table folder: one that reads passes its
//! own check and names table files inside the folder.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put};
use topograsp_synth::TableManifest;

fuzz_target!(|data: &[u8]| {
    let dir = fresh_dir("tables");
    put(&dir, "manifest.json", data);
    let Ok(m) = TableManifest::read(&dir) else {
        return;
    };
    m.check().expect("a manifest that reads passes its check");
    for t in &m.tables {
        assert!(dir.join(&t.file).starts_with(&dir), "{} is outside", t.file);
    }
});
