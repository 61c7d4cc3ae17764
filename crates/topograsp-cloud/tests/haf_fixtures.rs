//! The real files of `../shared/haf`: exact point counts and bounds. The expected values were
//! computed independently by a small Python script (float -> f32 rounding via `struct`, and
//! its own LZF decoder for the table scene), not by this crate.

// The bounds are written as the exact f64 value of each f32, as Python printed them.
#![allow(clippy::excessive_precision)]

use std::path::{Path, PathBuf};
use topograsp_cloud::read_cloud;

fn haf() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    assert!(
        p.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        p.display()
    );
    p
}

/// (file, points, min, max)
type Expected = (&'static str, usize, [f32; 3], [f32; 3]);

const EXPECTED: [Expected; 7] = [
    (
        "pcd1.pcd",
        2935,
        [
            -0.021580519154667854,
            -0.047610700130462646,
            0.04108810052275658,
        ],
        [
            0.017922760918736458,
            0.06448792666196823,
            0.2186003029346466,
        ],
    ),
    (
        "pcd2.pcd",
        5088,
        [
            -0.04624545946717262,
            -0.06989175081253052,
            0.04000085964798927,
        ],
        [0.06990796327590942, 0.0697174072265625, 0.14542369544506073],
    ),
    (
        "pcd3.pcd",
        3853,
        [
            -0.06999456882476807,
            -0.02809154987335205,
            0.04001206159591675,
        ],
        [0.06776010990142822, 0.06990671157836914, 0.1798838973045349],
    ),
    // pcd4 and pcd5 say POINTS 200 but hold 208 lines: like PCL, the first 200 are read.
    (
        "pcd4.pcd",
        200,
        [
            -0.009999999776482582,
            -0.05999999865889549,
            0.10000000149011612,
        ],
        [
            0.010999999940395355,
            0.05999999865889549,
            0.10000000149011612,
        ],
    ),
    (
        "pcd5.pcd",
        200,
        [
            0.03999999910593033,
            -0.05999999865889549,
            0.10000000149011612,
        ],
        [
            0.061000000685453415,
            0.05999999865889549,
            0.10000000149011612,
        ],
    ),
    (
        "pcd6.pcd",
        208,
        [0.09000000357627869, 0.0, 0.10000000149011612],
        [0.11100000143051147, 0.125, 0.10000000149011612],
    ),
    (
        "table2_mult_obj_rcs_1428580941635676.pcd",
        76691,
        [
            -0.1781359314918518,
            -0.14477992057800293,
            0.00021341443061828613,
        ],
        [
            0.44613000750541687,
            0.49999916553497314,
            0.19836440682411194,
        ],
    ),
];

#[test]
fn haf_files_have_the_exact_points_and_bounds() {
    let dir = haf();
    for (name, n, lo, hi) in EXPECTED {
        let loaded = read_cloud(&dir.join(name)).unwrap();
        assert_eq!(loaded.cloud.len(), n, "{name}");
        assert_eq!(loaded.dropped_non_finite, 0, "{name}");
        assert_eq!(loaded.cloud.bounds(), Some((lo, hi)), "{name}");
    }
}

#[test]
fn haf_table_scene_first_and_last_points() {
    let dir = haf();
    let loaded = read_cloud(&dir.join(EXPECTED[6].0)).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert_eq!(
        loaded.cloud.points[0],
        [0.13388940691947937, 0.3347320854663849, 0.18772274255752563]
    );
    assert_eq!(
        loaded.cloud.points[76690],
        [
            -0.1781359314918518,
            0.08549679815769196,
            0.007840156555175781
        ]
    );
}

#[test]
fn haf_extra_lines_after_points_are_a_warning() {
    let dir = haf();
    let loaded = read_cloud(&dir.join("pcd4.pcd")).unwrap();
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(
        loaded.warnings[0].contains("line 211: data after the 200 points of POINTS ignored"),
        "{:?}",
        loaded.warnings
    );
    let clean = read_cloud(&dir.join("pcd6.pcd")).unwrap();
    assert!(clean.warnings.is_empty(), "{:?}", clean.warnings);
}

#[test]
fn haf_files_survive_a_round_trip_in_every_encoding() {
    use topograsp_cloud::pcd::{encode_pcd, parse_pcd, PcdEncoding};
    let dir = haf();
    for name in ["pcd1.pcd", EXPECTED[6].0] {
        let cloud = read_cloud(&dir.join(name)).unwrap().cloud;
        for enc in PcdEncoding::ALL {
            let back = parse_pcd(&encode_pcd(&cloud, enc), name).unwrap();
            assert_eq!(back.cloud, cloud, "{name} {enc:?}");
        }
    }
}
