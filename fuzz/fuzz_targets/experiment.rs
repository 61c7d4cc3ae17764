//! Experiment files (TOML), through the pipeline's public parse function.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use topograsp_pipeline::Experiment;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = Experiment::parse(text, Path::new("/nonexistent/fuzz/exp.toml"));
});
