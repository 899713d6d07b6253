//! The jaw hinge joint: one rotational DOF θ (thesis §2.3.3: hinge-like opening only).
//! Passive joint stiffness k (ligaments, capsule and resting tone) about the rest angle, a preload
//! that holds the jaw's own weight at rest (tonic closer activity), and a unilateral teeth stop
//! at θ_min so that JC closes the mouth until the incisors meet and no further.
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder};

/// The jaw's hinge joint on its one DOF θ (rad, + opens): passive stiffness about rest, the
/// weight-holding preload and the teeth stop.
pub struct JawHingeEffect {
    /// Index of θ among the system's DOFs.
    pub dof: usize,
    /// Rotational stiffness, N·m/rad.
    pub stiffness: f64,
    /// Constant closing torque balancing the jaw's weight at θ = 0, N·m (sign: +θ opens).
    pub preload: f64,
    /// Teeth contact angle θ_min (rad); the stop acts only for θ < θ_min.
    pub theta_min: f64,
    /// Stiffness of the teeth stop, N·m/rad.
    pub stop_stiffness: f64,
    slot: usize,
}

impl JawHingeEffect {
    /// The joint on DOF `dof`; stiffnesses N·m/rad, preload N·m, `theta_min` rad.
    pub fn new(
        dof: usize,
        stiffness: f64,
        preload: f64,
        theta_min: f64,
        stop_stiffness: f64,
    ) -> Self {
        JawHingeEffect {
            dof,
            stiffness,
            preload,
            theta_min,
            stop_stiffness,
            slot: 0,
        }
    }
}

/// Moment (N·m, + opens) of the unilateral teeth stop at jaw angle `theta`: the penalty
/// k_stop·(θ_min − θ) while the incisors are pressed together (θ < θ_min), else 0. One formula
/// for the effect and for read-outs of what the stop carries (`control::jaw`).
pub fn teeth_stop_moment(theta: f64, theta_min: f64, stop_stiffness: f64) -> f64 {
    stop_stiffness * (theta_min - theta).max(0.0)
}

impl Effect for JawHingeEffect {
    fn name(&self) -> String {
        "jaw hinge".into()
    }
    fn kind(&self) -> EffectKind {
        EffectKind::JawHinge
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        self.slot = pb.dof_slot(self.dof, self.dof);
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let th = ctx.q[self.dof];
        let mut tau = -self.stiffness * th - self.preload;
        let mut k = self.stiffness;
        asm.energy += 0.5 * self.stiffness * th * th + self.preload * th;
        let pen = self.theta_min - th;
        if pen > 0.0 {
            tau += teeth_stop_moment(th, self.theta_min, self.stop_stiffness);
            k += self.stop_stiffness;
            asm.energy += 0.5 * self.stop_stiffness * pen * pen;
        }
        asm.add_dof_force(self.dof, tau);
        if asm.want_stiffness {
            asm.add_dof_block(self.slot, k);
        }
        Ok(())
    }
}
