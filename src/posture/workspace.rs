//! Reference and dynamic PCA workspaces (thesis §4.2.2, Eq. 4.9–4.10, Fig. 4.5–4.6).
//!
//! A reference workspace is a PCA centre reached by an activation pattern plus the 18
//! muscle-function vectors there (Eq. 4.9: posture after a unit increment of unit i minus the
//! posture of the pattern, both in 6-D PCA coordinates). The dynamic workspace at any position
//! interpolates them with the weights of Eq. 4.10.
use crate::error::Result;
use crate::muscle::units::{parse_activations, N_UNITS};
use crate::posture::corpus::{solve_from, Status};
use crate::posture::fits::{coords6, rest_equilibrium, UnitFit, Workers};
use crate::posture::pca::Pca;
use crate::sim::Simulator;

/// The seven extreme patterns (plus rest) chosen to span the space; see notes/posture.md.
/// Each pushes one direction of Fig. 4.1 and the jaw both ways, using agonists only.
pub const REFERENCES: [(&str, &str); 8] = [
    ("rest", ""),
    ("high-front", "GGp=0.4,MH=0.3,JC=0.1"),
    ("low-back", "HG=0.5,JO=0.3"),
    ("retracted", "SG=0.5,SLp=0.2"),
    ("advanced", "GGp=0.6,GGm=0.4,GH=0.3"),
    ("tip-up", "SLa=0.6,Ta=0.4"),
    ("jaw-open", "JO=0.6"),
    ("jaw-closed", "JC=0.5"),
];

/// A reference workspace (Eq. 4.9): a PCA centre and the muscle-function vectors there.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefWorkspace {
    /// Name of the pattern (e.g. `retracted`).
    pub name: String,
    /// The activation pattern, in unit order.
    pub activation: [f64; N_UNITS],
    /// PCA centre of the workspace (6-D coordinates of the pattern's equilibrium).
    pub origin: [f64; 6],
    /// Muscle-function vector of each unit (Eq. 4.9), 6-D.
    pub functions: [[f64; 6]; N_UNITS],
    /// Units whose incremented solve failed (their vector is left at 0).
    pub failed: Vec<usize>,
}

/// Eq. 4.10 weights: L_s = Π_{j≠s} l_j², normalised. Dividing numerator and denominator by
/// Π_j l_j² gives L_s ∝ 1/l_s² (Shepard's inverse-distance weighting with power 2), which is
/// how it is evaluated here (no under/overflow of the product); at a reference (l_s = 0) the
/// weight is 1 there and 0 elsewhere, so the interpolation is exact, and with power 2 > 1 its
/// gradient vanishes at every reference (the flat plateaus of Fig. 4.6).
pub fn weights(origins: &[&[f64]], p: &[f64]) -> Vec<f64> {
    let d2: Vec<f64> = origins
        .iter()
        .map(|o| o.iter().zip(p).map(|(a, b)| (a - b).powi(2)).sum())
        .collect();
    if let Some(s) = d2.iter().position(|&d| d == 0.0) {
        return (0..d2.len())
            .map(|j| if j == s { 1.0 } else { 0.0 })
            .collect();
    }
    let inv: Vec<f64> = d2.iter().map(|d| 1.0 / d).collect();
    let t: f64 = inv.iter().sum();
    inv.iter().map(|w| w / t).collect()
}

/// Interpolate scalar `values` carried by `origins` at `p` (Eq. 4.10).
pub fn interpolate(origins: &[&[f64]], values: &[f64], p: &[f64]) -> f64 {
    weights(origins, p)
        .iter()
        .zip(values)
        .map(|(w, v)| w * v)
        .sum()
}

/// The dynamic PCA workspace: muscle-function vectors at `p` from the references (Eq. 4.10).
pub fn muscle_functions_at(refs: &[RefWorkspace], p: &[f64; 6]) -> [[f64; 6]; N_UNITS] {
    let origins: Vec<&[f64]> = refs.iter().map(|r| &r.origin[..]).collect();
    let w = weights(&origins, p);
    let mut v = [[0.0; 6]; N_UNITS];
    for (r, ws) in refs.iter().zip(&w) {
        for u in 0..N_UNITS {
            for d in 0..6 {
                v[u][d] += ws * r.functions[u][d];
            }
        }
    }
    v
}

/// Build one reference workspace: the pattern's equilibrium from rest, then each unit's unit
/// increment (from rest, `fits[u].unit_increment`, capped at a = 1) warm-started from it.
pub fn build_reference(
    sim: &mut Simulator,
    pca: &Pca,
    fits: &[UnitFit],
    name: &str,
    act: [f64; N_UNITS],
) -> Result<RefWorkspace> {
    let q_ref = if act.iter().all(|a| *a == 0.0) {
        rest_equilibrium(sim)?
    } else {
        let rest = sim.rest_q();
        if solve_from(sim, &rest, &act).0 == Status::Failed {
            return Err(crate::error::GlossaError::Solver(format!(
                "reference workspace '{name}' did not converge"
            )));
        }
        sim.q().to_vec()
    };
    let origin = coords6(pca, sim);
    let mut functions = [[0.0; 6]; N_UNITS];
    let mut failed = Vec::new();
    for u in 0..N_UNITS {
        let mut a = act;
        a[u] = (a[u] + fits[u].unit_increment).min(1.0);
        if solve_from(sim, &q_ref, &a).0 == Status::Failed {
            failed.push(u);
            continue;
        }
        let p = coords6(pca, sim);
        functions[u] = std::array::from_fn(|d| p[d] - origin[d]);
    }
    Ok(RefWorkspace {
        name: name.to_string(),
        activation: act,
        origin,
        functions,
        failed,
    })
}

/// All eight reference workspaces of `REFERENCES`, in parallel.
pub fn build_all(w: &Workers, pca: &Pca, fits: &[UnitFit]) -> Result<Vec<RefWorkspace>> {
    w.map(&REFERENCES, |sim, (name, spec)| {
        let act = parse_activations(spec).expect("built-in reference pattern");
        build_reference(sim, pca, fits, name, act)
    })
    .into_iter()
    .collect()
}
