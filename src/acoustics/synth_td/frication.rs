//! The turbulence noise source of a fricative. The steady airflow comes from the lung pressure
//! across the glottis and the supraglottal constriction in series, each a Bernoulli orifice
//! whose pressure drop is the kinetic pressure ρU²/2A² (Flanagan 1972; Stevens 1998: the
//! viscous term is small at the Reynolds numbers of a fricative, Re ≈ 10⁴). The
//! noise is a pressure (dipole) source of the jet against the walls just downstream of the
//! constriction, its rms p_s = K·U³/A_c^{5/2} (Stevens 1971: the source pressure grows as
//! Δp^{3/2}·A_c^{1/2}, the same law written with U = A_c·√(2Δp/ρ)).
use crate::acoustics::AIR_DENSITY;

/// Lung (subglottal) pressure of conversational speech, Pa (8 cm H₂O, Stevens 1998).
pub const LUNG_PRESSURE_PA: f64 = 8.0 * 98.0665;
/// Glottal opening of a voiceless fricative, m² (0.2 cm², the order of the abducted glottis
/// Stevens 1998 takes for voiceless fricatives).
pub const GLOTTIS_ABDUCTED_M2: f64 = 0.2e-4;
/// K of p_s = K·U³/A_c^{5/2}, Pa·m^{5/2}/(m³/s)³. Not derived: set so that /s/ in "a s a"
/// (3 syllables/s, 44.1 kHz) is about 10 dB below the vowels' middles in RMS, an assumed
/// level for a sibilant (docs/design/acoustics.md). At 0.1 cm² and 330 cm³/s, p_s ≈ 17 Pa.
pub const NOISE_K: f64 = 0.15;

/// Steady volume velocity (m³/s) driven by `lung_pa` through a glottis of `glottis_m2` and a
/// constriction of `constriction_m2` in series: Δp = ρU²/2 · (1/A_g² + 1/A_c²).
pub fn orifice_flow(lung_pa: f64, glottis_m2: f64, constriction_m2: f64) -> f64 {
    if glottis_m2 <= 0.0 || constriction_m2 <= 0.0 {
        return 0.0;
    }
    let inertance = glottis_m2.powi(-2) + constriction_m2.powi(-2);
    (2.0 * lung_pa / (AIR_DENSITY * inertance)).sqrt()
}

/// Rms of the turbulence source pressure (Pa) of a flow `flow_m3s` through a constriction of
/// `constriction_m2`: K·U³/A_c^{5/2}.
pub fn source_pressure(flow_m3s: f64, constriction_m2: f64) -> f64 {
    if constriction_m2 <= 0.0 {
        return 0.0;
    }
    NOISE_K * flow_m3s.powi(3) / constriction_m2.powf(2.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 8 cm H₂O through 0.2 cm² of glottis and 0.1 cm² of constriction: U = √(2·784.5 /
    /// (1.14·1.25·10¹⁰)) ≈ 332 cm³/s; the source grows with the flow's cube.
    #[test]
    fn flow_and_source_follow_their_closed_forms() {
        let u = orifice_flow(LUNG_PRESSURE_PA, 0.2e-4, 0.1e-4);
        assert!((u * 1e6 - 331.8).abs() < 0.5, "{}", u * 1e6);
        assert_eq!(orifice_flow(LUNG_PRESSURE_PA, 0.0, 0.1e-4), 0.0);
        let p = source_pressure(u, 0.1e-4);
        assert!((source_pressure(2.0 * u, 0.1e-4) / p - 8.0).abs() < 1e-12);
    }
}
