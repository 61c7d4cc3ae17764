//! The PCD header alone: a header that parses writes back as text that parses to the same
//! header (a missing VERSION line is written as PCL's `VERSION 0.7`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::pcd::parse_header;

fuzz_target!(|data: &[u8]| {
    let Ok(parsed) = parse_header(data, "fuzz.pcd") else {
        return;
    };
    let text = parsed.header.to_text();
    let again = parse_header(text.as_bytes(), "again.pcd").expect("a written header reads back");
    let mut want = parsed.header;
    if want.version.is_none() {
        want.version = Some("0.7".to_string());
    }
    assert_eq!(again.header, want);
});
