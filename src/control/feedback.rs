//! Feedback error learning (thesis §4.2, Fig. 4.4): the muscle activation adjuster driven by
//! the dynamic PCA workspace (Eq. 4.6–4.10), accept-if-closer (Eq. 4.5), drop the smallest
//! adjustment on a failure, stop at D < TH or after n failures.
//!
//! Extensions, all off with [`FeedbackOptions::faithful`]:
//! * **step control** — the step Δa is scaled so that its predicted PCA displacement
//!   Σ (Δa_i / u_i) V_i does not overshoot the target vector V_t (a line search along the
//!   prediction). Fixed unit increments overshoot near the target and waste iterations on
//!   failures (the "knee points" and ripples of thesis Fig. 5.1).
//! * **refinement** — when the failure counter reaches n, instead of stopping, the step bound is
//!   halved (at most `max_halvings` times) and the muscle functions are re-measured at the
//!   current posture by Eq. 4.9 itself (18 probe solves) rather than interpolated by Eq. 4.10,
//!   whose eight reference workspaces are too coarse for the last millimetre — and compared in
//!   the full 24-D posture space, not the 6-D PCA space.
//! * **joint projection** in the refinement — Δa from the bounded least-squares projection of
//!   V_t onto the span of all V_i, instead of Eq. 4.7's projection onto each V_i alone, which
//!   counts the shared part of correlated units (GGp, GGm, MH) several times and stalls.
use super::qp::box_qp;
use super::{probe, try_candidate, Iterate, ReachOptions, ReachResult, StopReason};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::model_file::{PostureModel, K};
use crate::posture::pca::to_pca_vector;
use crate::posture::Posture;
use crate::sim::Simulator;

/// Options of the feedback error learning loop (thesis Fig. 4.4, Eq. 4.5–4.10).
#[derive(Debug, Clone)]
pub struct FeedbackOptions {
    /// Threshold, iteration cap and the other settings shared with the QP controller.
    pub reach: ReachOptions,
    /// Floor on the Eq. 4.4 unit increment (JC's fit gives ~1e-4, useless as a step).
    pub min_increment: f64,
    /// Scale Δa so the predicted move does not overshoot V_t (extension, see module doc).
    pub step_control: bool,
    /// Step halvings (with local Eq. 4.9 muscle functions) after n failures; 0 = the thesis.
    pub max_halvings: usize,
    /// Whether negative contributions lower active units (Eq. 4.7 allows Δa < 0; the thesis
    /// clamps at 0). Default true.
    pub allow_decrease: bool,
    /// In the refinement, solve for Δa jointly over the local V_i (see `reach`). Default true.
    pub joint_refine: bool,
}

impl Default for FeedbackOptions {
    fn default() -> Self {
        FeedbackOptions {
            reach: ReachOptions::default(),
            min_increment: 0.01,
            step_control: true,
            max_halvings: 8,
            allow_decrease: true,
            joint_refine: true,
        }
    }
}

impl FeedbackOptions {
    /// The loop exactly as Fig. 4.4 (still with the increment floor and the iteration cap).
    pub fn faithful(reach: ReachOptions) -> Self {
        FeedbackOptions {
            reach,
            step_control: false,
            max_halvings: 0,
            ..Default::default()
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// V_t (Eq. 4.8) and the V_i per unit increment `du` from the dynamic workspace (Eq. 4.10) at
/// posture `p`, in the 6-D PCA space: what the thesis's loop sees. The workspaces were built with
/// the model's own increments, so V_i is rescaled linearly by du_i/u_i(model).
pub fn workspace_vectors(
    pm: &PostureModel,
    p: &Posture,
    target: &Posture,
    du: &[f64; N_UNITS],
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let cur = pm.project(p);
    let ct = pm.project(target);
    let du_model = pm.unit_increments();
    let v = pm.muscle_functions_at(&cur);
    let vs = (0..N_UNITS)
        .map(|u| {
            let s = du[u] / du_model[u].max(1e-12);
            v[u].iter().map(|x| x * s).collect()
        })
        .collect();
    ((0..K).map(|k| ct[k] - cur[k]).collect(), vs)
}

/// Target vector V_t (Eq. 4.8) and muscle-function vectors V_i per (floored) unit increment `du`.
/// From the dynamic workspace (Eq. 4.10, built with the model's increments, rescaled linearly),
/// in the 6-D PCA space; or, when `local`, measured at the current state by Eq. 4.9 itself,
/// V_i = P(a + du_i e_i) − P(a), in the full 24-D posture space: the 6-D projection hides the
/// residual that is left near the target (the model's reconstruction error is ~0.01 cm mean).
#[allow(clippy::too_many_arguments)]
fn vectors(
    sim: &mut Simulator,
    pm: &PostureModel,
    a: &[f64; N_UNITS],
    p: &Posture,
    target: &Posture,
    du: &[f64; N_UNITS],
    enabled: &[bool; N_UNITS],
    local: bool,
    solves: &mut usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    if !local {
        return workspace_vectors(pm, p, target, du);
    }
    let pv = to_pca_vector(p);
    let tv = to_pca_vector(target);
    let mut vs = vec![vec![0.0; 24]; N_UNITS];
    for u in (0..N_UNITS).filter(|&u| enabled[u]) {
        let (b, sign) = probe_pattern(a, du, u);
        *solves += 1;
        if let Ok(pu) = probe(sim, a, &b) {
            let c = to_pca_vector(&pu);
            vs[u] = (0..24).map(|k| sign * (c[k] - pv[k])).collect();
        }
    }
    ((0..24).map(|k| tv[k] - pv[k]).collect(), vs)
}

/// Eq. 4.9's probe of unit `u` at `a`: the pattern with `u` raised by `du[u]` and the sign of the
/// difference (forward; backward, negated, when the increment would pass the upper bound 1).
pub fn probe_pattern(a: &[f64; N_UNITS], du: &[f64; N_UNITS], u: usize) -> ([f64; N_UNITS], f64) {
    let (h, sign) = if a[u] + du[u] <= 1.0 {
        (du[u], 1.0)
    } else {
        (-du[u], -1.0)
    };
    let mut b = *a;
    b[u] = (a[u] + h).clamp(0.0, 1.0);
    (b, sign)
}

/// Reach `target` from the simulator's current state, which must be the equilibrium of `start`.
pub fn reach(
    sim: &mut Simulator,
    pm: &PostureModel,
    target: &Posture,
    start: &[f64; N_UNITS],
    opts: &FeedbackOptions,
) -> Result<ReachResult> {
    let ro = &opts.reach;
    let en = ro.enabled;
    let n_units = en.iter().filter(|&&e| e).count().max(1);
    let du: [f64; N_UNITS] =
        std::array::from_fn(|u| pm.unit_increments()[u].max(opts.min_increment));
    let mut a: [f64; N_UNITS] = std::array::from_fn(|u| if en[u] { start[u] } else { 0.0 });
    let mut p = sim.posture();
    let mut d = p.distance(target);
    let mut history = vec![Iterate {
        iteration: 0,
        activations: a,
        posture: p,
        distance_cm: d,
        accepted: true,
        state: None,
    }];
    let (mut iterations, mut solves) = (0usize, 0usize);
    // Step scale: halved when n failures in a row; kept once refined (we are near the target).
    let mut shrink = 1.0;
    let mut halvings = 0;
    let mut local = false;
    let stop = 'outer: loop {
        if d < ro.threshold {
            break StopReason::Threshold;
        }
        if iterations >= ro.max_iterations {
            break StopReason::MaxIterations;
        }
        // Target vector (Eq. 4.8) and muscle functions at the current position (Eq. 4.9–4.10).
        let (vt, v) = vectors(sim, pm, &a, &p, target, &du, &en, local, &mut solves);
        let vt_norm = dot(&vt, &vt).sqrt().max(1e-12);
        // Contributions by projection (Eq. 4.7).
        let c: [f64; N_UNITS] = std::array::from_fn(|u| {
            if en[u] {
                dot(&v[u], &vt) / vt_norm
            } else {
                0.0
            }
        });
        let cmax = c.iter().cloned().fold(0.0, f64::max);
        let mut da = [0.0; N_UNITS];
        if cmax > 0.0 {
            for u in 0..N_UNITS {
                if c[u] > 0.0 || (opts.allow_decrease && c[u] < 0.0 && a[u] > 0.0) {
                    da[u] = shrink * du[u] * c[u] / cmax;
                }
            }
        }
        if local && opts.joint_refine {
            // Refinement: contributions by projection onto the span of all V_i jointly
            // (bounded least squares in unit-increment coordinates, |x_i| ≤ 4·shrink), instead
            // of onto each V_i separately — Eq. 4.7 ignores that the V_i are correlated, which
            // is why the greedy steps stall a few hundredths of a cm from the target.
            let h: Vec<Vec<f64>> = (0..N_UNITS)
                .map(|i| {
                    (0..N_UNITS)
                        .map(|j| dot(&v[i], &v[j]) + if i == j { 1e-6 } else { 0.0 })
                        .collect()
                })
                .collect();
            let g: Vec<f64> = (0..N_UNITS).map(|i| -dot(&v[i], &vt)).collect();
            let lim = 4.0 * shrink;
            let lo: Vec<f64> = (0..N_UNITS)
                .map(|u| {
                    if en[u] {
                        (-a[u] / du[u]).max(-lim)
                    } else {
                        0.0
                    }
                })
                .collect();
            let hi: Vec<f64> = (0..N_UNITS)
                .map(|u| {
                    if en[u] {
                        ((1.0 - a[u]) / du[u]).min(lim)
                    } else {
                        0.0
                    }
                })
                .collect();
            let x = box_qp(&h, &g, &lo, &hi, 500);
            da = std::array::from_fn(|u| x[u] * du[u]);
        } else if opts.step_control {
            // Predicted displacement of the step; scale it onto the target vector.
            let pred: Vec<f64> = (0..vt.len())
                .map(|k| (0..N_UNITS).map(|u| da[u] / du[u] * v[u][k]).sum())
                .collect();
            let pp = dot(&pred, &pred);
            let pv = dot(&pred, &vt);
            if pp > 0.0 && pv > 0.0 && pv < pp {
                let s = pv / pp;
                da.iter_mut().for_each(|x| *x *= s);
            }
        }
        // Try the step; on a failure drop the smallest non-zero |Δa| and count (Fig. 4.4).
        let mut counter = 0;
        loop {
            let a_new: [f64; N_UNITS] = std::array::from_fn(|u| {
                if en[u] {
                    (a[u] + da[u]).clamp(0.0, 1.0)
                } else {
                    0.0
                }
            });
            let eff: [f64; N_UNITS] = std::array::from_fn(|u| a_new[u] - a[u]);
            if counter >= n_units || eff.iter().all(|x| x.abs() < 1e-12) {
                break;
            }
            if iterations >= ro.max_iterations {
                break 'outer StopReason::MaxIterations;
            }
            iterations += 1;
            solves += 1;
            let (pn, dn, accepted) =
                try_candidate(sim, &a, &a_new, target, p, d, iterations, &mut history);
            if accepted {
                a = a_new;
                p = pn;
                d = dn;
                continue 'outer;
            }
            counter += 1;
            // Adjuster on failure: the smallest non-zero effective Δa is set to 0.
            if let Some(u) = (0..N_UNITS)
                .filter(|&u| eff[u].abs() > 1e-12)
                .min_by(|&x, &y| eff[x].abs().total_cmp(&eff[y].abs()))
            {
                da[u] = 0.0;
            }
        }
        if halvings >= opts.max_halvings {
            break StopReason::Failures;
        }
        halvings += 1;
        shrink *= 0.5;
        local = true;
    };
    Ok(ReachResult {
        activations: a,
        posture: p,
        distance_cm: d,
        iterations,
        solves,
        stop_reason: stop,
        history,
    })
}
