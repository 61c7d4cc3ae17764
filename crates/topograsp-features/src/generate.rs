//! HAF generation and selection, as Fischinger did: enumerate about 70,000 candidate HAFs
//! systematically, rank them by F-score (Chen & Lin 2006) on a labelled grid dataset, and keep
//! the best while skipping near-duplicates. The 21 SHAF strips are made by rule.
//!
//! Candidates are symmetric about the window's centre lines (between rows 6 and 7 and between
//! columns 6 and 7). With a centred span of half-size h = rows/columns `7-h..=6+h` (h = 1..7)
//! and a mirrored pair of bars at gap g from the centre line with thickness t (rows
//! `7-g-t..=6-g` and `7+g..=6+g+t`, g + t <= 7), the layouts are, each in both orientations
//! (bars split along the rows, or transposed along the columns):
//!
//! | layout | regions | weights | count |
//! |---|---|---|---|
//! | centre-surround | centred inner rectangle, centred enclosing rectangle | inner w in {1, 1.5, 2, 3, 4}, outer -1 | 735 x 5 = 3,675 |
//! | bar pair | a mirrored pair of bars | 1, 1 | 2 x 28 x 7 = 392 |
//! | centre and sides | a centred band (half-height hc), a mirrored pair outside it (g >= hc) | centre w in {0.5, 1, 2, 3, 4}, sides -1 | 2 x 56 x 49 x 5 = 27,440 |
//! | two pairs | an inner mirrored pair, an outer mirrored pair outside it | inner w in {0.5, 1, 2}, outer -1 | 2 x 126 x 49 x 3 = 37,044 |
//!
//! 68,551 candidates in all. The F-score of a feature x on classes + and - is
//! `((m+ - m)^2 + (m- - m)^2) / (s+^2 + s-^2)` with the class means m+, m-, the overall mean m
//! and the unbiased class variances s+^2, s-^2 (infinite when the classes are separated with no
//! spread, 0 for a constant feature). Candidates are taken best first (ties by enumeration order);
//! one whose Pearson correlation with an already kept feature has |r| > 0.98 is skipped
//! (correlations on at most 4,096 evenly spaced rows). Everything is deterministic.

use rayon::prelude::*;

use crate::defs::{FeatureDef, NamedFeature, Region};
use crate::extract::load_window;
use crate::{FeatureError, Result, WINDOW};

/// Settings of a generation run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerateConfig {
    /// How many HAFs to keep (default 302, as haf_grasping).
    pub count: usize,
    /// Skip a candidate whose |correlation| with a kept one exceeds this (default 0.98).
    pub max_abs_corr: f64,
    /// Rows used for correlations (evenly spaced; default 4096).
    pub corr_rows: usize,
}

impl Default for GenerateConfig {
    fn default() -> Self {
        GenerateConfig {
            count: 302,
            max_abs_corr: 0.98,
            corr_rows: 4096,
        }
    }
}

/// The result of [`generate_hafs`].
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    /// The kept HAFs, best first, named `haf_001`, `haf_002`, ...
    pub features: Vec<NamedFeature>,
    /// F-score of each kept HAF.
    pub fscores: Vec<f64>,
    /// Number of candidates ranked.
    pub n_candidates: usize,
    /// Candidates skipped as near-duplicates before the count was reached.
    pub n_skipped_correlated: usize,
}

const CENTRE: u8 = 7;

fn centred(h: u8) -> (u8, u8) {
    (CENTRE - h, CENTRE - 1 + h)
}

fn pair(g: u8, t: u8) -> [(u8, u8); 2] {
    [
        (CENTRE - g - t, CENTRE - 1 - g),
        (CENTRE + g, CENTRE - 1 + g + t),
    ]
}

fn rect(rows: (u8, u8), cols: (u8, u8), w: f64, transpose: bool) -> Region {
    if transpose {
        Region::new(cols.0, cols.1, rows.0, rows.1, w)
    } else {
        Region::new(rows.0, rows.1, cols.0, cols.1, w)
    }
}

/// Every candidate HAF (its regions), in a fixed order (see the module documentation).
pub fn candidates() -> Vec<Vec<Region>> {
    let mut out = Vec::with_capacity(70_000);
    // Centre-surround (symmetric in both axes; one orientation).
    for hr in 1..=7u8 {
        for hc in 1..=7u8 {
            for big_r in hr..=7u8 {
                for big_c in hc..=7u8 {
                    if big_r == hr && big_c == hc {
                        continue;
                    }
                    for w in [1.0, 1.5, 2.0, 3.0, 4.0] {
                        out.push(vec![
                            rect(centred(hr), centred(hc), w, false),
                            rect(centred(big_r), centred(big_c), -1.0, false),
                        ]);
                    }
                }
            }
        }
    }
    for transpose in [false, true] {
        // Bar pairs.
        for g in 0..=6u8 {
            for t in 1..=7 - g {
                for e in 1..=7u8 {
                    let [a, b] = pair(g, t);
                    out.push(vec![
                        rect(a, centred(e), 1.0, transpose),
                        rect(b, centred(e), 1.0, transpose),
                    ]);
                }
            }
        }
        // Centre band and side pair.
        for hc in 1..=6u8 {
            for g in hc..=6u8 {
                for t in 1..=7 - g {
                    for e1 in 1..=7u8 {
                        for e2 in 1..=7u8 {
                            for w in [0.5, 1.0, 2.0, 3.0, 4.0] {
                                let [a, b] = pair(g, t);
                                out.push(vec![
                                    rect(centred(hc), centred(e1), w, transpose),
                                    rect(a, centred(e2), -1.0, transpose),
                                    rect(b, centred(e2), -1.0, transpose),
                                ]);
                            }
                        }
                    }
                }
            }
        }
        // Two pairs: 0 <= g1 < g1 + t1 <= g2 < g2 + t2 <= 7.
        for g1 in 0..=6u8 {
            for t1 in 1..=7 - g1 {
                for g2 in g1 + t1..=6u8 {
                    for t2 in 1..=7 - g2 {
                        for e1 in 1..=7u8 {
                            for e2 in 1..=7u8 {
                                for w in [0.5, 1.0, 2.0] {
                                    let [a, b] = pair(g1, t1);
                                    let [c, d] = pair(g2, t2);
                                    out.push(vec![
                                        rect(a, centred(e1), w, transpose),
                                        rect(b, centred(e1), w, transpose),
                                        rect(c, centred(e2), -1.0, transpose),
                                        rect(d, centred(e2), -1.0, transpose),
                                    ]);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// The 21 SHAF strips: three equal 2-column strips, the middle one on the centre columns 6..=7,
/// the others at gap g in {0, 1, 2} columns on either side (columns `4-g..=5-g` and
/// `8+g..=9+g`), all over the centred rows `7-h..=6+h`, h = 1..7; weights 1. Named
/// `shaf_01`..`shaf_21`.
pub fn shaf_strips() -> Vec<NamedFeature> {
    let mut out = Vec::with_capacity(21);
    for g in 0..=2u8 {
        for h in 1..=7u8 {
            let rows = centred(h);
            let regions = [
                Region::new(rows.0, rows.1, 4 - g, 5 - g, 1.0),
                Region::new(rows.0, rows.1, 6, 7, 1.0),
                Region::new(rows.0, rows.1, 8 + g, 9 + g, 1.0),
            ];
            out.push(NamedFeature {
                name: format!("shaf_{:02}", out.len() + 1),
                def: FeatureDef::Shaf { regions },
            });
        }
    }
    out
}

/// The F-score of one feature (Chen & Lin 2006); see the module documentation.
pub fn fscore(values: &[f64], labels: &[i8]) -> f64 {
    let mut st = Stats::default();
    let shift = values.first().copied().unwrap_or(0.0);
    for (&v, &l) in values.iter().zip(labels) {
        st.add(v - shift, l);
    }
    st.fscore()
}

#[derive(Debug, Clone, Copy, Default)]
struct Stats {
    n: [f64; 2],
    s: [f64; 2],
    ss: [f64; 2],
}

impl Stats {
    #[inline]
    fn add(&mut self, v: f64, label: i8) {
        let k = usize::from(label > 0);
        self.n[k] += 1.0;
        self.s[k] += v;
        self.ss[k] += v * v;
    }

    fn fscore(&self) -> f64 {
        let [nn, np] = self.n;
        if nn < 2.0 || np < 2.0 {
            return 0.0;
        }
        let mean = (self.s[0] + self.s[1]) / (nn + np);
        let (mn, mp) = (self.s[0] / nn, self.s[1] / np);
        let var_n = ((self.ss[0] - nn * mn * mn) / (nn - 1.0)).max(0.0);
        let var_p = ((self.ss[1] - np * mp * mp) / (np - 1.0)).max(0.0);
        let num = (mp - mean).powi(2) + (mn - mean).powi(2);
        let den = var_n + var_p;
        if den > 0.0 {
            num / den
        } else if num > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// Summed-area tables of the centred windows, structure of arrays: `t[c * n + g]`.
struct Tables {
    n: usize,
    t: Vec<f64>,
}

const P: usize = WINDOW + 1;

impl Tables {
    fn new(rows: usize, cols: usize, grids: &[f32]) -> Tables {
        let per = rows * cols;
        let n = grids.len() / per;
        let (top, left) = ((rows - WINDOW) / 2, (cols - WINDOW) / 2);
        let mut t = vec![0.0; P * P * n];
        let mut cells = [0.0f64; 256];
        for g in 0..n {
            load_window(&grids[g * per..(g + 1) * per], cols, top, left, &mut cells);
            let mut local = [0.0f64; P * P];
            for a in 0..WINDOW {
                let mut row_sum = 0.0;
                for b in 0..WINDOW {
                    row_sum += cells[a * WINDOW + b];
                    local[(a + 1) * P + b + 1] = local[a * P + b + 1] + row_sum;
                }
            }
            for (c, &v) in local.iter().enumerate() {
                t[c * n + g] = v;
            }
        }
        Tables { n, t }
    }

    /// Values of `regions` on grids `lo..hi`, into `out` (`hi - lo` long).
    fn eval(&self, regions: &[Region], lo: usize, hi: usize, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for r in regions {
            let (x1, x2, y1, y2) = (r.x1 as usize, r.x2 as usize, r.y1 as usize, r.y2 as usize);
            let col = |c: usize| &self.t[c * self.n + lo..c * self.n + hi];
            let a = col((x2 + 1) * P + y2 + 1);
            let b = col(x1 * P + y2 + 1);
            let c = col((x2 + 1) * P + y1);
            let d = col(x1 * P + y1);
            let w = r.weight;
            for k in 0..out.len() {
                out[k] += w * (a[k] - b[k] - c[k] + d[k]);
            }
        }
    }
}

/// Ranks [`candidates`] by F-score on the centred windows of `grids` (row-major `rows x cols`
/// each, labels +1/-1) and keeps the best `cfg.count` that are not near-duplicates.
pub fn generate_hafs(
    rows: usize,
    cols: usize,
    grids: &[f32],
    labels: &[i8],
    cfg: &GenerateConfig,
) -> Result<Generated> {
    if rows < WINDOW || cols < WINDOW {
        return Err(FeatureError::Generate(format!(
            "grids of {rows} x {cols} cells are smaller than the {WINDOW} x {WINDOW} window"
        )));
    }
    let per = rows * cols;
    if grids.len() != labels.len() * per {
        return Err(FeatureError::Generate(format!(
            "{} heights for {} labelled {rows} x {cols} grids",
            grids.len(),
            labels.len()
        )));
    }
    let n_pos = labels.iter().filter(|&&l| l > 0).count();
    let n_neg = labels.len() - n_pos;
    if n_pos < 2 || n_neg < 2 {
        return Err(FeatureError::Generate(format!(
            "ranking needs at least 2 grids of each class; the data has {n_pos} positive and \
             {n_neg} negative"
        )));
    }
    let tables = Tables::new(rows, cols, grids);
    let n = tables.n;
    let cands = candidates();

    const BLOCK: usize = 512;
    let scores: Vec<f64> = cands
        .par_chunks(64)
        .flat_map_iter(|chunk| {
            let mut buf = vec![0.0; BLOCK.min(n)];
            let mut stats = vec![Stats::default(); chunk.len()];
            let mut shifts = vec![0.0; chunk.len()];
            let mut lo = 0;
            while lo < n {
                let hi = (lo + BLOCK).min(n);
                let out = &mut buf[..hi - lo];
                for (k, regions) in chunk.iter().enumerate() {
                    tables.eval(regions, lo, hi, out);
                    if lo == 0 {
                        shifts[k] = out[0];
                    }
                    let st = &mut stats[k];
                    for (v, &l) in out.iter().zip(&labels[lo..hi]) {
                        st.add(v - shifts[k], l);
                    }
                }
                lo = hi;
            }
            stats.into_iter().map(|s| s.fscore()).collect::<Vec<_>>()
        })
        .collect();

    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));

    // Rows for correlations.
    let m = cfg.corr_rows.clamp(2, n.max(2)).min(n);
    let sample: Vec<usize> = (0..m).map(|k| k * n / m).collect();
    let mut kept: Vec<usize> = Vec::new();
    let mut kept_z: Vec<Vec<f64>> = Vec::new();
    let mut skipped = 0usize;
    let mut full = vec![0.0; n];
    for &ci in &order {
        if kept.len() >= cfg.count {
            break;
        }
        let s = scores[ci];
        if s.is_nan() || s <= 0.0 {
            break;
        }
        tables.eval(&cands[ci], 0, n, &mut full);
        let mut z: Vec<f64> = sample.iter().map(|&g| full[g]).collect();
        let mean = z.iter().sum::<f64>() / m as f64;
        z.iter_mut().for_each(|v| *v -= mean);
        let norm = z.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= 1e-12 * (1.0 + mean.abs()) {
            skipped += 1;
            continue;
        }
        z.iter_mut().for_each(|v| *v /= norm);
        let dup = kept_z.iter().any(|k| {
            let r: f64 = k.iter().zip(&z).map(|(a, b)| a * b).sum();
            r.abs() > cfg.max_abs_corr
        });
        if dup {
            skipped += 1;
            continue;
        }
        kept.push(ci);
        kept_z.push(z);
    }
    let width = cfg.count.max(kept.len()).to_string().len().max(3);
    let features = kept
        .iter()
        .enumerate()
        .map(|(k, &ci)| NamedFeature {
            name: format!("haf_{:0width$}", k + 1),
            def: FeatureDef::Haf {
                regions: cands[ci].clone(),
            },
        })
        .collect();
    Ok(Generated {
        features,
        fscores: kept.iter().map(|&ci| scores[ci]).collect(),
        n_candidates: cands.len(),
        n_skipped_correlated: skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_are_valid_symmetric_and_counted() {
        let c = candidates();
        assert_eq!(c.len(), 3675 + 392 + 27440 + 37044);
        for regions in &c {
            let def = FeatureDef::Haf {
                regions: regions.clone(),
            };
            def.check().unwrap();
            // Mirror symmetry about both centre lines: the multiset of regions maps onto itself.
            let mirror =
                |r: &Region| Region::new(13 - r.x2, 13 - r.x1, 13 - r.y2, 13 - r.y1, r.weight);
            for r in regions {
                assert!(regions.contains(&mirror(r)), "{regions:?}");
            }
        }
        let s = shaf_strips();
        assert_eq!(s.len(), 21);
        for f in &s {
            f.def.check().unwrap();
            f.def.check_shaf_shape().unwrap();
        }
    }

    #[test]
    fn fscore_by_hand() {
        // + : 1, 3 (mean 2, var 2); - : 0, 0 (mean 0, var 0); overall mean 1.
        // F = ((2-1)^2 + (0-1)^2) / (2 + 0) = 1.
        assert_eq!(fscore(&[1.0, 3.0, 0.0, 0.0], &[1, 1, -1, -1]), 1.0);
        assert_eq!(
            fscore(&[1.0, 1.0, 0.0, 0.0], &[1, 1, -1, -1]),
            f64::INFINITY
        );
        assert_eq!(fscore(&[5.0; 4], &[1, 1, -1, -1]), 0.0);
    }
}
