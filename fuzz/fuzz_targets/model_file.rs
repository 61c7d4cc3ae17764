//! Model files (TGMODEL) as they are on disk: header, CRC and payload. A file that loads
//! predicts on rows of its width without panicking, with finite scores.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use topograsp_learn::model_file::ModelFile;

fuzz_target!(|data: &[u8]| {
    if let Ok(file) = ModelFile::from_bytes(data, Path::new("fuzz.model")) {
        topograsp_fuzz::models::check(&file);
    }
});
