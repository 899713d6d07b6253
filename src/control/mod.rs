#![warn(missing_docs)]
//! Controllers that find an activation pattern reaching a 12-point posture target:
//! the feedback error learning loop of thesis Fig. 4.4 (Eq. 4.5–4.10) in [`feedback`], and for
//! comparison the ArtiSynth-style bounded least-squares inverse (Stavness et al. 2012) in [`qp`].
//! Both drive a [`Simulator`] to static equilibrium and keep every simulated (activation,
//! posture) pair: the training data of the feedforward mapping (thesis §4.3).
use crate::error::{GlossaError, Result};
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::posture::pca::to_pca_vector;
use crate::posture::Posture;
use crate::sim::Simulator;

pub mod adapt;
pub mod ambiguity;
pub mod auditory;
pub mod distribution_plot;
pub mod feedback;
pub mod integrated;
pub mod jaw;
pub mod network;
pub mod open_set;
pub mod qp;
pub mod target_generator;
pub mod targets;
pub mod tract;
pub mod vowel_space;
pub mod vowel_table;

/// Why a controller stopped. Every run ends with one of these (never an endless loop).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// D < threshold (Fig. 4.4, decision 2).
    Threshold,
    /// The failure counter reached the number of units (Fig. 4.4) and no smaller step helped.
    Failures,
    /// The iteration cap.
    MaxIterations,
    /// QP: no step along the least-squares direction lowered D.
    NoProgress,
}

impl StopReason {
    /// Kebab-case name of the stop reason, as printed and serialised.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Threshold => "threshold",
            StopReason::Failures => "failures",
            StopReason::MaxIterations => "max-iterations",
            StopReason::NoProgress => "no-progress",
        }
    }
}

/// One simulated pattern: what the model did under it, and whether the controller kept it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Iterate {
    /// Simulation number (0 = the starting state).
    pub iteration: usize,
    /// The 18 unit activations simulated, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// The 12-point posture the model settled in, cm.
    pub posture: Posture,
    /// Eq. 4.5 distance to the target, cm.
    pub distance_cm: f64,
    /// Whether the controller kept this pattern.
    pub accepted: bool,
    /// The configuration q it came to rest in, for an accepted candidate of a simulator that
    /// keeps states ([`crate::sim::Simulator::keep_states`]); a recording reads it instead of
    /// solving again.
    #[serde(skip)]
    pub state: Option<std::sync::Arc<Vec<f64>>>,
}

/// Result of a reach: the best pattern found, its posture and distance, and the history.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ReachResult {
    /// The 18 unit activations of the best pattern, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// Its 12-point posture, cm.
    pub posture: Posture,
    /// Eq. 4.5 distance of that posture to the target, cm.
    pub distance_cm: f64,
    /// Simulations of candidate patterns (the thesis's iterations).
    pub iterations: usize,
    /// All static solves, including finite-difference probes.
    pub solves: usize,
    /// Why the controller stopped.
    pub stop_reason: StopReason,
    /// Every simulated pattern, in order.
    pub history: Vec<Iterate>,
}

/// Options shared by both controllers.
#[derive(Debug, Clone)]
pub struct ReachOptions {
    /// Stop when D < threshold (cm).
    pub threshold: f64,
    /// Cap on simulated candidate patterns.
    pub max_iterations: usize,
    /// Units the controller may use (a disabled unit stays at 0; build the simulator without it).
    pub enabled: [bool; N_UNITS],
}

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            threshold: 0.05,
            max_iterations: 300,
            enabled: [true; N_UNITS],
        }
    }
}

/// One candidate of a controller: settle `a_new` from the current equilibrium of `a`, record it
/// in `history`, and return its posture and distance (∞ if it could not be solved; then the
/// posture is `p`). A rejected candidate (D not below `d`) leaves the state as it was.
#[allow(clippy::too_many_arguments)]
pub fn try_candidate(
    sim: &mut Simulator,
    a: &[f64; N_UNITS],
    a_new: &[f64; N_UNITS],
    target: &Posture,
    p: Posture,
    d: f64,
    iteration: usize,
    history: &mut Vec<Iterate>,
) -> (Posture, f64, bool) {
    let q_prev = sim.q().to_vec();
    let (pn, dn) = match settle(sim, a, a_new) {
        Ok(pn) => (pn, pn.distance(target)),
        Err(_) => (p, f64::INFINITY),
    };
    let accepted = dn < d;
    history.push(Iterate {
        iteration,
        activations: *a_new,
        posture: pn,
        distance_cm: if dn.is_finite() { dn } else { -1.0 },
        accepted,
        state: (accepted && sim.keeps_states()).then(|| std::sync::Arc::new(sim.q().to_vec())),
    });
    if !accepted {
        sim.set_q(&q_prev);
    }
    (pn, dn, accepted)
}

/// Static equilibrium of `act`, warm-started from the current state (the previous equilibrium
/// of pattern `from`). If Newton fails, a 4-step ramp from `from` to `act` is tried; if that fails
/// too the state is restored and the error returned, so a caller can count it as a failure.
///
/// Both are tried without the solver's exact-Newton continuation, which gets the last word
/// from the start state when they fail.
pub fn settle(sim: &mut Simulator, from: &[f64; N_UNITS], act: &[f64; N_UNITS]) -> Result<Posture> {
    let fallback = sim.newton_options().exact_fallback;
    sim.newton_options_mut().exact_fallback = false;
    let q0 = sim.q().to_vec();
    let r = settle_direct_or_ramp(sim, &q0, from, act);
    sim.newton_options_mut().exact_fallback = fallback;
    if r.is_ok() || !fallback {
        return r;
    }
    if sim.equilibrate(act, 0.0).is_ok() && sim.is_finite() {
        return Ok(sim.posture());
    }
    sim.set_q(&q0);
    r
}

fn settle_direct_or_ramp(
    sim: &mut Simulator,
    q0: &[f64],
    from: &[f64; N_UNITS],
    act: &[f64; N_UNITS],
) -> Result<Posture> {
    if sim.equilibrate(act, 0.0).is_ok() && sim.is_finite() {
        return Ok(sim.posture());
    }
    sim.set_q(q0);
    for s in 1..=4 {
        let a: [f64; N_UNITS] =
            std::array::from_fn(|u| from[u] + (act[u] - from[u]) * s as f64 / 4.0);
        if sim.equilibrate(&a, 0.0).is_err() || !sim.is_finite() {
            sim.set_q(q0);
            return Err(GlossaError::Solver(
                "equilibrium of a candidate pattern did not converge".into(),
            ));
        }
    }
    Ok(sim.posture())
}

/// The history as CSV: `iteration,accepted,distance_cm`, the 18 activations (thesis order), then
/// the posture in the corpus's column order `tx1..tx11,jx,ty1..ty11,jy` (cm) — the same layout
/// as `glossa corpus`, so the feedforward training can read both.
pub fn history_csv(h: &[Iterate]) -> String {
    let mut s = String::from("iteration,accepted,distance_cm");
    for n in UNIT_NAMES {
        s.push(',');
        s.push_str(n);
    }
    for axis in ["x", "y"] {
        for i in 1..=11 {
            s.push_str(&format!(",t{axis}{i}"));
        }
        s.push_str(&format!(",j{axis}"));
    }
    s.push('\n');
    for it in h {
        s.push_str(&format!(
            "{},{},{:?}",
            it.iteration, it.accepted as u8, it.distance_cm
        ));
        for a in it.activations {
            s.push_str(&format!(",{a:?}"));
        }
        for v in to_pca_vector(&it.posture) {
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    s
}

/// Posture of pattern `act` probed from the current state, with the state restored afterwards
/// (finite-difference probes of Eq. 4.9 and of the QP sensitivities).
pub(crate) fn probe(
    sim: &mut Simulator,
    from: &[f64; N_UNITS],
    act: &[f64; N_UNITS],
) -> Result<Posture> {
    let q0 = sim.q().to_vec();
    let r = settle(sim, from, act);
    sim.set_q(&q0);
    r
}
