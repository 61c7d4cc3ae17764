//! The circle masks of CF, DICF and BCF (thesis section 3.1).
//!
//! Cell (i, j) of the 14 x 14 window has its centre at (u, v) = (i - 6.5, j - 6.5), relative to
//! the point where cells (6,6), (6,7), (7,6) and (7,7) meet; d = sqrt(u^2 + v^2). For an integer
//! radius r the border is B_r = {r <= d < r + 1} and the inside I_r = {d < r}, so the cells with
//! d < 7 fall into the 7 rings B_0..B_6 and I_r = B_0 + ... + B_(r-1). Ring membership is decided
//! in integers: with p = 2i - 13 and q = 2j - 13, d^2 = (p^2 + q^2) / 4, so
//! r <= d < r + 1 iff 4r^2 <= p^2 + q^2 < 4(r + 1)^2.
//!
//! BCF weighs a border cell by |cos a| = |u| / d, a being the angle between the cell's direction
//! and the gripper's closing axis, the row axis i.

use std::sync::OnceLock;

use crate::WINDOW;

/// Number of rings (radii 0..=6).
pub const RINGS: usize = 7;

/// One cell of a ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingCell {
    /// `i * 14 + j`.
    pub cell: u8,
    /// BCF weight |u| / d.
    pub bcf_weight: f64,
}

/// The cells of every ring B_0..B_6, ring by ring, each ring in row-major order.
#[derive(Debug, Clone)]
pub struct Rings {
    /// Cells of ring r are `cells[starts[r]..starts[r + 1]]`.
    pub cells: Vec<RingCell>,
    /// Start of each ring in `cells` (and the end of the last).
    pub starts: [usize; RINGS + 1],
    /// Sum of the BCF weights of each ring.
    pub bcf_weight_sums: [f64; RINGS],
}

impl Rings {
    /// The cells of ring `r`.
    pub fn ring(&self, r: usize) -> &[RingCell] {
        &self.cells[self.starts[r]..self.starts[r + 1]]
    }

    /// Number of cells in ring `r`.
    pub fn count(&self, r: usize) -> usize {
        self.starts[r + 1] - self.starts[r]
    }
}

/// The ring of cell (i, j): `Some(r)` when r <= d < r + 1 for some r in 0..=6, `None` when d >= 7.
pub fn ring_of(i: usize, j: usize) -> Option<usize> {
    let p = 2 * i as i64 - 13;
    let q = 2 * j as i64 - 13;
    let s = p * p + q * q;
    (0..RINGS as i64)
        .find(|&r| 4 * r * r <= s && s < 4 * (r + 1) * (r + 1))
        .map(|r| r as usize)
}

/// The BCF weight |u| / d of cell (i, j).
pub fn bcf_weight(i: usize, j: usize) -> f64 {
    let u = i as f64 - 6.5;
    let v = j as f64 - 6.5;
    u.abs() / (u * u + v * v).sqrt()
}

/// The ring tables (computed once).
pub fn rings() -> &'static Rings {
    static RINGS_TABLE: OnceLock<Rings> = OnceLock::new();
    RINGS_TABLE.get_or_init(|| {
        let mut cells = Vec::new();
        let mut starts = [0usize; RINGS + 1];
        let mut sums = [0.0f64; RINGS];
        for r in 0..RINGS {
            starts[r] = cells.len();
            for i in 0..WINDOW {
                for j in 0..WINDOW {
                    if ring_of(i, j) == Some(r) {
                        let w = bcf_weight(i, j);
                        sums[r] += w;
                        cells.push(RingCell {
                            cell: (i * WINDOW + j) as u8,
                            bcf_weight: w,
                        });
                    }
                }
            }
        }
        starts[RINGS] = cells.len();
        Rings {
            cells,
            starts,
            bcf_weight_sums: sums,
        }
    })
}

/// An ASCII picture of a mask, one line per row i (top = row 0), one character per column j:
/// `#` border B_r, `o` inside I_r, `.` outside. For `bcf`, border cells show their weight |u|/d
/// as a digit 0..9 (rounded tenths; `9` is 0.9 or more).
pub fn ascii_mask(family: crate::Family, radius: usize) -> String {
    let mut s = String::new();
    for i in 0..WINDOW {
        for j in 0..WINDOW {
            let ring = ring_of(i, j);
            let c = match (family, ring) {
                (crate::Family::Bcf, Some(r)) if r == radius => {
                    let t = (bcf_weight(i, j) * 10.0).round().min(9.0) as u8;
                    (b'0' + t) as char
                }
                (crate::Family::Bcf, _) => '.',
                (_, Some(r)) if r == radius && family == crate::Family::Cf => '#',
                (_, Some(r)) if r < radius => 'o',
                _ => '.',
            };
            s.push(c);
            if j + 1 < WINDOW {
                s.push(' ');
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_sizes_are_those_counted_by_hand() {
        let r = rings();
        // Ring 0: d < 1 holds only the four centre cells (d = sqrt(0.5)).
        assert_eq!(r.count(0), 4);
        let centre: Vec<u8> = r.ring(0).iter().map(|c| c.cell).collect();
        assert_eq!(centre, vec![6 * 14 + 6, 6 * 14 + 7, 7 * 14 + 6, 7 * 14 + 7]);
        // Ring 1: 1 <= d < 2, i.e. 4 <= p^2 + q^2 < 16 with odd p, q: (+-1, +-3) and (+-3, +-1),
        // 8 cells ((3, 3) gives 18 >= 16: ring 2).
        assert_eq!(r.count(1), 8);
        // Every cell with d < 7 is in exactly one ring; the rest (corners) are outside.
        let total: usize = (0..RINGS).map(|k| r.count(k)).sum();
        let mut by_hand = 0;
        for p in (-13i64..=13).step_by(2) {
            for q in (-13i64..=13).step_by(2) {
                if p * p + q * q < 196 {
                    by_hand += 1;
                }
            }
        }
        assert_eq!(total, by_hand);
        assert!(ring_of(0, 0).is_none());
        // BCF weights: a cell on the row axis direction has |cos a| close to 1.
        assert!((bcf_weight(0, 6) - 6.5 / (6.5f64 * 6.5 + 0.25).sqrt()).abs() < 1e-15);
    }
}
