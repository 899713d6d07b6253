//! The finest mesh's reference equilibria, solved by continuation (level 1 → 2 → 3, each start
//! prolonged from the coarser equilibrium: `Simulator::prolong_from`), and cached as JSON so a
//! rerun of the full study does not pay the level-3 solves (~40 s each) again. The cache keeps
//! each end state's F1–F3 too (the configuration itself is not stored).
use super::accuracy::Patterns;
use super::formants::f123;
use crate::acoustics::area3d::Extractor;
use crate::acoustics::LipTube;
use crate::error::Result;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use crate::system::build::EffectOptions;
use std::path::Path;
use std::time::Instant;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
/// The finest setting's end states (the level-3 reference of the full study), cached on disk.
pub struct Reference {
    /// Mesh level of the reference.
    pub level: u32,
    /// The patterns solved.
    pub patterns: Vec<[f64; N_UNITS]>,
    /// The end posture per pattern.
    pub postures: Vec<Posture>,
    /// F1–F3 (Hz) of each end state with its pattern's lip tube; absent in caches written
    /// before formants were measured (such a cache is solved again).
    #[serde(default)]
    pub formants: Vec<[f64; 3]>,
    /// The lip tube each pattern's formants were computed with; absent in caches written before
    /// it was recorded (such a cache is solved again, as is one whose tubes differ).
    #[serde(default)]
    pub lips: Vec<LipTube>,
    /// Whether contact was on (the vowel patterns need it); absent = off.
    #[serde(default)]
    pub contact: bool,
    /// Mean wall time per pattern of the whole continuation (ms).
    pub ms: f64,
}

/// serde_json's float parser may be an ulp off on reading back, so compare within 1e-12.
fn same_patterns(a: &[[f64; N_UNITS]], b: &[[f64; N_UNITS]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.iter().zip(y).all(|(p, q)| (p - q).abs() < 1e-12))
}

/// Equilibria of `pats` at `level` by continuation from level 1, reusing `cache` when it holds
/// the same level, patterns, contact, lip tubes and the formants.
pub fn continuation(
    level: u32,
    pats: &Patterns,
    opts: &EffectOptions,
    cache: &Path,
) -> Result<Reference> {
    let contact = !opts.contact.is_empty();
    if let Some(r) = std::fs::read_to_string(cache)
        .ok()
        .and_then(|t| serde_json::from_str::<Reference>(&t).ok())
        .filter(|r| {
            r.level == level
                && r.contact == contact
                && r.formants.len() == pats.acts.len()
                && r.lips == pats.lips
                && same_patterns(&r.patterns, &pats.acts)
        })
    {
        return Ok(r);
    }
    let mut sims = (1..=level)
        .map(|l| Ok(Simulator::new(Model::default_model(l)?, opts)))
        .collect::<Result<Vec<_>>>()?;
    let ex = Extractor::new(sims[sims.len() - 1].model());
    let mut ms = 0.0;
    let (mut postures, mut formants) = (Vec::new(), Vec::new());
    for (a, lip) in pats.acts.iter().zip(&pats.lips) {
        let t0 = Instant::now();
        sims[0].reset_to_rest();
        sims[0].equilibrate(a, 0.0)?;
        for l in 1..sims.len() {
            let (coarse, fine) = sims.split_at_mut(l);
            fine[0].prolong_from(&coarse[l - 1])?;
            // A prolonged start can invert a thin fine element near the fan apex (interpolated
            // inside a coarse one); then the fine level starts from its own rest instead.
            if fine[0].equilibrate(a, 0.0).is_err() {
                fine[0].reset_to_rest();
                fine[0].equilibrate(a, 0.0)?;
            }
        }
        ms += t0.elapsed().as_secs_f64() * 1e3;
        let fine = &sims[sims.len() - 1];
        postures.push(fine.posture());
        formants.push(f123(fine, &ex, lip)?);
    }
    let r = Reference {
        level,
        patterns: pats.acts.clone(),
        postures,
        formants,
        lips: pats.lips.clone(),
        contact,
        ms: ms / pats.acts.len().max(1) as f64,
    };
    crate::reproduce::write_atomic(cache, &serde_json::to_string_pretty(&r).unwrap())?;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuation_at_level_1_is_the_plain_solve_and_is_cached() {
        let pats = super::super::accuracy::patterns(&["e"]).unwrap();
        let a = pats.acts[0];
        let opts = super::super::accuracy::contact_options();
        let p = std::env::temp_dir().join(format!("glossa-ref-{}.json", std::process::id()));
        let r = continuation(1, &pats, &opts, &p).unwrap();
        let mut s = Simulator::new(Model::default_model(1).unwrap(), &opts);
        s.equilibrate(&a, 0.0).unwrap();
        assert!(r.postures[0].distance(&s.posture()) < 1e-9);
        let f = f123(&s, &Extractor::new(s.model()), &pats.lips[0]).unwrap();
        assert!((0..3).all(|k| (f[k] - r.formants[0][k]).abs() < 1e-6));
        // Read back from the cache (a different pattern would be solved, not read).
        std::fs::write(
            &p,
            std::fs::read_to_string(&p)
                .unwrap()
                .replace("\"ms\"", "\"ms\": -1.0, \"old_ms\""),
        )
        .unwrap();
        let again = continuation(1, &pats, &opts, &p).unwrap();
        assert_eq!(again.ms, -1.0);
        assert!(again.postures[0].distance(&r.postures[0]) < 1e-12);
        // Another lip tube changes the formants, so the cache is not reused.
        let mut other = pats.clone();
        other.lips[0].area_cm2 *= 0.5;
        let resolved = continuation(1, &other, &opts, &p).unwrap();
        assert!(resolved.ms >= 0.0);
        assert_eq!(resolved.lips, other.lips);
        std::fs::remove_file(&p).ok();
    }
}
