//! The hyoid's elastic suspension: the infra- and suprahyoid tissues and the larynx below hold the
//! hyoid near its rest place; modelled as linear springs on its three translations.
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder};

/// Linear springs holding the hyoid's three translations at its rest place.
pub struct HyoidSuspensionEffect {
    /// Index of the hyoid's first translation DOF (x; y and z follow).
    pub dof: usize,
    /// Spring stiffness per axis (x, y, z), N/m.
    pub stiffness: [f64; 3],
    slots: [usize; 3],
}

impl HyoidSuspensionEffect {
    /// The suspension on DOFs `dof..dof + 3` with `stiffness` N/m per axis.
    pub fn new(dof: usize, stiffness: [f64; 3]) -> Self {
        HyoidSuspensionEffect {
            dof,
            stiffness,
            slots: [0; 3],
        }
    }
}

impl Effect for HyoidSuspensionEffect {
    fn name(&self) -> String {
        "hyoid suspension".into()
    }
    fn kind(&self) -> EffectKind {
        EffectKind::HyoidSuspension
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        for c in 0..3 {
            self.slots[c] = pb.dof_slot(self.dof + c, self.dof + c);
        }
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        for c in 0..3 {
            let u = ctx.q[self.dof + c];
            asm.add_dof_force(self.dof + c, -self.stiffness[c] * u);
            asm.energy += 0.5 * self.stiffness[c] * u * u;
            if asm.want_stiffness {
                asm.add_dof_block(self.slots[c], self.stiffness[c]);
            }
        }
        Ok(())
    }
}
