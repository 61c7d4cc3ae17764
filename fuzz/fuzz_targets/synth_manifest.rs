//! The manifest of a `topograsp synth` split (`manifest.json`): one that reads passes its own
//! check and names scene files inside the split folder.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put};
use topograsp_synth::Manifest;

fuzz_target!(|data: &[u8]| {
    let dir = fresh_dir("synth");
    put(&dir, "manifest.json", data);
    let Ok(m) = Manifest::read(&dir) else { return };
    m.check().expect("a manifest that reads passes its check");
    for s in &m.scenes {
        let p = Manifest::scene_path(&dir, s);
        assert!(
            p.starts_with(&dir),
            "{} is outside the split folder",
            p.display()
        );
    }
});
