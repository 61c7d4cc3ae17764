//! Property tests: the grid equals a plain, obviously-correct loop over the points, for random
//! sizes, resolutions, points (many exactly on borders) and transforms.

use proptest::prelude::*;
use topograsp_cloud::RigidTransform;
use topograsp_grid::{build_grid, build_grid_transformed, Fill, Flip, GridConfig};

/// The rule written plainly (for power-of-two resolutions every step is exact).
fn naive(points: &[[f32; 3]], cfg: &GridConfig) -> Vec<f32> {
    let (n, m, res) = (cfg.rows as f64, cfg.cols as f64, cfg.resolution_m);
    let mut cells = vec![None::<f32>; cfg.rows * cfg.cols];
    for p in points {
        let (x, y) = (p[0] as f64, p[1] as f64);
        if x > -n * res / 2.0 && x < n * res / 2.0 && y > -m * res / 2.0 && y < m * res / 2.0 {
            let i = ((x + n * res / 2.0) / res).floor() as usize;
            let j = ((y + m * res / 2.0) / res).floor() as usize;
            let c = &mut cells[i * cfg.cols + j];
            *c = Some(c.map_or(p[2], |v| v.max(p[2])));
        }
    }
    cells.into_iter().map(|c| c.unwrap_or(0.0)).collect()
}

fn config() -> impl Strategy<Value = GridConfig> {
    (
        1usize..12,
        1usize..12,
        prop::sample::select(vec![0.125, 0.25, 0.5, 1.0]),
    )
        .prop_map(|(rows, cols, resolution_m)| GridConfig {
            rows,
            cols,
            resolution_m,
            fill: Fill::Zero,
        })
}

/// Coordinates on a 1/16 m lattice (so many land exactly on borders and on the outer bound).
fn lattice_points() -> impl Strategy<Value = Vec<[f32; 3]>> {
    prop::collection::vec((-110i32..110, -110i32..110, -50i32..50), 0..300).prop_map(|v| {
        v.into_iter()
            .map(|(x, y, z)| [x as f32 / 16.0, y as f32 / 16.0, z as f32 / 8.0])
            .collect()
    })
}

proptest! {
    #[test]
    fn grid_equals_the_plain_rule(cfg in config(), pts in lattice_points()) {
        prop_assert_eq!(build_grid(&pts, &cfg).cells, naive(&pts, &cfg));
    }

    #[test]
    fn fused_transform_equals_transform_then_bin(
        cfg in config(),
        pts in lattice_points(),
        angle in -3.2f64..3.2,
        shift in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
    ) {
        let t = RigidTransform::rot_z(angle)
            .after(&RigidTransform::rot_x(angle / 3.0))
            .after(&RigidTransform::translation([shift.0, shift.1, shift.2]));
        let moved: Vec<[f32; 3]> = pts.iter().map(|&p| t.apply_f32(p)).collect();
        prop_assert_eq!(build_grid_transformed(&pts, &t, &cfg), build_grid(&moved, &cfg));
    }

    #[test]
    fn flipping_the_cloud_flips_the_grid_off_borders(cfg in config(), pts in lattice_points()) {
        // Move every point off the lattice (and so off every border) by a tiny amount.
        let off: Vec<[f32; 3]> = pts.iter().map(|p| [p[0] + 1e-3, p[1] - 1e-3, p[2]]).collect();
        let g = build_grid(&off, &cfg);
        for f in Flip::ALL {
            let flipped: Vec<[f32; 3]> = off.iter().map(|&p| f.apply_point(p)).collect();
            prop_assert_eq!(build_grid(&flipped, &cfg), g.flipped(f));
        }
    }
}
