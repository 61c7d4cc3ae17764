//! Does the grasp succeed? The end-to-end benchmark: planners and baselines on simulated
//! tables, every grasp judged on the exact geometry by [`topograsp_judge`].
//!
//! * [`methods`]: what is benchmarked: the planner with a model, haf_grasping's HAF+SHAF SVM
//!   with vote counting, the geometric [`heuristic`], random windows;
//! * [`run`]: tables (generated or read) through every method, every grasp judged, the
//!   oracle's answer whether the table holds a grasp at all;
//! * [`summary`]: success@1 / success@k with Wilson intervals ([`stats`]) per layout, per
//!   object kind, the failure reasons, times, as text and as a serialisable summary;
//! * [`picture`]: failures drawn over the table's height map with the true outlines.
//!
//! ```
//! use topograsp_benchmark::methods::Method;
//! use topograsp_benchmark::run::{run, BenchConfig, TableSource};
//! use topograsp_benchmark::summary::Summary;
//! use topograsp_benchmark::heuristic::HeuristicConfig;
//! use topograsp_synth::TableConfig;
//! let tables = TableSource::Generated(TableConfig { tables: 2, ..TableConfig::bench() });
//! let methods = vec![Method::heuristic(HeuristicConfig::default())];
//! let cfg = BenchConfig::default();
//! let result = run(&methods, &tables, &cfg, &|| {}).unwrap();
//! let infos: Vec<_> = methods.iter().map(|m| m.info()).collect();
//! let summary = Summary::of(&result, &infos, cfg.top_k, cfg.gripper);
//! assert_eq!(summary.tables, 2);
//! println!("{summary}");
//! ```

pub mod error;
pub mod heuristic;
pub mod methods;
pub mod picture;
pub mod run;
pub mod stats;
pub mod summary;

pub use error::{BenchError, Result};
