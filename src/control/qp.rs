//! The inverse used by ArtiSynth (Stavness et al. 2012), for comparison with the feedback loop:
//! finite-difference posture sensitivities J = ∂P/∂a at the current pattern (one warm-started
//! probe solve per unit), then the bounded, L2-regularised least-squares step
//!   min |J Δa − (P_t − P)|² + λ |a + Δa|²   s.t.  0 ≤ a + Δa ≤ 1,  |Δa_i| ≤ δ,
//! solved by projected Gauss–Seidel (exact coordinate minimisation of a convex box QP), then a
//! backtracking line search on the true D (Eq. 4.5); repeated until D < TH or no step helps.
use super::{probe, try_candidate, Iterate, ReachOptions, ReachResult, StopReason};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::pca::to_pca_vector;
use crate::posture::Posture;
use crate::sim::Simulator;

/// Options of the bounded least-squares inverse (Stavness et al. 2012).
#[derive(Debug, Clone)]
pub struct QpOptions {
    /// Threshold, iteration cap and the other settings shared with the feedback loop.
    pub reach: ReachOptions,
    /// L2 weight on the activations (cm² per activation²): picks the least-effort pattern among
    /// equivalent ones (Stavness et al.'s minimum-activation criterion).
    pub lambda: f64,
    /// Finite-difference step for J.
    pub fd_step: f64,
    /// Trust region |Δa_i| ≤ δ: the linearisation holds only nearby.
    pub trust: f64,
}

impl Default for QpOptions {
    fn default() -> Self {
        QpOptions {
            reach: ReachOptions::default(),
            lambda: 1e-4,
            fd_step: 0.01,
            trust: 0.2,
        }
    }
}

/// Minimise ½ xᵀHx + gᵀx over lo ≤ x ≤ hi (H symmetric positive semidefinite with a positive
/// diagonal, n small) by projected Gauss–Seidel. Every iterate lies in the box by construction.
pub fn box_qp(h: &[Vec<f64>], g: &[f64], lo: &[f64], hi: &[f64], sweeps: usize) -> Vec<f64> {
    let n = g.len();
    let mut x: Vec<f64> = (0..n).map(|i| 0.0f64.clamp(lo[i], hi[i])).collect();
    for _ in 0..sweeps {
        let mut change = 0.0f64;
        for i in 0..n {
            if h[i][i] <= 0.0 {
                continue;
            }
            let grad: f64 = g[i] + (0..n).map(|j| h[i][j] * x[j]).sum::<f64>();
            let xi = (x[i] - grad / h[i][i]).clamp(lo[i], hi[i]);
            change = change.max((xi - x[i]).abs());
            x[i] = xi;
        }
        if change < 1e-12 {
            break;
        }
    }
    x
}

/// Gauss–Newton normal equations of residual r with sensitivities `jac` (one row per
/// parameter): H = JᵀJ (+1e-9 on the diagonal, so a parameter without effect stays put) and
/// g = Jᵀr, the inputs of [`box_qp`].
pub fn normal_equations(jac: &[Vec<f64>], r: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let np = jac.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let h = (0..np)
        .map(|i| {
            (0..np)
                .map(|j| dot(&jac[i], &jac[j]) + if i == j { 1e-9 } else { 0.0 })
                .collect()
        })
        .collect();
    let g = jac.iter().map(|row| dot(row, r)).collect();
    (h, g)
}

/// Reach `target` from the simulator's current state (the equilibrium of `start`).
pub fn reach(
    sim: &mut Simulator,
    target: &Posture,
    start: &[f64; N_UNITS],
    opts: &QpOptions,
) -> Result<ReachResult> {
    let ro = &opts.reach;
    let en = ro.enabled;
    let tv = to_pca_vector(target);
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
    let mut trust = opts.trust;
    let stop = 'outer: loop {
        if d < ro.threshold {
            break StopReason::Threshold;
        }
        if iterations >= ro.max_iterations {
            break StopReason::MaxIterations;
        }
        let pv = to_pca_vector(&p);
        // Sensitivities: J[:, u] = (P(a + h e_u) − P(a)) / h, backward at the upper bound.
        let mut jac = vec![[0.0f64; 24]; N_UNITS];
        for u in (0..N_UNITS).filter(|&u| en[u]) {
            let h = if a[u] + opts.fd_step <= 1.0 {
                opts.fd_step
            } else {
                -opts.fd_step
            };
            let mut b = a;
            b[u] += h;
            solves += 1;
            if let Ok(pu) = probe(sim, &a, &b) {
                let v = to_pca_vector(&pu);
                jac[u] = std::array::from_fn(|k| (v[k] - pv[k]) / h);
            }
        }
        let r: [f64; 24] = std::array::from_fn(|k| tv[k] - pv[k]);
        // Normal equations of the regularised least squares.
        let hm: Vec<Vec<f64>> = (0..N_UNITS)
            .map(|i| {
                (0..N_UNITS)
                    .map(|j| {
                        let jj: f64 = (0..24).map(|k| jac[i][k] * jac[j][k]).sum();
                        jj + if i == j { opts.lambda } else { 0.0 }
                    })
                    .collect()
            })
            .collect();
        let g: Vec<f64> = (0..N_UNITS)
            .map(|i| -(0..24).map(|k| jac[i][k] * r[k]).sum::<f64>() + opts.lambda * a[i])
            .collect();
        let lo: Vec<f64> = (0..N_UNITS)
            .map(|u| if en[u] { (-a[u]).max(-trust) } else { 0.0 })
            .collect();
        let hi: Vec<f64> = (0..N_UNITS)
            .map(|u| if en[u] { (1.0 - a[u]).min(trust) } else { 0.0 })
            .collect();
        let step = box_qp(&hm, &g, &lo, &hi, 500);
        // Backtracking on the true D.
        let mut t = 1.0;
        for _ in 0..5 {
            if iterations >= ro.max_iterations {
                break 'outer StopReason::MaxIterations;
            }
            let a_new: [f64; N_UNITS] =
                std::array::from_fn(|u| (a[u] + t * step[u]).clamp(0.0, 1.0));
            iterations += 1;
            solves += 1;
            let (pn, dn, accepted) =
                try_candidate(sim, &a, &a_new, target, p, d, iterations, &mut history);
            if accepted {
                a = a_new;
                p = pn;
                // Progress too small to matter: a stationary point of the linearised problem.
                let gain = d - dn;
                d = dn;
                if gain < 1e-5 {
                    break 'outer StopReason::NoProgress;
                }
                continue 'outer;
            }
            t *= 0.5;
        }
        trust *= 0.5;
        if trust < 1e-3 {
            break StopReason::NoProgress;
        }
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
