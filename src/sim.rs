#![warn(missing_docs)]
//! The engine API every consumer uses (CLI, controllers, views): a model, the chosen effects and
//! solvers behind one handle. `Plant` answers "given activations, where does the model come to
//! rest?" — statically (Newton) or by dynamic settling — so callers can swap one for the other.
use crate::error::Result;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::solve::dynamic::{DynState, DynamicSolver, StepOptions, StepStats};
use crate::solve::statics::{NewtonOptions, SolveStats, StaticSolver};
use crate::system::build::{build_system, EffectOptions};
use crate::system::{EffectStats, System};
use nalgebra::Vector3;
use std::sync::Arc;

/// A model, its assembled system and both solvers behind one handle, with the current
/// configuration.
pub struct Simulator {
    /// Shared (read-only once built) with what views derive from it, e.g. a recording's scene.
    pub model: Arc<Model>,
    /// The generalized forces and stiffness (thesis Eq. 2.1, Eq. 2.6) of the model and the
    /// chosen effects.
    pub system: System,
    /// Newton solver for static equilibrium.
    pub statics: StaticSolver,
    /// Implicit time stepper of the equations of motion (thesis Eq. 2.1, each step Eq. 2.6).
    pub dynamics: DynamicSolver,
    /// Options of the static (Newton) solves.
    pub newton: NewtonOptions,
    /// Options of the dynamic steps.
    pub stepping: StepOptions,
    /// Current configuration.
    pub q: Vec<f64>,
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
        &self.system.stats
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
