//! Lip tubes per vowel (`data/lips.toml`): the 3D model does not model the lips, so a short
//! uniform tube is appended at the lips end of its area function.
use super::area::{AreaFunction, Section};
use crate::error::{GlossaError, Result};
use std::collections::BTreeMap;

/// The lip table shipped with glossa (see the file for its source and limits).
pub const LIPS_TOML: &str = include_str!("../../data/lips.toml");

/// A uniform lip tube, centimetre units as in the table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LipTube {
    /// Cross-sectional area, cm².
    pub area_cm2: f64,
    /// Length, cm.
    pub length_cm: f64,
}

/// Lip tubes keyed by vowel name (`a i u e o`).
#[derive(Debug, Clone, PartialEq)]
pub struct LipTable {
    /// The tubes by vowel name.
    pub vowels: BTreeMap<String, LipTube>,
}

impl LipTable {
    /// The built-in table [`LIPS_TOML`].
    pub fn builtin() -> Result<Self> {
        Self::parse(LIPS_TOML, "data/lips.toml")
    }

    /// Parses a lip table; every tube needs a finite area ≥ 0 and a length > 0.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let vowels: BTreeMap<String, LipTube> = GlossaError::parse_toml(text, file)?;
        for (v, t) in &vowels {
            if !(t.area_cm2.is_finite()
                && t.area_cm2 >= 0.0
                && t.length_cm.is_finite()
                && t.length_cm > 0.0)
            {
                return Err(GlossaError::Invalid(format!(
                    "{file}: [{v}]: bad lip tube {t:?}"
                )));
            }
        }
        Ok(LipTable { vowels })
    }

    /// The lip tube of `vowel`, or an error listing the known vowels.
    pub fn get(&self, vowel: &str) -> Result<LipTube> {
        self.vowels.get(vowel).copied().ok_or_else(|| {
            let known: Vec<&str> = self.vowels.keys().map(String::as_str).collect();
            GlossaError::Invalid(format!(
                "no lip tube for vowel `{vowel}` (known: {})",
                known.join(" ")
            ))
        })
    }
}

/// Longest section (cm) a lip tube is split into when appended: the tract's own sections are
/// ≈ 0.23 cm (76 planes over 17 cm), so a 1–1.5 cm tube becomes 2–3 sections.
pub const LIP_SECTION_CM: f64 = 0.5;

impl AreaFunction {
    /// This area function with `lip` appended at the lips end, split into equal sections no
    /// longer than `max_section_cm` (so the tube is discretised like the rest of the tract).
    pub fn with_lips(&self, lip: &LipTube, max_section_cm: f64) -> Result<AreaFunction> {
        if !(max_section_cm.is_finite() && max_section_cm > 0.0) {
            return Err(GlossaError::Invalid(format!(
                "lip section length {max_section_cm} cm must be > 0"
            )));
        }
        let n = (lip.length_cm / max_section_cm).ceil().max(1.0) as usize;
        let mut sections = self.sections.clone();
        sections.extend((0..n).map(|_| Section::from_cm(lip.length_cm / n as f64, lip.area_cm2)));
        AreaFunction::new(sections)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_table_has_five_vowels_and_appends() {
        let t = LipTable::builtin().unwrap();
        for v in ["a", "i", "u", "e", "o"] {
            let lip = t.get(v).unwrap();
            assert!(lip.area_cm2 > 0.0 && lip.length_cm > 0.0);
        }
        assert!(t.get("x").is_err());
        let af = AreaFunction::uniform(15.0, 3.0, 30).unwrap();
        let u = t.get("u").unwrap();
        let with = af.with_lips(&u, 0.5).unwrap();
        assert_eq!(with.sections.len(), 33);
        assert!((with.length_m() - 0.165).abs() < 1e-12);
        assert!((with.sections[32].area_m2 - 0.44e-4).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_tables() {
        assert!(LipTable::parse("[a]\narea_cm2 = -1.0\nlength_cm = 1.0\n", "t").is_err());
        assert!(LipTable::parse("[a]\narea_cm2 = 1.0\n", "t").is_err());
        assert!(LipTable::parse("[a]\narea_cm2 = 1.0\nlength_cm = 1.0\nx = 2\n", "t").is_err());
    }
}
