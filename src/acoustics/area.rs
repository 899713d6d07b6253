//! The area function: a sequence of cylindrical tube sections from the glottis to the lips.
use crate::error::{GlossaError, Result};

/// Smallest area used by the acoustics, cm². A closed section (area 0) would make the
/// characteristic impedance ρc/A infinite; flooring keeps the chain matrix finite while a
/// 0.01 cm² section still passes almost no sound (as in Maeda's and Story's tube codes).
pub const AREA_FLOOR_CM2: f64 = 0.01;

/// One cylindrical tube section, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Section length along the midline, m (> 0).
    pub length_m: f64,
    /// Cross-sectional area, m² (≥ the floor [`AREA_FLOOR_CM2`]).
    pub area_m2: f64,
}

/// An area function ordered glottis → lips. Invariant: at least one section, every length > 0
/// and finite, every area ≥ the floor and finite (enforced by [`AreaFunction::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AreaFunction {
    /// Sections glottis → lips.
    pub sections: Vec<Section>,
}

impl Section {
    /// Converts centimetre values to a section (unchecked; [`AreaFunction::new`] validates).
    pub fn from_cm(length_cm: f64, area_cm2: f64) -> Self {
        Section {
            length_m: length_cm * 1e-2,
            area_m2: area_cm2 * 1e-4,
        }
    }
}

impl AreaFunction {
    /// Checks the invariant and floors small areas; rejects empty, non-finite, ≤ 0 lengths and
    /// negative areas (a negative area is a bug upstream, not something to floor silently).
    pub fn new(sections: Vec<Section>) -> Result<Self> {
        if sections.is_empty() {
            return Err(GlossaError::Invalid("area function has no sections".into()));
        }
        let floor = AREA_FLOOR_CM2 * 1e-4;
        let mut out = Vec::with_capacity(sections.len());
        for (i, s) in sections.into_iter().enumerate() {
            if !(s.length_m.is_finite() && s.length_m > 0.0) {
                return Err(GlossaError::Invalid(format!(
                    "section {}: length {} m must be finite and > 0",
                    i + 1,
                    s.length_m
                )));
            }
            if !(s.area_m2.is_finite() && s.area_m2 >= 0.0) {
                return Err(GlossaError::Invalid(format!(
                    "section {}: area {} m² must be finite and ≥ 0",
                    i + 1,
                    s.area_m2
                )));
            }
            out.push(Section {
                length_m: s.length_m,
                area_m2: s.area_m2.max(floor),
            });
        }
        Ok(AreaFunction { sections: out })
    }

    /// Builds from `(length_cm, area_cm2)` pairs, the unit of CSV files and the thesis.
    pub fn from_cm(pairs: &[(f64, f64)]) -> Result<Self> {
        Self::new(pairs.iter().map(|&(l, a)| Section::from_cm(l, a)).collect())
    }

    /// A uniform tube of `n` equal sections (test and benchmark geometry).
    pub fn uniform(length_cm: f64, area_cm2: f64, n: usize) -> Result<Self> {
        let n = n.max(1);
        Self::from_cm(&vec![(length_cm / n as f64, area_cm2); n])
    }

    /// Total length from glottis to lips, m.
    pub fn length_m(&self) -> f64 {
        self.sections.iter().map(|s| s.length_m).sum()
    }

    /// Distance of each section's *centre* from the glottis, cm (what the JSON output reports).
    pub fn distance_from_glottis_cm(&self) -> Vec<f64> {
        let mut start = 0.0;
        self.sections
            .iter()
            .map(|s| {
                let centre = start + 0.5 * s.length_m;
                start += s.length_m;
                centre * 100.0
            })
            .collect()
    }

    /// `[distance_from_glottis_cm (section centre), area_cm2]` rows, for JSON and plots.
    pub fn profile_cm(&self) -> Vec<[f64; 2]> {
        self.distance_from_glottis_cm()
            .into_iter()
            .zip(&self.sections)
            .map(|(d, s)| [d, s.area_m2 * 1e4])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_and_floor() {
        let af = AreaFunction::from_cm(&[(1.0, 2.0), (0.5, 0.0), (2.0, 3.0)]).unwrap();
        let d = af.distance_from_glottis_cm();
        assert!((d[0] - 0.5).abs() < 1e-12 && (d[1] - 1.25).abs() < 1e-12);
        assert!((d[2] - 2.5).abs() < 1e-12);
        assert!((af.sections[1].area_m2 - AREA_FLOOR_CM2 * 1e-4).abs() < 1e-18);
        assert!((af.length_m() - 0.035).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_sections() {
        assert!(AreaFunction::new(vec![]).is_err());
        assert!(AreaFunction::from_cm(&[(0.0, 1.0)]).is_err());
        assert!(AreaFunction::new(vec![Section {
            length_m: 0.01,
            area_m2: -1e-4
        }])
        .is_err());
        assert!(AreaFunction::new(vec![Section {
            length_m: 0.01,
            area_m2: f64::NAN
        }])
        .is_err());
    }
}
