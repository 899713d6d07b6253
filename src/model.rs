//! `Model`: rest geometry and parameters of one speaker at one mesh level (immutable). Built from
//! a speaker file by the mesher; everything downstream (systems, solvers, posture) reads it.
#![warn(missing_docs)]
use crate::body::forces::gravity;
use crate::error::GlossaError;
use crate::error::Result;
use crate::fem::hex8::Hex8Ref;
use crate::muscle::effect::{Fibre, FibrePoint};
use crate::muscle::units::{unit_index, N_UNITS};
use crate::speaker::anatomy::{MuscleSpec, PathPoint, Speaker};
use crate::speaker::mesh::{HexMesh, TriSurface};
use crate::speaker::mesher::{TongueMesh, CM};
use crate::speaker::surfaces::{merge, sweep};
use crate::system::points::{DofLayout, Hinge, PointKind, Points};
use nalgebra::Vector3;
use std::sync::Arc;

/// Density of bone (jaw, hyoid), kg/m³ (thesis §2.5).
pub const BONE_DENSITY: f64 = 2000.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Body {
    Jaw,
    Hyoid,
    Fixed,
}

/// Points under construction: mesh nodes first, then body points, one per distinct (body,
/// position) so that muscles sharing an attachment share its point.
pub(crate) struct PointBuilder {
    pub rest: Vec<Vector3<f64>>,
    pub kinds: Vec<PointKind>,
    pub mass: Vec<f64>,
    index: Vec<(Body, Vector3<f64>, usize)>,
}

/// Node kinds, the DOF layout (free nodes 3 each, then θ, then the hyoid's 3 translations) and
/// lumped node masses (each element's mass split equally over its 8 nodes).
pub(crate) fn node_points(
    n_nodes: usize,
    elements: &[Hex8Ref],
    density: f64,
    kind_of: impl Fn(usize) -> PointKind,
) -> (Vec<PointKind>, DofLayout, Vec<f64>) {
    let mut kinds = Vec::with_capacity(n_nodes);
    let mut n_free = 0;
    for n in 0..n_nodes {
        let k = match kind_of(n) {
            PointKind::Free { .. } => {
                n_free += 1;
                PointKind::Free {
                    dof: 3 * (n_free - 1),
                }
            }
            k => k,
        };
        kinds.push(k);
    }
    let jaw_dof = 3 * n_free;
    let hyoid_dof = jaw_dof + 1;
    let layout = DofLayout {
        n_dofs: hyoid_dof + 3,
        jaw: Some(jaw_dof),
        hyoid: Some(hyoid_dof),
    };
    let mut mass = vec![0.0; n_nodes];
    for e in elements {
        for &n in &e.nodes {
            mass[n] += density * e.volume / 8.0;
        }
    }
    (kinds, layout, mass)
}

impl PointBuilder {
    pub(crate) fn new(rest: Vec<Vector3<f64>>, kinds: Vec<PointKind>, mass: Vec<f64>) -> Self {
        PointBuilder {
            rest,
            kinds,
            mass,
            index: Vec::new(),
        }
    }

    /// The point of `body` at rest position `x` (m), created on first use.
    pub(crate) fn body_point(&mut self, body: Body, x: Vector3<f64>) -> usize {
        if let Some(&(_, _, i)) = self
            .index
            .iter()
            .find(|(b, y, _)| *b == body && (y - x).norm() < 1e-9)
        {
            return i;
        }
        let i = self.rest.len();
        self.rest.push(x);
        self.kinds.push(match body {
            Body::Jaw => PointKind::Jaw,
            Body::Hyoid => PointKind::Hyoid,
            Body::Fixed => PointKind::Fixed,
        });
        self.mass.push(0.0);
        self.index.push((body, x, i));
        i
    }
}

/// Where a tongue puts the speaker's bone coordinates (cm, midsagittal): none for the built-in
/// tongue; an imported tongue translates them onto its attachments
/// (`speaker::import::model`, module doc).
#[derive(Debug, Clone, Copy)]
pub struct BonePlacement {
    /// Shift of the speaker's jaw points (cm, x and y).
    pub d_jaw_cm: [f64; 2],
    /// Shift of the speaker's hyoid points (cm, x and y).
    pub d_hyoid_cm: [f64; 2],
}

impl BonePlacement {
    /// The speaker's own frame.
    pub const NONE: BonePlacement = BonePlacement {
        d_jaw_cm: [0.0; 2],
        d_hyoid_cm: [0.0; 2],
    };
    /// A jaw or skull point (cm).
    pub fn jaw(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.d_jaw_cm[0], p[1] + self.d_jaw_cm[1]]
    }
    /// A hyoid point (cm).
    pub fn hyoid(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.d_hyoid_cm[0], p[1] + self.d_hyoid_cm[1]]
    }
    fn jaw_polyline(&self, o: &[[f64; 2]]) -> Vec<[f64; 2]> {
        o.iter().map(|&p| self.jaw(p)).collect()
    }
}

/// The reference elements of a tongue mesh; `inverted(e, det)` words the error of one that is
/// inverted at rest.
pub(crate) fn rest_elements(
    mesh: &HexMesh,
    inverted: impl Fn(usize, f64) -> String,
) -> Result<Vec<Hex8Ref>> {
    mesh.hexes
        .iter()
        .enumerate()
        .map(|(e, h)| {
            Hex8Ref::new(*h, &mesh.nodes).map_err(|det| GlossaError::Invalid(inverted(e, det)))
        })
        .collect()
}

/// The bones' points: the jaw's and hyoid's centres of mass (carrying their masses) and the lower
/// incisor, the twelfth posture point.
pub(crate) struct BonePoints {
    pub jaw_com: usize,
    pub hyoid_com: usize,
    pub incisor: usize,
    pub jaw_mass: f64,
    pub hyoid_mass: f64,
}

impl BonePoints {
    pub(crate) fn add(pb: &mut PointBuilder, sp: &Speaker, at: &BonePlacement) -> BonePoints {
        let (jw, hy) = (&sp.jaw, &sp.hyoid);
        let jaw_mass = BONE_DENSITY * jw.volume * 1e-6;
        let jaw_com = pb.body_point(Body::Jaw, v2(at.jaw(jw.centre_of_mass), 0.0));
        pb.mass[jaw_com] = jaw_mass;
        let hyoid_mass = BONE_DENSITY * hy.volume * 1e-6;
        let hyoid_com = pb.body_point(Body::Hyoid, v2(at.hyoid(hy.position), 0.0));
        pb.mass[hyoid_com] = hyoid_mass;
        let incisor = pb.body_point(Body::Jaw, v2(at.jaw(jw.incisor), 0.0));
        BonePoints {
            jaw_com,
            hyoid_com,
            incisor,
            jaw_mass,
            hyoid_mass,
        }
    }
}

/// What one kind of tongue (meshed or imported) supplies to [`Model::assemble`].
pub(crate) struct TongueParts {
    pub speaker: Speaker,
    pub level: u32,
    pub mesh: HexMesh,
    pub lattice: Option<TongueMesh>,
    pub elements: Vec<Hex8Ref>,
    pub points: PointBuilder,
    pub layout: DofLayout,
    pub units: Vec<Vec<Fibre>>,
    pub posture_points: [usize; 12],
    pub bones: BonePoints,
}

/// One speaker's model at one mesh level: tongue mesh, points and DOF layout, muscle fibres,
/// bodies and walls at rest (SI units).
pub struct Model {
    /// The speaker it was built from (cm, as in the file).
    pub speaker: Speaker,
    /// Mesh refinement level, 1..=4 (level 1: 240 elements; each level halves the spacing).
    pub level: u32,
    /// The tongue's hexahedral mesh at rest (metres).
    pub mesh: HexMesh,
    /// The structured lattice when the mesh came from the mesher (None for imported meshes).
    pub lattice: Option<TongueMesh>,
    /// Rest data of each hexahedral element (material gradients, quadrature weights).
    pub elements: Arc<Vec<Hex8Ref>>,
    /// All points (mesh nodes first, then body points): rest positions, kinds, masses, DOF layout.
    pub points: Points,
    /// Number of mesh nodes (the first `n_nodes` points).
    pub n_nodes: usize,
    /// Fibres of each control unit (empty where the speaker defines none).
    pub units: Vec<Vec<Fibre>>,
    /// Point indices of the 12 posture points (11 tongue, then the lower incisor).
    pub posture_points: [usize; 12],
    /// Point carrying the jaw's mass, at its centre of mass.
    pub jaw_com: usize,
    /// Point carrying the hyoid's mass.
    pub hyoid_com: usize,
    /// Mass of the mandible, kg.
    pub jaw_mass: f64,
    /// Mass of the hyoid, kg.
    pub hyoid_mass: f64,
    /// Extra rotational inertia of the mandible about its centre of mass (kg m²).
    pub jaw_extra_inertia: f64,
    /// Closing torque that balances the jaw's weight at θ = 0 (N m).
    pub hinge_preload: f64,
    /// The rigid vocal-tract wall (roof, pharynx, larynx) swept laterally, for drawing.
    pub wall: TriSurface,
    /// The mandible's outline swept laterally, for drawing.
    pub jaw_surface: TriSurface,
    /// Volume of the tongue at rest, m³.
    pub tongue_volume: f64,
}

/// Fibre groups (lateral copies, own F_max if given) of one unit → fibres with their F_max:
/// fibres with their own value carry it (split over copies); the unit's value is split over all
/// remaining fibre copies.
pub(crate) type FibreGroup = (Vec<Vec<FibrePoint>>, Option<f64>);

pub(crate) fn distribute_fmax(ms: &MuscleSpec, groups: Vec<FibreGroup>) -> Result<Vec<Fibre>> {
    let n_rest: usize = groups
        .iter()
        .filter(|g| g.1.is_none())
        .map(|g| g.0.len())
        .sum();
    let mut out = Vec::new();
    for (copies, fmax) in groups {
        let nc = copies.len().max(1) as f64;
        let per = match fmax {
            Some(f) => f / nc,
            None => {
                ms.fmax.ok_or_else(|| {
                    GlossaError::Invalid(format!(
                        "muscle {}: no fmax for the unit or its fibres",
                        ms.unit
                    ))
                })? / n_rest.max(1) as f64
            }
        };
        out.extend(copies.into_iter().map(|points| Fibre { points, fmax: per }));
    }
    Ok(out)
}

fn v2(p: [f64; 2], z: f64) -> Vector3<f64> {
    Vector3::new(p[0], p[1], z) * CM
}

impl Model {
    /// A model from a tongue's parts: the hinge, the jaw's rest loads, the walls and the jaw
    /// surface placed as `at` says, the same for every kind of tongue.
    pub(crate) fn assemble(parts: TongueParts, at: &BonePlacement) -> Model {
        let TongueParts {
            speaker,
            level,
            mesh,
            lattice,
            elements,
            points: pb,
            layout,
            units,
            posture_points,
            bones,
        } = parts;
        let jw = &speaker.jaw;
        let hinge = Hinge {
            centre: v2(at.jaw(jw.hinge), 0.0),
        };
        let points = Points {
            rest: pb.rest,
            kind: pb.kinds,
            mass: pb.mass,
            hinge,
            layout,
        };
        // Jaw gravity torque at rest (about +θ): Q = ∂x/∂θ · m g.
        let hinge_preload = hinge
            .tangent(&points.rest[bones.jaw_com])
            .dot(&(gravity() * bones.jaw_mass));
        let jaw_extra_inertia = bones.jaw_mass * (jw.radius_of_gyration * CM).powi(2);
        let w = &speaker.wall;
        let mut wall = sweep(&at.jaw_polyline(&w.roof), w.oral_half_width, 4, false);
        for part in [&w.pharynx, &w.larynx] {
            merge(
                &mut wall,
                sweep(&at.jaw_polyline(part), w.pharynx_half_width, 4, false),
            );
        }
        let jaw_surface = sweep(&at.jaw_polyline(&jw.outline), jw.half_width, 4, true);
        let tongue_volume = elements.iter().map(|e| e.volume).sum();
        Model {
            level,
            n_nodes: mesh.n_nodes(),
            mesh,
            lattice,
            elements: Arc::new(elements),
            points,
            units,
            posture_points,
            jaw_com: bones.jaw_com,
            hyoid_com: bones.hyoid_com,
            jaw_mass: bones.jaw_mass,
            hyoid_mass: bones.hyoid_mass,
            jaw_extra_inertia,
            hinge_preload,
            wall,
            jaw_surface,
            tongue_volume,
            speaker,
        }
    }

    /// The default speaker's model at mesh level `level`.
    pub fn default_model(level: u32) -> Result<Model> {
        Model::build(Speaker::default_speaker(), level)
    }

    /// Meshes `speaker` at `level` and assembles its points, fibres, bodies and walls; errors on
    /// an inverted rest element or an invalid muscle.
    pub fn build(speaker: Speaker, level: u32) -> Result<Model> {
        let tongue = TongueMesh::build(&speaker.tongue, level)?;
        let n_nodes = tongue.mesh.n_nodes();
        let elements = rest_elements(&tongue.mesh, |e, det| {
            format!("tongue mesh element {e} is inverted at rest (det J = {det:.3e}); check tongue.surface and attachment")
        })?;
        // Node kinds: GG origin (r = 0) on the jaw; floor nodes near the hyoid on the hyoid.
        let [h0, h1] = speaker.tongue.hyoid_attachment;
        let (kinds, layout, mass) = node_points(n_nodes, &elements, speaker.tongue.density, |n| {
            let [s, r, _] = tongue.param(n);
            if r == 0.0 {
                PointKind::Jaw
            } else if s >= 1.0 - 1e-12 && r >= h0 - 1e-9 && r <= h1 + 1e-9 {
                PointKind::Hyoid
            } else {
                PointKind::Free { dof: 0 }
            }
        });
        let mut pb = PointBuilder::new(tongue.mesh.nodes.clone(), kinds, mass);
        let bones = BonePoints::add(&mut pb, &speaker, &BonePlacement::NONE);
        // Muscle fibres.
        let mut units: Vec<Vec<Fibre>> = vec![Vec::new(); N_UNITS];
        for ms in &speaker.muscles {
            let u = unit_index(&ms.unit).expect("validated");
            let mut groups: Vec<(Vec<Vec<FibrePoint>>, Option<f64>)> = Vec::new();
            for fs in &ms.fibres {
                let mut copies = Vec::new();
                if let Some(ac) = &fs.across {
                    for &s in &ac.s {
                        for &r in &ac.r {
                            let n = tongue.nw - 1;
                            let pts = (0..=n)
                                .map(|k| FibrePoint {
                                    terms: tongue.embed(s, r, -1.0 + 2.0 * k as f64 / n as f64),
                                })
                                .collect();
                            copies.push(pts);
                        }
                    }
                } else {
                    let ncopies = fs.lateral.len().max(fs.bone_z.len()).max(1);
                    for c in 0..ncopies {
                        let w = fs.lateral.get(c).copied().unwrap_or(0.0);
                        let z = fs.bone_z.get(c).copied().unwrap_or(0.0);
                        let mut pts: Vec<FibrePoint> = Vec::new();
                        for (pi, p) in fs.path.iter().enumerate() {
                            match *p {
                                PathPoint::T([s, r]) => {
                                    // Subdivide legs between consecutive tongue points in (s, r).
                                    if pi > 0 {
                                        if let PathPoint::T([s0, r0]) = fs.path[pi - 1] {
                                            let n = fs.n.max(1) * (1usize << (level - 1));
                                            for k in 1..n {
                                                let t = k as f64 / n as f64;
                                                pts.push(FibrePoint {
                                                    terms: tongue.embed(
                                                        s0 + (s - s0) * t,
                                                        r0 + (r - r0) * t,
                                                        w,
                                                    ),
                                                });
                                            }
                                        }
                                    }
                                    pts.push(FibrePoint {
                                        terms: tongue.embed(s, r, w),
                                    });
                                }
                                PathPoint::Jaw(xy) => {
                                    pts.push(FibrePoint::at(pb.body_point(Body::Jaw, v2(xy, z))))
                                }
                                PathPoint::Hyoid(xy) => {
                                    pts.push(FibrePoint::at(pb.body_point(Body::Hyoid, v2(xy, z))))
                                }
                                PathPoint::Fixed(xy) => {
                                    pts.push(FibrePoint::at(pb.body_point(Body::Fixed, v2(xy, z))))
                                }
                            }
                        }
                        copies.push(pts);
                    }
                }
                groups.push((copies, fs.fmax));
            }
            units[u].extend(distribute_fmax(ms, groups)?);
        }
        // Posture points: tongue surface midline nodes at the given fan positions.
        let mut posture_points = [0usize; 12];
        for (i, &s) in speaker.posture.tongue_s.iter().enumerate() {
            let e = tongue.embed(s, 1.0, 0.0);
            let best = e.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
            posture_points[i] = best.0;
        }
        posture_points[11] = bones.incisor;
        Ok(Model::assemble(
            TongueParts {
                mesh: tongue.mesh.clone(),
                lattice: Some(tongue),
                speaker,
                level,
                elements,
                points: pb,
                layout,
                units,
                posture_points,
                bones,
            },
            &BonePlacement::NONE,
        ))
    }
}
