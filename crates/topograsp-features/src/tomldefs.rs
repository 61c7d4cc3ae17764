//! The project's own definition format: TOML, one `[[feature]]` table per attribute, any of the
//! five families, in output order.
//!
//! ```toml
//! version = 1
//! description = "optional free text"
//!
//! [[feature]]
//! name = "haf_001"
//! kind = "haf"                       # haf | shaf | cf | dicf | bcf
//! regions = [                        # haf: 1 to 4; shaf: exactly 3 (first, middle, last)
//!   { rows = [5, 8], cols = [0, 4], weight = -1.0 },   # rows x1..=x2, columns y1..=y2
//!   { rows = [5, 8], cols = [5, 8], weight = 2.0 },
//! ]
//!
//! [[feature]]
//! name = "cf_r3"
//! kind = "cf"
//! radius = 3                         # cf, bcf: 0..=6; dicf: 1..=6
//! ```
//!
//! Every entry is validated on load; an error names the file and the line of the entry.

use serde::Deserialize;

use crate::defs::{check_name, FeatureDef, NamedFeature, Region};
use crate::{Family, FeatureError, Result};

/// The format version this code reads and writes.
pub const FORMAT_VERSION: i64 = 1;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    version: Option<i64>,
    #[allow(dead_code)]
    description: Option<String>,
    #[serde(default)]
    feature: Vec<toml::Spanned<RawFeature>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFeature {
    name: String,
    kind: String,
    regions: Option<Vec<RawRegion>>,
    radius: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegion {
    rows: [i64; 2],
    cols: [i64; 2],
    weight: f64,
}

fn line_of(text: &str, byte: usize) -> usize {
    text.as_bytes()[..byte.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Parses a definition text in the TOML format. `origin` names the file in errors. (The
/// haf_grasping mode's dropping of a 4th HAF region happens when the set is compiled.)
pub fn parse_toml_defs(text: &str, origin: &str) -> Result<Vec<NamedFeature>> {
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let place = match e.span() {
            Some(span) => format!("{origin}:{}", line_of(text, span.start)),
            None => origin.to_string(),
        };
        FeatureError::def(
            place,
            format!("not a valid definition file: {}", e.message()),
        )
    })?;
    match raw.version {
        Some(FORMAT_VERSION) => {}
        Some(v) => {
            return Err(FeatureError::def(
                origin,
                format!("version {v} is not supported (expected version = {FORMAT_VERSION})"),
            ))
        }
        None => {
            return Err(FeatureError::def(
                origin,
                format!("missing `version = {FORMAT_VERSION}`"),
            ))
        }
    }
    if raw.feature.is_empty() {
        return Err(FeatureError::def(
            origin,
            "no [[feature]] entries (expected at least one)",
        ));
    }
    let mut out = Vec::with_capacity(raw.feature.len());
    for (k, spanned) in raw.feature.into_iter().enumerate() {
        let line = line_of(text, spanned.span().start);
        let place = format!("{origin}:{line}");
        let f = spanned.into_inner();
        let wrap = |m: String| {
            FeatureError::def(
                place.clone(),
                format!("feature {} ({:?}): {m}", k + 1, f.name),
            )
        };
        check_name(&f.name).map_err(wrap)?;
        let family = Family::from_name(&f.kind).ok_or_else(|| {
            wrap(format!(
                "kind {:?} is unknown (expected haf, shaf, cf, dicf or bcf)",
                f.kind
            ))
        })?;
        let def = match family {
            Family::Haf | Family::Shaf => {
                if f.radius.is_some() {
                    return Err(wrap(format!("a {} has regions, not a radius", f.kind)));
                }
                let raw_regions = f
                    .regions
                    .as_ref()
                    .ok_or_else(|| wrap("missing `regions`".to_string()))?;
                let mut regions = Vec::with_capacity(raw_regions.len());
                for (r, g) in raw_regions.iter().enumerate() {
                    let v = [g.rows[0], g.rows[1], g.cols[0], g.cols[1]];
                    if v.iter().any(|&x| !(0..=255).contains(&x)) {
                        return Err(wrap(format!(
                            "region {}: index out of the 14 x 14 window (rows {:?}, cols {:?}; \
                             expected 0..=13)",
                            r + 1,
                            g.rows,
                            g.cols
                        )));
                    }
                    regions.push(Region::new(
                        v[0] as u8, v[1] as u8, v[2] as u8, v[3] as u8, g.weight,
                    ));
                }
                if family == Family::Haf {
                    FeatureDef::Haf { regions }
                } else {
                    if regions.len() != 3 {
                        return Err(wrap(format!(
                            "a SHAF has exactly 3 regions (first, middle, last), this one has {}",
                            regions.len()
                        )));
                    }
                    FeatureDef::Shaf {
                        regions: [regions[0], regions[1], regions[2]],
                    }
                }
            }
            _ => {
                if f.regions.is_some() {
                    return Err(wrap(format!("a {} has a radius, not regions", f.kind)));
                }
                let r = f
                    .radius
                    .ok_or_else(|| wrap("missing `radius`".to_string()))?;
                let range = family.radii().expect("circle family");
                if !(*range.start() as i64..=*range.end() as i64).contains(&r) {
                    return Err(wrap(format!(
                        "{} radius {r} is out of range (expected {}..={})",
                        f.kind,
                        range.start(),
                        range.end()
                    )));
                }
                let radius = r as u8;
                match family {
                    Family::Cf => FeatureDef::Cf { radius },
                    Family::Dicf => FeatureDef::Dicf { radius },
                    _ => FeatureDef::Bcf { radius },
                }
            }
        };
        def.check().map_err(wrap)?;
        def.check_shaf_shape().map_err(wrap)?;
        out.push(NamedFeature { name: f.name, def });
    }
    Ok(out)
}

fn fmt_weight(w: f64) -> String {
    // Shortest text that reads back to the same f64, always with a decimal point for TOML floats.
    let s = format!("{w:?}");
    if s.contains(['.', 'e', 'E']) || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// Writes features in the TOML format, with `description` (may be empty) as a comment and field.
pub fn to_toml(features: &[NamedFeature], description: &str) -> String {
    let mut s = String::new();
    s.push_str("# topograsp feature definitions (format: docs/features.md)\n");
    s.push_str(&format!("version = {FORMAT_VERSION}\n"));
    if !description.is_empty() {
        s.push_str(&format!(
            "description = {}\n",
            serde_json::to_string(description).expect("a string serialises")
        ));
    }
    for f in features {
        s.push_str("\n[[feature]]\n");
        s.push_str(&format!("name = {:?}\n", f.name));
        s.push_str(&format!("kind = \"{}\"\n", f.def.family().name()));
        let regions: &[Region] = match &f.def {
            FeatureDef::Haf { regions } => regions,
            FeatureDef::Shaf { regions } => regions,
            FeatureDef::Cf { radius }
            | FeatureDef::Dicf { radius }
            | FeatureDef::Bcf { radius } => {
                s.push_str(&format!("radius = {radius}\n"));
                continue;
            }
        };
        s.push_str("regions = [\n");
        for g in regions {
            s.push_str(&format!(
                "  {{ rows = [{}, {}], cols = [{}, {}], weight = {} }},\n",
                g.x1,
                g.x2,
                g.y1,
                g.y2,
                fmt_weight(g.weight)
            ));
        }
        s.push_str("]\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defs::circle_family;

    #[test]
    fn round_trip_and_line_numbers_in_errors() {
        let mut feats = vec![NamedFeature {
            name: "h1".into(),
            def: FeatureDef::Haf {
                regions: vec![Region::new(5, 8, 0, 4, -1.0), Region::new(5, 8, 5, 8, 0.1)],
            },
        }];
        feats.push(NamedFeature {
            name: "s1".into(),
            def: FeatureDef::Shaf {
                regions: [
                    Region::new(2, 11, 4, 5, 1.0),
                    Region::new(2, 11, 6, 7, 1.0),
                    Region::new(2, 11, 8, 9, 1.0),
                ],
            },
        });
        feats.extend(circle_family(Family::Dicf));
        let text = to_toml(&feats, "test \"set\"");
        assert_eq!(parse_toml_defs(&text, "t.toml").unwrap(), feats);

        let bad = text.replace(
            "rows = [2, 11], cols = [8, 9]",
            "rows = [2, 11], cols = [8, 10]",
        );
        let e = parse_toml_defs(&bad, "t.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.toml:13: feature 2 (\"s1\"): SHAF regions must be of equal size: region 1 is \
             10 x 2 cells, region 3 is 10 x 3"
        );
        let bad = text.replace("radius = 6", "radius = 7");
        let e = parse_toml_defs(&bad, "t.toml").unwrap_err().to_string();
        assert!(
            e.ends_with("dicf radius 7 is out of range (expected 1..=6)"),
            "{e}"
        );
        assert!(e.starts_with("t.toml:"), "{e}");
        let bad = text.replace("cols = [0, 4]", "cols = [0, 14]");
        let e = parse_toml_defs(&bad, "t.toml").unwrap_err().to_string();
        assert!(e.starts_with("t.toml:5: feature 1 (\"h1\"): region 1: region rows 5..8 columns 0..14 lies outside"), "{e}");
        let e = parse_toml_defs("version = 1\n[[feature]]\nname = 3\n", "u.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("u.toml:3: not a valid definition file"),
            "{e}"
        );
    }
}
