//! Articulatory inversion from a measured area function: the activations, and the lip tube,
//! whose tract best matches a target tract (glottis → lips).
//!
//! Objective (minimised over activations a ∈ [0, a_max] and the lip tube):
//!
//!   J = (1/N) Σ_k (ln A_m(u_k) − ln A_t(u_k))²  +  (w_F/3) Σ_{i≤3} (ln F_m,i − ln F_t,i)²  +  λ |a|²
//!
//! with both tracts sampled at N points u_k of their *normalised* length (0 glottis, 1 lips),
//! areas floored at [`AREA_FLOOR_CM2`] (a closure in the target is a section at the floor, and
//! the model reaches it when its tongue seals against the wall), F_i both tracts' formants through
//! the same tube model. Log areas because acoustics depend on area ratios (a 0.1 vs 0.2 cm²
//! constriction matters as much as 2 vs 4 cm²) and because MRI areas carry a roughly constant
//! relative error; the normalised length compares shapes of tracts of different lengths (the
//! model's is its own), and the formant term, in log Hz (a perceptual, ratio scale), holds the
//! length and the fine shape that the log-area term weighs little. λ picks the least effort
//! among equivalent patterns. With a closure in the target the formant term is dropped (a
//! sealed tract has no meaningful F1) and the samples around the closure weigh
//! [`CLOSURE_WEIGHT`] times more (the closure is what makes a stop that stop).
//!
//! Method: Gauss–Newton with finite-difference sensitivities (one warm-started static solve per
//! unit, as the QP posture inverse, Stavness et al. 2012), a box QP step under a trust region,
//! a backtracking line search on the true J, repeated until J stops falling.
use super::qp::{box_qp, normal_equations};
use super::settle;
use super::StopReason;
use crate::acoustics::area3d::Extractor;
use crate::acoustics::LIP_SECTION_CM;
use crate::acoustics::{formants, AreaFunction, LipTube, TractOptions, AREA_FLOOR_CM2};
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;

/// Physiological bounds of the lip tube (cm², cm): a closed-rounded /u/ 0.1 cm² to a wide /a/
/// 6 cm², 0.5 cm (spread) to 2.5 cm (protruded) (Story, Titze & Hoffman 1996; Fant 1960).
pub const LIP_AREA_CM2: (f64, f64) = (0.1, 6.0);
/// Physiological bounds of the lip tube length (cm); see [`LIP_AREA_CM2`].
pub const LIP_LENGTH_CM: (f64, f64) = (0.5, 2.5);

/// Samples along the normalised length.
pub const SAMPLES: usize = 60;

/// Weight of the log-area samples within [`CLOSURE_SPAN`] of a closed target section: a stop's
/// closure is what makes it that stop, so missing it costs as much as missing the shape of
/// [`CLOSURE_WEIGHT`]² as many open samples.
pub const CLOSURE_WEIGHT: f64 = 3.0;
/// Half-width of the weighted span around a closure, as a fraction of the tract's length.
pub const CLOSURE_SPAN: f64 = 0.04;

/// A target tract: sections glottis → lips (cm, cm²).
#[derive(Debug, Clone)]
pub struct TractTarget {
    /// (length cm, area cm²) per section, glottis first.
    pub sections: Vec<(f64, f64)>,
}

impl TractTarget {
    /// A target from its sections; errors with fewer than two, or a length ≤ 0 or area < 0.
    pub fn new(sections: Vec<(f64, f64)>) -> Result<TractTarget> {
        if sections.len() < 2 {
            return Err(GlossaError::Invalid(
                "a target area function needs at least two sections".into(),
            ));
        }
        if sections
            .iter()
            .any(|&(l, a)| !(l.is_finite() && l > 0.0 && a.is_finite() && a >= 0.0))
        {
            return Err(GlossaError::Invalid(
                "target sections need finite lengths > 0 and areas ≥ 0".into(),
            ));
        }
        Ok(TractTarget { sections })
    }

    /// Total length of the target tract, cm.
    pub fn length_cm(&self) -> f64 {
        self.sections.iter().map(|s| s.0).sum()
    }

    /// Whether some section is at or below the area floor (a closure).
    pub fn has_closure(&self) -> bool {
        self.sections.iter().any(|s| s.1 <= AREA_FLOOR_CM2 * 1.0001)
    }

    /// The target as an [`AreaFunction`].
    pub fn area_function(&self) -> Result<AreaFunction> {
        AreaFunction::from_cm(&self.sections)
    }

    /// Per-sample weights of the log-area term: [`CLOSURE_WEIGHT`] near closed sections, else 1.
    fn sample_weights(&self) -> Vec<f64> {
        let total = self.length_cm();
        let mut closed = Vec::new();
        let mut pos = 0.0;
        for &(l, a) in &self.sections {
            if a <= AREA_FLOOR_CM2 * 1.0001 {
                closed.push((pos + 0.5 * l) / total);
            }
            pos += l;
        }
        (0..SAMPLES)
            .map(|k| {
                let u = (k as f64 + 0.5) / SAMPLES as f64;
                if closed.iter().any(|c| (c - u).abs() <= CLOSURE_SPAN) {
                    CLOSURE_WEIGHT
                } else {
                    1.0
                }
            })
            .collect()
    }

    /// The target's lip opening: the mean area of its last centimetre (the start value of the
    /// lip tube's area).
    fn lip_area_guess(&self) -> f64 {
        let (mut len, mut sum) = (0.0, 0.0);
        for &(l, a) in self.sections.iter().rev() {
            if len >= 1.0 {
                break;
            }
            len += l;
            sum += l * a;
        }
        (sum / len.max(1e-9)).clamp(LIP_AREA_CM2.0, LIP_AREA_CM2.1)
    }
}

/// ln(area) at N points of the normalised length of `sections` (cm, cm²).
pub fn log_area_profile(sections: &[(f64, f64)]) -> Vec<f64> {
    let total: f64 = sections.iter().map(|s| s.0).sum();
    let mut out = Vec::with_capacity(SAMPLES);
    let (mut i, mut end) = (0usize, sections[0].0);
    for k in 0..SAMPLES {
        let u = (k as f64 + 0.5) / SAMPLES as f64 * total;
        while u > end && i + 1 < sections.len() {
            i += 1;
            end += sections[i].0;
        }
        out.push(sections[i].1.max(AREA_FLOOR_CM2).ln());
    }
    out
}

/// Options of a tract reach.
#[derive(Debug, Clone)]
pub struct TractReachOptions {
    /// Units that may be used.
    pub enabled: [bool; N_UNITS],
    /// Upper bound of every activation.
    pub a_max: f64,
    /// Weight of the formant term (ignored when the target has a closure).
    pub formant_weight: f64,
    /// Effort weight λ.
    pub lambda: f64,
    /// Finite-difference step of the activation sensitivities.
    pub fd_step: f64,
    /// Trust region of one step, in activation.
    pub trust: f64,
    /// Cap on Gauss–Newton iterations.
    pub max_iterations: usize,
    /// Starting patterns tried (the best by J is the start); rest is always tried.
    pub seeds: Vec<[f64; N_UNITS]>,
}

impl Default for TractReachOptions {
    fn default() -> Self {
        TractReachOptions {
            enabled: [true; N_UNITS],
            a_max: 1.0,
            formant_weight: 1.0,
            lambda: 1e-3,
            fd_step: 0.02,
            trust: 0.3,
            max_iterations: 25,
            seeds: Vec::new(),
        }
    }
}

/// Parameters: activations, then ln(lip area), lip length (cm).
#[derive(Debug, Clone, Copy)]
struct Params {
    a: [f64; N_UNITS],
    ln_lip: f64,
    lip_len: f64,
}

impl Params {
    fn lips(&self) -> LipTube {
        LipTube {
            area_cm2: self.ln_lip.exp(),
            length_cm: self.lip_len,
        }
    }
}

/// What the model does at one parameter set.
#[derive(Debug, Clone)]
struct Eval {
    residual: Vec<f64>,
    objective: f64,
    log_area_rms: f64,
    area_function: AreaFunction,
    formants_hz: Vec<f64>,
}

/// The result of a tract reach.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TractReach {
    /// The 18 unit activations found, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// The lip tube found (cm², cm).
    pub lips: LipTube,
    /// The reached tract, lip tube included: [distance_from_glottis_cm, area_cm2] per section.
    pub area_function: Vec<[f64; 2]>,
    /// Formants of the reached tract, Hz.
    pub formants_hz: Vec<f64>,
    /// Formants of the target tract through the same tube model, Hz.
    pub target_formants_hz: Vec<f64>,
    /// RMS of ln(A_model / A_target) over the normalised length.
    pub log_area_rms: f64,
    /// Final value of the objective J (module doc).
    pub objective: f64,
    /// The reached 12-point posture, cm.
    pub posture: Posture,
    /// Gauss–Newton iterations (each one Jacobian and a line search).
    pub iterations: usize,
    /// Static solves in all (probes included).
    pub solves: usize,
    /// Why the Gauss–Newton iteration stopped.
    pub stop_reason: StopReason,
    /// J after each accepted step (the start first).
    pub history: Vec<f64>,
}

struct Problem<'a> {
    ext: &'a Extractor,
    target_profile: Vec<f64>,
    weights: Vec<f64>,
    target_formants: Vec<f64>,
    formant_weight: f64,
    lambda: f64,
    tract: TractOptions,
}

impl Problem<'_> {
    /// The residual at the simulator's current equilibrium with lip tube `lips`.
    fn eval(&self, sim: &Simulator, p: &Params) -> Result<Eval> {
        let af = self
            .ext
            .extract_sim(sim)?
            .area_function()?
            .with_lips(&p.lips(), LIP_SECTION_CM)?;
        let sections: Vec<(f64, f64)> = af
            .sections
            .iter()
            .map(|s| (s.length_m * 100.0, s.area_m2 * 1e4))
            .collect();
        let prof = log_area_profile(&sections);
        let n = SAMPLES as f64;
        let plain: Vec<f64> = prof
            .iter()
            .zip(&self.target_profile)
            .map(|(m, t)| (m - t) / n.sqrt())
            .collect();
        let rms = (plain.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let mut r: Vec<f64> = plain
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| x * w)
            .collect();
        let fm: Vec<f64> = formants(&af, &self.tract)
            .iter()
            .map(|f| f.freq_hz)
            .collect();
        let wf = (self.formant_weight / 3.0).sqrt();
        for i in 0..3 {
            let d = match (fm.get(i), self.target_formants.get(i)) {
                (Some(m), Some(t)) if self.formant_weight > 0.0 => (m / t).ln(),
                _ => 0.0,
            };
            r.push(wf * d);
        }
        r.extend(p.a.iter().map(|a| self.lambda.sqrt() * a));
        let objective = r.iter().map(|x| x * x).sum();
        Ok(Eval {
            residual: r,
            objective,
            log_area_rms: rms,
            area_function: af,
            formants_hz: fm,
        })
    }
}

/// Reach `target` from rest (the simulator is reset to rest first).
pub fn reach_tract(
    sim: &mut Simulator,
    ext: &Extractor,
    target: &TractTarget,
    opts: &TractReachOptions,
) -> Result<TractReach> {
    let tract = TractOptions::default();
    let taf = target.area_function()?;
    let target_formants: Vec<f64> = formants(&taf, &tract).iter().map(|f| f.freq_hz).collect();
    let pb = Problem {
        ext,
        target_profile: log_area_profile(&target.sections),
        weights: target.sample_weights(),
        target_formants: target_formants.clone(),
        formant_weight: if target.has_closure() {
            0.0
        } else {
            opts.formant_weight
        },
        lambda: opts.lambda,
        tract,
    };
    let en = opts.enabled;
    let clamp = |a: [f64; N_UNITS]| -> [f64; N_UNITS] {
        std::array::from_fn(|u| {
            if en[u] {
                a[u].clamp(0.0, opts.a_max)
            } else {
                0.0
            }
        })
    };
    let lip0 = target.lip_area_guess();
    let mut solves = 0usize;
    // The best seed by J (each from rest).
    let rest_q = sim.rest_q();
    let mut start: Option<(Params, Eval, Vec<f64>)> = None;
    let zero = [0.0; N_UNITS];
    for seed in std::iter::once(zero).chain(opts.seeds.iter().copied()) {
        let p = Params {
            a: clamp(seed),
            ln_lip: lip0.ln(),
            lip_len: 1.0,
        };
        sim.set_q(&rest_q);
        solves += 1;
        if settle(sim, &zero, &p.a).is_err() {
            continue;
        }
        let e = pb.eval(sim, &p)?;
        if start.as_ref().is_none_or(|s| e.objective < s.1.objective) {
            start = Some((p, e, sim.q().to_vec()));
        }
    }
    let (mut p, mut cur, q) = start.ok_or_else(|| {
        GlossaError::Solver("tract reach: no starting pattern could be solved".into())
    })?;
    sim.set_q(&q);
    let mut history = vec![cur.objective];
    let mut trust = opts.trust;
    let mut iterations = 0;
    let np = N_UNITS + 2;
    let stop = loop {
        if iterations >= opts.max_iterations {
            break StopReason::MaxIterations;
        }
        iterations += 1;
        // Sensitivities of the residual to each parameter.
        let m = cur.residual.len();
        let mut jac = vec![vec![0.0; m]; np];
        for u in (0..N_UNITS).filter(|&u| en[u]) {
            let h = if p.a[u] + opts.fd_step <= opts.a_max {
                opts.fd_step
            } else {
                -opts.fd_step
            };
            let mut b = p;
            b.a[u] += h;
            let q0 = sim.q().to_vec();
            solves += 1;
            if settle(sim, &p.a, &b.a).is_ok() {
                if let Ok(e) = pb.eval(sim, &b) {
                    for k in 0..m {
                        jac[u][k] = (e.residual[k] - cur.residual[k]) / h;
                    }
                }
            }
            sim.set_q(&q0);
        }
        for (j, h) in [(N_UNITS, 0.05), (N_UNITS + 1, 0.05)] {
            let mut b = p;
            if j == N_UNITS {
                b.ln_lip += h;
            } else {
                b.lip_len += h;
            }
            let e = pb.eval(sim, &b)?;
            for k in 0..m {
                jac[j][k] = (e.residual[k] - cur.residual[k]) / h;
            }
        }
        // Gauss–Newton step in the box ∩ trust region (lip parameters: their own scales).
        let (hm, g) = normal_equations(&jac, &cur.residual);
        let (ll, lh) = (LIP_AREA_CM2.0.ln(), LIP_AREA_CM2.1.ln());
        let mut lo = vec![0.0; np];
        let mut hi = vec![0.0; np];
        for u in (0..N_UNITS).filter(|&u| en[u]) {
            lo[u] = (-p.a[u]).max(-trust);
            hi[u] = (opts.a_max - p.a[u]).min(trust);
        }
        lo[N_UNITS] = (ll - p.ln_lip).max(-2.0 * trust);
        hi[N_UNITS] = (lh - p.ln_lip).min(2.0 * trust);
        lo[N_UNITS + 1] = (LIP_LENGTH_CM.0 - p.lip_len).max(-trust);
        hi[N_UNITS + 1] = (LIP_LENGTH_CM.1 - p.lip_len).min(trust);
        let step = box_qp(&hm, &g, &lo, &hi, 500);
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..4 {
            let cand = Params {
                a: clamp(std::array::from_fn(|u| p.a[u] + t * step[u])),
                ln_lip: (p.ln_lip + t * step[N_UNITS]).clamp(ll, lh),
                lip_len: (p.lip_len + t * step[N_UNITS + 1])
                    .clamp(LIP_LENGTH_CM.0, LIP_LENGTH_CM.1),
            };
            let q0 = sim.q().to_vec();
            solves += 1;
            if settle(sim, &p.a, &cand.a).is_ok() {
                if let Ok(e) = pb.eval(sim, &cand) {
                    if e.objective < cur.objective {
                        accepted = Some((cand, e));
                        break;
                    }
                }
            }
            sim.set_q(&q0);
            t *= 0.5;
        }
        match accepted {
            Some((cand, e)) => {
                let gain = cur.objective - e.objective;
                p = cand;
                cur = e;
                history.push(cur.objective);
                if gain < 1e-4 * cur.objective.max(1e-6) {
                    break StopReason::NoProgress;
                }
            }
            None => {
                trust *= 0.5;
                if trust < 0.02 {
                    break StopReason::NoProgress;
                }
            }
        }
    };
    Ok(TractReach {
        activations: p.a,
        lips: p.lips(),
        area_function: cur.area_function.profile_cm(),
        formants_hz: cur.formants_hz.clone(),
        target_formants_hz: target_formants,
        log_area_rms: cur.log_area_rms,
        objective: cur.objective,
        posture: sim.posture(),
        iterations,
        solves,
        stop_reason: stop,
        history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_samples_normalised_length() {
        // Two tracts of different length but the same shape give the same profile.
        let a = log_area_profile(&[(5.0, 1.0), (5.0, 4.0)]);
        let b = log_area_profile(&[(8.0, 1.0), (8.0, 4.0)]);
        assert_eq!(a, b);
        assert!((a[0] - 0.0).abs() < 1e-12 && (a[SAMPLES - 1] - 4f64.ln()).abs() < 1e-12);
        // A closure is floored, not −∞.
        let c = log_area_profile(&[(5.0, 0.0), (5.0, 1.0)]);
        assert!((c[0] - AREA_FLOOR_CM2.ln()).abs() < 1e-12);
    }

    #[test]
    fn bad_targets_are_rejected() {
        assert!(TractTarget::new(vec![(1.0, 1.0)]).is_err());
        assert!(TractTarget::new(vec![(1.0, 1.0), (0.0, 1.0)]).is_err());
        assert!(TractTarget::new(vec![(1.0, -1.0), (1.0, 1.0)]).is_err());
        assert!(TractTarget::new(vec![(1.0, f64::NAN), (1.0, 1.0)]).is_err());
        let t = TractTarget::new(vec![(1.0, 0.0), (1.0, 1.0)]).unwrap();
        assert!(t.has_closure());
    }
}
