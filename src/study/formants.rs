//! Formant errors of the accuracy study: F1–F3 of the 3D configuration's own area
//! function (`acoustics::area3d`, thesis §2.5.2) with the vowel's lip tube from `data/lips.toml`,
//! the same path as `glossa acoustics --target`, so a setting's cost can be read in Hz.
use crate::acoustics::area3d::{neutral_lips, Extractor};
use crate::acoustics::{formants, LipTable, LipTube, TractOptions};
use crate::error::{GlossaError, Result};
use crate::muscle::units::{parse_activations, N_UNITS};
use crate::sim::Simulator;

/// The generating activation patterns of the shipped vowel targets (`data/targets/README.md`:
/// /a e i/ inverted from Fant's 1960 tracts, /o/ from Story et al.'s 1996 MRI /o/, a ≤ 0.7; /u/
/// the thesis-derived pattern on the peak force scale), so the formants compared are those of
/// vowel-like tracts.
pub const VOWEL_PATTERNS: [(&str, &str); 5] = [
    ("a", "GGa=0.7000,GGm=0.6370,GGp=0.2885,HG=0.3841,SG=0.0098,SLa=0.0870,IL=0.0375,Va=0.2652,Vm=0.3410,Ta=0.3423,Tm=0.2726,Tp=0.3350,GH=0.0712,MH=0.0113,JO=0.6385"),
    ("i", "GGm=0.1765,GGp=0.7000,SG=0.1730,SLa=0.7000,SLp=0.5684,IL=0.6949,Vm=0.1295,Vp=0.6487,Tm=0.0452,Tp=0.3566,GH=0.7000,MH=0.0502,JO=0.0001,JC=0.0669"),
    ("u", "GGa=0.0043,SG=0.1375,SLa=0.0515,Vm=0.0047,Vp=0.1230,Tm=0.0645,GH=0.0204,MH=0.0304,JO=0.0315,JC=0.0566"),
    ("e", "GGa=0.0416,GGm=0.6921,GGp=0.7000,SG=0.3293,SLa=0.6944,SLp=0.6883,IL=0.6775,Vp=0.7000,GH=0.6853,JC=0.0174"),
    ("o", "GGa=0.0790,HG=0.0046,SG=0.6941,SLa=0.0086,IL=0.1727,Va=0.5983,Vp=0.7000,Ta=0.3502,Tm=0.4000,Tp=0.7000,MH=0.7000,JO=0.3300,JC=0.0589"),
];

/// The activation pattern of vowel `v` (one of a i u e o).
pub fn vowel_pattern(v: &str) -> Result<[f64; N_UNITS]> {
    let (_, p) = VOWEL_PATTERNS
        .iter()
        .find(|(n, _)| *n == v)
        .ok_or_else(|| GlossaError::Invalid(format!("no vowel pattern for `{v}`")))?;
    parse_activations(p).map_err(|m| GlossaError::Invalid(format!("vowel /{v}/ pattern: {m}")))
}

/// The lip tube of vowel `v`, or the neutral one for `None` (a pattern that is no vowel).
pub fn lip_tube(v: Option<&str>) -> Result<LipTube> {
    let t = LipTable::builtin()?;
    match v {
        Some(v) => t.get(v),
        None => neutral_lips(&t),
    }
}

/// F1–F3 (Hz) of the simulator's current tract with lip tube `lip` (all losses, radiation:
/// `TractOptions::default()`, as `glossa acoustics`). An error, never NaN, if the tract has
/// fewer than three resonances below 5 kHz.
pub fn f123(sim: &Simulator, ex: &Extractor, lip: &LipTube) -> Result<[f64; 3]> {
    let af = ex.tract_with_lips(sim, lip)?;
    let f = formants(&af, &TractOptions::default());
    if f.len() < 3 || f[..3].iter().any(|x| !x.freq_hz.is_finite()) {
        return Err(GlossaError::Solver(format!(
            "tract has {} resonances below 5 kHz, F1–F3 needed",
            f.len()
        )));
    }
    Ok([f[0].freq_hz, f[1].freq_hz, f[2].freq_hz])
}

/// Formant error of a run against its reference: mean over the patterns of |ΔFk| (k = 1..3),
/// and the largest |ΔFk| of any pattern and formant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FormantError {
    /// Mean |ΔF1|, |ΔF2|, |ΔF3| over the patterns (Hz).
    pub df_hz: [f64; 3],
    /// The largest |ΔFk| of any pattern (Hz).
    pub max_hz: f64,
}

impl FormantError {
    /// The error of `run`'s formants against `reference`'s, pattern by pattern.
    pub fn between(run: &[[f64; 3]], reference: &[[f64; 3]]) -> FormantError {
        let n = run.len().max(1) as f64;
        let mut df_hz = [0.0; 3];
        let mut max_hz = 0.0f64;
        for (f, r) in run.iter().zip(reference) {
            for k in 0..3 {
                let d = (f[k] - r[k]).abs();
                df_hz[k] += d / n;
                max_hz = max_hz.max(d);
            }
        }
        FormantError { df_hz, max_hz }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_means_and_a_maximum() {
        let e = FormantError::between(
            &[[500.0, 1500.0, 2500.0], [400.0, 2000.0, 2600.0]],
            &[[510.0, 1500.0, 2500.0], [400.0, 1970.0, 2500.0]],
        );
        assert_eq!(e.df_hz, [5.0, 15.0, 50.0]);
        assert_eq!(e.max_hz, 100.0);
        assert_eq!(FormantError::between(&[], &[]).max_hz, 0.0);
    }

    #[test]
    fn every_vowel_has_a_pattern_and_a_lip_tube() {
        for v in crate::control::targets::VOWELS {
            assert!(vowel_pattern(v).unwrap().iter().any(|&a| a > 0.0));
            assert!(lip_tube(Some(v)).unwrap().area_cm2 > 0.0);
        }
        assert!(vowel_pattern("x").is_err());
        assert!(lip_tube(None).unwrap().length_cm > 0.0);
    }
}
