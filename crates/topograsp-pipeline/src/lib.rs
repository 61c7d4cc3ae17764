//! The staged, cached, resumable grasp-evaluation experiment and its reports.
//!
//! The API the front ends (CLI, web app, Python) build on:
//!
//! * [`Experiment::parse`] checks an experiment given as TOML text (the path names it in errors
//!   and anchors its relative paths; [`Experiment::read`] reads a file). Errors name the key
//!   (`table.key`), its line, what is accepted and a did-you-mean.
//! * [`engine::run`] runs it from an [`engine::Entry`] with an [`engine::Progress`] observer,
//!   which receives stage starts, ticks, item lines (`grids train: 1,204 / 2,869 clouds`) and
//!   warnings, and is asked between work units whether to stop: then the run returns
//!   [`PipelineError::Cancelled`], every finished artifact stays valid in the cache and the
//!   next run resumes.
//! * [`evaluate::evaluate_files`] scores a saved model on a labelled feature file
//!   (`topograsp evaluate`; the web page's mode 4).
//! * Runs on one output folder are serialised by its lock ([`lock::RunLock`], `<out>/run.lock`):
//!   [`engine::run`] refuses with [`PipelineError::Locked`] while another run holds it;
//!   [`engine::run_with_lock`] with [`lock::LockWait::Wait`] waits for it instead;
//!   [`engine::run_holding`] runs with a lock the caller took ([`lock::RunLock::acquire`]).
//! * Shards ([`shard`]): [`engine::run_stage_shard`] computes shard K of N of one stage into
//!   the cache exactly as a whole run would, [`engine::merge`] is the whole run with every
//!   artifact cached (naming missing units and unfinished shards); [`merge`] assembles the
//!   shards of the stand-alone `synth`, `grids` and `features extract`.
//! * Protocols, folds and fold summaries are `topograsp_learn::protocol`'s, the same as
//!   `topograsp cv`'s; [`scenes`] gives the labelled scenes of a source.
//!
//! ```
//! use std::path::Path;
//! use topograsp_pipeline::Experiment;
//! let text = "[data]\nsynth = { preset = \"small\" }\n[test]\nprotocol = \"kfold\"\n\
//!             test_portion = 0.2\n[features]\nsets = [\"cf\"]\n[[learner]]\nname = \"knn\"\n";
//! let exp = Experiment::parse(text, Path::new("web/exp.toml")).unwrap();
//! assert_eq!(exp.protocol.describe(), "kfold k=5");
//! let bad = text.replace("kfold", "kfodl");
//! let e = Experiment::parse(&bad, Path::new("web/exp.toml")).unwrap_err().to_string();
//! assert!(e.starts_with("web/exp.toml: line 4: bad value \"kfodl\" for key `test.protocol`; did you mean `kfold`?"), "{e}");
//! ```

pub mod adapters;
pub mod cache;
pub mod config;
pub mod engine;
pub mod error;
pub mod evaluate;
pub mod lock;
pub mod merge;
pub mod report;
pub mod results;
pub mod scenes;
pub mod shard;

pub use config::Experiment;
pub use error::{PipelineError, Result};
