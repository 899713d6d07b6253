//! Unilateral tongue–wall contact (thesis Eq. 2.3, 2.6: forces only while in contact, never
//! adhesive) by a one-sided penalty E = ½ k d² on each penetrating surface node: stiff for bone
//! and teeth, or a node's share of a soft-tissue layer (a Winkler foundation, k = E A / t) for
//! the velum. The surface is fixed to the skull or rides on the jaw, which then receives the
//! reaction torque.
use super::surface::ContactSurface;
use crate::effect::{ContactReadout, Effect, EffectKind, EvalCtx, EvalError, Readout};
use crate::system::assembly::{Assembly, PatternBuilder, SlotRef};
use crate::system::points::Hinge;
use nalgebra::{Matrix3, Vector3};

/// What the surface is attached to.
#[derive(Debug, Clone, Copy)]
pub enum Carrier {
    /// The skull: the surface does not move.
    Fixed,
    /// On the jaw: the surface turns with θ and the jaw receives the reaction torque.
    Jaw {
        /// The jaw's hinge.
        hinge: Hinge,
        /// Index of θ among the system's DOFs.
        dof: usize,
        /// A point on the jaw (with a nonzero hinge tangent) through which the node–θ
        /// stiffness coupling is assembled.
        anchor: usize,
    },
}

/// A stretch of a fixed wall that is soft tissue (the velum behind the hard palate): nodes whose
/// x lies behind `x_soft` meet their own stiffness `k` (a Winkler layer), nodes in front of
/// `x_rigid` the wall's, with a smoothstep between so that force and energy stay continuous.
#[derive(Debug, Clone)]
pub struct SoftRegion {
    /// Where the blend starts (m, the wall's frame); x ≥ x_rigid is rigid.
    pub x_rigid: f64,
    /// Where it ends (m, < x_rigid); x ≤ x_soft is soft.
    pub x_soft: f64,
    /// Each node's stiffness on the soft stretch (N/m).
    pub k: Vec<f64>,
}

impl SoftRegion {
    /// The weight of the soft stiffness at x and its first two derivatives.
    fn weight(&self, x: f64) -> (f64, f64, f64) {
        let span = self.x_rigid - self.x_soft;
        let t = ((self.x_rigid - x) / span).clamp(0.0, 1.0);
        if t <= 0.0 || t >= 1.0 {
            return (t, 0.0, 0.0);
        }
        let w = t * t * (3.0 - 2.0 * t);
        // dt/dx = −1/span.
        let dw = -6.0 * t * (1.0 - t) / span;
        let ddw = (6.0 - 12.0 * t) / (span * span);
        (w, dw, ddw)
    }
}

/// The one-sided penalty contact of a set of tongue surface nodes against one rigid surface.
pub struct ContactEffect {
    /// Name of the surface (e.g. `palate`), shown in the effect's name.
    pub label: String,
    /// The tongue surface nodes that may touch it.
    pub nodes: Vec<usize>,
    /// The rigid solid, in its carrier's rest frame.
    pub surface: ContactSurface,
    /// What the surface is attached to.
    pub carrier: Carrier,
    /// Penalty stiffness per node (N/m).
    pub stiffness: f64,
    /// A soft stretch of a fixed wall, if any.
    pub soft: Option<SoftRegion>,
    slots: Vec<SlotRef>,
    anchor_slots: Vec<SlotRef>,
    jaw_slot: usize,
    /// Node–surface distance queries made (after the bounding-box rejection).
    pub queries: u64,
    /// Nodes in contact at the last evaluation.
    pub active: usize,
    /// Deepest penetration at the last evaluation, m.
    pub max_penetration: f64,
    /// Total contact force on the tongue at the last evaluation, N.
    pub total_force: Vector3<f64>,
}

impl ContactEffect {
    /// Contact of `nodes` with `surface` on `carrier`, penalty `stiffness` N/m per node, no soft
    /// stretch.
    pub fn new(
        label: &str,
        nodes: Vec<usize>,
        surface: ContactSurface,
        carrier: Carrier,
        stiffness: f64,
    ) -> Self {
        ContactEffect {
            label: label.into(),
            nodes,
            surface,
            carrier,
            stiffness,
            soft: None,
            slots: Vec::new(),
            anchor_slots: Vec::new(),
            jaw_slot: 0,
            queries: 0,
            active: 0,
            max_penetration: 0.0,
            total_force: Vector3::zeros(),
        }
    }
}

/// Rotation by θ about −z (the hinge's opening sense) applied to a vector.
fn rot(theta: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
}

impl Effect for ContactEffect {
    fn name(&self) -> String {
        format!("contact {}", self.label)
    }
    fn kind(&self) -> EffectKind {
        EffectKind::Contact
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        self.slots = self.nodes.iter().map(|&n| pb.slot(n, n)).collect();
        if let Carrier::Jaw { dof, anchor, .. } = self.carrier {
            self.jaw_slot = pb.dof_slot(dof, dof);
            self.anchor_slots = self.nodes.iter().map(|&n| pb.slot(n, anchor)).collect();
        }
    }
    fn queries(&self) -> u64 {
        self.queries
    }
    fn readout(&self) -> Option<Readout> {
        Some(Readout::Contact(ContactReadout {
            nodes_in_contact: self.active,
            max_penetration_mm: self.max_penetration * 1e3,
            force_n: [self.total_force.x, self.total_force.y, self.total_force.z],
        }))
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let k = self.stiffness;
        self.active = 0;
        self.max_penetration = 0.0;
        self.total_force = Vector3::zeros();
        let theta = match self.carrier {
            Carrier::Jaw { dof, .. } => ctx.q[dof],
            Carrier::Fixed => 0.0,
        };
        for (i, &n) in self.nodes.iter().enumerate() {
            let x = ctx.x[n];
            // Into the surface's rest frame.
            let y = match self.carrier {
                Carrier::Fixed => x,
                Carrier::Jaw { hinge, .. } => hinge.centre + rot(-theta, &(x - hinge.centre)),
            };
            if !self.surface.near(&y) {
                continue;
            }
            self.queries += 1;
            let Some(hit) = self.surface.query(&y) else {
                continue;
            };
            let (gx, hx) = match self.carrier {
                Carrier::Fixed => (hit.grad, hit.hess),
                Carrier::Jaw { .. } => {
                    let r = Matrix3::from_columns(&[
                        rot(theta, &Vector3::x()),
                        rot(theta, &Vector3::y()),
                        Vector3::z(),
                    ]);
                    (r * hit.grad, r * hit.hess * r.transpose())
                }
            };
            // E = ½ k(x) d²; on a soft stretch k varies with the node's x (fixed walls only).
            let (k, dk, ddk) = match &self.soft {
                Some(sr) if matches!(self.carrier, Carrier::Fixed) => {
                    let (w, dw, ddw) = sr.weight(y.x);
                    let diff = sr.k[i] - k;
                    (k + diff * w, diff * dw, diff * ddw)
                }
                _ => (k, 0.0, 0.0),
            };
            let ex = Vector3::x();
            let d = hit.d;
            let f = -k * d * gx - 0.5 * d * d * dk * ex;
            asm.add_force(n, f);
            asm.energy += 0.5 * k * d * d;
            self.active += 1;
            self.max_penetration = self.max_penetration.max(-d);
            self.total_force += f;
            if asm.want_stiffness {
                let mut b = k * (gx * gx.transpose() + hx * d);
                if dk != 0.0 || ddk != 0.0 {
                    b += d * dk * (gx * ex.transpose() + ex * gx.transpose())
                        + 0.5 * d * d * ddk * ex * ex.transpose();
                }
                asm.add_block(self.slots[i], &b);
            }
            if let Carrier::Jaw { hinge, dof, anchor } = self.carrier {
                // d(x, θ) = d_y(y), y = h + R(−θ)(x − h): ∂y/∂θ = ẑ × (y − h) = w.
                let r = y - hinge.centre;
                let w = Vector3::new(-r.y, r.x, 0.0);
                let dd = hit.grad.dot(&w);
                asm.add_dof_force(dof, -k * hit.d * dd);
                if asm.want_stiffness {
                    let rg = gx;
                    // ∂θ ∇ₓd = −ẑ × (R g) + R H_y w ;  ∂θθ d = (H_y w)·w − g·(y − h)⊥
                    let hw = hit.hess * w;
                    let rot_hw = rot(theta, &hw);
                    let dgx = Vector3::new(rg.y, -rg.x, 0.0) + rot_hw;
                    let h_xt = k * (gx * dd + dgx * hit.d);
                    let h_tt = k
                        * (dd * dd
                            + hit.d * (hw.dot(&w) - hit.grad.dot(&Vector3::new(r.x, r.y, 0.0))));
                    asm.add_dof_block(self.jaw_slot, h_tt);
                    // The (node, anchor) block maps to (node coords, θ) through the anchor's
                    // hinge tangent c: B c = h_xθ with B = h_xθ cᵀ/|c|².
                    let c = hinge.tangent(&ctx.x[anchor]);
                    let b = h_xt * c.transpose() / c.norm_squared();
                    asm.add_block(self.anchor_slots[i], &b);
                }
            }
        }
        Ok(())
    }
}
