//! The table plane of a scene, fitted robustly: seeded RANSAC on a sample of the cloud, then
//! least squares on the plane's inliers among all points. The table frame built from it is
//! the thesis's (z up, the table at z = 0).
//!
//! Hand-written rather than a dependency: the fit is a 3-point cross product, an inlier count
//! and a 2 x 2 least-squares solve in the plane's own frame, smaller than any geometry crate's
//! API around it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use topograsp_cloud::RigidTransform;

/// How the table is found.
///
/// | field | default | range | meaning |
/// |---|---|---|---|
/// | `tolerance_m` | 0.01 | (0, 1] | a point within this distance of the plane is on the table |
/// | `hypotheses` | 256 | 1..=100000 | RANSAC planes tried (each through 3 sample points) |
/// | `sample` | 8192 | 3.. | points (every k-th of the cloud) that score the hypotheses |
/// | `min_inlier_fraction` | 0.1 | [0, 1] | the table holds at least this share of the points |
/// | `seed` | 0 | any | seeds the choice of the 3 points |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableOptions {
    /// Inlier distance, metres.
    pub tolerance_m: f64,
    /// RANSAC hypotheses.
    pub hypotheses: usize,
    /// Points scoring the hypotheses.
    pub sample: usize,
    /// Smallest share of the cloud's points on the table.
    pub min_inlier_fraction: f64,
    /// Seed of the hypotheses.
    pub seed: u64,
}

impl Default for TableOptions {
    fn default() -> Self {
        Self {
            tolerance_m: 0.01,
            hypotheses: 256,
            sample: 8192,
            min_inlier_fraction: 0.1,
            seed: 0,
        }
    }
}

impl TableOptions {
    /// Checks the ranges in the table above; the error names the option.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.tolerance_m.is_finite() && self.tolerance_m > 0.0 && self.tolerance_m <= 1.0) {
            return Err(format!(
                "table tolerance {} m: expected metres in (0, 1], e.g. 0.01",
                self.tolerance_m
            ));
        }
        if !(1..=100_000).contains(&self.hypotheses) || self.sample < 3 {
            return Err(format!(
                "{} hypotheses on {} sample points: expected 1..=100000 hypotheses and at least 3 points",
                self.hypotheses, self.sample
            ));
        }
        if !(0.0..=1.0).contains(&self.min_inlier_fraction) {
            return Err(format!(
                "table inlier fraction {}: expected 0..=1",
                self.min_inlier_fraction
            ));
        }
        Ok(())
    }
}

/// A plane `n . p + d = 0` with a unit normal `n`; `n . p + d` is the height of `p` above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TablePlane {
    /// Unit normal (up, once [oriented](TablePlane::oriented)).
    pub normal: [f64; 3],
    /// `d`, metres.
    pub offset_m: f64,
    /// Points of the cloud within the tolerance of the final plane.
    pub inliers: usize,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

fn f64s(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

impl TablePlane {
    /// The plane through `point` with normal `normal` (any length but zero).
    pub fn through(point: [f64; 3], normal: [f64; 3]) -> Option<TablePlane> {
        let n = unit(normal)?;
        Some(TablePlane {
            normal: n,
            offset_m: -dot(n, point),
            inliers: 0,
        })
    }

    /// The height of `p` above the plane, metres (negative below).
    #[inline]
    pub fn height_m(&self, p: [f32; 3]) -> f64 {
        dot(self.normal, f64s(p)) + self.offset_m
    }

    /// The same plane with the other side up.
    pub fn flipped(&self) -> TablePlane {
        TablePlane {
            normal: self.normal.map(|v| -v),
            offset_m: -self.offset_m,
            inliers: self.inliers,
        }
    }

    /// Oriented by `votes` (points seen above minus points below, e.g. of the objects), or,
    /// when they tie, so that the normal points along `up`.
    pub fn oriented(&self, votes: i64, up: [f64; 3]) -> TablePlane {
        if votes < 0 || (votes == 0 && dot(self.normal, up) < 0.0) {
            self.flipped()
        } else {
            *self
        }
    }

    /// Two unit vectors in the plane: the cloud's x axis projected onto it (its y axis when x
    /// is nearly the normal), and `normal x` that.
    pub fn axes(&self) -> ([f64; 3], [f64; 3]) {
        let n = self.normal;
        let pick = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let k = dot(pick, n);
        let e1 = unit([pick[0] - k * n[0], pick[1] - k * n[1], pick[2] - k * n[2]])
            .expect("a unit axis not parallel to n");
        (e1, cross(n, e1))
    }

    /// The table frame: x = the projected cloud x axis ([`TablePlane::axes`]), z = the normal,
    /// z = 0 on the plane (`p_table = R p + (0, 0, d)`).
    pub fn table_from_cloud(&self) -> RigidTransform {
        let (e1, e2) = self.axes();
        RigidTransform {
            rotation: [e1, e2, self.normal],
            translation: [0.0, 0.0, self.offset_m],
        }
    }

    /// Least squares refit on the points within `tol` of this plane: the heights above it as
    /// `a u + b v + c` over its own axes. `None` with fewer than 3 such points or when they lie
    /// on a line.
    fn refit(&self, points: &[[f32; 3]], tol: f64) -> Option<TablePlane> {
        let (e1, e2) = self.axes();
        let n = self.normal;
        let origin = n.map(|v| -v * self.offset_m);
        let (mut m, mut su, mut sv, mut sh) = (0usize, 0.0, 0.0, 0.0);
        let mut uvh = Vec::new();
        for &p in points {
            let q = f64s(p);
            let r = [q[0] - origin[0], q[1] - origin[1], q[2] - origin[2]];
            let h = dot(n, r);
            if h.abs() <= tol {
                let (u, v) = (dot(e1, r), dot(e2, r));
                uvh.push((u, v, h));
                m += 1;
                su += u;
                sv += v;
                sh += h;
            }
        }
        if m < 3 {
            return None;
        }
        let (mu, mv, mh) = (su / m as f64, sv / m as f64, sh / m as f64);
        let (mut suu, mut suv, mut svv, mut suh, mut svh) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(u, v, h) in &uvh {
            let (u, v, h) = (u - mu, v - mv, h - mh);
            suu += u * u;
            suv += u * v;
            svv += v * v;
            suh += u * h;
            svh += v * h;
        }
        let det = suu * svv - suv * suv;
        if det.is_nan() || det <= 1e-12 * suu * svv {
            return None;
        }
        let a = (suh * svv - svh * suv) / det;
        let b = (svh * suu - suh * suv) / det;
        let c = mh - a * mu - b * mv;
        // h = a u + b v + c  <=>  (n - a e1 - b e2) . r = c
        let mvec = [
            n[0] - a * e1[0] - b * e2[0],
            n[1] - a * e1[1] - b * e2[1],
            n[2] - a * e1[2] - b * e2[2],
        ];
        let len = dot(mvec, mvec).sqrt();
        let normal = mvec.map(|v| v / len);
        let offset_m = -dot(normal, origin) - c / len;
        Some(TablePlane {
            normal,
            offset_m,
            inliers: m,
        })
    }
}

/// The dominant plane of `points_m` (see the module docs), unoriented: orient it with
/// [`TablePlane::oriented`]. The error says how many points the best plane held.
pub fn fit_table(points_m: &[[f32; 3]], opts: &TableOptions) -> Result<TablePlane, String> {
    let n = points_m.len();
    if n < 3 {
        return Err(format!("{n} valid points: expected a table of at least 3"));
    }
    let step = n.div_ceil(opts.sample.max(3));
    let sample: Vec<[f64; 3]> = points_m.iter().step_by(step).map(|&p| f64s(p)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let tol = opts.tolerance_m;
    let mut best: Option<(usize, TablePlane)> = None;
    for _ in 0..opts.hypotheses {
        let i = rng.random_range(0..sample.len());
        let j = rng.random_range(0..sample.len());
        let k = rng.random_range(0..sample.len());
        let (a, b, c) = (sample[i], sample[j], sample[k]);
        let normal = cross(
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        if dot(normal, normal) < 1e-16 {
            continue;
        }
        let Some(plane) = TablePlane::through(a, normal) else {
            continue;
        };
        let count = sample
            .iter()
            .filter(|&&p| (dot(plane.normal, p) + plane.offset_m).abs() <= tol)
            .count();
        if best.as_ref().is_none_or(|(b, _)| count > *b) {
            best = Some((count, plane));
        }
    }
    let Some((_, mut plane)) = best else {
        return Err(format!(
            "no plane through 3 of {n} points: the points lie on a line or at one place"
        ));
    };
    for _ in 0..3 {
        match plane.refit(points_m, tol) {
            Some(p) => plane = p,
            None => break,
        }
    }
    let inliers = points_m
        .iter()
        .filter(|&&p| plane.height_m(p).abs() <= tol)
        .count();
    plane.inliers = inliers;
    let need = ((opts.min_inlier_fraction * n as f64).ceil() as usize).max(3);
    if inliers < need {
        return Err(format!(
            "no table plane: the best plane holds {inliers} of {n} points within {} m (expected at \
             least {need}, {} % of them)",
            tol,
            opts.min_inlier_fraction * 100.0
        ));
    }
    Ok(plane)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tilted table (normal (0, sin 20, cos 20) degrees, 0.8 m from the origin) with a box on
    /// it and a far wall: the fit finds the table and its frame puts it at z = 0.
    #[test]
    fn finds_a_tilted_table_among_a_box_and_a_wall() {
        let t = 20f64.to_radians();
        let n = [0.0, t.sin(), t.cos()];
        let (e1, e2) = ([1.0, 0.0, 0.0], [0.0, t.cos(), -t.sin()]);
        let d = -0.8;
        let at = |u: f64, v: f64, h: f64| -> [f32; 3] {
            let p = [0, 1, 2].map(|k| u * e1[k] + v * e2[k] + (h - d) * n[k]);
            [p[0] as f32, p[1] as f32, p[2] as f32]
        };
        let mut pts = Vec::new();
        for i in 0..60 {
            for j in 0..60 {
                // a little deterministic noise, below the tolerance (a checkerboard of +-0.5 mm)
                let noise = if (i + j) % 2 == 0 { 0.0005 } else { -0.0005 };
                pts.push(at(i as f64 * 0.01 - 0.3, j as f64 * 0.01 - 0.3, noise));
            }
        }
        for i in 0..20 {
            for j in 0..20 {
                pts.push(at(i as f64 * 0.005, j as f64 * 0.005, 0.08));
            }
        }
        for i in 0..40 {
            for j in 0..40 {
                pts.push([i as f32 * 0.02, 2.0, 1.0 + j as f32 * 0.02]);
            }
        }
        let plane = fit_table(&pts, &TableOptions::default()).unwrap();
        let plane = plane.oriented(0, [0.0, 0.0, 1.0]);
        for k in 0..3 {
            assert!((plane.normal[k] - n[k]).abs() < 1e-6, "{:?}", plane.normal);
        }
        assert!((plane.offset_m - d).abs() < 1e-6, "{}", plane.offset_m);
        assert_eq!(plane.inliers, 3600);
        let t = plane.table_from_cloud();
        let on = t.apply_f32(at(0.1, 0.2, 0.0));
        assert!(on[2].abs() < 2e-3 && (on[0] - 0.1).abs() < 1e-3, "{on:?}");
        let top = t.apply_f32(at(0.05, 0.05, 0.08));
        assert!((top[2] - 0.08).abs() < 2e-3, "{top:?}");
        // the same seed gives the same plane
        assert_eq!(
            fit_table(&pts, &TableOptions::default())
                .unwrap()
                .oriented(0, [0.0, 0.0, 1.0]),
            plane
        );
    }

    #[test]
    fn orientation_follows_votes_then_the_hint() {
        let p = TablePlane::through([0.0, 0.0, 1.0], [0.0, 0.0, -2.0]).unwrap();
        assert_eq!(p.normal, [0.0, 0.0, -1.0]);
        assert_eq!(p.height_m([0.0, 0.0, 0.0]), 1.0);
        assert_eq!(p.oriented(0, [0.0, 0.0, 1.0]).normal, [0.0, 0.0, 1.0]);
        assert_eq!(p.oriented(3, [0.0, 0.0, 1.0]).normal, [0.0, 0.0, -1.0]);
        assert_eq!(p.oriented(-1, [0.0, 0.0, -1.0]).normal, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn too_few_table_points_is_an_error_saying_so() {
        let pts: Vec<[f32; 3]> = (0..100)
            .map(|i| [(i % 10) as f32, (i / 10) as f32, ((i * 37) % 17) as f32])
            .collect();
        let opts = TableOptions {
            min_inlier_fraction: 0.5,
            ..TableOptions::default()
        };
        let e = fit_table(&pts, &opts).unwrap_err();
        assert!(
            e.starts_with("no table plane: the best plane holds "),
            "{e}"
        );
        assert!(e.ends_with("(expected at least 50, 50 % of them)"), "{e}");
        assert!(fit_table(&pts[..2], &opts)
            .unwrap_err()
            .contains("2 valid points"));
    }
}
