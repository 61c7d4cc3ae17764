//! The payload decoder behind the model file's checksum: the input is wrapped in a valid
//! header with the right length and CRC, so every input reaches the postcard decoder and the
//! models' structural checks (a mutated file almost never passes the CRC).
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use topograsp_learn::model_file::{ModelFile, FORMAT_VERSION, MAGIC};

fuzz_target!(|data: &[u8]| {
    let mut bytes = Vec::with_capacity(24 + data.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(data.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(data).to_le_bytes());
    bytes.extend_from_slice(data);
    if let Ok(file) = ModelFile::from_bytes(&bytes, Path::new("fuzz.model")) {
        topograsp_fuzz::models::check(&file);
    }
});
