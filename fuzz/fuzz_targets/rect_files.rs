//! The importer's text files, the first byte choosing: 0 Cornell rectangles (four `x y` lines
//! each), 1 Jacquard lines (`x;y;theta;opening;jaw`), 2 a `z.txt` image -> object mapping, 3 a
//! list of cloud,rectangles pairs. Rectangles that parse are numbered 1, 2, ... on ascending
//! lines, and a usable one has finite corners.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::{fresh_dir, put};
use topograsp_import::cornell::read_objects;
use topograsp_import::generic::read_pairs;
use topograsp_import::RectFormat;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    match kind % 4 {
        k @ (0 | 1) => {
            let Ok(text) = std::str::from_utf8(rest) else {
                return;
            };
            let format = if k == 0 {
                RectFormat::Cornell
            } else {
                RectFormat::Jacquard
            };
            let Ok(entries) = format.parse(text, "pcd0100cpos.txt") else {
                return;
            };
            let mut last = 0;
            for (k, e) in entries.iter().enumerate() {
                assert_eq!(e.number, k + 1);
                assert!(e.lines.0 <= e.lines.1 && e.lines.0 > last);
                last = e.lines.1;
                if let Ok(r) = &e.rect {
                    assert!(r.corners_px.iter().flatten().all(|v| v.is_finite()));
                }
            }
        }
        2 => {
            let dir = fresh_dir("objects");
            let _ = read_objects(&put(&dir, "z.txt", rest));
        }
        _ => {
            let dir = fresh_dir("pairs");
            if let Ok(jobs) = read_pairs(&put(&dir, "pairs.csv", rest)) {
                assert!(jobs.iter().all(|j| !j.files.is_empty()));
            }
        }
    }
});
