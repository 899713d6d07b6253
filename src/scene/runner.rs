//! Run a scene: build the model and exactly the effects it names, then solve the schedule
//! statically (the pattern at the end time, to equilibrium) or dynamically (settle at rest with
//! zero activation, then step from t = 0 with the schedule's activations at each step's end).
use super::{BodyName, Mode, ModelSource, Scene};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use crate::solve::statics::eval_error;
use crate::speaker::anatomy::Speaker;
use crate::speaker::import::model::artisynth_model;
use crate::system::build::EffectOptions;
use std::path::Path;
use std::time::Instant;

/// Time at which a dynamic scene settles before t = 0: earlier than any force's `on_s` (≥ 0), so
/// a force switched on at 0 acts from the first step, not on the rest state.
const SETTLE_TIME: f64 = -1.0;

/// One dynamic step (or the single static solve).
#[derive(Debug, Clone, serde::Serialize)]
pub struct StepRecord {
    /// Simulated time at the end of the step (s).
    pub time_s: f64,
    /// Only when the scene's `outputs.posture` is on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub posture_cm: Option<Posture>,
    /// Jaw opening angle (°).
    pub jaw_angle_deg: f64,
    /// Newton iterations of the step.
    pub newton_iterations: usize,
}

/// What a scene's run did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Total Newton iterations (static solve, or summed over steps).
    pub iterations: usize,
    /// Largest generalized force left at the end (N).
    pub residual: f64,
    /// Wall time of the run (ms).
    pub wall_ms: f64,
    /// Simulated end time (s).
    pub time_s: f64,
    /// The activations at the end.
    pub activations: [f64; N_UNITS],
    /// Every dynamic step, or the single static solve.
    pub steps: Vec<StepRecord>,
}

fn at(scene: &Scene, pos: super::Pos, msg: String, hint: &str) -> GlossaError {
    pos.error(&scene.file, msg, hint).into()
}

fn load_speaker(scene: &Scene, path: &str, pos: super::Pos) -> Result<Speaker> {
    if !Path::new(path).exists() {
        return Err(at(
            scene,
            pos,
            format!("speaker file '{path}' not found"),
            "paths are relative to the working directory (run from the repository root)",
        ));
    }
    Speaker::load(Path::new(path))
}

/// The model the scene names: embedded speaker, a speaker file, or the ArtiSynth tongue.
pub fn build_model(scene: &Scene) -> Result<Model> {
    let level = scene.model.level.unwrap_or(1);
    match &scene.model.source {
        ModelSource::Embedded => Model::default_model(level),
        ModelSource::Speaker { path, pos } => Model::build(load_speaker(scene, path, *pos)?, level),
        ModelSource::ArtiSynth { dir, pos, speaker } => {
            if !Path::new(dir).is_dir() {
                return Err(at(
                    scene,
                    *pos,
                    format!("ArtiSynth mesh directory '{dir}' not found"),
                    "paths are relative to the working directory (run from the repository root)",
                ));
            }
            let sp = match speaker {
                Some((p, pos)) => load_speaker(scene, p, *pos)?,
                None => Speaker::default_speaker(),
            };
            artisynth_model(Path::new(dir), &sp)
        }
    }
}

/// Effect options holding only what the scene names (jaw hinge and hyoid suspension are part
/// of every model with those bodies).
pub fn effect_options(scene: &Scene, model: &Model) -> EffectOptions {
    let e = &scene.effects;
    let forces = e
        .forces
        .iter()
        .map(|f| {
            let p = match f.body {
                BodyName::Jaw => model.jaw_com,
                BodyName::Hyoid => model.hyoid_com,
            };
            (f.label.clone(), p, f.force, f.on)
        })
        .collect();
    EffectOptions {
        material: scene.model.material,
        incompressibility: scene.model.incompressibility,
        poisson: scene.model.poisson,
        gravity: e.gravity,
        units: e.units,
        jaw_hinge: true,
        hyoid_suspension: true,
        damping: e.damping,
        forces,
        contact: scene.effects.contact.clone(),
    }
}

/// A simulator for the scene, with its solver options.
pub fn simulator(scene: &Scene) -> Result<Simulator> {
    let model = build_model(scene)?;
    let opts = effect_options(scene, &model);
    let mut sim = Simulator::new(model, &opts);
    sim.set_newton_options(scene.solver.newton);
    sim.set_step_options(scene.solver.stepping);
    Ok(sim)
}

/// Build and run the scene.
pub fn run(scene: &Scene) -> Result<(Simulator, RunReport)> {
    let mut sim = simulator(scene)?;
    let report = run_on(scene, &mut sim)?;
    Ok((sim, report))
}

/// Run the scene on an existing simulator (from its current configuration).
pub fn run_on(scene: &Scene, sim: &mut Simulator) -> Result<RunReport> {
    run_observed(scene, sim, &mut |_, _, _, _| {})
}

/// What a run shows an observer after each solve: the simulator, time, activations, Newton its.
pub type Observer<'a> = dyn FnMut(&Simulator, f64, &[f64; N_UNITS], usize) + 'a;

/// [`run_on`], calling `observe(sim, t, activations, newton_iterations)` after the solve (static)
/// or after every step (dynamic) — how a recording sees each state.
pub fn run_observed(
    scene: &Scene,
    sim: &mut Simulator,
    observe: &mut Observer,
) -> Result<RunReport> {
    let t0 = Instant::now();
    let end = scene.end_time();
    let record_posture = scene.outputs.posture;
    let record = |sim: &Simulator, t: f64, its: usize| StepRecord {
        time_s: t,
        posture_cm: record_posture.then(|| sim.posture()),
        jaw_angle_deg: sim.jaw_angle_deg(),
        newton_iterations: its,
    };
    let mut steps = Vec::new();
    let act_end = scene.schedule.at(end);
    let (iterations, residual) = match scene.solver.mode {
        Mode::Static => {
            let st = sim.equilibrate(&act_end, end)?;
            steps.push(record(sim, end, st.iterations));
            observe(sim, end, &act_end, st.iterations);
            (st.iterations, st.residual)
        }
        Mode::Dynamic => {
            sim.equilibrate(&[0.0; N_UNITS], SETTLE_TIME)?;
            let dt = scene.solver.dt;
            let mut st = sim.start_dynamic(&scene.schedule.at(0.0), 0.0)?;
            let n = (end / dt).round().max(1.0) as usize;
            let mut its = 0;
            let mut prev = 0.0;
            for k in 1..=n {
                // The last step lands exactly on the end time.
                let t = if k == n { end } else { k as f64 * dt };
                let act = scene.schedule.at(t);
                let s = sim.step(&mut st, &act, t - prev)?;
                prev = t;
                its += s.newton_iterations;
                steps.push(record(sim, t, s.newton_iterations));
                observe(sim, t, &act, s.newton_iterations);
            }
            let residual = sim
                .residual(&st.q, &act_end, st.t)
                .map_err(|e| eval_error(e, "final state"))?;
            (its, residual)
        }
    };
    let posture = sim.posture();
    if posture.to_vec().iter().any(|v| !v.is_finite()) {
        return Err(GlossaError::Solver("non-finite posture".into()));
    }
    Ok(RunReport {
        iterations,
        residual,
        wall_ms: t0.elapsed().as_secs_f64() * 1e3,
        time_s: end,
        activations: act_end,
        steps,
    })
}
