//! The jaw under a perturbation (thesis §5.4, Tables 5.4–5.5): what the teeth stop carries, and
//! a minimal-effort pass that lets the jaw closers, not the stop, hold a closed jaw.
//!
//! A pattern that pushes the jaw into the teeth stop (θ < θ_min) gets the stop's reaction for
//! free: an external opening force is then taken by the stop (it only unloads) and nothing needs
//! compensating. The thesis's jaw is held by its muscles, so to reproduce its experiment the
//! closer is first lowered to the least activation that keeps D ([`release_stop`]).
use super::{probe, settle};
use crate::body::jaw::teeth_stop_moment;
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use nalgebra::Vector3;

/// Moment (N·m, + opens) the teeth stop exerts on the jaw at the current state: the penalty
/// k_stop·(θ_min − θ) for θ < θ_min ([`teeth_stop_moment`], the formula the hinge effect
/// applies, with the speaker's parameters), 0 when the incisors are apart.
pub fn stop_moment(sim: &Simulator) -> f64 {
    let Some(j) = sim.model().points.layout.jaw else {
        return 0.0;
    };
    let jw = &sim.model().speaker.jaw;
    teeth_stop_moment(
        sim.q()[j],
        jw.closed_angle_deg.to_radians(),
        jw.stop_stiffness,
    )
}

/// Moment (N·m, + opens) about the condylar axis of a force `f` (N) on the jaw's centre of mass
/// at the current state: ∂x/∂θ · f, the virtual work per radian.
pub fn force_moment(sim: &Simulator, f: &Vector3<f64>) -> f64 {
    let x = sim.positions()[sim.model().jaw_com];
    sim.model().points.hinge.tangent(&x).dot(f)
}

/// The result of [`release_stop`].
#[derive(Debug, Clone)]
pub struct Released {
    /// The 18 unit activations after the release, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// The posture reached, cm.
    pub posture: Posture,
    /// Eq. 4.5 distance of that posture from the target, cm.
    pub distance_cm: f64,
    /// Probe solves spent by the bisection.
    pub solves: usize,
}

/// Lower unit `unit` (the jaw closer, JC) from its value in `a` to the least activation whose
/// equilibrium keeps D ≤ `d_max` (cm), by bisection over `steps` halvings, the other units held.
/// D is flat in JC while the stop carries the surplus and rises once the jaw leaves it, so the
/// result holds the jaw at the stop's edge by muscle. The simulator must be at the equilibrium
/// of `a`; it is left at the equilibrium of the result.
pub fn release_stop(
    sim: &mut Simulator,
    target: &Posture,
    a: &[f64; N_UNITS],
    unit: usize,
    d_max: f64,
    steps: usize,
) -> Result<Released> {
    let (mut lo, mut hi) = (0.0, a[unit]);
    let mut best = *a;
    let mut solves = 0;
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        let mut b = *a;
        b[unit] = mid;
        solves += 1;
        let ok = probe(sim, a, &b).is_ok_and(|p| p.distance(target) <= d_max);
        if ok {
            hi = mid;
            best = b;
        } else {
            lo = mid;
        }
    }
    let posture = settle(sim, a, &best)?;
    Ok(Released {
        activations: best,
        distance_cm: posture.distance(target),
        posture,
        solves: solves + 1,
    })
}
