//! Issue 21: the faster search gives bit-identical results. `tests/data/plan_golden.txt` was
//! recorded by this test on the code before issue 21's changes (commit c913324), on the real
//! scenes of ../shared/haf with every model family the planner ships or reads: the built-in
//! forest on BCF, the built-in linear SVM on HAF+SHAF, and haf_grasping's libsvm model in the
//! default mode and in `--haf-grasping-compat` (both roll modes). Every grasp field is
//! compared as its exact bits, with the windows scored and every candidate window.
//!
//! To re-record after an intended change of results (never for a speed-up):
//! `TOPOGRASP_RECORD_GOLDEN=1 cargo test -p topograsp-planner --test bit_identical`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use topograsp_planner::{GraspModel, Planner, PlannerConfig};

#[path = "support/haf.rs"]
mod support;
use support::{haf_dir, haf_libsvm_model};

fn golden_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/plan_golden.txt")
}

fn bits(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

/// Every answer of one planner on one cloud, as text: the search's grasps (every field's
/// bits), its counts, and the candidate windows (their number and an order-sensitive hash).
fn describe(p: &Planner, points: &[[f32; 3]]) -> String {
    let r = p.plan(points).unwrap();
    let mut s = format!(
        "scored {} rolls {} side {} grasps {}\n",
        r.windows_scored,
        r.rolls,
        r.grid_side,
        r.grasps.len()
    );
    for g in &r.grasps {
        let mut line = format!(
            "  cell {} {} {} score {} roll {} opening {}",
            g.cell.roll,
            g.cell.top,
            g.cell.left,
            bits(g.score),
            bits(g.roll_deg),
            bits(g.opening_m)
        );
        for v in g
            .finger_points
            .iter()
            .flatten()
            .chain(&g.center)
            .chain(&g.approach)
        {
            line += " ";
            line += &bits(*v);
        }
        s += &line;
        s += "\n";
    }
    let windows = p.candidate_windows(points).unwrap();
    let mut h: u64 = 0xcbf29ce484222325;
    for w in &windows {
        for v in [w.roll, w.top, w.left] {
            h = (h ^ v as u64).wrapping_mul(0x100000001b3);
        }
    }
    writeln!(s, "  candidates {} hash {h:016x}", windows.len()).unwrap();
    // The per-window calls give the search's grasps.
    for g in &r.grasps {
        let again = p.grasp_at_window(points, g.cell, g.score).unwrap();
        assert_eq!(&again, g);
    }
    s
}

#[test]
fn searches_equal_the_recorded_ones_bit_for_bit() {
    let haf = haf_dir();
    assert!(
        haf.exists(),
        "../shared/haf is needed (CI lays it beside the clone)"
    );
    let scenes: [(&str, Option<[f64; 3]>); 4] = [
        ("table2_mult_obj_rcs_1428580941635676.pcd", None),
        (
            "table2_mult_obj_rcs_1428580941635676.pcd",
            Some([0.134, 0.18, 0.0]),
        ),
        ("pcd1.pcd", Some([-0.002, 0.008, 0.0])),
        ("pcd3.pcd", Some([-0.001, 0.021, 0.0])),
    ];
    let models: Vec<(&str, GraspModel, bool, bool)> = vec![
        (
            "builtin-forest-bcf",
            GraspModel::builtin().unwrap(),
            false,
            false,
        ),
        (
            "builtin-svm-haf-shaf",
            GraspModel::builtin_haf_shaf_svm().unwrap(),
            false,
            false,
        ),
        (
            "haf-model-lin-default",
            haf_libsvm_model(true),
            false,
            false,
        ),
        ("haf-model-lin-compat", haf_libsvm_model(true), true, false),
        (
            "haf-model-lin-compat-best-only",
            haf_libsvm_model(true),
            true,
            true,
        ),
    ];
    let mut out = String::new();
    for (file, centre) in scenes {
        let cloud = topograsp_cloud::read_cloud(&haf.join(file)).unwrap().cloud;
        let centre = centre.unwrap_or_else(|| {
            let (lo, hi) = cloud.bounds().unwrap();
            [
                (lo[0] as f64 + hi[0] as f64) / 2.0,
                (lo[1] as f64 + hi[1] as f64) / 2.0,
                0.0,
            ]
        });
        for (name, model, compat, best_only) in &models {
            let base = if *compat {
                PlannerConfig::haf_grasping()
            } else {
                PlannerConfig::default()
            };
            let cfg = PlannerConfig {
                centre_m: centre,
                top_n: 12,
                haf_grasping_quirks: *compat,
                haf_show_only_best_grasp: *best_only,
                // the golden file predates the centring refit (now the default): it records
                // the search itself, which the refit leaves alone
                centre_on_object: false,
                ..base
            };
            let p = Planner::new(model.clone(), cfg).unwrap();
            writeln!(out, "{file} {} {name}", bits(centre[0])).unwrap();
            out += &describe(&p, &cloud.points);
        }
    }
    let path = golden_path();
    if std::env::var_os("TOPOGRASP_RECORD_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &out).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap();
    for (k, (a, b)) in out.lines().zip(want.lines()).enumerate() {
        assert_eq!(a, b, "line {} of {} differs", k + 1, path.display());
    }
    assert_eq!(out.lines().count(), want.lines().count());
}
