//! What a feature is: the five families and their parameters.

use crate::WINDOW;

/// An axis-aligned rectangle of a 14 x 14 window with a weight: rows `x1..=x2`, columns
/// `y1..=y2` (0-based, inclusive; x indexes the window's rows, i.e. the grid's first axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// First row.
    pub x1: u8,
    /// Last row (inclusive).
    pub x2: u8,
    /// First column.
    pub y1: u8,
    /// Last column (inclusive).
    pub y2: u8,
    /// Weight of the region's height sum.
    pub weight: f64,
}

impl Region {
    /// A region; call [`Region::check`] before using it.
    pub fn new(x1: u8, x2: u8, y1: u8, y2: u8, weight: f64) -> Self {
        Region {
            x1,
            x2,
            y1,
            y2,
            weight,
        }
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        (self.x2 as usize + 1).saturating_sub(self.x1 as usize)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        (self.y2 as usize + 1).saturating_sub(self.y1 as usize)
    }

    /// Whether the two regions share a cell.
    pub fn overlaps(&self, other: &Region) -> bool {
        self.x1 <= other.x2 && other.x1 <= self.x2 && self.y1 <= other.y2 && other.y1 <= self.y2
    }

    /// Checks that the region lies inside the window with `x1 <= x2`, `y1 <= y2` and a finite
    /// weight; the message says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        let last = (WINDOW - 1) as u8;
        if self.x2 > last || self.y2 > last || self.x1 > last || self.y1 > last {
            return Err(format!(
                "region rows {}..{} columns {}..{} lies outside the {WINDOW} x {WINDOW} window \
                 (indices must be 0..={last})",
                self.x1, self.x2, self.y1, self.y2
            ));
        }
        if self.x2 < self.x1 || self.y2 < self.y1 {
            return Err(format!(
                "region rows {}..{} columns {}..{} is empty (expected first <= last)",
                self.x1, self.x2, self.y1, self.y2
            ));
        }
        if !self.weight.is_finite() {
            return Err(format!("region weight {} is not finite", self.weight));
        }
        Ok(())
    }
}

/// The feature families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Height accumulated feature: a weighted sum of up to 4 rectangle sums.
    Haf,
    /// Symmetry HAF: 3 regions, middle minus the larger neighbour, or -1.
    Shaf,
    /// Circular feature: Avg(border) - Avg(inside).
    Cf,
    /// Differential intra-circular feature: Max(inside) - Min(inside).
    Dicf,
    /// Bell-circular feature: |cos|-weighted average over the border.
    Bcf,
}

impl Family {
    /// Every family, in the order of the built-in set `all`. A new family goes here too (the
    /// test `every_family_is_registered_everywhere` names every place it must be added).
    pub const ALL: [Family; 5] = [
        Family::Haf,
        Family::Shaf,
        Family::Cf,
        Family::Dicf,
        Family::Bcf,
    ];

    /// The lower-case name used in files and specs (`haf`, `shaf`, `cf`, `dicf`, `bcf`).
    pub fn name(self) -> &'static str {
        match self {
            Family::Haf => "haf",
            Family::Shaf => "shaf",
            Family::Cf => "cf",
            Family::Dicf => "dicf",
            Family::Bcf => "bcf",
        }
    }

    /// The family called `name`.
    pub fn from_name(name: &str) -> Option<Family> {
        Some(match name {
            "haf" => Family::Haf,
            "shaf" => Family::Shaf,
            "cf" => Family::Cf,
            "dicf" => Family::Dicf,
            "bcf" => Family::Bcf,
            _ => return None,
        })
    }

    /// The radii a circle family accepts (`None` for HAF and SHAF).
    pub fn radii(self) -> Option<std::ops::RangeInclusive<u8>> {
        match self {
            Family::Cf | Family::Bcf => Some(0..=6),
            Family::Dicf => Some(1..=6),
            Family::Haf | Family::Shaf => None,
        }
    }
}

/// One feature's definition.
#[derive(Debug, Clone, PartialEq)]
pub enum FeatureDef {
    /// Sum over regions of weight x (sum of heights in the region); 1 to 4 regions.
    Haf {
        /// The regions that count.
        regions: Vec<Region>,
    },
    /// `GDiff = RV_middle - max(RV_first, RV_last)` with `RV = weight x sum`; the value is GDiff
    /// when GDiff >= 0, else -1 (in haf_grasping compatibility mode: GDiff when GDiff > 0).
    Shaf {
        /// First, middle and last region.
        regions: [Region; 3],
    },
    /// `Avg(B_r) - Avg(I_r)`, r = 0..=6.
    Cf {
        /// Circle radius in cells.
        radius: u8,
    },
    /// `Max(I_r) - Min(I_r)`, r = 1..=6.
    Dicf {
        /// Circle radius in cells.
        radius: u8,
    },
    /// `sum_{B_r} |cos a| h / sum_{B_r} |cos a|`, r = 0..=6, `|cos a| = |u| / d`.
    Bcf {
        /// Circle radius in cells.
        radius: u8,
    },
}

impl FeatureDef {
    /// The family of this definition.
    pub fn family(&self) -> Family {
        match self {
            FeatureDef::Haf { .. } => Family::Haf,
            FeatureDef::Shaf { .. } => Family::Shaf,
            FeatureDef::Cf { .. } => Family::Cf,
            FeatureDef::Dicf { .. } => Family::Dicf,
            FeatureDef::Bcf { .. } => Family::Bcf,
        }
    }

    /// Checks the definition: regions inside the window with first <= last and finite weights,
    /// 1..=4 HAF regions, radii in range.
    pub fn check(&self) -> Result<(), String> {
        match self {
            FeatureDef::Haf { regions } => {
                if regions.is_empty() || regions.len() > 4 {
                    return Err(format!(
                        "a HAF has 1 to 4 regions, this one has {}",
                        regions.len()
                    ));
                }
                for (k, r) in regions.iter().enumerate() {
                    r.check().map_err(|e| format!("region {}: {e}", k + 1))?;
                }
            }
            FeatureDef::Shaf { regions } => {
                for (k, r) in regions.iter().enumerate() {
                    r.check().map_err(|e| format!("region {}: {e}", k + 1))?;
                }
            }
            FeatureDef::Cf { radius }
            | FeatureDef::Dicf { radius }
            | FeatureDef::Bcf { radius } => {
                let range = self.family().radii().expect("circle family");
                if !range.contains(radius) {
                    return Err(format!(
                        "{} radius {radius} is out of range (expected {}..={})",
                        self.family().name(),
                        range.start(),
                        range.end()
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks what the project's format demands of a SHAF beyond [`FeatureDef::check`]: its 3
    /// regions are of equal size and disjoint (Fischinger's `Features.txt` has SHAFs that are
    /// not, so this is not checked for that format). Other families pass.
    pub fn check_shaf_shape(&self) -> Result<(), String> {
        let FeatureDef::Shaf { regions } = self else {
            return Ok(());
        };
        let (h, w) = (regions[0].height(), regions[0].width());
        for (k, r) in regions.iter().enumerate().skip(1) {
            if r.height() != h || r.width() != w {
                return Err(format!(
                    "SHAF regions must be of equal size: region 1 is {h} x {w} cells, \
                     region {} is {} x {}",
                    k + 1,
                    r.height(),
                    r.width()
                ));
            }
        }
        for a in 0..3 {
            for b in a + 1..3 {
                if regions[a].overlaps(&regions[b]) {
                    return Err(format!(
                        "SHAF regions must be disjoint: regions {} and {} overlap",
                        a + 1,
                        b + 1
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A feature definition with the name of its attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedFeature {
    /// Attribute name (unique within a feature set; letters, digits, `_`, `-`, `.`, `:`).
    pub name: String,
    /// The definition.
    pub def: FeatureDef,
}

/// Checks an attribute name: non-empty, only ASCII letters, digits and `_ - . :` (so it can be a
/// CSV header field and a TOML string without quoting trouble).
pub fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("an attribute name must not be empty".into());
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ':')))
    {
        return Err(format!(
            "attribute name {name:?} contains {c:?} (allowed: ASCII letters, digits, _ - . :)"
        ));
    }
    Ok(())
}

/// The standard circle features of one family: `cf_r0..cf_r6`, `dicf_r1..dicf_r6`, `bcf_r0..bcf_r6`.
pub fn circle_family(family: Family) -> Vec<NamedFeature> {
    let radii = family.radii().expect("a circle family");
    radii
        .map(|radius| NamedFeature {
            name: format!("{}_r{radius}", family.name()),
            def: match family {
                Family::Cf => FeatureDef::Cf { radius },
                Family::Dicf => FeatureDef::Dicf { radius },
                _ => FeatureDef::Bcf { radius },
            },
        })
        .collect()
}
