//! Issue 16: a cache manifest is data from disk like any other file. One that names files
//! outside its artifact folder (`/dev/zero`, `../..`) is reported corrupt at once instead of
//! being hashed (forever, for `/dev/zero`), and so is one naming a folder or itself.

use topograsp_pipeline::cache::{Cache, Key, Lookup};

#[test]
fn issue_16_a_manifest_naming_files_outside_its_folder_is_corrupt() {
    let root = tempfile::tempdir().unwrap();
    let cache = Cache::new(root.path());
    let key = Key("k0".into());
    let dir = cache
        .store("features", &key, |d| {
            std::fs::write(d.join("x.npy"), b"abc").unwrap();
            std::fs::create_dir(d.join("sub")).unwrap();
            std::fs::write(d.join("sub/y"), b"").unwrap();
            Ok(())
        })
        .unwrap();
    assert_eq!(cache.lookup("features", &key), Lookup::Valid(dir.clone()));
    let manifest = dir.join("manifest.json");
    let good = std::fs::read_to_string(&manifest).unwrap();
    assert!(good.contains("\"sub/y\""), "{good}");
    for (name, why) in [
        ("/dev/zero", "is not a file of the artifact"),
        (
            "../../../../../../../../dev/zero",
            "is not a file of the artifact",
        ),
        ("sub/../x.npy", "is not a file of the artifact"),
        ("", "is not a file of the artifact"),
        ("manifest.json", "is not a file of the artifact"),
        ("sub", "missing or not a regular file"),
    ] {
        std::fs::write(&manifest, good.replace("\"x.npy\"", &format!("{name:?}"))).unwrap();
        match cache.lookup("features", &key) {
            Lookup::Corrupt(r) => assert!(r.contains(why), "{name}: {r}"),
            other => panic!("{name}: {other:?}"),
        }
    }
}
