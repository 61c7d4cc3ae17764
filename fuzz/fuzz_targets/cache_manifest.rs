//! The manifest of a pipeline cache artifact (`cache/STAGE/KEY/manifest.json`) over a folder
//! holding one file: a lookup answers valid, missing or corrupt, never reads outside the
//! artifact folder and never hangs.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put};
use topograsp_pipeline::cache::{Cache, Key, Lookup};

fuzz_target!(|data: &[u8]| {
    let root = fresh_dir("cache");
    let key = Key("k0".to_string());
    let dir = root.join("features").join(&key.0);
    std::fs::create_dir_all(&dir).unwrap();
    put(&dir, "x.npy", b"abc");
    put(&dir, "manifest.json", data);
    match Cache::new(&root).lookup("features", &key) {
        Lookup::Valid(p) => assert_eq!(p, dir),
        Lookup::Missing => panic!("the artifact folder exists"),
        Lookup::Corrupt(_) => {}
    }
});
