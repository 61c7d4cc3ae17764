//! Fischinger's definition format, as haf_grasping's `Features.txt`.
//!
//! One feature per line, 20 tab-separated columns: 16 integers (`x1 x2 y1 y2` for up to 4
//! rectangular regions of the 14 x 14 window; x indexes the rows) and then the 4 region weights.
//! A region is skipped when its weight is 0, `x2 < x1`, `y2 < y1`, or `x2 = y2 = 0`. The first
//! `haf_count` lines are HAF, the rest SHAF (regions 1, 2, 3 = first, middle, last). A blank line
//! at the end is no feature. In haf_grasping compatibility mode the 4th region never counts (the
//! production code never stores its weight).

use crate::defs::{FeatureDef, NamedFeature, Region};
use crate::{FeatureError, Result, WINDOW};

/// How many leading lines haf_grasping treats as HAF (the rest of its 323 are SHAF).
pub const HAF_GRASPING_HAF_COUNT: usize = 302;

/// Parses a definition text in Fischinger's format. `origin` names the file in errors; attribute
/// names are `{stem}_haf{k}` and `{stem}_shaf{k}` (k counted from 1 within each family).
pub fn parse_fischinger(
    text: &str,
    origin: &str,
    stem: &str,
    haf_count: usize,
    compat: bool,
) -> Result<Vec<NamedFeature>> {
    let lines: Vec<&str> = text.lines().collect();
    // Trailing blank lines are no features.
    let mut n = lines.len();
    while n > 0 && lines[n - 1].trim().is_empty() {
        n -= 1;
    }
    if n == 0 {
        return Err(FeatureError::def(
            origin,
            "no feature definitions (expected lines of 20 tab-separated values)",
        ));
    }
    let mut out = Vec::with_capacity(n);
    let (mut n_haf, mut n_shaf) = (0usize, 0usize);
    for (k, line) in lines[..n].iter().enumerate() {
        let place = format!("{origin}:{}", k + 1);
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 20 {
            return Err(FeatureError::def(
                place,
                format!(
                    "{} values (expected 20 tab-separated values: 16 region indices x1 x2 y1 y2 \
                     for 4 regions, then 4 weights)",
                    fields.len()
                ),
            ));
        }
        let mut idx = [0i64; 16];
        for c in 0..16 {
            idx[c] = fields[c].parse::<i64>().map_err(|_| {
                FeatureError::def(
                    place.clone(),
                    format!(
                        "column {}: {:?} is not an integer (expected a region index)",
                        c + 1,
                        fields[c]
                    ),
                )
            })?;
        }
        let mut weights = [0f64; 4];
        for c in 0..4 {
            let f = fields[16 + c];
            weights[c] = f
                .parse::<f64>()
                .ok()
                .filter(|w| w.is_finite())
                .ok_or_else(|| {
                    FeatureError::def(
                        place.clone(),
                        format!(
                            "column {}: {f:?} is not a finite number (expected a region weight)",
                            17 + c
                        ),
                    )
                })?;
        }
        let is_haf = k < haf_count;
        // Each of the 4 regions: None when skipped.
        let mut regions: [Option<Region>; 4] = [None; 4];
        for r in 0..4 {
            let [x1, x2, y1, y2] = [idx[4 * r], idx[4 * r + 1], idx[4 * r + 2], idx[4 * r + 3]];
            let w = weights[r];
            if w == 0.0 || x2 < x1 || y2 < y1 || (x2 == 0 && y2 == 0) {
                continue;
            }
            let last = (WINDOW - 1) as i64;
            for (c, v) in [x1, x2, y1, y2].iter().enumerate() {
                if !(0..=last).contains(v) {
                    return Err(FeatureError::def(
                        place.clone(),
                        format!(
                            "column {}: region {} index {v} is outside the {WINDOW} x {WINDOW} \
                             window (expected 0..={last})",
                            4 * r + c + 1,
                            r + 1
                        ),
                    ));
                }
            }
            regions[r] = Some(Region::new(x1 as u8, x2 as u8, y1 as u8, y2 as u8, w));
        }
        if compat {
            regions[3] = None;
        }
        let def = if is_haf {
            let regions: Vec<Region> = regions.iter().flatten().copied().collect();
            if regions.is_empty() {
                return Err(FeatureError::def(
                    place,
                    "every region is skipped (weight 0, x2 < x1, y2 < y1 or x2 = y2 = 0); \
                     expected at least one region",
                ));
            }
            n_haf += 1;
            FeatureDef::Haf { regions }
        } else {
            if regions[3].is_some() {
                return Err(FeatureError::def(
                    place,
                    format!(
                        "line {} is a SHAF (after the first {haf_count} HAF lines) and must have \
                         3 regions, but region 4 has weight {}",
                        k + 1,
                        weights[3]
                    ),
                ));
            }
            // A skipped SHAF region contributes a region value of 0.
            let zero = Region::new(0, 0, 0, 0, 0.0);
            n_shaf += 1;
            FeatureDef::Shaf {
                regions: [
                    regions[0].unwrap_or(zero),
                    regions[1].unwrap_or(zero),
                    regions[2].unwrap_or(zero),
                ],
            }
        };
        let name = match def {
            FeatureDef::Haf { .. } => format!("{stem}_haf{n_haf}"),
            _ => format!("{stem}_shaf{n_shaf}"),
        };
        out.push(NamedFeature { name, def });
    }
    Ok(out)
}

/// Writes features in Fischinger's format (HAF and SHAF only; HAFs must come before SHAFs so
/// that `--haf-count` can tell them apart). Returns the text.
pub fn to_fischinger(features: &[NamedFeature]) -> std::result::Result<String, String> {
    let mut s = String::new();
    let mut seen_shaf = false;
    for f in features {
        let regions: Vec<Region> = match &f.def {
            FeatureDef::Haf { regions } if !seen_shaf => regions.clone(),
            FeatureDef::Haf { .. } => {
                return Err(format!("{}: a HAF after a SHAF cannot be written", f.name))
            }
            FeatureDef::Shaf { regions } => {
                seen_shaf = true;
                regions.to_vec()
            }
            _ => {
                return Err(format!(
                    "{}: Fischinger's format holds only HAF and SHAF",
                    f.name
                ))
            }
        };
        let mut cols: Vec<String> = Vec::with_capacity(20);
        for r in 0..4 {
            match regions.get(r) {
                Some(g) => cols.extend([g.x1, g.x2, g.y1, g.y2].iter().map(|v| v.to_string())),
                None => cols.extend(["0", "0", "0", "0"].iter().map(|v| v.to_string())),
            }
        }
        for r in 0..4 {
            cols.push(
                regions
                    .get(r)
                    .map_or("0".to_string(), |g| g.weight.to_string()),
            );
        }
        s.push_str(&cols.join("\t"));
        s.push('\n');
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skip_rules_and_errors() {
        let text = "5\t8\t0\t4\t5\t8\t3\t7\t0\t0\t0\t0\t1\t2\t1\t2\t-1\t1.5\t0\t2\n\n";
        let f = parse_fischinger(text, "a.txt", "a", 302, false).unwrap();
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].name, "a_haf1");
        match &f[0].def {
            FeatureDef::Haf { regions } => {
                assert_eq!(regions.len(), 3);
                assert_eq!(regions[0], Region::new(5, 8, 0, 4, -1.0));
                assert_eq!(regions[2], Region::new(1, 2, 1, 2, 2.0));
            }
            d => panic!("{d:?}"),
        }
        let compat = parse_fischinger(text, "a.txt", "a", 302, true).unwrap();
        match &compat[0].def {
            FeatureDef::Haf { regions } => assert_eq!(regions.len(), 2),
            d => panic!("{d:?}"),
        }
        let e = parse_fischinger("1\t2\n", "b.txt", "b", 302, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "b.txt:1: 2 values (expected 20 tab-separated values: 16 region indices x1 x2 y1 y2 \
             for 4 regions, then 4 weights)"
        );
        let bad = "0\t14\t0\t3\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t1\t0\t0\t0\n";
        let e = parse_fischinger(bad, "c.txt", "c", 302, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.txt:1: column 2: region 1 index 14 is outside the 14 x 14 window (expected 0..=13)"
        );
        let bad = "0\t1\t0\t3\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t1\tx\t0\t0\n";
        let e = parse_fischinger(bad, "c.txt", "c", 302, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.txt:1: column 18: \"x\" is not a finite number (expected a region weight)"
        );
    }

    #[test]
    fn writes_what_it_reads() {
        let text = "5\t8\t0\t4\t5\t8\t3\t7\t0\t0\t0\t0\t0\t0\t0\t0\t-1\t1.5\t0\t0\n\
                    2\t11\t4\t5\t2\t11\t6\t7\t2\t11\t8\t9\t0\t0\t0\t0\t1\t1\t1\t0\n";
        let f = parse_fischinger(text, "a", "a", 1, false).unwrap();
        assert!(matches!(f[1].def, FeatureDef::Shaf { .. }));
        assert_eq!(to_fischinger(&f).unwrap(), text);
    }
}
