//! For profiling the search (issue 21): plans `table2` of ../shared/haf (the bench's scene and
//! centre) `N` times with the built-in model (`forest`) or the built-in HAF+SHAF linear SVM
//! (`svm`), so `valgrind --tool=callgrind` or `perf record` sees only the search.
//!
//! `cargo build --release -p topograsp-planner --example plan_profile` then
//! `RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/plan_profile svm 3`.

use std::path::Path;

use topograsp_planner::{GraspModel, Planner, PlannerConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map_or("forest", String::as_str);
    let n: usize = args.get(1).map_or(Ok(1), |s| s.parse())?;
    let haf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    let scene = std::fs::read_dir(&haf)?
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .is_some_and(|f| f.to_string_lossy().starts_with("table2_"))
        })
        .ok_or("../shared/haf/table2_*.pcd not found")?;
    let cloud = topograsp_cloud::read_cloud(&scene)?.cloud;
    let (lo, hi) = cloud.bounds().ok_or("the cloud has no finite point")?;
    let cfg = PlannerConfig {
        centre_m: [
            (lo[0] as f64 + hi[0] as f64) / 2.0,
            (lo[1] as f64 + hi[1] as f64) / 2.0,
            0.0,
        ],
        ..PlannerConfig::default()
    };
    let model = match which {
        "forest" => GraspModel::builtin()?,
        "svm" => GraspModel::builtin_haf_shaf_svm()?,
        other => return Err(format!("model {other:?}: expected forest or svm").into()),
    };
    let planner = Planner::new(model, cfg)?;
    let t = std::time::Instant::now();
    let mut scored = 0;
    for _ in 0..n {
        scored = planner.plan(&cloud.points)?.windows_scored;
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "{which}: {n} searches, {scored} windows each, {:.3} ms per search",
        per * 1e3
    );
    Ok(())
}
