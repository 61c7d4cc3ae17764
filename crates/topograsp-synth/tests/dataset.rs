//! Whole-dataset behaviour: determinism across thread counts, the manifest matching the files,
//! and the pipeline's view of a positive scene (camera-frame points -> table_from_camera ->
//! height grid).

use std::collections::BTreeMap;
use std::path::Path;

use rand::SeedableRng;
use topograsp_cloud::read_cloud;
use topograsp_grid::{build_grid_transformed, GridConfig};
use topograsp_synth::dataset::{generate_split, scene_rng};
use topograsp_synth::generate::generate_scene;
use topograsp_synth::label::{judge, Cause};
use topograsp_synth::scene::{ObjectKind, Scene};
use topograsp_synth::{Manifest, SynthConfig};

/// Every file under `dir`, relative path -> bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn small(seed: u64) -> SynthConfig {
    SynthConfig {
        seed,
        train_scenes: 30,
        test_scenes: 0,
        ..SynthConfig::default()
    }
}

#[test]
fn same_seed_gives_the_same_bytes_with_one_or_two_threads() {
    let cfg = small(11);
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for (dir, threads) in [(a.path(), 1), (b.path(), 2)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| generate_split(&cfg, "train", 1, 30, dir, &|| {}).unwrap());
    }
    let (fa, fb) = (files(a.path()), files(b.path()));
    assert_eq!(fa.len(), 31, "30 scenes and a manifest");
    assert_eq!(fa, fb);
    // another seed gives other scenes
    let c = tempfile::tempdir().unwrap();
    generate_split(&small(12), "train", 1, 30, c.path(), &|| {}).unwrap();
    assert_ne!(files(c.path()), fa);
}

#[test]
fn manifest_matches_the_files_and_the_rule() {
    let cfg = small(5);
    let dir = tempfile::tempdir().unwrap();
    let summary = generate_split(&cfg, "train", 1, 30, dir.path(), &|| {}).unwrap();
    let m = Manifest::read(dir.path()).unwrap();
    assert_eq!(m.scenes.len(), 30);
    assert_eq!(summary.positives, 11, "round(30 * 0.36)");
    let mut per_chunk = [[0usize; 2]; 5];
    for s in &m.scenes {
        let expected_folder = if s.label > 0 {
            "positive/"
        } else {
            "negative/"
        };
        assert!(s.file.starts_with(expected_folder), "{}", s.file);
        let loaded = read_cloud(&dir.path().join(&s.file)).unwrap();
        assert_eq!(loaded.cloud.len(), s.points);
        // the label is the rule's verdict on the recorded geometry
        let scene = Scene {
            objects: s.objects.clone(),
        };
        let v = judge(&scene, &m.config.rule);
        assert_eq!(v.cause.as_str(), s.cause);
        assert_eq!(v.label(), s.label);
        per_chunk[s.chunk as usize - 1][usize::from(s.label > 0)] += 1;
    }
    // balanced per label: 19 negatives -> 4,4,4,4,3; 11 positives -> 3,2,2,2,2
    assert_eq!(per_chunk.map(|c| c[0]), [4, 4, 4, 4, 3]);
    assert_eq!(per_chunk.map(|c| c[1]), [3, 2, 2, 2, 2]);
}

#[test]
fn a_positive_scene_has_its_object_at_the_grid_centre() {
    let cfg = SynthConfig {
        clutter: 0.0,
        heap_fraction: 0.0,
        ..SynthConfig::default()
    };
    for index in 0..8 {
        let mut rng = scene_rng(3, 1, index);
        let g = generate_scene(&mut rng, Cause::Graspable, &cfg);
        assert_eq!(g.verdict.cause, Cause::Graspable);
        let k = g.verdict.centre_object.unwrap();
        let top = g.scene.objects[k].shape.top_m() as f32;
        // what `topograsp grids --dataset` does: the pose from the manifest, then binning
        let grid = build_grid_transformed(
            &g.points_in_camera,
            &g.camera.table_from_camera(),
            &GridConfig::default(),
        );
        // within 5 cm of the centre, the highest cell is the object's top
        let mut best = f32::MIN;
        for i in 2..12 {
            for j in 2..12 {
                best = best.max(grid.get(i, j));
            }
        }
        let what = format!("scene {index}: {:?}, {:?}", g.scene.objects[k], g.camera);
        assert!(
            (best - top).abs() < 0.015,
            "{what}: highest {best}, top {top}"
        );
        // solid objects fill the centre cells; a cup's inside may be hidden by its rim
        if !matches!(g.scene.objects[k].kind, ObjectKind::Cup | ObjectKind::Bowl) {
            let centre = [
                grid.get(6, 6),
                grid.get(6, 7),
                grid.get(7, 6),
                grid.get(7, 7),
            ];
            let highest = centre.iter().copied().fold(f32::MIN, f32::max);
            assert!(
                (highest - top).abs() < 0.015,
                "{what}: centre cells {centre:?}, top {top}"
            );
        }
        // the corners of the 14 x 14 cm scene are table (nothing else is in the scene) or the
        // object's side, never above its top
        for (i, j) in [(0, 0), (0, 13), (13, 0), (13, 13)] {
            assert!(grid.get(i, j) < top + 0.01);
        }
    }
}

#[test]
fn scene_streams_are_independent_of_order() {
    // drawing scene 7 alone gives the same result as drawing it after scene 6
    let cfg = SynthConfig::default();
    let alone = generate_scene(&mut scene_rng(1, 1, 7), Cause::TooWide, &cfg);
    let _ = generate_scene(&mut scene_rng(1, 1, 6), Cause::TooWide, &cfg);
    let again = generate_scene(&mut scene_rng(1, 1, 7), Cause::TooWide, &cfg);
    assert_eq!(alone.points_in_camera, again.points_in_camera);
    assert_eq!(alone.scene, again.scene);
    let other = generate_scene(
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
        Cause::TooWide,
        &cfg,
    );
    assert_ne!(other.points_in_camera, alone.points_in_camera);
}

#[test]
fn table_sets_are_byte_identical_with_one_or_two_threads() {
    use topograsp_synth::table_set::generate_tables;
    use topograsp_synth::TableConfig;
    let cfg = TableConfig {
        tables: 4,
        seed: 9,
        ..TableConfig::bench()
    };
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for (dir, threads) in [(a.path(), 1), (b.path(), 2)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| generate_tables(&cfg, dir, &|| {}).unwrap());
    }
    let (fa, fb) = (files(a.path()), files(b.path()));
    assert_eq!(fa.len(), 5, "4 tables and a manifest");
    assert_eq!(fa, fb);
    // a smaller second run into the same folder leaves no stale table behind
    let fewer = TableConfig { tables: 2, ..cfg };
    generate_tables(&fewer, a.path(), &|| {}).unwrap();
    assert_eq!(files(a.path()).len(), 3);
}
