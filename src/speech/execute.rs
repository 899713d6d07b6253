//! Executing a motor plan: activation dynamics → dynamics with contact (trapezoidal, exact
//! Newton per step) → at every step the 3D area function with the lip tube, the constrictions
//! per place and the EPG frame.
use super::plan::{activation_step, LipMotion, Plan};
use crate::acoustics::area3d::epg::{Frame as EpgFrame, Palate};
use crate::acoustics::area3d::places::{constrictions, Constriction, Landmarks};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::{AreaFunction, LIP_SECTION_CM};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::sim::Simulator;
use crate::solve::dynamic::StepOptions;
use crate::speaker::anatomy::Speaker;
use crate::system::build::{ContactPair, EffectOptions};

/// Smallest and largest time step accepted, s (the 1–5 ms, with margin).
pub const DT_RANGE_S: (f64, f64) = (0.0005, 0.005);

/// One step's picture of the tract.
#[derive(Debug, Clone)]
pub struct TractState {
    pub t_s: f64,
    /// Glottis → lips, with the lip tube of the moment.
    pub area: AreaFunction,
    pub constrictions: Vec<Constriction>,
    pub epg: EpgFrame,
}

/// What the solver did over the run.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct SolverStats {
    pub steps: usize,
    pub newton_iterations: usize,
    pub max_newton_per_step: usize,
    pub factorizations: usize,
    pub halvings: u32,
    /// Wall time of the dynamics and of the area-function/EPG extraction, s.
    pub dynamics_s: f64,
    pub extraction_s: f64,
}

/// The run: one state per step (the first at t = 0, the rest equilibrium), solver statistics.
#[derive(Debug, Clone)]
pub struct Trace {
    pub states: Vec<TractState>,
    pub stats: SolverStats,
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
    pub sim: &'a Simulator,
    pub activations: &'a [f64; N_UNITS],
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
    check_dt(dt)?;
    let zero = [0.0; N_UNITS];
    sim.q = sim.rest_q();
    sim.equilibrate(&zero, 0.0)?;
    sim.stepping = StepOptions::default();
    let ext = Extractor::new(&sim.model);
    let lm = Landmarks::new(&sim.model.speaker);
    let palate = Palate::new(&sim.model.speaker);
    let first = plan.commands.first().map(|c| c.lips);
    let mut lips = LipMotion::at(first.ok_or_else(|| GlossaError::Invalid("empty plan".into()))?);
    let picture = |sim: &Simulator, t: f64, lips| -> Result<TractState> {
        let tract = ext.extract_sim(sim)?;
        Ok(TractState {
            t_s: t,
            area: tract.area_function()?.with_lips(&lips, LIP_SECTION_CM)?,
            constrictions: constrictions(&tract, &lm),
            epg: palate.frame(&ext.surface, &sim.positions()),
        })
    };
    let mut states = vec![picture(sim, 0.0, lips.tube)?];
    observe(StepView {
        sim,
        activations: &zero,
        state: &states[0],
        step: None,
        wall_ms: 0.0,
    });
    let mut st = sim.start_dynamic(&zero, 0.0)?;
    let mut a = zero;
    let mut stats = SolverStats::default();
    let steps = (plan.duration_s / dt).round() as usize;
    for k in 0..steps {
        let t0 = k as f64 * dt;
        activation_step(&mut a, &plan.excitation(t0), dt);
        if let Some(c) = plan.command_at(t0) {
            lips.step(&c.lips, dt);
        }
        let clock = std::time::Instant::now();
        let s = sim
            .step(&mut st, &a, dt)
            .map_err(|e| GlossaError::Solver(format!("step at t = {t0:.3} s: {e}")))?;
        if st.q.iter().any(|v| !v.is_finite()) {
            return Err(GlossaError::Solver(format!(
                "non-finite state at t = {t0:.3} s"
            )));
        }
        let step_s = clock.elapsed().as_secs_f64();
        stats.dynamics_s += step_s;
        stats.steps += 1;
        stats.newton_iterations += s.newton_iterations;
        stats.max_newton_per_step = stats.max_newton_per_step.max(s.newton_iterations);
        stats.factorizations += s.factorizations;
        stats.halvings += s.halvings;
        let clock = std::time::Instant::now();
        states.push(picture(sim, t0 + dt, lips.tube)?);
        stats.extraction_s += clock.elapsed().as_secs_f64();
        observe(StepView {
            sim,
            activations: &a,
            state: states.last().expect("a state per step"),
            step: Some(&s),
            wall_ms: step_s * 1e3,
        });
    }
    Ok(Trace {
        states,
        stats,
        dt_s: dt,
    })
}
