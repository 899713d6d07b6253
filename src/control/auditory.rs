//! Auditory feedback (thesis §6.3's first future work): reach formant targets by
//! correcting the articulatory target — the 6-D PCA posture and the lip tube — and letting the
//! somatosensory machinery (the feedback loop of Fig. 4.4, or the feedforward mapping refined by
//! it) reach each corrected target.
//!
//! 1. The target generator (`control::target_generator`) gives the first target (c₀, lips₀).
//! 2. The somatosensory stage reaches c₀ from rest; the lip tube is then fitted on the reached
//!    tract (the lips are not part of the FE model: a tube appended to its area function, so
//!    its effect is exact and costs no solve).
//! 3. Each auditory iteration linearises ln F (log-Hz, `acoustics::auditory`) in the target:
//!    the lip columns by finite differences on the current tract, the posture columns from the
//!    generator's local regression, corrected by Broyden's update after every reach (what the
//!    last correction did is the best evidence of what the next will do). A bounded
//!    Gauss–Newton step (`qp::box_qp`) within a trust region and the table's range moves the
//!    target from the reached posture; the feedback loop reaches it, warm-started, to a
//!    threshold below the size of the move (else a small correction would already count as
//!    reached and change nothing), within a smaller cap than the first reach's (the candidate
//!    is judged by its sound, not by how close it came to its posture target).
//! 4. The new state is accepted only if the error fell; otherwise the state is restored and the
//!    trust region halved. Stop: every given formant within the tolerance, or the trust region
//!    below its floor (no move improves), or the iteration cap.
use super::feedback::{self, FeedbackOptions};
use super::integrated;
use super::network::Network;
use super::qp::{box_qp, normal_equations};
use super::target_generator::{params, Guess, TargetGenerator, NP};
use super::tract::{LIP_AREA_CM2, LIP_LENGTH_CM};
use super::vowel_space::formants_with_lips;
use super::Iterate;
use crate::acoustics::area3d::Extractor;
use crate::acoustics::auditory::FormantTarget;
use crate::acoustics::{AreaFunction, LipTube};
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::model_file::{PostureModel, K};
use crate::posture::Posture;
use crate::sim::Simulator;

/// Options of a formant reach.
#[derive(Debug, Clone)]
pub struct AuditoryOptions {
    /// Stop when every given formant is within this many percent.
    pub tolerance_pct: f64,
    /// Cap on auditory iterations (each one somatosensory reach).
    pub max_iterations: usize,
    /// D threshold (cm) of the first somatosensory reach; later ones use less (module doc).
    pub threshold: f64,
    /// Smallest D threshold of a correction (cm).
    pub min_threshold: f64,
    /// Trust region of a step, in standard deviations of each target parameter over the table.
    pub trust: f64,
    /// Below this trust region no move is tried any more.
    pub min_trust: f64,
    /// The somatosensory loop (its `reach.max_iterations` caps each reach).
    pub feedback: FeedbackOptions,
    /// Hold the lip tube at this one instead of fitting it (`--lips VOWEL`).
    pub fixed_lips: Option<LipTube>,
    /// Cap on the feedback iterations of one correction's reach (the first reach has
    /// `feedback`'s): a correction is a small move from a reached posture, and the loop judges
    /// it by its sound, so a reach that has not arrived within the cap is heard as it is.
    pub correction_iterations: usize,
    /// Step halvings (each with 18 probe solves) of one correction's reach: past two, a
    /// correction's reach spent hundreds of solves on the last hundredths of a cm that the
    /// formants did not need.
    pub correction_halvings: usize,
}

impl Default for AuditoryOptions {
    fn default() -> Self {
        let mut feedback = FeedbackOptions::default();
        feedback.reach.max_iterations = 120;
        AuditoryOptions {
            tolerance_pct: crate::acoustics::auditory::TOLERANCE_PCT,
            max_iterations: 12,
            threshold: 0.05,
            min_threshold: 0.005,
            trust: 0.5,
            min_trust: 0.03,
            correction_iterations: 30,
            correction_halvings: 2,
            feedback,
            fixed_lips: None,
        }
    }
}

/// Why the auditory loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AuditoryStop {
    /// Every given formant within the tolerance.
    Tolerance,
    /// No move within the smallest trust region lowered the error.
    NoImprovement,
    /// The iteration cap.
    MaxIterations,
}

impl AuditoryStop {
    /// Kebab-case name of the stop reason, as printed and serialised.
    pub fn as_str(self) -> &'static str {
        match self {
            AuditoryStop::Tolerance => "tolerance",
            AuditoryStop::NoImprovement => "no-improvement",
            AuditoryStop::MaxIterations => "max-iterations",
        }
    }
}

/// One auditory iteration: the target tried and what it sounded like.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AuditoryStep {
    /// Auditory iteration number (0 = the generator's first target).
    pub iteration: usize,
    /// The pattern the somatosensory stage reached.
    pub activations: [f64; N_UNITS],
    /// The PCA target handed to the somatosensory stage.
    pub target_coords: [f64; K],
    /// Lip tube of this target (cm², cm).
    pub lips: LipTube,
    /// F1–F4 of the reached tract with that lip tube, Hz.
    pub formants_hz: [f64; 4],
    /// Mean square log-Hz error of the given formants.
    pub cost: f64,
    /// Eq. 4.5 distance of the reached posture from that target (cm).
    pub distance_cm: f64,
    /// Whether the step lowered the cost and was kept.
    pub accepted: bool,
    /// Static solves of this iteration's somatosensory reach.
    pub solves: usize,
    /// The reached configuration of an accepted step, when the simulator keeps states
    /// ([`crate::sim::Simulator::keep_states`]); a recording reads it instead of solving again.
    #[serde(skip)]
    pub state: Option<std::sync::Arc<Vec<f64>>>,
}

/// The result of a formant reach.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AuditoryReach {
    /// The 18 unit activations of the best pattern, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// The lip tube fitted with it (cm², cm).
    pub lips: LipTube,
    /// F1–F4 of the reached tract with that lip tube, Hz.
    pub formants_hz: [f64; 4],
    /// The reached 12-point posture, cm.
    pub posture: Posture,
    /// The last accepted PCA target.
    pub target_coords: [f64; K],
    /// The target generator's first guess.
    pub guess: Guess,
    /// Mean square log-Hz error of the given formants at the result.
    pub cost: f64,
    /// Auditory iterations run.
    pub iterations: usize,
    /// Static solves in all.
    pub solves: usize,
    /// Why the auditory loop stopped.
    pub stop_reason: AuditoryStop,
    /// Every auditory iteration, in order.
    pub steps: Vec<AuditoryStep>,
    /// Every somatosensory candidate simulated (the (activation, posture) pairs).
    #[serde(skip)]
    pub history: Vec<Iterate>,
}

/// What the model does at one accepted or candidate target.
#[derive(Debug, Clone)]
struct State {
    a: [f64; N_UNITS],
    q: Vec<f64>,
    posture: Posture,
    coords: [f64; K],
    tract: AreaFunction,
    lips: LipTube,
    formants: [f64; 4],
    cost: f64,
}

fn bounded_lips(l: LipTube) -> LipTube {
    LipTube {
        area_cm2: l.area_cm2.clamp(LIP_AREA_CM2.0, LIP_AREA_CM2.1),
        length_cm: l.length_cm.clamp(LIP_LENGTH_CM.0, LIP_LENGTH_CM.1),
    }
}

/// ln F of the given formants of `tract` under `lips`, and the cost.
fn hear(tract: &AreaFunction, lips: &LipTube, t: &FormantTarget) -> ([f64; 4], f64) {
    let f = formants_with_lips(tract, lips).unwrap_or([0.0; 4]);
    (f, t.cost(&f))
}

/// ∂ ln F_i / ∂ (ln lip area, lip length) on a fixed tract, by forward differences.
fn lip_sensitivity(tract: &AreaFunction, lips: &LipTube, t: &FormantTarget) -> Vec<[f64; 2]> {
    let r0 = t.log_residual(&hear(tract, lips, t).0);
    let h = 0.05f64;
    let wide = LipTube {
        area_cm2: lips.area_cm2 * h.exp(),
        ..*lips
    };
    let long = LipTube {
        length_cm: lips.length_cm + h,
        ..*lips
    };
    let ra = t.log_residual(&hear(tract, &wide, t).0);
    let rl = t.log_residual(&hear(tract, &long, t).0);
    (0..r0.len())
        .map(|i| [(ra[i] - r0[i]) / h, (rl[i] - r0[i]) / h])
        .collect()
}

/// Fit the lip tube on a fixed tract: bounded Gauss–Newton steps, each kept only if the cost
/// falls (a few formant evaluations, no solve).
fn fit_lips(tract: &AreaFunction, lips: LipTube, t: &FormantTarget) -> (LipTube, [f64; 4], f64) {
    let (mut best, (mut f, mut cost)) = (lips, hear(tract, &lips, t));
    for _ in 0..8 {
        let jl = lip_sensitivity(tract, &best, t);
        let jac: Vec<Vec<f64>> = (0..2).map(|k| jl.iter().map(|r| r[k]).collect()).collect();
        let (h, g) = normal_equations(&jac, &t.log_residual(&f));
        let lo = [
            LIP_AREA_CM2.0.ln() - best.area_cm2.ln(),
            LIP_LENGTH_CM.0 - best.length_cm,
        ];
        let hi = [
            LIP_AREA_CM2.1.ln() - best.area_cm2.ln(),
            LIP_LENGTH_CM.1 - best.length_cm,
        ];
        let s = box_qp(&h, &g, &lo, &hi, 100);
        let cand = bounded_lips(LipTube {
            area_cm2: best.area_cm2 * s[0].exp(),
            length_cm: best.length_cm + s[1],
        });
        let (fc, cc) = hear(tract, &cand, t);
        if cc >= cost * (1.0 - 1e-6) {
            break;
        }
        (best, f, cost) = (cand, fc, cc);
    }
    (best, f, cost)
}

/// The state the simulator is in (equilibrium of `a`), heard with `lips` (fitted unless fixed).
fn state_at(
    sim: &Simulator,
    ext: &Extractor,
    pm: &PostureModel,
    t: &FormantTarget,
    a: [f64; N_UNITS],
    lips: LipTube,
    fit: bool,
) -> Result<State> {
    let tract = ext.extract_sim(sim)?.area_function()?;
    let (lips, formants, cost) = if fit {
        fit_lips(&tract, lips, t)
    } else {
        let (f, c) = hear(&tract, &lips, t);
        (lips, f, c)
    };
    let posture = sim.posture();
    Ok(State {
        a,
        q: sim.q().to_vec(),
        posture,
        coords: pm.project(&posture),
        tract,
        lips,
        formants,
        cost,
    })
}

/// The learned inputs of a formant reach.
pub struct Plan<'a> {
    /// The posture model whose PCA coordinates the targets are in.
    pub pm: &'a PostureModel,
    /// The formant-to-target generator giving the first target.
    pub generator: &'a TargetGenerator,
    /// The feedforward mapping for integrated control; `None`: the feedback loop from rest.
    pub mapping: Option<&'a Network>,
}

/// The somatosensory reach of the first target from rest: integrated control with a mapping,
/// else the feedback loop. Returns the pattern, the candidates simulated and the solves.
fn first_reach(
    sim: &mut Simulator,
    rest_q: &[f64],
    plan: &Plan,
    tp: &Posture,
    opts: &AuditoryOptions,
) -> Result<([f64; N_UNITS], Vec<Iterate>, usize)> {
    sim.set_q(rest_q);
    Ok(match plan.mapping {
        Some(net) => {
            let o = integrated::reach(
                sim,
                rest_q,
                plan.pm,
                net,
                tp,
                opts.threshold,
                &opts.feedback,
            )?;
            (o.activations, o.history, o.solves)
        }
        None => {
            let mut fb = opts.feedback.clone();
            fb.reach.threshold = opts.threshold;
            let r = feedback::reach(sim, plan.pm, tp, &[0.0; N_UNITS], &fb)?;
            (r.activations, r.history, r.solves)
        }
    })
}

/// A formant reach taken one auditory iteration at a time: [`AuditoryLoop::start`] makes the
/// first guess and its somatosensory reach (iteration 0), each [`AuditoryLoop::step`] one
/// correction, accepted or rejected. [`reach_formants`] is `start`, `step` until a stop, then
/// [`AuditoryLoop::finish`]; the dashboard calls them one by one. Every call must get the same
/// simulator, extractor and plan; after each call the simulator holds the accepted state.
pub struct AuditoryLoop {
    target: FormantTarget,
    opts: AuditoryOptions,
    guess: Guess,
    fit: bool,
    cur: State,
    steps: Vec<AuditoryStep>,
    target_coords: [f64; K],
    jac_c: [[f64; NP]; 3],
    trust: f64,
    iterations: usize,
    solves: usize,
    history: Vec<Iterate>,
    stop: Option<AuditoryStop>,
}

impl AuditoryLoop {
    /// The generator's first guess for `target`, reached from rest (`rest_q`, the simulator's
    /// rest equilibrium); the lip tube is then fitted unless `opts.fixed_lips` holds it.
    pub fn start(
        sim: &mut Simulator,
        rest_q: &[f64],
        ext: &Extractor,
        plan: &Plan,
        target: &FormantTarget,
        opts: &AuditoryOptions,
    ) -> Result<AuditoryLoop> {
        let guess = plan.generator.guess(target);
        let lips0 = bounded_lips(opts.fixed_lips.unwrap_or(guess.lips));
        let tp = plan.pm.reconstruct(&guess.coords);
        let (a, history, solves) = first_reach(sim, rest_q, plan, &tp, opts)?;
        let fit = opts.fixed_lips.is_none();
        let cur = state_at(sim, ext, plan.pm, target, a, lips0, fit)?;
        let keep = sim.keeps_states();
        let steps = vec![step(0, guess.coords, &cur, &tp, (true, keep), solves)];
        let jac_c = plan.generator.sensitivity(&params(&cur.coords, &cur.lips));
        let mut l = AuditoryLoop {
            target: target.clone(),
            opts: opts.clone(),
            guess,
            fit,
            cur,
            steps,
            target_coords: guess.coords,
            jac_c,
            trust: opts.trust,
            iterations: 0,
            solves,
            history,
            stop: None,
        };
        l.stop = l.check();
        Ok(l)
    }

    /// Why the loop stops at the current state, if it does.
    fn check(&self) -> Option<AuditoryStop> {
        if self.target.met(&self.cur.formants, self.opts.tolerance_pct) {
            Some(AuditoryStop::Tolerance)
        } else if self.trust < self.opts.min_trust {
            Some(AuditoryStop::NoImprovement)
        } else if self.iterations >= self.opts.max_iterations {
            Some(AuditoryStop::MaxIterations)
        } else {
            None
        }
    }

    /// One auditory iteration (module doc, steps 3–4), unless the loop has stopped; returns the
    /// stop reason once there is one. A rejected candidate leaves the simulator at the
    /// accepted state.
    pub fn step(
        &mut self,
        sim: &mut Simulator,
        ext: &Extractor,
        plan: &Plan,
    ) -> Result<Option<AuditoryStop>> {
        if self.stop.is_some() {
            return Ok(self.stop);
        }
        let opts = &self.opts;
        self.iterations += 1;
        let (coords, lips) = correction(
            plan.generator,
            &self.target,
            &self.cur,
            &self.jac_c,
            self.trust,
            self.fit,
        );
        let tp = moved(plan.pm, &self.cur, &coords);
        sim.set_q(&self.cur.q);
        let mut fb = opts.feedback.clone();
        fb.reach.threshold =
            (0.5 * tp.distance(&self.cur.posture)).clamp(opts.min_threshold, opts.threshold);
        fb.reach.max_iterations = opts.correction_iterations;
        fb.max_halvings = opts.correction_halvings;
        let r = feedback::reach(sim, plan.pm, &tp, &self.cur.a, &fb)?;
        self.solves += r.solves;
        self.history.extend(r.history.into_iter().skip(1));
        let cand = state_at(
            sim,
            ext,
            plan.pm,
            &self.target,
            r.activations,
            lips,
            self.fit,
        )?;
        broyden(
            &mut self.jac_c,
            &self.cur,
            &cand,
            plan.generator,
            &self.target,
        );
        let accepted = cand.cost < self.cur.cost;
        self.steps.push(step(
            self.iterations,
            coords,
            &cand,
            &tp,
            (accepted, sim.keeps_states()),
            r.solves,
        ));
        if accepted {
            self.cur = cand;
            self.target_coords = coords;
            self.trust = (self.trust * 1.5).min(2.0 * opts.trust);
        } else {
            sim.set_q(&self.cur.q);
            self.trust *= 0.5;
        }
        self.stop = self.check();
        Ok(self.stop)
    }

    /// Why the loop has stopped, or `None` while it goes on.
    pub fn stop_reason(&self) -> Option<AuditoryStop> {
        self.stop
    }

    /// The iterations so far: the first reach (iteration 0), then one per correction.
    pub fn steps(&self) -> &[AuditoryStep] {
        &self.steps
    }

    /// The formant target.
    pub fn target(&self) -> &FormantTarget {
        &self.target
    }

    /// The target generator's first guess.
    pub fn guess(&self) -> &Guess {
        &self.guess
    }

    /// F1–F4 of the accepted state, Hz.
    pub fn formants_hz(&self) -> [f64; 4] {
        self.cur.formants
    }

    /// The accepted state's mean square log-Hz error of the given formants.
    pub fn cost(&self) -> f64 {
        self.cur.cost
    }

    /// The accepted state's pattern.
    pub fn activations(&self) -> [f64; N_UNITS] {
        self.cur.a
    }

    /// The accepted state's lip tube.
    pub fn lips(&self) -> LipTube {
        self.cur.lips
    }

    /// The accepted state's posture.
    pub fn posture(&self) -> Posture {
        self.cur.posture
    }

    /// The last accepted PCA target.
    pub fn target_coords(&self) -> [f64; K] {
        self.target_coords
    }

    /// Auditory iterations so far (corrections after the first reach).
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Static solves so far.
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// The result at the accepted state (whether or not the loop has stopped; a loop that has
    /// not stopped reports the iteration cap).
    pub fn finish(self) -> Result<AuditoryReach> {
        if !self.cur.cost.is_finite() {
            return Err(GlossaError::Solver(
                "formant reach: no tract was heard".into(),
            ));
        }
        Ok(AuditoryReach {
            activations: self.cur.a,
            lips: self.cur.lips,
            formants_hz: self.cur.formants,
            posture: self.cur.posture,
            target_coords: self.target_coords,
            guess: self.guess,
            cost: self.cur.cost,
            iterations: self.iterations,
            solves: self.solves,
            stop_reason: self.stop.unwrap_or(AuditoryStop::MaxIterations),
            steps: self.steps,
            history: self.history,
        })
    }
}

/// Reach `target` from rest (`rest_q`, the simulator's rest equilibrium).
pub fn reach_formants(
    sim: &mut Simulator,
    rest_q: &[f64],
    ext: &Extractor,
    plan: &Plan,
    target: &FormantTarget,
    opts: &AuditoryOptions,
) -> Result<AuditoryReach> {
    let mut l = AuditoryLoop::start(sim, rest_q, ext, plan, target, opts)?;
    while l.step(sim, ext, plan)?.is_none() {}
    l.finish()
}

fn step(
    iteration: usize,
    coords: [f64; K],
    s: &State,
    tp: &Posture,
    (accepted, keep): (bool, bool),
    solves: usize,
) -> AuditoryStep {
    AuditoryStep {
        state: (accepted && keep).then(|| std::sync::Arc::new(s.q.clone())),
        iteration,
        activations: s.a,
        target_coords: coords,
        lips: s.lips,
        formants_hz: s.formants,
        cost: s.cost,
        distance_cm: s.posture.distance(tp),
        accepted,
        solves,
    }
}

/// The corrected target: a bounded Gauss–Newton step on ln F from the reached posture and lips.
fn correction(
    g: &TargetGenerator,
    t: &FormantTarget,
    cur: &State,
    jac_c: &[[f64; NP]; 3],
    trust: f64,
    fit: bool,
) -> ([f64; K], LipTube) {
    let r = t.log_residual(&cur.formants);
    let jl = lip_sensitivity(&cur.tract, &cur.lips, t);
    // One row per parameter (normal_equations' layout), one column per given formant.
    let jac: Vec<Vec<f64>> = (0..NP)
        .map(|k| {
            (0..r.len())
                .map(|i| match k {
                    k if k < K => jac_c[i][k],
                    _ if !fit => 0.0,
                    k => jl[i][k - K],
                })
                .collect()
        })
        .collect();
    let (mut h, grad) = normal_equations(&jac, &r);
    let z = params(&cur.coords, &cur.lips);
    let (tlo, thi) = g.bounds();
    let scale = g.scale();
    let (mut lo, mut hi) = ([0.0; NP], [0.0; NP]);
    for k in 0..NP {
        // Levenberg damping in standardised units keeps flat directions from running off.
        h[k][k] += 1e-3 / (scale[k] * scale[k]);
        let (blo, bhi) = match k {
            k if k < K => (tlo[k], thi[k]),
            k if k == K => (LIP_AREA_CM2.0.ln(), LIP_AREA_CM2.1.ln()),
            _ => LIP_LENGTH_CM,
        };
        lo[k] = (blo - z[k]).max(-trust * scale[k]).min(0.0);
        hi[k] = (bhi - z[k]).min(trust * scale[k]).max(0.0);
        if k >= K && !fit {
            (lo[k], hi[k]) = (0.0, 0.0);
        }
    }
    let s = box_qp(&h, &grad, &lo, &hi, 500);
    let coords = std::array::from_fn(|k| cur.coords[k] + s[k]);
    let lips = if fit {
        bounded_lips(LipTube {
            area_cm2: cur.lips.area_cm2 * s[K].exp(),
            length_cm: cur.lips.length_cm + s[K + 1],
        })
    } else {
        cur.lips
    };
    (coords, lips)
}

/// The posture target of a correction to `coords`: the reached posture moved by the change of
/// its PCA reconstruction, so the part of the posture outside the PCA plane stays as the tongue
/// made it instead of being pulled back onto the plane.
fn moved(pm: &PostureModel, cur: &State, coords: &[f64; K]) -> Posture {
    let (to, from) = (pm.reconstruct(coords), pm.reconstruct(&cur.coords));
    Posture(std::array::from_fn(|i| {
        std::array::from_fn(|c| cur.posture.0[i][c] + to.0[i][c] - from.0[i][c])
    }))
}

/// Broyden's update of the posture columns from what the last reach did: the change of ln F on
/// the tract alone (both heard through the old lips) against the change of the reached PCA
/// point, in standardised units.
fn broyden(
    jac_c: &mut [[f64; NP]; 3],
    cur: &State,
    cand: &State,
    g: &TargetGenerator,
    t: &FormantTarget,
) {
    let scale = g.scale();
    let s: [f64; K] = std::array::from_fn(|k| (cand.coords[k] - cur.coords[k]) / scale[k]);
    let ss: f64 = s.iter().map(|x| x * x).sum();
    if ss < 1e-12 {
        return;
    }
    let f_new = hear(&cand.tract, &cur.lips, t).0;
    for i in 0..t.hz.len() {
        if !(f_new[i] > 0.0 && cur.formants[i] > 0.0) {
            continue;
        }
        let dy = (f_new[i] / cur.formants[i]).ln();
        let pred: f64 = (0..K).map(|k| jac_c[i][k] * s[k] * scale[k]).sum();
        for k in 0..K {
            jac_c[i][k] += (dy - pred) * s[k] / ss / scale[k];
        }
    }
}
