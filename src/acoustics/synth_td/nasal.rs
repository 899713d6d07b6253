//! The nasal tract of the time-domain line: a measured area function from the velopharyngeal
//! port to the nostrils (Dang, Honda & Suzuki 1994, MRI, subject 1; both passages together, no
//! paranasal sinuses), coupled to the oral line at the velum by a three-way junction and
//! radiating at the nostrils through the same R–L load as the lips.
use crate::acoustics::{parse_area_csv, AreaFunction};
use crate::error::Result;

/// The shipped nasal area function (`length_cm,area_cm2`, port first; its source in the header).
pub const DANG1994_CSV: &str = include_str!("../../../data/area-functions/dang1994_nasal.csv");

/// The nasal tract, port → nostrils: 19 sections of 0.6 cm, 11.4 cm long.
pub fn nasal_tract() -> Result<AreaFunction> {
    parse_area_csv(DANG1994_CSV, "data/area-functions/dang1994_nasal.csv")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_nasal_tract_is_dang_subject_1() {
        let t = nasal_tract().unwrap();
        assert_eq!(t.sections.len(), 19);
        assert!((t.length_m() - 0.114).abs() < 1e-12);
        let nostrils = t.sections.last().unwrap().area_m2;
        assert!((nostrils - 0.76e-4).abs() < 1e-12);
    }
}
