#![warn(missing_docs)]
//! Executing a motor plan: activation dynamics → dynamics with contact (trapezoidal, exact
//! Newton per step) → at every step the 3D area function with the lip tube, the constrictions
//! per place and the EPG frame.
use super::plan::{activation_step, LipMotion, Plan};
use crate::acoustics::area3d::epg::{Frame as EpgFrame, Palate};
use crate::acoustics::area3d::places::{constrictions, Constriction, Landmarks, Place};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::{AreaFunction, LIP_SECTION_CM};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::sim::Simulator;
use crate::solve::dynamic::{DynState, StepOptions, StepStats};
use crate::speaker::anatomy::Speaker;
use crate::system::build::{ContactPair, EffectOptions};

/// Smallest and largest time step accepted, s (the intended 1–5 ms, with margin).
pub const DT_RANGE_S: (f64, f64) = (0.0005, 0.005);

/// One step's picture of the tract.
#[derive(Debug, Clone)]
pub struct TractState {
    /// Time of the state (s).
    pub t_s: f64,
    /// Glottis → lips, with the lip tube of the moment.
    pub area: AreaFunction,
    /// Constrictions along the tract at this step.
    pub constrictions: Vec<Constriction>,
    /// Electropalatogram contact frame at this step.
    pub epg: EpgFrame,
    /// Where the pharynx meets the velar region (the first plane under the velum), m from the
    /// glottis: where a nasal branch joins the tract.
    pub velum_at_m: f64,
}

/// What the solver did over the run.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct SolverStats {
    /// Dynamic steps taken.
    pub steps: usize,
    /// Newton iterations over all steps.
    pub newton_iterations: usize,
    /// Most Newton iterations of one step.
    pub max_newton_per_step: usize,
    /// Factorisations of the step matrix over all steps.
    pub factorizations: usize,
    /// Step halvings over all steps.
    pub halvings: u32,
    /// Wall time of the dynamics and of the area-function/EPG extraction, s.
    pub dynamics_s: f64,
    /// See `dynamics_s`.
    pub extraction_s: f64,
}

/// The run: one state per step (the first at t = 0, the rest equilibrium), solver statistics.
#[derive(Debug, Clone)]
pub struct Trace {
    /// One tract state per step.
    pub states: Vec<TractState>,
    /// What the solver did over the run.
    pub stats: SolverStats,
    /// Time step of the dynamics (s).
    pub dt_s: f64,
}

/// The built-in speaker, mesh level 1, every contact pair (the soft velum by default).
pub fn speaking_simulator() -> Result<Simulator> {
    let model = Model::build(Speaker::default_speaker(), 1)?;
    Ok(Simulator::new(
        model,
        &EffectOptions {
            contact: ContactPair::ALL.to_vec(),
            ..Default::default()
        },
    ))
}

/// Checks dt against [`DT_RANGE_S`].
pub fn check_dt(dt: f64) -> Result<()> {
    if !(dt.is_finite() && (DT_RANGE_S.0..=DT_RANGE_S.1).contains(&dt)) {
        return Err(GlossaError::Invalid(format!(
            "dt {dt} s: must lie in [{}, {}]",
            DT_RANGE_S.0, DT_RANGE_S.1
        )));
    }
    Ok(())
}

/// What an observer of [`execute_observed`] sees after each step (and once at the start): the
/// simulator, the activations in force, the tract and the step's solver statistics.
pub struct StepView<'a> {
    /// The simulator, at the state after the step.
    pub sim: &'a Simulator,
    /// Muscle activations in force (0–1 per unit).
    pub activations: &'a [f64; N_UNITS],
    /// The tract at this step.
    pub state: &'a TractState,
    /// None for the start state.
    pub step: Option<&'a crate::solve::dynamic::StepStats>,
    /// Wall time of the step's dynamics (ms).
    pub wall_ms: f64,
}

/// Runs `plan` on `sim` from its rest equilibrium at step `dt`: the commands filtered by the
/// activation dynamics, one trapezoidal step (exact Newton) per dt, the tract after each.
pub fn execute(sim: &mut Simulator, plan: &Plan, dt: f64) -> Result<Trace> {
    execute_observed(sim, plan, dt, &mut |_| {})
}

/// [`execute`], showing every step to `observe` (a recorder, a view) as it is made: the
/// observer reads the run and never re-simulates it.
pub fn execute_observed(
    sim: &mut Simulator,
    plan: &Plan,
    dt: f64,
    observe: &mut dyn FnMut(StepView),
) -> Result<Trace> {
    let mut run = Execution::start(sim, plan, dt)?;
    observe(run.view(sim));
    while run.step(sim)? {
        observe(run.view(sim));
    }
    Ok(run.finish())
}

/// A plan being executed one step at a time ([`execute_observed`] drives it to the end; a
/// viewer may drive it at its own pace). It owns what the steps need between calls; the
/// simulator stays the caller's and must be the one [`Execution::start`] was given.
pub struct Execution {
    plan: Plan,
    dt: f64,
    ext: Extractor,
    lm: Landmarks,
    palate: Palate,
    lips: LipMotion,
    /// The dynamic state, made on the first step (the start state is the rest equilibrium).
    dynamic: Option<DynState>,
    activations: [f64; N_UNITS],
    stats: SolverStats,
    states: Vec<TractState>,
    steps: usize,
    last_step: Option<(StepStats, f64)>,
}

impl Execution {
    /// Puts `sim` at its rest equilibrium and pictures the start state (t = 0).
    pub fn start(sim: &mut Simulator, plan: &Plan, dt: f64) -> Result<Execution> {
        check_dt(dt)?;
        let zero = [0.0; N_UNITS];
        sim.reset_to_rest();
        sim.equilibrate(&zero, 0.0)?;
        sim.set_step_options(StepOptions::default());
        let first = plan.commands.first().map(|c| c.lips);
        let lips = LipMotion::at(first.ok_or_else(|| GlossaError::Invalid("empty plan".into()))?);
        let mut run = Execution {
            plan: plan.clone(),
            dt,
            ext: Extractor::new(sim.model()),
            lm: Landmarks::new(&sim.model().speaker),
            palate: Palate::new(&sim.model().speaker),
            lips,
            dynamic: None,
            activations: zero,
            stats: SolverStats::default(),
            states: Vec::new(),
            steps: (plan.duration_s / dt).round() as usize,
            last_step: None,
        };
        let first = run.picture(sim, 0.0)?;
        run.states.push(first);
        Ok(run)
    }

    fn picture(&self, sim: &Simulator, t: f64) -> Result<TractState> {
        let tract = self.ext.extract_sim(sim)?;
        let velar = tract
            .planes
            .iter()
            .find(|gp| self.lm.place(gp) == Place::Velar);
        Ok(TractState {
            velum_at_m: velar.or(tract.planes.last()).map_or(0.0, |gp| gp.s),
            t_s: t,
            area: tract
                .area_function()?
                .with_lips(&self.lips.tube, LIP_SECTION_CM)?,
            constrictions: constrictions(&tract, &self.lm),
            epg: self.palate.frame(&self.ext.surface, &sim.positions()),
        })
    }

    /// Takes the next step of dt on `sim`: the activations toward the plan's commands, the lip
    /// tube toward the command's, one trapezoidal step, the tract pictured. False (and nothing
    /// done) once the plan has been said.
    pub fn step(&mut self, sim: &mut Simulator) -> Result<bool> {
        let k = self.steps_done();
        if k >= self.steps {
            return Ok(false);
        }
        let (dt, t0) = (self.dt, k as f64 * self.dt);
        if self.dynamic.is_none() {
            self.dynamic = Some(sim.start_dynamic(&[0.0; N_UNITS], 0.0)?);
        }
        activation_step(&mut self.activations, &self.plan.excitation(t0), dt);
        if let Some(c) = self.plan.command_at(t0) {
            self.lips.step(&c.lips, dt);
        }
        let st = self.dynamic.as_mut().expect("dynamic state");
        let clock = std::time::Instant::now();
        let s = sim
            .step(st, &self.activations, dt)
            .map_err(|e| GlossaError::Solver(format!("step at t = {t0:.3} s: {e}")))?;
        if st.q.iter().any(|v| !v.is_finite()) {
            return Err(GlossaError::Solver(format!(
                "non-finite state at t = {t0:.3} s"
            )));
        }
        let step_s = clock.elapsed().as_secs_f64();
        let stats = &mut self.stats;
        stats.dynamics_s += step_s;
        stats.steps += 1;
        stats.newton_iterations += s.newton_iterations;
        stats.max_newton_per_step = stats.max_newton_per_step.max(s.newton_iterations);
        stats.factorizations += s.factorizations;
        stats.halvings += s.halvings;
        let clock = std::time::Instant::now();
        let state = self.picture(sim, t0 + dt)?;
        self.states.push(state);
        self.stats.extraction_s += clock.elapsed().as_secs_f64();
        self.last_step = Some((s, step_s * 1e3));
        Ok(true)
    }

    /// What an observer sees of the latest state (the start state before the first step).
    pub fn view<'a>(&'a self, sim: &'a Simulator) -> StepView<'a> {
        StepView {
            sim,
            activations: &self.activations,
            state: self.state(),
            step: self.last_step.as_ref().map(|(s, _)| s),
            wall_ms: self.last_step.as_ref().map_or(0.0, |(_, ms)| *ms),
        }
    }

    /// The latest state.
    pub fn state(&self) -> &TractState {
        self.states.last().expect("the start state")
    }

    /// The activations in force (after the activation dynamics).
    pub fn activations(&self) -> &[f64; N_UNITS] {
        &self.activations
    }

    /// The plan being said.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Steps taken so far, and in all.
    pub fn steps_done(&self) -> usize {
        self.states.len() - 1
    }

    /// Steps the plan takes in all.
    pub fn steps_total(&self) -> usize {
        self.steps
    }

    /// Whether every step has been taken.
    pub fn finished(&self) -> bool {
        self.steps_done() >= self.steps
    }

    /// The run so far as a trace.
    pub fn finish(self) -> Trace {
        Trace {
            states: self.states,
            stats: self.stats,
            dt_s: self.dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speech::plan::{parse_utterance, plan_utterance};

    /// Stepping an execution by hand gives the run `execute` makes, state for state, and a
    /// finished execution takes no more steps.
    #[test]
    fn stepping_by_hand_matches_the_whole_run() {
        let plan = plan_utterance(&parse_utterance("a").unwrap(), 20.0, 120.0).unwrap();
        let mut sim = speaking_simulator().unwrap();
        let whole = execute(&mut sim, &plan, 0.005).unwrap();
        let mut run = Execution::start(&mut sim, &plan, 0.005).unwrap();
        assert_eq!(run.steps_done(), 0);
        let mut n = 0;
        while run.step(&mut sim).unwrap() {
            n += 1;
            assert_eq!(run.steps_done(), n);
            assert!(run.view(&sim).step.is_some());
        }
        assert!(run.finished() && n == run.steps_total() && n == 30);
        assert!(!run.step(&mut sim).unwrap(), "no step after the end");
        let trace = run.finish();
        assert_eq!(trace.states.len(), whole.states.len());
        for (a, b) in trace.states.iter().zip(&whole.states) {
            assert_eq!(a.t_s, b.t_s);
            assert_eq!(a.epg.rows, b.epg.rows);
            assert_eq!(a.area.profile_cm(), b.area.profile_cm());
        }
    }
}
