#![warn(missing_docs)]
//! Tissue elasticity of a hex8 mesh (total Lagrangian, 2×2×2 Gauss points, consistent tangent).
use super::hex8::Hex8Ref;
use super::incompressibility::{add_mean_dilatation, mean_dilatation, Augmented};
use super::kernel::{self, ElemK, ElemSoa, ElemX, FastLaw, Kernel, Sink};
use super::material::{add_tangent_blocks, Material, Tangent, Volumetric};
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder, SlotRef};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// Forces, energy and (if `kblocks` is given) upper-triangle stiffness blocks of one element:
/// each Gauss point (deformation gradients `fs`) through the law's [`Material::gauss_point`], plus the Gauss-point bulk
/// penalty when given. Err(det) if an element is inverted.
pub(crate) fn add_element(
    e: &Hex8Ref,
    fs: &[Matrix3<f64>; 8],
    mat: &dyn Material,
    penalty: Option<Volumetric>,
    forces: &mut [Vector3<f64>; 8],
    mut kblocks: Option<&mut [Matrix3<f64>; 36]>,
) -> Result<f64, f64> {
    let mut energy = 0.0;
    for (q, f) in fs.iter().enumerate() {
        let det = f.determinant();
        if det <= 0.0 || !det.is_finite() {
            return Err(det);
        }
        let w = e.weights[q];
        let g = &e.grads[q];
        energy += mat.gauss_point(f, g, w, kblocks.as_deref_mut(), forces);
        if let Some(v) = penalty {
            let want_k = kblocks.is_some();
            let mut t = Tangent::zeros();
            let p = v.stress(f, want_k.then_some(&mut t));
            energy += w * v.u(det).0;
            for a in 0..8 {
                forces[a] -= w * (p * g[a]);
            }
            if let Some(kb) = kblocks.as_deref_mut() {
                add_tangent_blocks(&t, g, w, kb);
            }
        }
    }
    Ok(energy)
}

/// Deviatoric tissue elasticity of every element (plus a Gauss-point bulk penalty when
/// `penalty` is set — the plain, locking-prone alternative to mixed u–P).
pub struct TissueEffect {
    /// The elements (reference data at the Gauss points).
    pub elements: Arc<Vec<Hex8Ref>>,
    /// Deviatoric tissue law evaluated at each Gauss point.
    pub material: Arc<dyn Material>,
    /// Bulk penalty at each Gauss point (the plain alternative to mixed u–P), if any.
    pub penalty: Option<Volumetric>,
    /// Mixed u–P (mean dilatation, [`super::incompressibility`]) computed in the same pass:
    /// F, the gathered positions and the scatter are shared (the separate
    /// `MeanDilatationEffect` computes F a second time).
    pub mixed: Option<Volumetric>,
    /// Nearly incompressible tissue: static solves use the moderate bulk law of these
    /// multipliers instead of `mixed` (the target law) while they are switched on.
    pub augmented: Option<Augmented>,
    /// The multipliers are in use ([`Effect::use_multipliers`]).
    multipliers_on: bool,
    /// The pressure's geometric (initial-stress) blocks go to the undamped stiffness, out of
    /// Rayleigh damping β K_F (Eq. 2.10): set with the nearly incompressible law (see
    /// [`TissueEffect::with_augmented_mean_dilatation`]).
    undamped_pressure_geometry: bool,
    slots: Vec<[SlotRef; 36]>,
    /// The elements in the lane layouts of [`super::kernel`] (F for the check, and the whole
    /// evaluation when the law is an Ī₁ law without a Gauss-point penalty).
    soa: Vec<ElemSoa>,
    /// Which compiled copy of the kernels runs ([`Kernel::detect`] unless chosen).
    pub kernel: Kernel,
}

impl TissueEffect {
    /// The effect of `material` (and an optional Gauss-point `penalty`) on `elements`; mixed u–P
    /// off, kernel detected.
    pub fn new(
        elements: Arc<Vec<Hex8Ref>>,
        material: Arc<dyn Material>,
        penalty: Option<Volumetric>,
    ) -> Self {
        let soa = elements.iter().map(ElemSoa::new).collect();
        TissueEffect {
            elements,
            material,
            penalty,
            mixed: None,
            augmented: None,
            multipliers_on: false,
            undamped_pressure_geometry: false,
            slots: Vec::new(),
            soa,
            kernel: Kernel::detect(),
        }
    }

    /// Run this copy of the kernels (tests compare the portable and the AVX2 + FMA copies).
    pub fn with_kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// The law of the structure-of-arrays kernel, when this effect's law has one (the kernel
    /// assembles one stiffness class, so not when the pressure's geometry is undamped).
    fn fast_law(&self) -> Option<FastLaw> {
        match (self.material.isochoric_i1(), self.penalty) {
            _ if self.undamped_pressure_geometry => None,
            (Some(law), None) => Some(FastLaw {
                law,
                mixed: self.bulk_law(),
            }),
            _ => None,
        }
    }

    /// Tissue and mixed u–P incompressibility with law `law` in one effect (one pass).
    pub fn with_mean_dilatation(mut self, law: Volumetric) -> Self {
        self.mixed = Some(law);
        self
    }

    /// Mixed u–P with bulk law `law` whose static solves run by the method of multipliers
    /// ([`Augmented`]) on the moderate law `moderate` (κ_a < κ). The pressure's geometric
    /// blocks stay out of the Rayleigh damping: p·∂²J̄ is indefinite, and with a κ-scaled
    /// pressure transient β (2/h) of it is a negative damping that grows as the step shrinks.
    pub fn with_augmented_mean_dilatation(mut self, law: Volumetric, moderate: Volumetric) -> Self {
        self.mixed = Some(law);
        self.undamped_pressure_geometry = true;
        self.augmented = Some(Augmented::new(
            law.kappa,
            moderate.kappa,
            self.elements.len(),
        ));
        self
    }

    /// The bulk law evaluated now: the moderate one while the multipliers are on.
    fn bulk_law(&self) -> Option<Volumetric> {
        match &self.augmented {
            Some(al) if self.multipliers_on => Some(Volumetric { kappa: al.kappa_a }),
            _ => self.mixed,
        }
    }

    /// The dilatation shift of element `ei` (0 without multipliers).
    fn dil_shift(&self, ei: usize) -> f64 {
        self.soa[ei].dil_shift
    }

    /// Each element's dilatation shift from its multiplier (0 while they are off).
    fn set_shifts(&mut self) {
        let on = self.multipliers_on;
        if let Some(al) = &self.augmented {
            for (e, p) in self.soa.iter_mut().zip(&al.pressures) {
                e.dil_shift = if on { al.shift(*p) } else { 0.0 };
            }
        }
    }
}

pub(crate) fn declare_elements(
    elements: &[Hex8Ref],
    pb: &mut PatternBuilder,
) -> Vec<[SlotRef; 36]> {
    elements
        .iter()
        .map(|e| {
            let mut s = [SlotRef {
                idx: 0,
                transpose: false,
            }; 36];
            let mut k = 0;
            for a in 0..8 {
                for b in a..8 {
                    s[k] = pb.slot(e.nodes[a], e.nodes[b]);
                    k += 1;
                }
            }
            s
        })
        .collect()
}

pub(crate) fn scatter_element(
    e: &Hex8Ref,
    slots: &[SlotRef; 36],
    forces: &[Vector3<f64>; 8],
    kb: &[Matrix3<f64>; 36],
    want_k: bool,
    asm: &mut Assembly,
) {
    for a in 0..8 {
        asm.add_force(e.nodes[a], forces[a]);
    }
    if want_k {
        for (s, blk) in slots.iter().zip(kb.iter()) {
            asm.add_block(*s, blk);
        }
    }
}

impl Effect for TissueEffect {
    fn name(&self) -> String {
        match self.mixed {
            Some(_) => format!(
                "tissue ({}) + incompressibility (u-P, Q1P0)",
                self.material.name()
            ),
            None => format!("tissue ({})", self.material.name()),
        }
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        self.slots = declare_elements(&self.elements, pb);
        if self.undamped_pressure_geometry {
            pb.set_fem(false);
            declare_elements(&self.elements, pb);
            pb.set_fem(true);
        }
    }
    fn kind(&self) -> EffectKind {
        EffectKind::Tissue
    }
    fn has_multipliers(&self) -> bool {
        self.augmented.is_some()
    }
    fn use_multipliers(&mut self, on: bool) {
        self.multipliers_on = on && self.augmented.is_some();
        self.set_shifts();
    }
    fn update_multipliers(&mut self, ctx: &EvalCtx, init: bool) -> f64 {
        let Some(al) = &mut self.augmented else {
            return 0.0;
        };
        let mut change: f64 = 0.0;
        for (ei, e) in self.elements.iter().enumerate() {
            let p = al.pressures[ei];
            let next = al.next(p, mean_dilatation(e, ctx.x), init);
            // The force a pressure change puts on a node: Δp times about a face's area.
            change = change.max((next - p).abs() * e.volume.powf(2.0 / 3.0));
            al.pressures[ei] = next;
        }
        self.set_shifts();
        change
    }
    fn check(&self, ctx: &EvalCtx) -> Result<(), EvalError> {
        let gather = Gather {
            elements: &self.elements,
            x: ctx.x,
        };
        kernel::check(self.kernel, &self.soa, &gather)
            .map_err(|(element, det)| EvalError::Inverted { element, det })
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let want_k = asm.want_stiffness;
        if let Some(law) = self.fast_law() {
            let mut sink = Scatter {
                gather: Gather {
                    elements: &self.elements,
                    x: ctx.x,
                },
                slots: &self.slots,
                asm,
            };
            let energy = kernel::evaluate(self.kernel, &self.soa, &law, want_k, &mut sink)
                .map_err(|(element, det)| EvalError::Inverted { element, det })?;
            asm.energy += energy;
            return Ok(());
        }
        let mat = &*self.material;
        // One block buffer for all elements, cleared only when stiffness is wanted.
        let mut kb = [Matrix3::zeros(); 36];
        let mut geo = [Matrix3::zeros(); 36];
        let split = want_k && self.undamped_pressure_geometry;
        for (ei, e) in self.elements.iter().enumerate() {
            let x: [Vector3<f64>; 8] = std::array::from_fn(|a| ctx.x[e.nodes[a]]);
            let mut forces = [Vector3::zeros(); 8];
            if want_k {
                kb.fill(Matrix3::zeros());
            }
            let fs: [Matrix3<f64>; 8] = std::array::from_fn(|q| e.deformation_gradient(&x, q));
            let inverted = |det| EvalError::Inverted { element: ei, det };
            let blocks = want_k.then_some(&mut kb);
            asm.energy +=
                add_element(e, &fs, mat, self.penalty, &mut forces, blocks).map_err(inverted)?;
            if let Some(law) = &self.bulk_law() {
                let blocks = want_k.then_some(&mut kb);
                if split {
                    geo.fill(Matrix3::zeros());
                }
                let geo_blocks = split.then_some(&mut geo);
                let shift = self.dil_shift(ei);
                let (en, _, _) =
                    add_mean_dilatation(e, &fs, law, shift, &mut forces, blocks, geo_blocks)
                        .map_err(inverted)?;
                asm.energy += en;
            }
            scatter_element(e, &self.slots[ei], &forces, &kb, want_k, asm);
            if split {
                asm.set_fem(false);
                for (s, blk) in self.slots[ei].iter().zip(&geo) {
                    asm.add_block(*s, blk);
                }
                asm.set_fem(true);
            }
        }
        Ok(())
    }
}

/// Node positions of an element in the kernel's layout.
struct Gather<'a> {
    elements: &'a [Hex8Ref],
    x: &'a [Vector3<f64>],
}

/// The kernel's results into the assembly: forces per node, the a ≤ b blocks into their slots.
struct Scatter<'a> {
    gather: Gather<'a>,
    slots: &'a [[SlotRef; 36]],
    asm: &'a mut Assembly,
}

impl Sink for Gather<'_> {
    #[inline]
    fn gather(&self, ei: usize, x: &mut ElemX) {
        for (a, &n) in self.elements[ei].nodes.iter().enumerate() {
            let p = &self.x[n];
            for i in 0..3 {
                x[i][a] = p[i];
            }
        }
    }
    fn add(&mut self, _: usize, _: &ElemX, _: Option<&ElemK>) {}
}

impl Sink for Scatter<'_> {
    #[inline]
    fn gather(&self, ei: usize, x: &mut ElemX) {
        self.gather.gather(ei, x);
    }
    #[inline]
    fn add(&mut self, ei: usize, force: &ElemX, k: Option<&ElemK>) {
        let nodes = &self.gather.elements[ei].nodes;
        let [fx, fy, fz] = force;
        for (a, &n) in nodes.iter().enumerate() {
            self.asm.add_force(n, Vector3::new(fx[a], fy[a], fz[a]));
        }
        if let Some(k) = k {
            let slots = &self.slots[ei];
            let mut s = 0;
            for a in 0..8 {
                for kb in k.iter().skip(a) {
                    let blk = Matrix3::from_fn(|i, kk| kb[i][kk][a]);
                    self.asm.add_block(slots[s], &blk);
                    s += 1;
                }
            }
        }
    }
}
