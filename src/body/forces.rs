//! Gravity on lumped masses and external point forces.
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder};
use nalgebra::Vector3;

/// Standard gravity (m/s²), along −y (y superior): the one value every model and effect uses.
pub fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, -9.81, 0.0)
}

/// Gravity m g on every point with mass (tissue nodes, the jaw's and hyoid's centres of mass).
/// Constant forces add no stiffness, except through the hinge map (handled by the assembler).
pub struct GravityEffect {
    /// Gravitational acceleration, m/s² (normally [`gravity`]).
    pub g: Vector3<f64>,
    /// (point, mass in kg) of every point with mass.
    pub masses: Vec<(usize, f64)>,
}

impl Effect for GravityEffect {
    fn name(&self) -> String {
        "gravity".into()
    }
    fn kind(&self) -> EffectKind {
        EffectKind::Gravity
    }
    fn declare(&mut self, _pb: &mut PatternBuilder) {}
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        for &(p, m) in &self.masses {
            let f = m * self.g;
            asm.add_force(p, f);
            asm.energy -= f.dot(&ctx.x[p]);
        }
        Ok(())
    }
}

/// A constant force on one point, on from `t_on` (s) — e.g. the thesis's 5 N downward pull on
/// the jaw (§5.4). In static solves it is on when `t_on` ≤ the solve's time.
pub struct PointForceEffect {
    /// Name shown in the effect's name (`force LABEL`).
    pub label: String,
    /// The point the force acts on.
    pub point: usize,
    /// The force, N.
    pub force: Vector3<f64>,
    /// Time from which the force acts, s.
    pub t_on: f64,
}

impl Effect for PointForceEffect {
    fn name(&self) -> String {
        format!("force {}", self.label)
    }
    fn kind(&self) -> EffectKind {
        EffectKind::PointForce
    }
    fn declare(&mut self, _pb: &mut PatternBuilder) {}
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        if ctx.time >= self.t_on {
            asm.add_force(self.point, self.force);
            asm.energy -= self.force.dot(&ctx.x[self.point]);
        }
        Ok(())
    }
}
