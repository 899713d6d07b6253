//! Formant targets and the perceptual scale the auditory loop measures their error in.
//!
//! Scale: **log-Hz**. The error of formant i is ln(F_i / T_i), and the loop minimises the mean
//! square over the given formants. Why log-Hz rather than Bark: formant difference limens are
//! roughly a constant fraction of the frequency (about 3–5 %, Flanagan 1955; Kewley-Port &
//! Watson 1994), which is what a log scale weighs equally, so the objective and the stopping
//! rule (each formant within a percentage) measure the same thing; Bark flattens above
//! ~500 Hz too but compresses low F1 less than its discrimination does. It is also the scale of
//! the formant term of the area-function inversion (`control::tract`) and of the vowel
//! distance (`acoustics::vowels`), so the three agree on what "closer" means.
use crate::error::{GlossaError, Result};

/// Default tolerance: each given formant within this many percent (about a difference limen).
pub const TOLERANCE_PCT: f64 = 3.0;
/// Accepted range of a target formant, Hz (the plane-wave tube model holds to about 5 kHz).
pub const RANGE_HZ: (f64, f64) = (100.0, 5000.0);
/// Residual of a formant the tract does not have (fewer peaks than targets): one e-fold.
const MISSING: f64 = 1.0;

/// F1, F2 and optionally F3 to reach, Hz, strictly increasing, each in [`RANGE_HZ`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FormantTarget {
    /// The target formants, Hz, F1 first.
    pub hz: Vec<f64>,
}

impl FormantTarget {
    /// Checks the target: 2 or 3 finite formants, strictly increasing, each in [`RANGE_HZ`].
    pub fn new(hz: Vec<f64>) -> Result<FormantTarget> {
        let bad = |m: String| Err(GlossaError::Invalid(format!("--formants: {m}")));
        if !(2..=3).contains(&hz.len()) {
            return bad(format!("{} values, expected F1,F2 or F1,F2,F3", hz.len()));
        }
        for (i, &f) in hz.iter().enumerate() {
            if !(f.is_finite() && f > 0.0) {
                return bad(format!("F{} = {f}: must be a positive number of Hz", i + 1));
            }
            if !(RANGE_HZ.0..=RANGE_HZ.1).contains(&f) {
                return bad(format!(
                    "F{} = {f} Hz is outside {}–{} Hz",
                    i + 1,
                    RANGE_HZ.0,
                    RANGE_HZ.1
                ));
            }
            if i > 0 && f <= hz[i - 1] {
                return bad(format!(
                    "F{} = {f} Hz must exceed F{} = {} Hz",
                    i + 1,
                    i,
                    hz[i - 1]
                ));
            }
        }
        Ok(FormantTarget { hz })
    }

    /// Parse `F1,F2[,F3]` (Hz).
    pub fn parse(s: &str) -> Result<FormantTarget> {
        let hz = s
            .split(',')
            .map(|x| {
                x.trim().parse::<f64>().map_err(|_| {
                    GlossaError::Invalid(format!("--formants {s}: '{}' is not a number", x.trim()))
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        FormantTarget::new(hz)
    }

    /// ln(F_i / T_i) per given formant ([`MISSING`] where the tract has no F_i).
    pub fn log_residual(&self, formants_hz: &[f64]) -> Vec<f64> {
        self.hz
            .iter()
            .enumerate()
            .map(|(i, t)| match formants_hz.get(i) {
                Some(&f) if f.is_finite() && f > 0.0 => (f / t).ln(),
                _ => MISSING,
            })
            .collect()
    }

    /// The objective: mean square of [`Self::log_residual`].
    pub fn cost(&self, formants_hz: &[f64]) -> f64 {
        let r = self.log_residual(formants_hz);
        r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64
    }

    /// (F_i − T_i) / T_i in % per given formant (100 % where the tract has no F_i).
    pub fn error_pct(&self, formants_hz: &[f64]) -> Vec<f64> {
        self.hz
            .iter()
            .enumerate()
            .map(|(i, t)| match formants_hz.get(i) {
                Some(&f) if f.is_finite() && f > 0.0 => 100.0 * (f - t) / t,
                _ => 100.0,
            })
            .collect()
    }

    /// Whether every given formant is within `tol_pct` %.
    pub fn met(&self, formants_hz: &[f64], tol_pct: f64) -> bool {
        self.error_pct(formants_hz)
            .iter()
            .all(|e| e.abs() <= tol_pct)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_are_validated() {
        assert!(FormantTarget::parse("700,1200").is_ok());
        assert!(FormantTarget::parse("300,2200,3000").is_ok());
        for bad in [
            "700",
            "700,x",
            "1200,700",
            "0,1200",
            "-5,1200",
            "50,1200",
            "700,6000",
            "300,2200,2000",
            "1,2,3,4",
            "700,1200,",
        ] {
            assert!(FormantTarget::parse(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn residual_cost_and_tolerance() {
        let t = FormantTarget::parse("500,1500").unwrap();
        let f = [515.0, 1500.0, 2500.0];
        let e = t.error_pct(&f);
        assert!((e[0] - 3.0).abs() < 1e-12 && e[1] == 0.0);
        assert!(t.met(&f, 3.0) && !t.met(&f, 2.9));
        assert!((t.cost(&f) - (1.03f64.ln().powi(2) / 2.0)).abs() < 1e-15);
        assert_eq!(t.log_residual(&[500.0]), vec![0.0, MISSING]);
    }
}
