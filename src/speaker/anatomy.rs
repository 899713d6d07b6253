//! The speaker file (TOML): midsagittal outlines, widths, bodies, muscles. Parsed strictly:
//! unknown keys and wrong types are errors naming file:line.
use crate::error::{GlossaError, Result};
use serde::Deserialize;
use std::path::Path;

/// The embedded default speaker (data/speaker/default.toml).
pub const DEFAULT_SPEAKER: &str = include_str!("../../data/speaker/default.toml");

/// A speaker: the parsed and validated speaker file (cm, midsagittal frame: x anterior, y
/// superior, z lateral; origin at the upper incisor edge).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Speaker {
    /// Name of the speaker (free text).
    pub name: String,
    /// The tongue's rest outline and widths, from which the mesher builds the hex mesh.
    pub tongue: TongueSpec,
    /// The tongue's tissue (thesis §2.5).
    pub material: MaterialSpec,
    /// The mandible: hinge, outline, mass and passive stiffness.
    pub jaw: JawSpec,
    /// The hyoid bone: position, mass and elastic suspension.
    pub hyoid: HyoidSpec,
    /// The rigid vocal-tract wall the area function is measured against.
    pub wall: WallSpec,
    /// The rigid solids the tongue may touch (palate, teeth, symphysis, pharynx).
    pub contact: ContactSpec,
    /// The muscle units and their fibres (`[[muscle]]` tables).
    #[serde(rename = "muscle")]
    pub muscles: Vec<MuscleSpec>,
    /// How the Hill law scales (absent: the defaults of [`MuscleLawSpec`]).
    #[serde(default)]
    pub muscle_law: MuscleLawSpec,
    /// Where the posture's tongue points lie on the mesh.
    pub posture: PostureSpec,
}

/// The muscle law's options (thesis §2.4).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleLawSpec {
    /// What F_max means in Eq. 2.8: `peak` (a = 1 gives F_max at the optimal length, default)
    /// or `thesis` (Eq. 2.7 as printed, at most 0.174 F_max).
    #[serde(default)]
    pub active: crate::muscle::hill::ActiveScale,
    /// Where active force ends on the shortening side: `extended` (Eq. 2.7 continued to its
    /// zero at ε = −0.272, default) or `thesis` (cut off at ε = −0.185).
    #[serde(default)]
    pub shortening: crate::muscle::hill::ShorteningLimb,
}

impl MuscleLawSpec {
    /// The law these options give.
    pub fn law(&self) -> crate::muscle::hill::HillLaw {
        crate::muscle::hill::HillLaw::new(self.active, self.shortening)
    }
}

/// The tongue at rest (thesis §2.3.1): a fan of layers from the genioglossus origin to the
/// dorsum, swept laterally.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueSpec {
    /// Midsagittal dorsum outline, tip → root (cm).
    pub surface: Vec<[f64; 2]>,
    /// Genioglossus origin on the genial tubercle (cm), the centre of the fan.
    pub attachment: [f64; 2],
    /// Distance from the origin to the innermost layer of the fan (cm).
    pub inner_radius: f64,
    /// Lateral half-width (cm) at equally spaced fan positions, tip → root.
    pub half_width: Vec<f64>,
    /// Lateral half-width of the innermost layer, near the origin (cm).
    pub inner_half_width: f64,
    /// Lateral doming: fraction by which the radial extent shrinks at the lateral edge (|w| = 1).
    pub dome: f64,
    /// Range of depth r (origin 0 → surface 1) of the floor nodes attached to the hyoid.
    pub hyoid_attachment: [f64; 2],
    /// Tissue density (kg/m³).
    pub density: f64,
}

/// The tongue's hyperelastic material (thesis §2.5, Eq. 2.10 damping).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E (Pa).
    pub young: f64,
    /// Poisson's ratio ν (in (−1, 0.5)).
    pub poisson: f64,
    /// Mooney–Rivlin C10 (Pa; Buchaillard et al. 2009).
    pub c10: f64,
    /// Mooney–Rivlin C20 (Pa; Buchaillard et al. 2009).
    pub c20: f64,
    /// Rayleigh mass-proportional damping α (1/s, Eq. 2.10).
    pub rayleigh_alpha: f64,
    /// Rayleigh stiffness-proportional damping β (s, Eq. 2.10).
    pub rayleigh_beta: f64,
}

/// The mandible, a rigid body on a condylar hinge (thesis §2.3.3).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JawSpec {
    /// Condylar hinge (cm).
    pub hinge: [f64; 2],
    /// Lower incisor edge (cm), the posture's 12th point.
    pub incisor: [f64; 2],
    /// Closed midsagittal outline of the mandible (cm), for drawing and the walls.
    pub outline: Vec<[f64; 2]>,
    /// Lateral half-breadth of the mandible (cm).
    pub half_width: f64,
    /// Volume (cm³); the mass is this times the bone density.
    pub volume: f64,
    /// Centre of mass (cm).
    pub centre_of_mass: [f64; 2],
    /// Radius of gyration about the centre of mass (cm).
    pub radius_of_gyration: f64,
    /// Passive hinge stiffness about rest (N·m/rad).
    pub stiffness: f64,
    /// Hinge angle at which the incisors meet (degrees; negative closes).
    pub closed_angle_deg: f64,
    /// Stiffness of the teeth stop beyond `closed_angle_deg` (N·m/rad).
    pub stop_stiffness: f64,
}

/// The hyoid bone: a point mass on an elastic suspension.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HyoidSpec {
    /// Rest position (cm).
    pub position: [f64; 2],
    /// Volume (cm³); the mass is this times the bone density.
    pub volume: f64,
    /// Suspension stiffness per axis x, y, z (N/m).
    pub stiffness: [f64; 3],
}

/// The rigid vocal-tract wall (thesis §2.5.2) as midsagittal polylines (cm).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Oral roof from the upper incisor edge back to the velum tip.
    pub roof: Vec<[f64; 2]>,
    /// Posterior pharyngeal wall, nasopharynx down to the glottis.
    pub pharynx: Vec<[f64; 2]>,
    /// Anterior laryngeal wall below the tongue root, top down.
    pub larynx: Vec<[f64; 2]>,
    /// The glottis, where the area function starts.
    pub glottis: [f64; 2],
    /// The lips, where the area function ends (before the lip tube).
    pub lips: [f64; 2],
    /// Lateral half-width of the oral airway (cm), an upper bound on the dental arch's.
    pub oral_half_width: f64,
    /// Lateral half-width of the pharyngeal airway (cm).
    pub pharynx_half_width: f64,
}

/// Tongue–wall contact: a one-sided penalty per tongue surface node against closed
/// polygons (cm, midsagittal) swept laterally.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Penalty stiffness per tongue surface node (N/m).
    pub stiffness: f64,
    /// How far the palate falls toward the dental arch at the oral half-width (cm).
    pub palate_vault: f64,
    /// Closed polygons (cm, midsagittal) of the rigid walls.
    pub palate: Vec<[f64; 2]>,
    /// Upper incisor crown (skull-borne).
    pub upper_teeth: Vec<[f64; 2]>,
    /// Lower incisor crown (jaw-borne).
    pub lower_teeth: Vec<[f64; 2]>,
    /// Lingual face of the mandibular symphysis (jaw-borne).
    pub jaw_lingual: Vec<[f64; 2]>,
    /// Posterior pharyngeal wall (skull-borne), closed behind.
    pub pharynx: Vec<[f64; 2]>,
    /// How the velum, the stretch of `palate` behind the posterior nasal spine, meets the
    /// tongue (none: rigid, as the hard palate).
    #[serde(default)]
    pub velum: Option<VelumSpec>,
}

/// The velum (soft palate): rigid, or a soft-tissue layer on a rigid backing — a tongue node
/// pressing into it by d meets the pressure (E / t) d over its share of the tongue surface (a
/// Winkler foundation; with the velopharyngeal port closed in oral speech the raised velum is
/// held between the tongue and the posterior pharyngeal wall).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelumSpec {
    /// `rigid`: as the hard palate (the contact stiffness); `soft`: the layer below.
    #[serde(default)]
    pub layer: VelumLayer,
    /// Where the velum begins: the x of the posterior nasal spine (cm).
    pub pns_x: f64,
    /// Length over which the stiffness blends from the hard palate's to the layer's (cm).
    pub blend: f64,
    /// Young's modulus of the velum (Pa).
    pub modulus: f64,
    /// Thickness of the layer (cm).
    pub thickness: f64,
}

/// How the velum meets the tongue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelumLayer {
    /// As rigid as the hard palate (the contact stiffness per node).
    #[default]
    Rigid,
    /// A soft layer of `modulus` and `thickness` on a rigid backing (a Winkler foundation).
    Soft,
}

/// One muscle unit (one of the 18 of [`crate::muscle::units::UNIT_NAMES`]) and its fibres.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Unit name, e.g. `GGa`.
    pub unit: String,
    /// Total F_max of the unit (N), split over fibres that do not give their own.
    pub fmax: Option<f64>,
    /// The unit's fibres (`[[muscle.fibre]]` tables).
    #[serde(rename = "fibre")]
    pub fibres: Vec<FibreSpec>,
}

/// A fibre or a family of fibres: a path through tongue and bone points, repeated at each
/// lateral position (or transverse fibres from `across`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FibreSpec {
    /// The points the fibre passes, in order.
    #[serde(default)]
    pub path: Vec<PathPoint>,
    /// Transverse fibres instead of a path (side to side, w from −1 to +1).
    #[serde(default)]
    pub across: Option<AcrossSpec>,
    /// Segments per leg between two tongue points (default 1).
    #[serde(default = "one")]
    pub n: usize,
    /// Lateral fractions w (−1 … 1) at which tongue points are repeated.
    #[serde(default)]
    pub lateral: Vec<f64>,
    /// Lateral positions z (cm) at which bone points are repeated.
    #[serde(default)]
    pub bone_z: Vec<f64>,
    /// F_max of each fibre of this family (N); absent: a share of the unit's.
    pub fmax: Option<f64>,
}

fn one() -> usize {
    1
}

/// Transverse fibres: one side-to-side fibre for each (s, r).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcrossSpec {
    /// Fan positions s (tip 0 → root 1).
    pub s: Vec<f64>,
    /// Depths r (origin 0 → surface 1).
    pub r: Vec<f64>,
}

/// One point of a fibre path.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum PathPoint {
    /// A tongue point `[s, r]`: fan position (tip 0 → root 1), depth (origin 0 → surface 1).
    T([f64; 2]),
    /// A point on the jaw `[x, y]` (cm).
    Jaw([f64; 2]),
    /// A point on the hyoid `[x, y]` (cm).
    Hyoid([f64; 2]),
    /// A fixed (skull) point `[x, y]` (cm).
    Fixed([f64; 2]),
}

/// The posture's tongue points (thesis §3.5, Fig. 3.6).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    /// Fan positions s of the 11 midsagittal surface points, tip → root.
    pub tongue_s: Vec<f64>,
}

/// Line (1-based) of a byte offset in a text.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

impl Speaker {
    /// The embedded default speaker ([`DEFAULT_SPEAKER`]).
    pub fn default_speaker() -> Speaker {
        Speaker::parse(DEFAULT_SPEAKER, "data/speaker/default.toml")
            .expect("embedded default speaker is valid")
    }

    /// Reads and validates a speaker file.
    pub fn load(path: &Path) -> Result<Speaker> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| GlossaError::io(path.display().to_string(), e))?;
        Speaker::parse(&text, &path.display().to_string())
    }

    /// Parses and validates speaker TOML; errors name `file` and the line.
    pub fn parse(text: &str, file: &str) -> Result<Speaker> {
        let sp: Speaker = GlossaError::parse_toml(text, file)?;
        sp.validate().map_err(|m| GlossaError::input(file, 0, m))?;
        Ok(sp)
    }

    fn validate(&self) -> std::result::Result<(), String> {
        let t = &self.tongue;
        if t.surface.len() < 4 {
            return Err("tongue.surface needs at least 4 points".into());
        }
        if t.half_width.len() < 2 || t.half_width.iter().any(|w| !(*w > 0.0)) {
            return Err("tongue.half_width needs at least 2 positive values".into());
        }
        let all = t
            .surface
            .iter()
            .flatten()
            .chain(t.attachment.iter())
            .chain(t.half_width.iter());
        if all.clone().any(|v| !v.is_finite()) {
            return Err("tongue: every coordinate must be a finite number".into());
        }
        if !(t.inner_radius > 0.0) || !(t.density > 0.0) || !(t.inner_half_width > 0.0) {
            return Err(
                "tongue: inner_radius, inner_half_width and density must be positive".into(),
            );
        }
        let m = &self.material;
        if !(m.young > 0.0 && m.poisson > -1.0 && m.poisson < 0.5) {
            return Err(format!(
                "material: young must be > 0 and poisson in (-1, 0.5), got {} and {}",
                m.young, m.poisson
            ));
        }
        for ms in &self.muscles {
            if crate::muscle::units::unit_index(&ms.unit).is_none() {
                return Err(format!(
                    "muscle unit '{}' is not one of {}",
                    ms.unit,
                    crate::muscle::units::UNIT_NAMES.join(" ")
                ));
            }
            for f in &ms.fibres {
                if f.path.is_empty() == f.across.is_none() {
                    return Err(format!(
                        "muscle {}: each fibre needs exactly one of path or across",
                        ms.unit
                    ));
                }
                let pts = f.path.iter().map(|p| match p {
                    PathPoint::T(v)
                    | PathPoint::Jaw(v)
                    | PathPoint::Hyoid(v)
                    | PathPoint::Fixed(v) => *v,
                });
                for v in pts {
                    if v.iter().any(|c| !c.is_finite()) {
                        return Err(format!("muscle {}: non-finite fibre point", ms.unit));
                    }
                }
                for p in &f.path {
                    if let PathPoint::T([s, r]) = p {
                        if !(0.0..=1.0).contains(s) || !(0.0..=1.0).contains(r) {
                            return Err(format!(
                                "muscle {}: tongue point t = [{s}, {r}] outside [0, 1]²",
                                ms.unit
                            ));
                        }
                    }
                }
                if f.lateral.iter().any(|w| !(-1.0..=1.0).contains(w)) {
                    return Err(format!(
                        "muscle {}: lateral fractions must lie in [-1, 1]",
                        ms.unit
                    ));
                }
                if let Some(v) = f.fmax {
                    if !(v > 0.0) {
                        return Err(format!("muscle {}: fibre fmax must be positive", ms.unit));
                    }
                }
            }
            if let Some(v) = ms.fmax {
                if !(v > 0.0) {
                    return Err(format!("muscle {}: fmax must be positive", ms.unit));
                }
            }
        }
        let c = &self.contact;
        if !(c.stiffness > 0.0 && c.palate_vault >= 0.0) {
            return Err("contact: stiffness must be positive and palate_vault ≥ 0".into());
        }
        for (name, poly) in [
            ("palate", &c.palate),
            ("upper_teeth", &c.upper_teeth),
            ("lower_teeth", &c.lower_teeth),
            ("jaw_lingual", &c.jaw_lingual),
            ("pharynx", &c.pharynx),
        ] {
            if poly.len() < 3 || poly.iter().flatten().any(|v| !v.is_finite()) {
                return Err(format!(
                    "contact.{name} needs a closed polygon of at least 3 finite points"
                ));
            }
        }
        if self.posture.tongue_s.len() != 11 {
            return Err("posture.tongue_s must list 11 fan positions (thesis §3.5)".into());
        }
        Ok(())
    }
}
