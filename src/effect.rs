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

/// What an effect models, one variant per built-in effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum EffectKind {
    /// Hyperelastic tongue tissue (with its augmented-Lagrangian incompressibility, if any).
    Tissue,
    /// Mean-dilatation (u–P) incompressibility of the tissue.
    Incompressibility,
    /// One muscle unit's fibres (Hill model) inside the tissue.
    Muscle,
    /// A unilateral contact of the tongue with a wall (stiffness switches on when a gap closes).
    Contact,
    /// The jaw's rotation about its hinge, with its passive torque.
    JawHinge,
    /// The hyoid's elastic suspension.
    HyoidSuspension,
    /// Gravity on every mass.
    Gravity,
    /// Fixed external forces on chosen points.
    PointForce,
}

impl EffectKind {
    /// Part of the FEM stiffness K_F that Rayleigh damping β K_F uses (thesis Eq. 2.10): the
    /// tissue and the muscle fibres inside it (ArtiSynth's `FemMuscleModel`).
    pub fn is_fem(self) -> bool {
        matches!(
            self,
            EffectKind::Tissue | EffectKind::Incompressibility | EffectKind::Muscle
        )
    }
}

/// An effect's plain-data read-out after an evaluation, for views and reports (serialised as
/// the read-out's own fields).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Readout {
    /// A contact's state.
    Contact(ContactReadout),
    /// A muscle unit's fibre state.
    Muscle(MuscleReadout),
}

impl Readout {
    /// The contact read-out, if this is one.
    pub fn contact(&self) -> Option<&ContactReadout> {
        match self {
            Readout::Contact(c) => Some(c),
            Readout::Muscle(_) => None,
        }
    }

    /// The muscle read-out, if this is one.
    pub fn muscle(&self) -> Option<&MuscleReadout> {
        match self {
            Readout::Muscle(m) => Some(m),
            Readout::Contact(_) => None,
        }
    }
}

/// A contact after an evaluation (fields in alphabetical order, as reports have always listed
/// them).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactReadout {
    /// Total contact force on the tongue (N).
    pub force_n: [f64; 3],
    /// Deepest penetration of a node into the wall (mm).
    pub max_penetration_mm: f64,
    /// Nodes pressing on the wall.
    pub nodes_in_contact: usize,
}

/// A muscle unit's fibres after an evaluation (fields in alphabetical order, as reports have
/// always listed them).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MuscleReadout {
    /// Largest fibre strain.
    pub max_strain: f64,
    /// Largest segment tension (N).
    pub max_tension_n: f64,
    /// Smallest fibre strain.
    pub min_strain: f64,
    /// Fibre segments of the unit.
    pub segments: usize,
    /// Segments whose strain lies outside the force–length law's range.
    pub segments_beyond_range: usize,
}

/// One physical effect (tissue, muscle unit, contact, joint, gravity, …): it declares the
/// stiffness blocks it writes once, then adds forces, energy and stiffness at each state.
pub trait Effect: Send {
    /// A short name for statistics (e.g. "tissue", "muscle GGp", "gravity").
    fn name(&self) -> String;
    /// What it models; the assembly and the solvers treat some kinds apart (see [`EffectKind`]).
    fn kind(&self) -> EffectKind;
    /// Register every point pair / coordinate pair whose stiffness block this effect writes.
    fn declare(&mut self, pattern: &mut PatternBuilder);
    /// Add forces and energy, and stiffness blocks when `asm.want_stiffness`.
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError>;
    /// Geometric queries made so far (contact); 0 for effects that make none.
    fn queries(&self) -> u64 {
        0
    }
    /// Plain-data read-out after an evaluation (e.g. contact force and penetration), for views.
    fn readout(&self) -> Option<Readout> {
        None
    }
    /// Cheap admissibility check of a configuration (no forces): e.g. no inverted element.
    fn check(&self, _ctx: &EvalCtx) -> Result<(), EvalError> {
        Ok(())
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
