#![warn(missing_docs)]
//! The engine API every consumer uses (CLI, controllers, views): a model, the chosen effects and
//! solvers behind one handle. `Plant` answers "given activations, where does the model come to
//! rest?" — statically (Newton) or by dynamic settling — so callers can swap one for the other.
use crate::effect::EvalError;
use crate::error::Result;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::solve::dynamic::{DynState, DynamicSolver, StepOptions, StepStats};
use crate::solve::statics::{inf_norm, NewtonOptions, QuasiNewton, SolveStats, StaticSolver};
use crate::system::build::{build_system, EffectOptions};
use crate::system::{EffectStats, Eval, System};
use nalgebra::Vector3;
use std::sync::Arc;

/// A model, its assembled system and both solvers behind one handle, with the current
/// configuration.
pub struct Simulator {
    /// Shared (read-only once built) with what views derive from it, e.g. a recording's scene.
    model: Arc<Model>,
    /// The generalized forces and stiffness (thesis Eq. 2.1, Eq. 2.6) of the model and the
    /// chosen effects.
    system: System,
    /// Newton solver for static equilibrium.
    statics: StaticSolver,
    /// Implicit time stepper of the equations of motion (thesis Eq. 2.1, each step Eq. 2.6).
    dynamics: DynamicSolver,
    /// Options of the static (Newton) solves.
    newton: NewtonOptions,
    /// Options of the dynamic steps.
    stepping: StepOptions,
    /// Current configuration.
    q: Vec<f64>,
    /// Controllers keep the configuration of each accepted candidate in their history
    /// ([`crate::control::Iterate::state`]), so a recording shows the path without re-solving it.
    keep_states: bool,
}

/// Plain-data picture of the state for views (TUI, recordings, JSON).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Snapshot {
    /// Time of the state (s).
    pub time: f64,
    /// The articulator posture (cm).
    pub posture_cm: Posture,
    /// Jaw rotation (degrees; 0 without a jaw).
    pub jaw_angle_deg: f64,
    /// Hyoid position (cm; zero without a hyoid).
    pub hyoid_cm: [f64; 3],
    /// Muscle activations, one per unit (0–1).
    pub activations: [f64; N_UNITS],
}

impl Simulator {
    /// Builds the system for `model` with the effects `opts` selects; starts at the rest
    /// configuration.
    pub fn new(model: impl Into<Arc<Model>>, opts: &EffectOptions) -> Simulator {
        let model = model.into();
        let system = build_system(&model, opts);
        let statics = StaticSolver::new(&system);
        let dynamics = DynamicSolver::new(&system);
        let q = model.points.rest_q();
        Simulator {
            model,
            system,
            statics,
            dynamics,
            newton: NewtonOptions::default(),
            stepping: StepOptions::default(),
            q,
            keep_states: false,
        }
    }

    /// The same model, configuration and settings with the effects `opts` selects (the engine
    /// has no run-time switch for an effect, so switching one rebuilds the system).
    pub fn with_effects(self, opts: &EffectOptions) -> Simulator {
        let mut s = Simulator::new(self.model, opts);
        s.q = self.q;
        s.newton = self.newton;
        s.stepping = self.stepping;
        s.keep_states = self.keep_states;
        s
    }

    /// Whether controllers keep the configuration of every accepted candidate (off by default:
    /// a history then holds postures only).
    pub fn keep_states(&mut self, on: bool) {
        self.keep_states = on;
    }

    /// See [`Simulator::keep_states`].
    pub fn keeps_states(&self) -> bool {
        self.keep_states
    }

    /// The model's rest configuration (SI: m for positions, rad for the jaw).
    pub fn rest_q(&self) -> Vec<f64> {
        self.model.points.rest_q()
    }

    /// The model, shared with what views derive from it (a recording's scene, an extractor).
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The assembled system, read-only: its pattern, masses and effects for diagnostics.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Number of generalized coordinates.
    pub fn n_dofs(&self) -> usize {
        self.system.n_dofs()
    }

    /// The current configuration (SI: m for positions, rad for the jaw).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Sets the current configuration to `q`, e.g. a saved state or one of a controller's
    /// iterates.
    ///
    /// # Panics
    /// If `q` is not a configuration of this model (another length).
    pub fn set_q(&mut self, q: &[f64]) {
        assert_eq!(q.len(), self.q.len(), "configuration of another model");
        self.q.copy_from_slice(q);
    }

    /// Back to the model's rest configuration.
    pub fn reset_to_rest(&mut self) {
        self.q = self.rest_q();
    }

    /// Whether every coordinate of the current configuration is finite (a failed solve may
    /// leave NaN behind).
    pub fn is_finite(&self) -> bool {
        self.q.iter().all(|v| v.is_finite())
    }

    /// Options of the static (Newton) solves.
    pub fn newton_options(&self) -> &NewtonOptions {
        &self.newton
    }

    /// See [`Simulator::newton_options`].
    pub fn newton_options_mut(&mut self) -> &mut NewtonOptions {
        &mut self.newton
    }

    /// Replaces the options of the static solves.
    pub fn set_newton_options(&mut self, o: NewtonOptions) {
        self.newton = o;
    }

    /// Options of the dynamic steps.
    pub fn step_options(&self) -> &StepOptions {
        &self.stepping
    }

    /// See [`Simulator::step_options`].
    pub fn step_options_mut(&mut self) -> &mut StepOptions {
        &mut self.stepping
    }

    /// Replaces the options of the dynamic steps.
    pub fn set_step_options(&mut self, o: StepOptions) {
        self.stepping = o;
    }

    /// Settings of the static solver's quasi-Newton iteration (memory, stall test, rest cache).
    pub fn quasi_newton_mut(&mut self) -> &mut QuasiNewton {
        self.statics.quasi_newton_mut()
    }

    /// Forget the static solver's cached rest factorisation (the next solve from rest factors
    /// its own first tangent).
    pub fn clear_rest_cache(&mut self) {
        self.statics.clear_rest_cache();
    }

    /// Forget the dynamic solver's cached start-state step matrix (the next run factors it).
    pub fn clear_start_cache(&mut self) {
        self.dynamics.clear_start_cache();
    }

    /// A buffer for [`Simulator::evaluate`] sized for this system.
    pub fn new_eval(&self) -> Eval {
        self.system.new_eval()
    }

    /// Forces and energy (and the stiffness when `want_k`) at the configuration `q` under `act`
    /// at `time`, into `out`; the current configuration is not changed.
    pub fn evaluate(
        &mut self,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
        want_k: bool,
        out: &mut Eval,
    ) -> std::result::Result<(), EvalError> {
        self.system.evaluate(q, act, time, want_k, out)
    }

    /// Largest generalized force (N or N·m) at the configuration `q` under `act` at `time`: how
    /// far `q` is from equilibrium.
    pub fn residual(
        &mut self,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
    ) -> std::result::Result<f64, EvalError> {
        let mut ev = self.system.new_eval();
        self.system.evaluate(q, act, time, false, &mut ev)?;
        Ok(inf_norm(&ev.force))
    }

    /// Admissibility of the configuration `q` (no inverted element), without forces.
    pub fn check(
        &mut self,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
    ) -> std::result::Result<(), EvalError> {
        self.system.check(q, act, time)
    }

    /// Static equilibrium from the current configuration.
    pub fn equilibrate(&mut self, act: &[f64; N_UNITS], time: f64) -> Result<SolveStats> {
        let mut q = std::mem::take(&mut self.q);
        let r = self
            .statics
            .solve(&mut self.system, &mut q, act, time, &self.newton);
        self.q = q;
        r
    }

    /// Start a dynamic run from the current configuration at rest.
    pub fn start_dynamic(&mut self, act: &[f64; N_UNITS], t: f64) -> Result<DynState> {
        self.dynamics
            .start(&mut self.system, self.q.clone(), act, t)
    }

    /// Advances a dynamic run by `dt` (s) under `act`; the current configuration follows.
    pub fn step(&mut self, st: &mut DynState, act: &[f64; N_UNITS], dt: f64) -> Result<StepStats> {
        let r = self
            .dynamics
            .step(&mut self.system, st, act, dt, &self.stepping)?;
        self.q.clone_from(&st.q);
        Ok(r)
    }

    /// Positions of every model point (m) in the current configuration.
    pub fn positions(&self) -> Vec<Vector3<f64>> {
        self.system.positions(&self.q)
    }

    /// [`Simulator::positions`] into `x`, reusing its memory.
    pub fn positions_into(&self, x: &mut Vec<Vector3<f64>>) {
        self.system.positions_into(&self.q, x)
    }

    /// The posture (cm) of the current configuration.
    pub fn posture(&self) -> Posture {
        Posture::from_points(&self.positions(), &self.model.posture_points)
    }

    /// Jaw rotation of the current configuration (degrees; 0 without a jaw).
    pub fn jaw_angle_deg(&self) -> f64 {
        self.model
            .points
            .layout
            .jaw
            .map(|j| self.q[j].to_degrees())
            .unwrap_or(0.0)
    }

    /// Plain-data picture of the current configuration at `time` (s) under `act`.
    pub fn snapshot(&self, time: f64, act: &[f64; N_UNITS]) -> Snapshot {
        let h = self
            .model
            .points
            .layout
            .hyoid
            .map(|h| {
                [
                    self.q[h] * 100.0,
                    self.q[h + 1] * 100.0,
                    self.q[h + 2] * 100.0,
                ]
            })
            .unwrap_or([0.0; 3]);
        Snapshot {
            time,
            posture_cm: self.posture(),
            jaw_angle_deg: self.jaw_angle_deg(),
            hyoid_cm: h,
            activations: *act,
        }
    }

    /// Per-effect evaluation statistics of the system.
    pub fn effect_stats(&self) -> &[EffectStats] {
        self.system.effect_stats()
    }

    /// Zero the per-effect statistics (before a measured run).
    pub fn reset_stats(&mut self) {
        self.system.reset_stats();
    }

    /// Current tongue volume (m³), from the element Gauss points.
    pub fn tongue_volume(&self) -> f64 {
        let x = self.positions();
        self.model
            .elements
            .iter()
            .map(|e| {
                let xe: [Vector3<f64>; 8] = std::array::from_fn(|a| x[e.nodes[a]]);
                (0..8)
                    .map(|g| e.weights[g] * e.deformation_gradient(&xe, g).determinant())
                    .sum::<f64>()
            })
            .sum()
    }
}

impl Simulator {
    /// Start from a coarser model's configuration: each node takes the displacement of the coarse
    /// mesh at its own material point (trilinear in the coarse lattice), the jaw angle and hyoid
    /// translation are copied. A continuation from level n to n + 1 then needs only a few Newton
    /// iterations. Both models must come from the mesher (structured lattices).
    pub fn prolong_from(&mut self, coarse: &Simulator) -> Result<()> {
        let (Some(fine_l), Some(coarse_l)) = (&self.model.lattice, &coarse.model.lattice) else {
            return Err(crate::error::GlossaError::Invalid(
                "prolongation needs meshed (lattice) models".into(),
            ));
        };
        let xc = coarse.positions();
        let rest_c = &coarse.model.points.rest;
        let mut q = self.rest_q();
        for n in 0..self.model.n_nodes {
            if let crate::system::points::PointKind::Free { dof } = self.model.points.kind[n] {
                let [s, r, w] = fine_l.param(n);
                let u: Vector3<f64> = coarse_l
                    .embed(s, r, w)
                    .iter()
                    .map(|&(m, wt)| (xc[m] - rest_c[m]) * wt)
                    .sum();
                let x = self.model.points.rest[n] + u;
                q[dof..dof + 3].copy_from_slice(x.as_slice());
            }
        }
        let (fl, cl) = (&self.model.points.layout, &coarse.model.points.layout);
        if let (Some(f), Some(c)) = (fl.jaw, cl.jaw) {
            q[f] = coarse.q[c];
        }
        if let (Some(f), Some(c)) = (fl.hyoid, cl.hyoid) {
            q[f..f + 3].copy_from_slice(&coarse.q[c..c + 3]);
        }
        self.q = q;
        Ok(())
    }
}
