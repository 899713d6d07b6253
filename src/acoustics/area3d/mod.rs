//! The vocal-tract area function of the 3D model (thesis §2.5.2, Fig. 2.13–2.15):
//! a midline from the glottis to the incisors for the current configuration, grid planes
//! perpendicular to it at equal spacing, and in each plane the airway's area — inside the rigid
//! wall (pharynx, velum, palate with its lateral vault, larynx, lateral walls at the oral and
//! pharyngeal half-widths), outside the deformed tongue and the jaw-borne teeth. The lips are not
//! modelled (as in the thesis): a lip tube from `data/lips.toml` is appended by the caller.
//!
//! SI metres inside; `*_cm` accessors at the edges.
pub mod bench;
pub mod epg;
pub mod geom;
pub mod midline;
pub mod places;
pub mod section;
pub mod tongue;
pub mod walls;

pub use midline::Midline;
pub use section::{cross_section, CrossSection, Plane, Scratch};
pub use tongue::{Seg, TongueSurface};
pub use walls::Walls;

use super::area::{AreaFunction, Section, AREA_FLOOR_CM2};
use super::lips::{LipTube, LIP_SECTION_CM};
use crate::contact::surface::ContactSurface;
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::sim::Simulator;
use crate::system::build::palate_solid;
use geom::{left, P2};
use nalgebra::Vector3;

/// Number of grid planes (thesis Fig. 2.13 uses about 76).
pub const N_PLANES: usize = 76;

/// One grid plane and its cross-section.
#[derive(Debug, Clone, Copy)]
pub struct GridPlane {
    /// The plane through the midline.
    pub plane: Plane,
    /// Arc length of the plane's centre from the glottis (m).
    pub s: f64,
    /// The airway's cross-section in the plane.
    pub section: CrossSection,
}

/// The extracted tract: midline, planes, and equal section lengths.
#[derive(Debug, Clone)]
pub struct TractAreas {
    /// The midline glottis → incisors.
    pub midline: Midline,
    /// Grid planes glottis first, one per section.
    pub planes: Vec<GridPlane>,
    /// Length of every section along the midline (m).
    pub section_length: f64,
}

impl TractAreas {
    /// Midline length glottis → incisors (cm).
    pub fn length_cm(&self) -> f64 {
        self.midline.length() * 100.0
    }

    /// `(length_cm, area_cm2)` per section, glottis first; areas floored at
    /// [`AREA_FLOOR_CM2`] (a closed constriction stays a tiny positive area).
    pub fn sections_cm(&self) -> Vec<(f64, f64)> {
        self.planes
            .iter()
            .map(|p| {
                (
                    self.section_length * 100.0,
                    (p.section.area * 1e4).max(AREA_FLOOR_CM2),
                )
            })
            .collect()
    }

    /// The area function glottis → incisors (no lip tube).
    pub fn area_function(&self) -> Result<AreaFunction> {
        AreaFunction::new(
            self.sections_cm()
                .iter()
                .map(|&(l, a)| Section::from_cm(l, a))
                .collect(),
        )
    }

    /// CSV text readable by `glossa acoustics --area-function` (`length_cm,area_cm2`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "# glossa 3D-model area function, glottis -> incisors (no lip tube)\nlength_cm,area_cm2\n",
        );
        for (l, a) in self.sections_cm() {
            s.push_str(&format!("{l:.5},{a:.5}\n"));
        }
        s
    }
}

/// Extraction state that depends only on the mesh topology (built once per model).
#[derive(Debug, Clone)]
pub struct Extractor {
    /// The tongue's boundary triangles.
    pub surface: TongueSurface,
    /// Number of grid planes (sections).
    pub n_planes: usize,
    /// The hard palate and velum as the contact sees them: a surface triangle whose corners
    /// all touch it is contact ([`TongueSurface::on_roof`]); `None` measures chords only.
    pub roof: Option<ContactSurface>,
}

impl Extractor {
    /// For a model's tongue mesh and its speaker's roof, [`N_PLANES`] planes.
    pub fn new(model: &Model) -> Extractor {
        Extractor {
            roof: Some(palate_solid(&model.speaker)),
            ..Extractor::from_mesh(&model.mesh)
        }
    }

    /// From the tongue mesh alone: contact only where a chord closes (no roof solid).
    pub fn from_mesh(mesh: &crate::speaker::mesh::HexMesh) -> Extractor {
        Extractor {
            surface: TongueSurface::new(mesh),
            n_planes: N_PLANES,
            roof: None,
        }
    }

    /// Per surface triangle, whether it lies on the roof (empty without a roof solid).
    pub fn on_roof(&self, x: &[Vector3<f64>]) -> Vec<bool> {
        match &self.roof {
            Some(roof) => self.surface.on_roof(x, roof),
            None => Vec::new(),
        }
    }

    /// Area function for tongue node positions `x` (mesh nodes first) inside `walls`.
    pub fn extract(&self, walls: &Walls, x: &[Vector3<f64>]) -> Result<TractAreas> {
        let mut segs = Vec::new();
        self.surface.cut_midsagittal(x, &mut segs);
        let contour = tongue::contour_points(&segs);
        let walls = &walls.with_epiglottis(&contour);
        let mid = midline::midline(walls, &contour);
        let len = mid.length();
        if !(len.is_finite() && len > 0.0) || self.n_planes == 0 {
            return Err(GlossaError::Invalid(format!(
                "vocal-tract midline has length {len} m"
            )));
        }
        let dl = len / self.n_planes as f64;
        let on_roof = self.on_roof(x);
        let mut scratch = section::Scratch::default();
        let mut planes = Vec::with_capacity(self.n_planes);
        for i in 0..self.n_planes {
            let s = (i as f64 + 0.5) * dl;
            let t = mid.tangent(s);
            let plane = Plane {
                o: mid.at(s),
                t,
                n: left(&t),
            };
            self.surface
                .cut_plane_marked(x, &plane.o, &plane.t, &plane.n, &on_roof, &mut segs);
            let mut section = cross_section(walls, &plane, &segs, &mut scratch);
            if section.missed {
                // No upper wall on this plane's line (can happen only at the tract's ends):
                // continue the neighbour's section rather than closing the tube.
                if let Some(prev) = planes.last().map(|p: &GridPlane| p.section) {
                    section = CrossSection {
                        missed: true,
                        ..prev
                    };
                }
            }
            planes.push(GridPlane { plane, s, section });
        }
        Ok(TractAreas {
            midline: mid,
            planes,
            section_length: dl,
        })
    }

    /// The model's tract for positions `x` and jaw angle θ (rad).
    pub fn extract_model(
        &self,
        model: &Model,
        x: &[Vector3<f64>],
        theta: f64,
    ) -> Result<TractAreas> {
        self.extract(&Walls::from_speaker(&model.speaker, theta), x)
    }

    /// The simulator's current configuration.
    pub fn extract_sim(&self, sim: &Simulator) -> Result<TractAreas> {
        let theta = sim
            .model()
            .points
            .layout
            .jaw
            .map(|j| sim.q()[j])
            .unwrap_or(0.0);
        self.extract_model(sim.model(), &sim.positions(), theta)
    }

    /// The simulator's area function from the glottis with lip tube `lip` appended: the tract
    /// every formant of the model is computed from (`glossa acoustics --target`, demo, study,
    /// reproduction, dashboard).
    pub fn tract_with_lips(&self, sim: &Simulator, lip: &LipTube) -> Result<AreaFunction> {
        self.extract_sim(sim)?
            .area_function()?
            .with_lips(lip, LIP_SECTION_CM)
    }
}

/// Point helper for callers in cm.
pub fn cm(p: &P2) -> [f64; 2] {
    [p.x * 100.0, p.y * 100.0]
}

/// The neutral lip tube used when no vowel is named: the mean area and length of the unrounded
/// vowels a, e, i of the lip table (spread lips, 1.0 cm) — a schwa-like opening, neither
/// rounded nor protruded.
pub fn neutral_lips(table: &super::LipTable) -> Result<super::LipTube> {
    let v: Vec<super::LipTube> = ["a", "e", "i"]
        .iter()
        .map(|n| table.get(n))
        .collect::<Result<_>>()?;
    let k = v.len() as f64;
    Ok(super::LipTube {
        area_cm2: v.iter().map(|t| t.area_cm2).sum::<f64>() / k,
        length_cm: v.iter().map(|t| t.length_cm).sum::<f64>() / k,
    })
}
