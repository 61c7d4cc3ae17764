//! One module per group of subcommands; each owns its argument structs and handlers.

pub mod bench;
pub mod common;
pub mod eval;
pub mod features;
pub mod grasp;
pub mod grid;
pub mod import;
pub mod judge;
pub mod learners;
pub mod merge;
pub mod run;
pub mod serve;
pub mod synth;
