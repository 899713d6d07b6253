//! One physical effect = one component behind this trait (after ArtiSynth's `ForceEffector`):
//! declare the blocks it touches once, then add its forces, energy and stiffness at a state.
//! A scene builds only the effects it names; an effect not in the list costs nothing.
#![warn(missing_docs)]
use crate::muscle::units::N_UNITS;
use crate::system::assembly::{Assembly, PatternBuilder};
use nalgebra::Vector3;

/// What an effect may read while it evaluates.
pub struct EvalCtx<'a> {
    /// Current positions of all points (nodes first, then body points), metres.
    pub x: &'a [Vector3<f64>],
    /// Generalized coordinates (θ of the jaw, hyoid translation, free nodes).
    pub q: &'a [f64],
    /// Activation of each control unit in [0, 1].
    pub activations: &'a [f64; N_UNITS],
    /// Simulated time, s.
    pub time: f64,
}

/// Why an evaluation could not be completed (the solver cuts its step and retries).
#[derive(Debug, Clone)]
pub enum EvalError {
    /// An element's Jacobian determinant reached ≤ 0.
    Inverted {
        /// Index of the element.
        element: usize,
        /// det F at its first inverted quadrature point (≤ 0).
        det: f64,
    },
}

/// One physical effect (tissue, muscle unit, contact, joint, gravity, …): it declares the
/// stiffness blocks it writes once, then adds forces, energy and stiffness at each state.
pub trait Effect: Send {
    /// A short name for statistics (e.g. "tissue", "muscle GGp", "gravity").
    fn name(&self) -> String;
    /// Register every point pair / coordinate pair whose stiffness block this effect writes.
    fn declare(&mut self, pattern: &mut PatternBuilder);
    /// Add forces and energy, and stiffness blocks when `asm.want_stiffness`.
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError>;
    /// Geometric queries made so far (contact); 0 for effects that make none.
    fn queries(&self) -> u64 {
        0
    }
    /// Plain-data read-out after an evaluation (e.g. contact force and penetration), for views.
    fn readout(&self) -> Option<serde_json::Value> {
        None
    }
    /// Cheap admissibility check of a configuration (no forces): e.g. no inverted element.
    fn check(&self, _ctx: &EvalCtx) -> Result<(), EvalError> {
        Ok(())
    }
    /// Part of the FEM stiffness K_F that Rayleigh damping β K_F uses (thesis Eq. 2.10).
    fn is_fem(&self) -> bool {
        false
    }
    /// A unilateral contact (its stiffness switches on when a gap closes).
    fn is_contact(&self) -> bool {
        false
    }
    /// Whether it carries augmented-Lagrangian multipliers (nearly incompressible tissue).
    fn has_multipliers(&self) -> bool {
        false
    }
    /// Solve with the multipliers (`true`: the moderate bulk law shifted by them) or with the
    /// target law directly (`false`, the default).
    fn use_multipliers(&mut self, _on: bool) {}
    /// Update the multipliers from the state in `ctx` (after a converged solve; `init`: from the
    /// target law at this state). Returns the largest change of a nodal force it makes (N).
    fn update_multipliers(&mut self, _ctx: &EvalCtx, _init: bool) -> f64 {
        0.0
    }
    /// Whether its stiffness keeps the system symmetric (all built-in effects do).
    fn symmetric(&self) -> bool {
        true
    }
}
