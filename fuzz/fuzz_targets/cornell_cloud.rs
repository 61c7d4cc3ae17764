//! A Cornell-style cloud (PCD-like without VERSION, an `index` column) through the importer's
//! pixel maps (the index field, organised, pinhole intrinsics): one that maps has only finite
//! points, each on its own pixel, and as many pixels with a point as points.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::pcd::parse_pcd_full;
use topograsp_import::pixels::{pixel_cloud_of, CORNELL_IMAGE};
use topograsp_import::{Intrinsics, PixelMapping};

fuzz_target!(|data: &[u8]| {
    let Ok((pcd, _)) = parse_pcd_full(data, "pcd0100.txt") else {
        return;
    };
    let mappings = [
        PixelMapping::cornell(),
        PixelMapping::Organised,
        PixelMapping::Intrinsics {
            intrinsics: Intrinsics {
                fx: 525.0,
                fy: 525.0,
                cx: 319.5,
                cy: 239.5,
            },
            size: CORNELL_IMAGE,
        },
    ];
    for mapping in &mappings {
        let Ok(cloud) = pixel_cloud_of(&pcd, mapping, 0.001, "pcd0100.txt") else {
            continue;
        };
        assert!(cloud
            .points_m
            .iter()
            .all(|p| p.iter().all(|v| v.is_finite())));
        let mut seen = 0usize;
        for row in 0..cloud.size.height {
            for col in 0..cloud.size.width {
                seen += usize::from(cloud.point_at(row, col).is_some());
            }
        }
        assert_eq!(seen, cloud.valid_pixels());
    }
});
