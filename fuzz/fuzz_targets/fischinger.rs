//! Fischinger's Features.txt (haf_grasping's definition file): definitions that parse compile
//! into a feature set whose values on a few windows are finite.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_features::fischinger::parse_fischinger;
use topograsp_features::FeatureSet;
use topograsp_fuzz::windows;

fuzz_target!(|data: &[u8]| {
    // Byte 0: haf_grasping compatibility (bit 0); bytes 1-2: how many leading lines are HAF.
    if data.len() < 3 {
        return;
    }
    let compat = data[0] & 1 == 1;
    let haf_count = usize::from(u16::from_le_bytes([data[1], data[2]]) % 1024);
    let text = String::from_utf8_lossy(&data[3..]);
    let Ok(defs) = parse_fischinger(&text, "Features.txt", "fd", haf_count, compat) else {
        return;
    };
    let Ok(set) = FeatureSet::new("Features.txt", defs, compat) else {
        return;
    };
    windows::check_set(&set);
});
