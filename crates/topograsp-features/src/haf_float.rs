//! HAF and SHAF in haf_grasping's own `f32` arithmetic, for `--haf-grasping-compat` in the
//! planner.
//!
//! topograsp's extraction ([`crate::extract`]) builds an exact local table per window and sums
//! in `f64`. haf_grasping's `CIntImage_to_Featurevec::calc_featurevalue` instead reads a
//! 15 x 15 slice of the whole grid's `float` integral image
//! ([`topograsp_grid::haf::HafIntegralImage`]) and computes, per feature, all in `f32`:
//!
//! * a region's sum `((s[x2+1][y2+1] - s[x1][y2+1]) - s[x2+1][y1]) + s[x1][y1]`, times its
//!   weight (the definition file's text read by `atof`, then held as `float`);
//! * a region is skipped when its weight is 0, `x2 < x1`, `y2 < y1` or `x2 = y2 = 0`;
//! * HAF: `v = 0; v += w * sum` over its first three regions (the 4th region's weight is never
//!   stored there, see [`crate::fischinger`]);
//! * SHAF: `r[k] = w * sum` (0 for a skipped region), then `min(r1 - r0, r1 - r2)` when
//!   `r1 > r0 && r1 > r2`, else -1.
//!
//! The program works on feature sets read in haf_grasping compatibility mode
//! ([`FeatureSet::haf_grasping_compat`]) that hold only HAF and SHAF features: haf_grasping has
//! no other family.

use rayon::prelude::*;
use topograsp_grid::haf::HafIntegralImage;

use crate::defs::{FeatureDef, Region};
use crate::{FeatureError, FeatureSet, Result, WINDOW};

#[derive(Debug, Clone, Copy)]
enum Op {
    /// Terms `start..end` summed.
    Haf { start: u32, end: u32 },
    /// Terms `start..start + 3`: first, middle, last.
    Shaf { start: u32 },
}

/// A weighted rectangle; `rect == SKIPPED` contributes 0 (a skipped SHAF region).
#[derive(Debug, Clone, Copy)]
struct Term {
    rect: u32,
    weight: f32,
}

const SKIPPED: u32 = u32::MAX;

/// A feature set compiled for haf_grasping's `f32` evaluation on an integral image of a given
/// stride.
#[derive(Debug, Clone)]
pub struct HafFloatProgram {
    ops: Vec<Op>,
    /// Unique rectangles: offsets from the window's top-left table entry of
    /// `s[x2+1][y2+1]`, `s[x1][y2+1]`, `s[x2+1][y1]`, `s[x1][y1]`.
    rects: Vec<[u32; 4]>,
    terms: Vec<Term>,
    stride: usize,
}

/// Features of the windows a mask kept, as `f32`: row `k` of `data` is window `windows[k]`
/// (`top * n_left + left`), in increasing order.
#[derive(Debug, Clone, PartialEq)]
pub struct HafFloatFeatures {
    /// Kept windows (`top * n_left + left`), increasing.
    pub windows: Vec<usize>,
    /// Features per window.
    pub n_features: usize,
    /// `windows.len() * n_features` values, row-major.
    pub data: Vec<f32>,
}

/// haf_grasping's skip rule for a region.
fn skipped(r: &Region, w: f32) -> bool {
    w == 0.0 || r.x2 < r.x1 || r.y2 < r.y1 || (r.x2 == 0 && r.y2 == 0)
}

impl HafFloatProgram {
    /// Compiles `set` for integral images of `stride` columns (grid columns + 1). Errors when
    /// the set was not read in haf_grasping compatibility mode or holds a family other than
    /// HAF and SHAF.
    pub fn compile(set: &FeatureSet, stride: usize) -> Result<Self> {
        let spec_err = |message: String| FeatureError::Spec {
            spec: set.spec().into(),
            message,
        };
        if !set.haf_grasping_compat() {
            return Err(spec_err(
                "haf_grasping's arithmetic needs the features read in haf_grasping \
                 compatibility mode"
                    .into(),
            ));
        }
        let mut ops = Vec::with_capacity(set.len());
        let mut rects: Vec<[u32; 4]> = Vec::new();
        let mut index: std::collections::HashMap<[u32; 4], u32> = Default::default();
        let mut terms = Vec::new();
        let mut term = |r: &Region| -> Term {
            let weight = r.weight as f32;
            if skipped(r, weight) {
                return Term {
                    rect: SKIPPED,
                    weight,
                };
            }
            let (x1, x2, y1, y2) = (r.x1 as usize, r.x2 as usize, r.y1 as usize, r.y2 as usize);
            let c = [
                (x2 + 1) * stride + y2 + 1,
                x1 * stride + y2 + 1,
                (x2 + 1) * stride + y1,
                x1 * stride + y1,
            ]
            .map(|v| v as u32);
            let k = *index.entry(c).or_insert_with(|| {
                rects.push(c);
                (rects.len() - 1) as u32
            });
            Term { rect: k, weight }
        };
        for f in set.features() {
            let op = match &f.def {
                FeatureDef::Haf { regions } => {
                    let start = terms.len() as u32;
                    for r in regions.iter().take(3) {
                        let t = term(r);
                        if t.rect != SKIPPED {
                            terms.push(t);
                        }
                    }
                    Op::Haf {
                        start,
                        end: terms.len() as u32,
                    }
                }
                FeatureDef::Shaf { regions } => {
                    let start = terms.len() as u32;
                    for r in regions {
                        terms.push(term(r));
                    }
                    Op::Shaf { start }
                }
                other => {
                    return Err(spec_err(format!(
                        "{}: haf_grasping computes only HAF and SHAF features, not {}",
                        f.name,
                        other.family().name()
                    )))
                }
            };
            ops.push(op);
        }
        Ok(HafFloatProgram {
            ops,
            rects,
            terms,
            stride,
        })
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Always false for a compiled set (a set has at least one feature).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Evaluates the window whose top-left cell is (`top`, `left`) of the grid behind `ii`
    /// into `out` (`out.len()` = features). `rect_sums` is working memory. Panics when the
    /// table's stride differs from the compiled one or the window does not fit.
    pub fn eval(
        &self,
        ii: &HafIntegralImage,
        top: usize,
        left: usize,
        rect_sums: &mut Vec<f32>,
        out: &mut [f32],
    ) {
        assert_eq!(ii.stride(), self.stride, "integral image stride");
        assert!(
            top + WINDOW <= ii.rows && left + WINDOW <= ii.cols,
            "window at ({top}, {left}) does not fit a {} x {} grid",
            ii.rows,
            ii.cols
        );
        assert_eq!(out.len(), self.ops.len(), "output row length");
        let s = &ii.sums[top * self.stride + left..];
        rect_sums.clear();
        rect_sums.extend(
            self.rects
                .iter()
                .map(|c| s[c[0] as usize] - s[c[1] as usize] - s[c[2] as usize] + s[c[3] as usize]),
        );
        let value = |t: &Term| {
            if t.rect == SKIPPED {
                0.0
            } else {
                t.weight * rect_sums[t.rect as usize]
            }
        };
        for (o, op) in out.iter_mut().zip(&self.ops) {
            *o = match *op {
                Op::Haf { start, end } => {
                    let mut v = 0.0f32;
                    for t in &self.terms[start as usize..end as usize] {
                        v += value(t);
                    }
                    v
                }
                Op::Shaf { start } => {
                    let t = &self.terms[start as usize..start as usize + 3];
                    let (r0, r1, r2) = (value(&t[0]), value(&t[1]), value(&t[2]));
                    if r1 > r0 && r1 > r2 {
                        // std::min(a, b) = (b < a) ? b : a
                        let (a, b) = (r1 - r0, r1 - r2);
                        if b < a {
                            b
                        } else {
                            a
                        }
                    } else {
                        -1.0
                    }
                }
            };
        }
    }

    /// Features of the windows of the grid behind `ii` where `keep[top * n_left + left]` is
    /// true (`n_left = cols - 13`), in parallel.
    pub fn extract_masked(&self, ii: &HafIntegralImage, keep: &[bool]) -> Result<HafFloatFeatures> {
        if ii.rows < WINDOW || ii.cols < WINDOW || ii.stride() != self.stride {
            return Err(FeatureError::Shape(format!(
                "a {} x {} integral image does not fit this program (stride {}, windows of \
                 {WINDOW} x {WINDOW})",
                ii.rows, ii.cols, self.stride
            )));
        }
        let (n_top, n_left) = (ii.rows - WINDOW + 1, ii.cols - WINDOW + 1);
        if keep.len() != n_top * n_left {
            return Err(FeatureError::Shape(format!(
                "the window mask has {} entries, expected {n_top} x {n_left} = {}",
                keep.len(),
                n_top * n_left
            )));
        }
        let windows: Vec<usize> = (0..keep.len()).filter(|&k| keep[k]).collect();
        let nf = self.len();
        let mut data = vec![0f32; windows.len() * nf];
        const BLOCK: usize = 64;
        data.par_chunks_mut(BLOCK * nf)
            .zip(windows.par_chunks(BLOCK))
            .for_each(|(rows, ws)| {
                let mut buf = Vec::with_capacity(self.rects.len());
                for (out, &w) in rows.chunks_exact_mut(nf).zip(ws) {
                    self.eval(ii, w / n_left, w % n_left, &mut buf, out);
                }
            });
        Ok(HafFloatFeatures {
            windows,
            n_features: nf,
            data,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defs::NamedFeature;
    use topograsp_grid::HeightGrid;

    fn set(features: Vec<NamedFeature>) -> FeatureSet {
        FeatureSet::new("test", features, true).unwrap()
    }

    /// haf_grasping's SHAF on a window, written out plainly from the f32 table.
    fn shaf_by_hand(ii: &HafIntegralImage, top: usize, left: usize, regs: [Region; 3]) -> f32 {
        let w = ii.stride();
        let m = |i: usize, j: usize| ii.sums[(top + i) * w + left + j];
        let r: Vec<f32> = regs
            .iter()
            .map(|g| {
                let (x1, x2, y1, y2) = (g.x1 as usize, g.x2 as usize, g.y1 as usize, g.y2 as usize);
                let sum = m(x2 + 1, y2 + 1) - m(x1, y2 + 1) - m(x2 + 1, y1) + m(x1, y1);
                g.weight as f32 * sum
            })
            .collect();
        if r[1] > r[0] && r[1] > r[2] {
            (r[1] - r[0]).min(r[1] - r[2])
        } else {
            -1.0
        }
    }

    #[test]
    fn a_flat_region_s_shaf_is_haf_grasping_s_float_value_not_minus_one() {
        // An empty table after the 0.15 m lift: every cell 0.15. Three equal 4 x 14 strips of
        // a window: exactly equal sums, so topograsp's exact SHAF (strict) is -1; haf_grasping's
        // float table makes the middle strip larger by rounding.
        let regs = [
            Region::new(1, 4, 0, 13, 1.0),
            Region::new(5, 8, 0, 13, 1.0),
            Region::new(9, 12, 0, 13, 1.0),
        ];
        let s = set(vec![NamedFeature {
            name: "shaf1".into(),
            def: FeatureDef::Shaf { regions: regs },
        }]);
        let mut g = HeightGrid::zeros(56, 56, 0.01);
        g.cells.fill(0.15);
        let exact = {
            let mut out = [0.0];
            s.extract_grid_window(&g, 21, 21, &mut out).unwrap();
            out[0]
        };
        assert_eq!(exact, -1.0);
        let ii = HafIntegralImage::new(&g);
        let p = HafFloatProgram::compile(&s, ii.stride()).unwrap();
        let mut out = [0f32];
        p.eval(&ii, 21, 21, &mut Vec::new(), &mut out);
        let by_hand = shaf_by_hand(&ii, 21, 21, regs);
        assert_eq!(out[0], by_hand);
        assert!(out[0] > 0.0 && out[0] < 1e-5, "{}", out[0]);
        // Over all windows of the grid the program agrees with the plain computation.
        for top in 0..43 {
            for left in 0..43 {
                p.eval(&ii, top, left, &mut Vec::new(), &mut out);
                assert_eq!(
                    out[0],
                    shaf_by_hand(&ii, top, left, regs),
                    "({top}, {left})"
                );
            }
        }
    }

    #[test]
    fn haf_sums_regions_in_float_and_skips_by_haf_grasping_s_rule() {
        let mut g = HeightGrid::zeros(20, 20, 0.01);
        for (k, c) in g.cells.iter_mut().enumerate() {
            *c = 0.1 + ((k * 37) % 11) as f32 * 0.013;
        }
        let ii = HafIntegralImage::new(&g);
        let regions = vec![
            Region::new(2, 5, 3, 9, -1.5),
            Region::new(0, 0, 0, 0, 7.0), // x2 = y2 = 0: skipped by haf_grasping
            Region::new(6, 13, 0, 13, 0.25),
            Region::new(1, 1, 1, 1, 3.0), // a 4th region: never counts in haf_grasping
        ];
        let s = set(vec![NamedFeature {
            name: "haf1".into(),
            def: FeatureDef::Haf {
                regions: regions.clone(),
            },
        }]);
        let p = HafFloatProgram::compile(&s, ii.stride()).unwrap();
        let (top, left) = (3, 4);
        let mut out = [0f32];
        p.eval(&ii, top, left, &mut Vec::new(), &mut out);
        let w = ii.stride();
        let m = |i: usize, j: usize| ii.sums[(top + i) * w + left + j];
        let sum = |g: &Region| {
            let (x1, x2, y1, y2) = (g.x1 as usize, g.x2 as usize, g.y1 as usize, g.y2 as usize);
            m(x2 + 1, y2 + 1) - m(x1, y2 + 1) - m(x2 + 1, y1) + m(x1, y1)
        };
        let mut want = 0f32;
        want += -1.5f32 * sum(&regions[0]);
        want += 0.25f32 * sum(&regions[2]);
        assert_eq!(out[0], want);
        // Close to the exact f64 value of the two regions that count.
        let counting = set(vec![NamedFeature {
            name: "haf1".into(),
            def: FeatureDef::Haf {
                regions: vec![regions[0], regions[2]],
            },
        }]);
        let mut exact = [0.0];
        counting
            .extract_grid_window(&g, top, left, &mut exact)
            .unwrap();
        assert!((out[0] as f64 - exact[0]).abs() < 1e-5);
    }

    #[test]
    fn only_compat_sets_of_haf_and_shaf() {
        let plain = FeatureSet::new(
            "x",
            vec![NamedFeature {
                name: "h".into(),
                def: FeatureDef::Haf {
                    regions: vec![Region::new(0, 3, 0, 3, 1.0)],
                },
            }],
            false,
        )
        .unwrap();
        let e = HafFloatProgram::compile(&plain, 57)
            .unwrap_err()
            .to_string();
        assert!(e.contains("compatibility mode"), "{e}");
        let cf = crate::parse_spec(
            "cf",
            &crate::SpecOptions {
                haf_grasping_compat: true,
                ..Default::default()
            },
        )
        .unwrap();
        let e = HafFloatProgram::compile(&cf, 57).unwrap_err().to_string();
        assert_eq!(
            e,
            "feature spec \"cf\": cf_r0: haf_grasping computes only HAF and SHAF features, not cf"
        );
    }

    #[test]
    fn masked_extraction_matches_window_by_window() {
        let mut g = HeightGrid::zeros(20, 18, 0.01);
        for (k, c) in g.cells.iter_mut().enumerate() {
            *c = ((k * 7919) % 17) as f32 * 0.01;
        }
        let ii = HafIntegralImage::new(&g);
        let s = crate::parse_spec(
            "haf,shaf",
            &crate::SpecOptions {
                haf_grasping_compat: true,
                ..Default::default()
            },
        )
        .unwrap();
        let p = HafFloatProgram::compile(&s, ii.stride()).unwrap();
        let (n_top, n_left) = (7, 5);
        let keep: Vec<bool> = (0..n_top * n_left).map(|k| k % 3 != 1).collect();
        let f = p.extract_masked(&ii, &keep).unwrap();
        assert_eq!(f.windows.len(), keep.iter().filter(|&&k| k).count());
        let mut one = vec![0f32; p.len()];
        for (row, &w) in f.data.chunks_exact(p.len()).zip(&f.windows) {
            p.eval(&ii, w / n_left, w % n_left, &mut Vec::new(), &mut one);
            assert_eq!(row, &one[..]);
        }
        assert!(p.extract_masked(&ii, &keep[1..]).is_err());
    }
}
