#![warn(missing_docs)]
//! `System` = model points + the effects a scene chose + the fixed sparse pattern. It evaluates
//! generalized forces Q(q) and stiffness K = −∂Q/∂q, timing each effect.
pub mod assembly;
pub mod build;
pub mod points;
pub mod rig;

use crate::effect::{ContactReadout, Effect, EffectKind, EvalCtx, EvalError, Readout};
use crate::muscle::units::N_UNITS;
use assembly::{Assembly, Pattern, PatternBuilder};
use nalgebra::Vector3;
use points::Points;
use std::time::Instant;

/// Per-effect counters (calls and wall time), reported after a run.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct EffectStats {
    /// The effect's name.
    pub name: String,
    /// Evaluations so far.
    pub calls: u64,
    /// Wall-clock time spent in the effect (ms).
    pub ms: f64,
    /// Geometric queries (contact effects only).
    pub queries: u64,
    /// The effect's own read-out from the last evaluation, if it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub readout: Option<Readout>,
}

impl EffectStats {
    /// The read-out of a contact effect (None for the others).
    pub fn contact(&self) -> Option<&ContactReadout> {
        self.readout.as_ref()?.contact()
    }
}

/// Model points, the effects acting on them and the fixed sparse pattern: evaluates the
/// generalized force Q(q) and stiffness K = −∂Q/∂q (thesis Eq. 2.1, Eq. 2.6).
pub struct System {
    /// The points and their generalized coordinates.
    points: Points,
    /// The effects (tissue, muscles, contact, body forces) summed into Q(q).
    effects: Vec<Box<dyn Effect>>,
    /// Per-effect counters, in the order of `effects`.
    stats: Vec<EffectStats>,
    /// Fixed sparse pattern of the stiffness and its scatter program.
    pattern: Pattern,
    /// Diagonal generalized mass.
    mass: Vec<f64>,
    /// Rayleigh damping D = α M + β K_F (thesis Eq. 2.10).
    alpha: f64,
    /// Stiffness-proportional Rayleigh coefficient β (s).
    beta: f64,
    asm: Assembly,
    x: Vec<Vector3<f64>>,
}

/// Results of one evaluation.
pub struct Eval {
    /// Generalized force Q(q) (N, or N·m for the jaw angle).
    pub force: Vec<f64>,
    /// FEM stiffness K_F values in the pattern's CSC order (the part Rayleigh β applies to).
    pub kf: Vec<f64>,
    /// The other stiffness K_o values (muscles, contact, body), in the same order.
    pub ko: Vec<f64>,
    /// Potential energy (J).
    pub energy: f64,
}

impl Eval {
    /// Zeroed results for `n` coordinates and `nnz` stored stiffness entries.
    pub fn new(n: usize, nnz: usize) -> Eval {
        Eval {
            force: vec![0.0; n],
            kf: crate::solve::linear::zeros_mapped(nnz),
            ko: crate::solve::linear::zeros_mapped(nnz),
            energy: 0.0,
        }
    }
}

impl System {
    /// The system of `effects` on `points`, with extra mass `extra_mass` (coordinate, kg or
    /// kg·m²) and Rayleigh coefficients `alpha` (1/s) and `beta` (s).
    pub fn new(
        points: Points,
        mut effects: Vec<Box<dyn Effect>>,
        extra_mass: &[(usize, f64)],
        alpha: f64,
        beta: f64,
    ) -> System {
        let mut pb = PatternBuilder::default();
        for e in effects.iter_mut() {
            pb.set_fem(e.kind().is_fem());
            e.declare(&mut pb);
        }
        let pattern = Pattern::build(pb, &points);
        let mut mass = points.generalized_mass();
        for &(d, m) in extra_mass {
            mass[d] += m;
        }
        let asm = pattern.new_assembly(points.len(), points.layout.n_dofs);
        let stats = effects
            .iter()
            .map(|e| EffectStats {
                name: e.name(),
                ..Default::default()
            })
            .collect();
        System {
            points,
            effects,
            stats,
            pattern,
            mass,
            alpha,
            beta,
            asm,
            x: Vec::new(),
        }
    }

    /// The points and their generalized coordinates.
    pub fn points(&self) -> &Points {
        &self.points
    }

    /// The effects summed into Q(q), in evaluation order.
    pub fn effects(&self) -> &[Box<dyn Effect>] {
        &self.effects
    }

    /// Per-effect counters, in the order of [`System::effects`].
    pub fn effect_stats(&self) -> &[EffectStats] {
        &self.stats
    }

    /// Fixed sparse pattern of the stiffness (CSC, upper triangle).
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// Diagonal generalized mass (kg, or kg·m² for the jaw angle).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Mass-proportional Rayleigh coefficient α (1/s) of D = α M + β K_F.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Stiffness-proportional Rayleigh coefficient β (s) of D = α M + β K_F.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Number of generalized coordinates.
    pub fn n_dofs(&self) -> usize {
        self.points.layout.n_dofs
    }

    /// Zeroed evaluation results sized for this system.
    pub fn new_eval(&self) -> Eval {
        Eval::new(self.n_dofs(), self.pattern.nnz())
    }

    /// Positions of all points at q.
    pub fn positions(&self, q: &[f64]) -> Vec<Vector3<f64>> {
        let mut x = Vec::new();
        self.positions_into(q, &mut x);
        x
    }

    /// [`System::positions`] into `x` (resized), reusing its memory.
    pub fn positions_into(&self, q: &[f64], x: &mut Vec<Vector3<f64>>) {
        self.points.positions(q, x);
    }

    /// Evaluate every effect at (q, activations, time).
    pub fn evaluate(
        &mut self,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
        want_k: bool,
        out: &mut Eval,
    ) -> Result<(), EvalError> {
        self.points.positions(q, &mut self.x);
        self.pattern.begin(&mut self.asm, want_k);
        let ctx = EvalCtx {
            x: &self.x,
            q,
            activations: act,
            time,
        };
        for (e, st) in self.effects.iter_mut().zip(self.stats.iter_mut()) {
            let t0 = Instant::now();
            self.asm.set_fem(e.kind().is_fem());
            let r = e.evaluate(&ctx, &mut self.asm);
            st.calls += 1;
            st.ms += t0.elapsed().as_secs_f64() * 1e3;
            st.queries = e.queries();
            st.readout = e.readout();
            r?;
        }
        self.pattern
            .map_forces(&self.asm, &self.x, &self.points, &mut out.force);
        if want_k {
            self.pattern
                .map_stiffness(&self.asm, &self.x, &self.points, &mut out.kf, &mut out.ko);
        }
        out.energy = self.asm.energy;
        Ok(())
    }

    /// Admissibility of q without computing forces (no inverted element).
    pub fn check(&mut self, q: &[f64], act: &[f64; N_UNITS], time: f64) -> Result<(), EvalError> {
        self.points.positions(q, &mut self.x);
        let ctx = EvalCtx {
            x: &self.x,
            q,
            activations: act,
            time,
        };
        self.effects.iter().try_for_each(|e| e.check(&ctx))
    }

    /// Energy only (for line searches).
    pub fn energy(
        &mut self,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
        scratch: &mut Eval,
    ) -> Result<f64, EvalError> {
        self.evaluate(q, act, time, false, scratch)?;
        Ok(scratch.energy)
    }

    /// Net force on every point from the last evaluation (N): at fixed points this is minus the
    /// reaction the support must supply.
    pub fn point_forces(&self) -> &[Vector3<f64>] {
        &self.asm.force
    }

    /// Zeroes the per-effect counters.
    pub fn reset_stats(&mut self) {
        for s in &mut self.stats {
            s.calls = 0;
            s.ms = 0.0;
        }
    }

    /// Whether any effect carries augmented-Lagrangian multipliers (nearly incompressible
    /// tissue, [`crate::fem::incompressibility::Augmented`]).
    pub fn has_multipliers(&self) -> bool {
        self.effects.iter().any(|e| e.has_multipliers())
    }

    /// Evaluate with the multipliers (`true`) or the target bulk law directly (`false`).
    pub fn use_multipliers(&mut self, on: bool) {
        for e in self.effects.iter_mut() {
            e.use_multipliers(on);
        }
    }

    /// Update every effect's multipliers from the state q (`init`: from the target law at q).
    /// Returns the largest change of a nodal force the update makes (N).
    pub fn update_multipliers(&mut self, q: &[f64], time: f64, init: bool) -> f64 {
        self.points.positions(q, &mut self.x);
        let act = [0.0; N_UNITS];
        let ctx = EvalCtx {
            x: &self.x,
            q,
            activations: &act,
            time,
        };
        self.effects
            .iter_mut()
            .map(|e| e.update_multipliers(&ctx, init))
            .fold(0.0, f64::max)
    }

    /// Whether any effect is a unilateral contact.
    pub fn has_contact(&self) -> bool {
        self.effects.iter().any(|e| e.kind() == EffectKind::Contact)
    }

    /// Find the effect of a type by downcasting its name (read-out helpers use this).
    pub fn effect_names(&self) -> Vec<String> {
        self.stats.iter().map(|s| s.name.clone()).collect()
    }
}
