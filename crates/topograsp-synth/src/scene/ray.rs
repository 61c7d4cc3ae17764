//! Ray casting against the primitives and the table plane: the nearest hit and its surface
//! normal, what the simulated sensor sees.

use super::{unyaw, yaw, Hit, Scene, Shape};

/// Hits closer than this ray parameter are ignored (self-intersection guard).
const T_MIN: f64 = 1e-9;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Keeps the nearer of two hits.
fn nearer(best: &mut Option<Hit>, t: f64, normal: [f64; 3]) {
    if t > T_MIN && best.is_none_or(|b| t < b.t) {
        *best = Some(Hit { t, normal });
    }
}

/// Roots of `a t^2 + 2 b t + c = 0` (half-b form), smaller first.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a.abs() < 1e-300 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    // numerically stable form
    let q = if b > 0.0 { -(b + s) } else { -(b - s) };
    let (t1, t2) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t1 <= t2 { (t1, t2) } else { (t2, t1) })
}

/// Hits of a ray with the side of a vertical cylinder of radius `r` around (cx, cy), for
/// `z0 <= z <= z1`.
fn vertical_tube(
    o: [f64; 3],
    d: [f64; 3],
    (cx, cy): (f64, f64),
    r: f64,
    (z0, z1): (f64, f64),
    best: &mut Option<Hit>,
) {
    let ox = o[0] - cx;
    let oy = o[1] - cy;
    let a = d[0] * d[0] + d[1] * d[1];
    let b = ox * d[0] + oy * d[1];
    let c = ox * ox + oy * oy - r * r;
    if let Some((t1, t2)) = quadratic(a, b, c) {
        for t in [t1, t2] {
            let z = o[2] + t * d[2];
            if (z0..=z1).contains(&z) {
                let nx = (ox + t * d[0]) / r;
                let ny = (oy + t * d[1]) / r;
                nearer(best, t, [nx, ny, 0.0]);
            }
        }
    }
}

/// Hit of a ray with the horizontal plane `z = h`, for points with `r_in <= rho <= r_out` from
/// (cx, cy).
fn horizontal_ring(
    o: [f64; 3],
    d: [f64; 3],
    (cx, cy): (f64, f64),
    (r_in, r_out): (f64, f64),
    h: f64,
    best: &mut Option<Hit>,
) {
    if d[2] == 0.0 {
        return;
    }
    let t = (h - o[2]) / d[2];
    let x = o[0] + t * d[0] - cx;
    let y = o[1] + t * d[1] - cy;
    let rho2 = x * x + y * y;
    if rho2 <= r_out * r_out && rho2 >= r_in * r_in {
        nearer(best, t, [0.0, 0.0, 1.0]);
    }
}

impl Shape {
    /// The nearest hit of the ray `origin + t * direction` (t > 0; `direction` need not be unit
    /// length) with the primitive's surface.
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<Hit> {
        let mut best = None;
        match *self {
            Shape::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                // slabs in the box's own frame
                let (lx, ly) = unyaw(o[0] - centre_m[0], o[1] - centre_m[1], yaw_rad);
                let (dx, dy) = unyaw(d[0], d[1], yaw_rad);
                let lo = [lx, ly, o[2] - centre_m[2]];
                let ld = [dx, dy, d[2]];
                let mut t_near = f64::NEG_INFINITY;
                let mut t_far = f64::INFINITY;
                let mut axis_near = 0;
                let mut sign_near = 1.0;
                let mut axis_far = 0;
                let mut sign_far = 1.0;
                for k in 0..3 {
                    let half = size_m[k] / 2.0;
                    if ld[k] == 0.0 {
                        if lo[k].abs() > half {
                            return None;
                        }
                        continue;
                    }
                    let mut t1 = (-half - lo[k]) / ld[k];
                    let mut t2 = (half - lo[k]) / ld[k];
                    let mut s1 = -1.0;
                    let mut s2 = 1.0;
                    if t1 > t2 {
                        std::mem::swap(&mut t1, &mut t2);
                        std::mem::swap(&mut s1, &mut s2);
                    }
                    if t1 > t_near {
                        t_near = t1;
                        axis_near = k;
                        sign_near = s1;
                    }
                    if t2 < t_far {
                        t_far = t2;
                        axis_far = k;
                        sign_far = s2;
                    }
                }
                if t_near > t_far {
                    return None;
                }
                let (t, axis, sign) = if t_near > T_MIN {
                    (t_near, axis_near, sign_near)
                } else {
                    (t_far, axis_far, sign_far)
                };
                let mut n = [0.0; 3];
                n[axis] = sign;
                let (nx, ny) = yaw(n[0], n[1], yaw_rad);
                nearer(&mut best, t, [nx, ny, n[2]]);
            }
            Shape::Cylinder {
                base_m,
                radius_m,
                height_m,
            } => {
                let c = (base_m[0], base_m[1]);
                let z0 = base_m[2];
                let z1 = z0 + height_m;
                vertical_tube(o, d, c, radius_m, (z0, z1), &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z1, &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z0, &mut best);
            }
            Shape::LyingCylinder {
                centre_m,
                radius_m,
                length_m,
                yaw_rad,
            } => {
                // own frame: u along the axis, v across, w up
                let (lu, lv) = unyaw(o[0] - centre_m[0], o[1] - centre_m[1], yaw_rad);
                let lw = o[2] - centre_m[2];
                let (du, dv) = unyaw(d[0], d[1], yaw_rad);
                let dw = d[2];
                let half = length_m / 2.0;
                let a = dv * dv + dw * dw;
                let b = lv * dv + lw * dw;
                let c = lv * lv + lw * lw - radius_m * radius_m;
                if let Some((t1, t2)) = quadratic(a, b, c) {
                    for t in [t1, t2] {
                        let u = lu + t * du;
                        if u.abs() <= half {
                            let nv = (lv + t * dv) / radius_m;
                            let nw = (lw + t * dw) / radius_m;
                            let (nx, ny) = yaw(0.0, nv, yaw_rad);
                            nearer(&mut best, t, [nx, ny, nw]);
                        }
                    }
                }
                if du != 0.0 {
                    for end in [-half, half] {
                        let t = (end - lu) / du;
                        let v = lv + t * dv;
                        let w = lw + t * dw;
                        if v * v + w * w <= radius_m * radius_m {
                            let (nx, ny) = yaw(end.signum(), 0.0, yaw_rad);
                            nearer(&mut best, t, [nx, ny, 0.0]);
                        }
                    }
                }
            }
            Shape::Sphere { centre_m, radius_m } => {
                let oc = [o[0] - centre_m[0], o[1] - centre_m[1], o[2] - centre_m[2]];
                let a = dot(d, d);
                let b = dot(oc, d);
                let c = dot(oc, oc) - radius_m * radius_m;
                if let Some((t1, t2)) = quadratic(a, b, c) {
                    for t in [t1, t2] {
                        let n = [
                            (oc[0] + t * d[0]) / radius_m,
                            (oc[1] + t * d[1]) / radius_m,
                            (oc[2] + t * d[2]) / radius_m,
                        ];
                        nearer(&mut best, t, n);
                    }
                }
            }
            Shape::Cup {
                base_m,
                radius_m,
                height_m,
                wall_m,
                bottom_m,
            } => {
                let c = (base_m[0], base_m[1]);
                let z0 = base_m[2];
                let z1 = z0 + height_m;
                let r_in = (radius_m - wall_m).max(0.0);
                let floor = z0 + bottom_m.min(height_m);
                vertical_tube(o, d, c, radius_m, (z0, z1), &mut best);
                vertical_tube(o, d, c, r_in, (floor, z1), &mut best);
                horizontal_ring(o, d, c, (r_in, radius_m), z1, &mut best);
                horizontal_ring(o, d, c, (0.0, r_in), floor, &mut best);
                horizontal_ring(o, d, c, (0.0, radius_m), z0, &mut best);
            }
        }
        best
    }
}

impl Scene {
    /// The nearest hit of a ray with the table plane `z = 0` or an object, and the object's
    /// index (`None` for the table).
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<(Hit, Option<usize>)> {
        let mut best: Option<(Hit, Option<usize>)> = None;
        if d[2] < 0.0 && o[2] > 0.0 {
            best = Some((
                Hit {
                    t: -o[2] / d[2],
                    normal: [0.0, 0.0, 1.0],
                },
                None,
            ));
        }
        for (k, obj) in self.objects.iter().enumerate() {
            if let Some(h) = obj.shape.intersect(o, d) {
                if best.is_none_or(|b| h.t < b.0.t) {
                    best = Some((h, Some(k)));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn box_hit_from_above_and_from_the_side() {
        let b = Shape::Box {
            centre_m: [0.0, 0.0, 0.05],
            size_m: [0.06, 0.04, 0.1],
            yaw_rad: 0.0,
        };
        let h = b.intersect([0.01, 0.0, 1.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(close(h.t, 0.9));
        assert_eq!(h.normal, [0.0, 0.0, 1.0]);
        let h = b.intersect([1.0, 0.0, 0.05], [-2.0, 0.0, 0.0]).unwrap();
        assert!(close(h.t, (1.0 - 0.03) / 2.0));
        assert_eq!(h.normal, [1.0, 0.0, 0.0]);
        assert!(b.intersect([0.2, 0.0, 1.0], [0.0, 0.0, -1.0]).is_none());
        // turned by 90 degrees, its 6 cm side lies along y
        let t = Shape::Box {
            centre_m: [0.0, 0.0, 0.05],
            size_m: [0.06, 0.04, 0.1],
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        let h = t.intersect([0.0, 1.0, 0.05], [0.0, -1.0, 0.0]).unwrap();
        assert!(close(h.t, 0.97), "{}", h.t);
        assert!((h.normal[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cup_shows_rim_wall_and_floor() {
        let c = Shape::Cup {
            base_m: [0.0, 0.0, 0.0],
            radius_m: 0.04,
            height_m: 0.1,
            wall_m: 0.005,
            bottom_m: 0.01,
        };
        let down = [0.0, 0.0, -1.0];
        assert!(close(c.intersect([0.0, 0.0, 1.0], down).unwrap().t, 0.99));
        assert!(close(c.intersect([0.038, 0.0, 1.0], down).unwrap().t, 0.9));
        assert_eq!(c.top_at(0.0, 0.0), Some(0.01));
        assert_eq!(c.top_at(0.038, 0.0), Some(0.1));
        assert_eq!(c.top_at(0.041, 0.0), None);
        // a slanted ray into the opening hits the inner wall
        let h = c
            .intersect([0.0, 0.0, 0.1], [1.0, 0.0, -1.0])
            .expect("inner wall");
        assert!(close(h.t, 0.035), "{}", h.t);
    }

    #[test]
    fn lying_cylinder_and_sphere_tops() {
        let l = Shape::LyingCylinder {
            centre_m: [0.0, 0.0, 0.03],
            radius_m: 0.03,
            length_m: 0.2,
            yaw_rad: 0.0,
        };
        assert!(close(l.top_at(0.09, 0.0).unwrap(), 0.06));
        assert!(close(l.top_at(0.0, 0.03).unwrap(), 0.03));
        assert!(l.top_at(0.11, 0.0).is_none());
        let h = l.intersect([0.05, 0.0, 1.0], [0.0, 0.0, -1.0]).unwrap();
        assert!(close(h.t, 0.94));
        let h = l.intersect([1.0, 0.0, 0.03], [-1.0, 0.0, 0.0]).unwrap();
        assert!(close(h.t, 0.9));
        let s = Shape::Sphere {
            centre_m: [0.0, 0.0, 0.05],
            radius_m: 0.05,
        };
        assert!(close(s.top_at(0.03, 0.0).unwrap(), 0.09));
        let h = s.intersect([0.0, 0.0, 1.0], [0.0, 0.0, -0.5]).unwrap();
        assert!(close(h.t, 1.8));
    }
}
