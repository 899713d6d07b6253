#![warn(missing_docs)]
//! Build a `System` from a `Model` and the effects a run asks for. Only named effects are built.
use super::System;
use crate::body::forces::{gravity, GravityEffect, PointForceEffect};
use crate::body::hyoid::HyoidSuspensionEffect;
use crate::body::jaw::JawHingeEffect;
use crate::contact::boundary_nodes;
use crate::contact::effect::{Carrier, ContactEffect, SoftRegion};
use crate::contact::surface::ContactSurface;
use crate::effect::Effect;
use crate::fem::corotated::CorotatedLinear;
use crate::fem::material::{IsochoricI1, LinearDeviatoric, Material, Volumetric};
use crate::fem::tissue::TissueEffect;
use crate::model::Model;
use crate::muscle::effect::MuscleUnitEffect;
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::speaker::anatomy::{Speaker, VelumLayer};
use crate::system::points::PointKind;
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

/// Hyperelastic (or linear) law of the tongue tissue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialKind {
    /// Neo-Hookean: W = μ/2 (Ī₁ − 3) plus the bulk term.
    NeoHookean,
    /// Mooney–Rivlin: the neo-Hookean term plus a second-invariant term.
    MooneyRivlin,
    /// Small-strain linear elasticity (not rotation invariant).
    Linear,
    /// Corotated linear: small-strain law in each Gauss point's rotated frame.
    Corotated,
}

/// How tissue incompressibility is enforced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Incompressibility {
    /// Mixed u–P, one pressure per element (Q1P0), condensed.
    MixedUp,
    /// Plain bulk penalty at every Gauss point (locks as ν → 0.5).
    Penalty,
    /// No volume term: the deviatoric law only.
    None,
}

/// Contact pairs a run can ask for (each builds one effect per rigid surface).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactPair {
    /// Hard palate and velum (skull).
    TonguePalate,
    /// Lingual faces of the upper (skull) and lower (jaw) incisors.
    TongueTeeth,
    /// Posterior pharyngeal wall (skull).
    TonguePharynx,
    /// Lingual face of the mandibular symphysis (jaw).
    TongueJaw,
}

impl ContactPair {
    /// Every contact pair, in a fixed order.
    pub const ALL: [ContactPair; 4] = [
        ContactPair::TonguePalate,
        ContactPair::TongueTeeth,
        ContactPair::TonguePharynx,
        ContactPair::TongueJaw,
    ];
    /// The pair's kebab-case name (as in scenes and on the command line).
    pub fn name(&self) -> &'static str {
        match self {
            ContactPair::TonguePalate => "tongue-palate",
            ContactPair::TongueTeeth => "tongue-teeth",
            ContactPair::TonguePharynx => "tongue-pharynx",
            ContactPair::TongueJaw => "tongue-jaw",
        }
    }
    /// The pair named `s` (kebab-case), if any.
    pub fn parse(s: &str) -> Option<ContactPair> {
        ContactPair::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// Which effects a run builds, and their parameters.
#[derive(Debug, Clone)]
pub struct EffectOptions {
    /// Tissue law.
    pub material: MaterialKind,
    /// How incompressibility is enforced.
    pub incompressibility: Incompressibility,
    /// Overrides the speaker's Poisson ratio.
    pub poisson: Option<f64>,
    /// Gravity on the point masses (9.81 m/s²).
    pub gravity: bool,
    /// Which units exist (a unit absent here is not built at all).
    pub units: [bool; N_UNITS],
    /// The jaw's hinge (rotation about its condyle axis).
    pub jaw_hinge: bool,
    /// The hyoid's elastic suspension.
    pub hyoid_suspension: bool,
    /// Rayleigh damping D = α M + β K_F (thesis Eq. 2.10); off: undamped.
    pub damping: bool,
    /// External point forces: (label, point, force N, on-time s).
    pub forces: Vec<(String, usize, Vector3<f64>, f64)>,
    /// Contact pairs (none by default: contact is built only when asked for).
    pub contact: Vec<ContactPair>,
}

impl Default for EffectOptions {
    fn default() -> Self {
        EffectOptions {
            material: MaterialKind::NeoHookean,
            incompressibility: Incompressibility::MixedUp,
            poisson: None,
            gravity: true,
            units: [true; N_UNITS],
            jaw_hinge: true,
            hyoid_suspension: true,
            damping: true,
            forces: Vec::new(),
            contact: Vec::new(),
        }
    }
}

/// Poisson's ratio whose bulk modulus mixed u–P solves directly (the default tissue's): a stiffer
/// bulk law (ν → 0.5) is solved by the method of multipliers on this one.
pub const MODERATE_POISSON: f64 = 0.49;

/// The moderate bulk law the multipliers iterate on, when `law` is stiffer than ν = 0.49 at
/// shear modulus `mu` (None: `law` is solved directly).
fn moderate_bulk_law(mu: f64, law: Volumetric) -> Option<Volumetric> {
    let moderate = Volumetric::from_poisson(mu, MODERATE_POISSON);
    (law.kappa > moderate.kappa * (1.0 + 1e-9)).then_some(moderate)
}

/// The system of `model` with the effects `opt` selects, its sparse pattern fixed.
pub fn build_system(model: &Model, opt: &EffectOptions) -> System {
    let sp = &model.speaker;
    let m = &sp.material;
    let nu = opt.poisson.unwrap_or(m.poisson);
    let mu = m.young / (2.0 * (1.0 + nu));
    let material: Arc<dyn Material> = match opt.material {
        MaterialKind::NeoHookean => Arc::new(IsochoricI1::NeoHookean { mu }),
        MaterialKind::MooneyRivlin => Arc::new(IsochoricI1::MooneyRivlin {
            c10: m.c10,
            c20: m.c20,
        }),
        MaterialKind::Linear => Arc::new(LinearDeviatoric { mu }),
        MaterialKind::Corotated => Arc::new(CorotatedLinear { mu }),
    };
    let mu_tissue = material.shear_modulus();
    let law = Volumetric::from_poisson(mu_tissue, nu);
    let mut effects: Vec<Box<dyn Effect>> = Vec::new();
    let penalty = (opt.incompressibility == Incompressibility::Penalty).then_some(law);
    // Mixed u–P runs in the tissue's pass (one F per Gauss point, one scatter per element).
    let tissue = TissueEffect::new(model.elements.clone(), material, penalty);
    effects.push(Box::new(match opt.incompressibility {
        Incompressibility::MixedUp => match moderate_bulk_law(mu_tissue, law) {
            Some(moderate) => tissue.with_augmented_mean_dilatation(law, moderate),
            None => tissue.with_mean_dilatation(law),
        },
        _ => tissue,
    }));
    for u in 0..N_UNITS {
        if opt.units[u] && !model.units[u].is_empty() {
            effects.push(Box::new(
                MuscleUnitEffect::new(u, UNIT_NAMES[u], model.units[u].clone(), &model.points.rest)
                    .with_law(sp.muscle_law.law()),
            ));
        }
    }
    let lay = &model.points.layout;
    if opt.gravity {
        let masses = (0..model.points.len())
            .filter(|&p| model.points.mass[p] > 0.0)
            .map(|p| (p, model.points.mass[p]))
            .collect();
        effects.push(Box::new(GravityEffect {
            g: gravity(),
            masses,
        }));
    }
    if let (true, Some(j)) = (opt.jaw_hinge, lay.jaw) {
        let jw = &sp.jaw;
        let preload = if opt.gravity {
            model.hinge_preload
        } else {
            0.0
        };
        effects.push(Box::new(JawHingeEffect::new(
            j,
            jw.stiffness,
            preload,
            jw.closed_angle_deg.to_radians(),
            jw.stop_stiffness,
        )));
    }
    if let (true, Some(h)) = (opt.hyoid_suspension, lay.hyoid) {
        effects.push(Box::new(HyoidSuspensionEffect::new(h, sp.hyoid.stiffness)));
    }
    for (label, p, f, t) in &opt.forces {
        effects.push(Box::new(PointForceEffect {
            label: label.clone(),
            point: *p,
            force: *f,
            t_on: *t,
        }));
    }
    for pair in &opt.contact {
        for e in contact_effects(model, *pair) {
            effects.push(Box::new(e));
        }
    }
    let mut extra = Vec::new();
    if let Some(j) = lay.jaw {
        extra.push((j, model.jaw_extra_inertia));
    }
    let (alpha, beta) = if opt.damping {
        (m.rayleigh_alpha, m.rayleigh_beta)
    } else {
        (0.0, 0.0)
    };
    System::new(model.points.clone(), effects, &extra, alpha, beta)
}

/// Each node's share of the tongue's outer surface at rest (m²): a quarter of every boundary
/// face it belongs to (the face split into two triangles).
fn surface_node_areas(mesh: &crate::speaker::mesh::HexMesh) -> Vec<f64> {
    let mut area = vec![0.0; mesh.nodes.len()];
    for q in mesh.boundary_quads() {
        let x = q.map(|n| mesh.nodes[n]);
        let a = 0.5
            * ((x[1] - x[0]).cross(&(x[2] - x[0])).norm()
                + (x[2] - x[0]).cross(&(x[3] - x[0])).norm());
        for n in q {
            area[n] += 0.25 * a;
        }
    }
    area
}

/// A rigid wall of the speaker as a solid (polygon and vault in cm, as in the speaker file).
fn wall_solid(sp: &Speaker, pts: &[[f64; 2]], vault: f64) -> ContactSurface {
    let pts = pts
        .iter()
        .map(|p| Vector2::new(p[0], p[1]) * 0.01)
        .collect();
    ContactSurface::new(pts, sp.wall.oral_half_width * 0.01, vault * 0.01)
}

/// The hard palate and velum as the tongue–palate contact sees them (skull frame).
pub fn palate_solid(sp: &Speaker) -> ContactSurface {
    wall_solid(sp, &sp.contact.palate, sp.contact.palate_vault)
}

/// The contact effects of one pair: tongue surface nodes that are free to move (not riding on the
/// jaw) against each rigid surface of the pair.
pub fn contact_effects(model: &Model, pair: ContactPair) -> Vec<ContactEffect> {
    let sp = &model.speaker;
    let c = &sp.contact;
    let nodes: Vec<usize> = boundary_nodes(&model.mesh)
        .into_iter()
        .filter(|&n| !matches!(model.points.kind[n], PointKind::Jaw | PointKind::Fixed))
        .collect();
    let jaw = model.points.layout.jaw.map(|dof| Carrier::Jaw {
        hinge: model.points.hinge,
        dof,
        anchor: model.jaw_com,
    });
    let mut out = Vec::new();
    let mut add = |label: &str, pts: &[[f64; 2]], vault: f64, carrier: Option<Carrier>| {
        if let Some(carrier) = carrier {
            let surface = wall_solid(sp, pts, vault);
            out.push(ContactEffect::new(
                label,
                nodes.clone(),
                surface,
                carrier,
                c.stiffness,
            ));
        }
    };
    match pair {
        ContactPair::TonguePalate => {
            add(
                "tongue-palate",
                &c.palate,
                c.palate_vault,
                Some(Carrier::Fixed),
            );
            if let Some(v) = c.velum.as_ref().filter(|v| v.layer == VelumLayer::Soft) {
                let winkler = v.modulus / (v.thickness * 0.01);
                let area = surface_node_areas(&model.mesh);
                let palate = out.last_mut().expect("the palate effect");
                palate.soft = Some(SoftRegion {
                    x_rigid: v.pns_x * 0.01,
                    x_soft: (v.pns_x - v.blend) * 0.01,
                    k: nodes.iter().map(|&n| winkler * area[n]).collect(),
                });
            }
        }
        ContactPair::TongueTeeth => {
            add(
                "tongue-teeth (upper)",
                &c.upper_teeth,
                0.0,
                Some(Carrier::Fixed),
            );
            add("tongue-teeth (lower)", &c.lower_teeth, 0.0, jaw);
        }
        ContactPair::TonguePharynx => add("tongue-pharynx", &c.pharynx, 0.0, Some(Carrier::Fixed)),
        ContactPair::TongueJaw => add("tongue-jaw", &c.jaw_lingual, 0.0, jaw),
    }
    out
}
