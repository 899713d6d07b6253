//! One control unit as one effect: its fibres are chains of points (mesh nodes, points embedded in
//! elements by trilinear weights, or bone points), each segment a Hill element that carries the
//! fibre's share of the unit's F_max (Eq. 2.8).
use super::hill::{sigma_passive, HillLaw};
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError, MuscleReadout, Readout};
use crate::system::assembly::{Assembly, PatternBuilder, SlotRef};
use nalgebra::{Matrix3, Vector3};

/// A point of a fibre: a weighted combination of system points (weights sum to 1).
#[derive(Debug, Clone)]
pub struct FibrePoint {
    /// (system point, weight) pairs.
    pub terms: Vec<(usize, f64)>,
}

impl FibrePoint {
    /// The system point `p` itself.
    pub fn at(p: usize) -> Self {
        FibrePoint {
            terms: vec![(p, 1.0)],
        }
    }
    /// Position (m) given the positions `x` of all system points.
    #[inline]
    pub fn position(&self, x: &[Vector3<f64>]) -> Vector3<f64> {
        self.terms.iter().map(|&(p, w)| x[p] * w).sum()
    }
}

/// One fibre: a chain of points, each consecutive pair a Hill segment (Eq. 2.8).
#[derive(Debug, Clone)]
pub struct Fibre {
    /// The fibre's points, in order.
    pub points: Vec<FibrePoint>,
    /// F_max carried by this fibre (N).
    pub fmax: f64,
}

#[derive(Debug, Clone)]
struct Segment {
    fibre: usize,
    a: usize,
    b: usize,
    l0: f64,
    /// Union of the nodes of both ends with signed weights (+ for end a, − for end b).
    nodes: Vec<(usize, f64)>,
    slots: Vec<SlotRef>,
}

/// Read-out of one segment after an evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct SegmentState {
    /// Strain ε = (l − l0)/l0.
    pub strain: f64,
    /// Tension, N.
    pub tension: f64,
}

/// One control unit (thesis §2.3.4) as one effect: all its fibres' Hill segments.
pub struct MuscleUnitEffect {
    /// Index of the unit in [`super::units::UNIT_NAMES`].
    pub unit: usize,
    /// The unit's name (e.g. `GGp`).
    pub name: String,
    /// The unit's fibres.
    pub fibres: Vec<Fibre>,
    segments: Vec<Segment>,
    /// Strain and tension of each segment at the last evaluation.
    pub state: Vec<SegmentState>,
    /// The active force–length law (Eq. 2.7 and how it is read).
    law: HillLaw,
}

impl MuscleUnitEffect {
    /// Build from fibres; `rest` gives rest positions of all points to fix each l0.
    pub fn new(unit: usize, name: &str, fibres: Vec<Fibre>, rest: &[Vector3<f64>]) -> Self {
        let mut segments = Vec::new();
        for (fi, f) in fibres.iter().enumerate() {
            for s in 0..f.points.len().saturating_sub(1) {
                let (pa, pb) = (&f.points[s], &f.points[s + 1]);
                let l0 = (pb.position(rest) - pa.position(rest)).norm();
                if l0 < 1e-9 {
                    continue;
                }
                let mut nodes: Vec<(usize, f64)> = Vec::new();
                for &(p, w) in &pa.terms {
                    merge(&mut nodes, p, w);
                }
                for &(p, w) in &pb.terms {
                    merge(&mut nodes, p, -w);
                }
                nodes.retain(|&(_, w)| w.abs() > 1e-14);
                segments.push(Segment {
                    fibre: fi,
                    a: s,
                    b: s + 1,
                    l0,
                    nodes,
                    slots: Vec::new(),
                });
            }
        }
        let n = segments.len();
        MuscleUnitEffect {
            unit,
            name: name.to_string(),
            fibres,
            segments,
            state: vec![SegmentState::default(); n],
            law: HillLaw::default(),
        }
    }

    /// The same unit under another force–length law (default [`HillLaw::default`]).
    pub fn with_law(mut self, law: HillLaw) -> Self {
        self.law = law;
        self
    }

    /// Number of Hill segments over all fibres.
    pub fn n_segments(&self) -> usize {
        self.segments.len()
    }
    /// Sum of the fibres' F_max, N.
    pub fn total_fmax(&self) -> f64 {
        self.fibres.iter().map(|f| f.fmax).sum()
    }
}

fn merge(nodes: &mut Vec<(usize, f64)>, p: usize, w: f64) {
    if let Some(e) = nodes.iter_mut().find(|e| e.0 == p) {
        e.1 += w;
    } else {
        nodes.push((p, w));
    }
}

impl Effect for MuscleUnitEffect {
    fn name(&self) -> String {
        format!("muscle {}", self.name)
    }
    fn kind(&self) -> EffectKind {
        EffectKind::Muscle
    }
    fn readout(&self) -> Option<Readout> {
        let strains = self.state.iter().map(|s| s.strain);
        let min = strains.clone().fold(f64::INFINITY, f64::min);
        let max = strains.fold(f64::NEG_INFINITY, f64::max);
        let beyond = self
            .state
            .iter()
            .filter(|s| s.strain <= self.law.eps_min || s.strain >= super::hill::EPS_MAX)
            .count();
        let tension = self.state.iter().map(|s| s.tension).fold(0.0, f64::max);
        Some(Readout::Muscle(MuscleReadout {
            min_strain: min,
            max_strain: max,
            segments_beyond_range: beyond,
            segments: self.state.len(),
            max_tension_n: tension,
        }))
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        for s in &mut self.segments {
            s.slots.clear();
            for i in 0..s.nodes.len() {
                for j in i..s.nodes.len() {
                    s.slots.push(pb.slot(s.nodes[i].0, s.nodes[j].0));
                }
            }
        }
        // The same slots in the undamped class, for the negative axial stiffness (below).
        pb.set_fem(false);
        for s in &self.segments {
            for i in 0..s.nodes.len() {
                for j in i..s.nodes.len() {
                    pb.slot(s.nodes[i].0, s.nodes[j].0);
                }
            }
        }
        pb.set_fem(true);
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let act = ctx.activations[self.unit];
        for (si, s) in self.segments.iter().enumerate() {
            let f = &self.fibres[s.fibre];
            let d = f.points[s.b].position(ctx.x) - f.points[s.a].position(ctx.x);
            let l = d.norm().max(1e-12);
            let u = d / l;
            let e = (l - s.l0) / s.l0;
            let (sa, dsa) = self.law.active(e);
            let (sp, dsp) = sigma_passive(e);
            let t = f.fmax * (act * sa + sp);
            let dt = f.fmax * (act * dsa + dsp) / s.l0;
            self.state[si] = SegmentState {
                strain: e,
                tension: t,
            };
            asm.energy += f.fmax * s.l0 * self.law.integral(e, act);
            // Force on end a: +T u (toward b); on end b: −T u. Node weights carry the sign.
            for &(p, w) in &s.nodes {
                asm.add_force(p, (w * t) * u);
            }
            if asm.want_stiffness {
                // Rayleigh damping β K_F (Eq. 2.10) sees the fibre's positive stiffness only: a
                // descending-limb tangent (dT/dl < 0) in β K_F would be negative damping, which
                // grows as 1/dt in the step matrix; it goes to the undamped stiffness instead.
                let uu = u * u.transpose();
                let k: Matrix3<f64> = dt.max(0.0) * uu + (t / l) * (Matrix3::identity() - uu);
                let soft: Matrix3<f64> = dt.min(0.0) * uu;
                let mut n = 0;
                for i in 0..s.nodes.len() {
                    for j in i..s.nodes.len() {
                        let w = s.nodes[i].1 * s.nodes[j].1;
                        asm.add_block(s.slots[n], &(k * w));
                        if dt < 0.0 {
                            asm.set_fem(false);
                            asm.add_block(s.slots[n], &(soft * w));
                            asm.set_fem(true);
                        }
                        n += 1;
                    }
                }
            }
        }
        Ok(())
    }
}
