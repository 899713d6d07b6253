//! The static scene of a recording: what the writer thread needs to turn a frame into rerun
//! archetypes (tongue surface triangles, rest positions, elements, fibres, rigid meshes), copied
//! once through the `Simulator`'s read accessors, and the static entities logged at the start.
use super::file::{Out, WriteResult};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::LipTable;
use crate::model::Model;
use crate::muscle::effect::Fibre;
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::sim::Simulator;
use crate::speaker::mesh::TriSurface;
use nalgebra::Vector3;
use std::sync::Arc;

/// m → cm, as f32 for rerun.
pub fn cm(x: &Vector3<f64>) -> [f32; 3] {
    (x * 100.0).map(|v| v as f32).into()
}

/// Static data of one model, owned by the writer thread: the model itself, shared with the
/// `Simulator` (so that starting a recording copies nothing on the solver's thread), and what
/// the writer derives from it.
pub struct Scene {
    /// The model, shared with the simulator.
    pub model: Arc<Model>,
    /// Surface nodes (mesh node indices).
    pub surface_nodes: Vec<usize>,
    /// Surface triangles, indices into `surface_nodes`.
    pub triangles: Vec<[u32; 3]>,
    /// Per surface node, the unit whose fibres pass nearest at rest (None: no unit has fibres);
    /// empty in a recording that does not colour by activation.
    pub nearest_unit: Vec<Option<usize>>,
    /// Half-sizes of the schematic hyoid box (cm).
    pub hyoid_half: [f64; 3],
    /// The area-function extractor of this mesh.
    pub extractor: Extractor,
    /// The built-in lip tubes (None if they failed to load: then acoustics entries say so).
    pub lips: Option<LipTable>,
}

impl Scene {
    /// The whole scene, nearest units included (what tests compare a recording with).
    pub fn from_sim(sim: &Simulator) -> Scene {
        let mut s = Scene::build(sim.model().clone());
        s.find_nearest_units();
        s
    }

    /// Everything but `nearest_unit` (left empty), derived on the writer thread from the model
    /// the solver's thread shares; the writer then calls [`Scene::find_nearest_units`] for the
    /// activation field (a search over every fibre point per surface node).
    pub fn build(model: Arc<Model>) -> Scene {
        let m = &*model;
        let quads = m.mesh.boundary_quads();
        let mut index = vec![u32::MAX; m.n_nodes];
        let mut surface_nodes = Vec::new();
        for q in &quads {
            for &n in q {
                if index[n] == u32::MAX {
                    index[n] = surface_nodes.len() as u32;
                    surface_nodes.push(n);
                }
            }
        }
        let triangles = quads
            .iter()
            .flat_map(|q| {
                let i = q.map(|n| index[n]);
                [[i[0], i[1], i[2]], [i[0], i[2], i[3]]]
            })
            .collect();
        // A schematic hyoid: a box of the bone's volume in proportions 2 : 1 : 5 (x : y : z),
        // enough to see it move; the model treats the hyoid as a point mass on springs.
        let v = m.speaker.hyoid.volume.max(0.1); // cm³
        let a = (v / 10.0).cbrt();
        Scene {
            extractor: Extractor::new(m),
            surface_nodes,
            triangles,
            nearest_unit: Vec::new(),
            hyoid_half: [a, 0.5 * a, 2.5 * a],
            lips: LipTable::builtin().ok(),
            model,
        }
    }

    /// Every point's rest position (m): mesh nodes first, then body points.
    pub fn rest(&self) -> &[Vector3<f64>] {
        &self.model.points.rest
    }

    /// Fibres of each control unit.
    pub fn fibres(&self) -> &[Vec<Fibre>] {
        &self.model.units
    }

    /// The jaw's hinge axis centre (m).
    pub fn hinge(&self) -> Vector3<f64> {
        self.model.points.hinge.centre
    }

    /// Per surface node the unit whose fibres pass nearest at rest.
    pub(super) fn find_nearest_units(&mut self) {
        self.nearest_unit = nearest_units(&self.surface_nodes, self.rest(), self.fibres());
    }

    /// The schematic hyoid box at rest, in cm (8 corners, 12 triangles).
    pub fn hyoid_box(&self) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let c = cm(&self.rest()[self.model.hyoid_com]);
        let h = self.hyoid_half.map(|v| v as f32);
        let corners = (0..8)
            .map(|k| {
                let s = |b: usize| if k & b != 0 { 1.0 } else { -1.0 };
                [c[0] + s(1) * h[0], c[1] + s(2) * h[1], c[2] + s(4) * h[2]]
            })
            .collect();
        (corners, BOX_TRIANGLES.to_vec())
    }
}

/// The 12 triangles of a box whose corner k lies on the + side of x, y, z where bit 1, 2, 4 of
/// k is set.
#[rustfmt::skip]
const BOX_TRIANGLES: [[u32; 3]; 12] = [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4],
    [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]];

/// For each surface node the unit with the fibre point nearest to it at rest.
fn nearest_units(
    nodes: &[usize],
    rest: &[Vector3<f64>],
    units: &[Vec<Fibre>],
) -> Vec<Option<usize>> {
    let pts: Vec<(usize, Vector3<f64>)> = units
        .iter()
        .enumerate()
        .flat_map(|(u, fs)| {
            fs.iter()
                .flat_map(move |f| f.points.iter().map(move |p| (u, p.position(rest))))
        })
        .collect();
    nodes
        .iter()
        .map(|&n| {
            pts.iter()
                .min_by(|a, b| (a.1 - rest[n]).norm().total_cmp(&(b.1 - rest[n]).norm()))
                .map(|p| p.0)
        })
        .collect()
}

fn mesh(s: &TriSurface, rgb: [u8; 3]) -> rerun::Mesh3D {
    rerun::Mesh3D::new(s.vertices.iter().map(cm))
        .with_triangle_indices(s.triangles.iter().map(|t| t.map(|i| i as u32)))
        .with_albedo_factor(rerun::Rgba32::from_unmultiplied_rgba(
            rgb[0], rgb[1], rgb[2], 110,
        ))
}

/// Static entities: the view frame, the vocal-tract wall, the jaw and hyoid meshes at rest (they
/// move by per-frame transforms), the rest tongue outline and the unit names.
pub fn log_static(out: &mut Out, scene: &Scene) -> WriteResult<()> {
    // Right-handed Y-up view (rerun has no left-handed frames): x (anterior) to the right, y up,
    // z (the speaker's left) toward the viewer, i.e. the midsagittal plane seen from the left.
    out.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Y_UP())?;
    out.log_static("world/wall", &mesh(&scene.model.wall, [200, 170, 150]))?;
    let jaw = mesh(&scene.model.jaw_surface, [235, 235, 210]);
    out.log_static("world/jaw/mesh", &jaw)?;
    let (v, t) = scene.hyoid_box();
    let bone = rerun::Rgba32::from_rgb(235, 235, 210);
    let hyoid = rerun::Mesh3D::new(v).with_triangle_indices(t);
    out.log_static("world/hyoid/mesh", &hyoid.with_albedo_factor(bone))?;
    // What does not change per frame (batch.rs sends the rest): the tongue's triangles, the
    // labels, colours and radii of points and contour. Static components shadow nothing here,
    // since the per-frame logs never carry them.
    let tris = scene.triangles.iter().copied();
    let tongue = rerun::Mesh3D::update_fields().with_triangle_indices(tris);
    out.log_static("world/tongue", &tongue)?;
    let rgb = rerun::Color::from_rgb;
    let points = |c, r| {
        rerun::Points3D::update_fields()
            .with_colors([c])
            .with_radii([r])
    };
    let labels = (1..=11)
        .map(|i| format!("T{i}"))
        .chain(["incisor".to_string()]);
    let posture = points(rgb(255, 255, 255), 0.08).with_labels(labels);
    out.log_static("world/posture", &posture)?;
    out.log_static("world/target", &points(rgb(40, 220, 60), 0.08))?;
    let contour = rerun::LineStrips3D::update_fields().with_colors([rgb(255, 90, 90)]);
    out.log_static("world/contour", &contour.with_radii([0.03]))?;
    // Each fibre strip's unit, as a label shown on hover (batch.rs sends the strips in this order).
    let fibres = scene.fibres().iter().enumerate();
    let labels = fibres.flat_map(|(u, fs)| fs.iter().map(move |_| UNIT_NAMES[u]));
    let labels = rerun::LineStrips3D::update_fields().with_labels(labels);
    out.log_static("world/fibres", &labels.with_show_labels(false))?;
    let outline = scene.model.speaker.tongue.surface.iter();
    let outline: Vec<[f32; 3]> = outline.map(|p| [p[0] as f32, p[1] as f32, 0.0]).collect();
    let grey = rerun::Color::from_rgb(120, 120, 120);
    let rest = rerun::LineStrips3D::new([outline]).with_colors([grey]);
    out.log_static("world/rest_contour", &rest.with_radii([0.02]))?;
    // Names of the 18 activation series (batch.rs logs them as one entity, in thesis order).
    out.log_static(
        "activation",
        &rerun::SeriesLines::new().with_names(UNIT_NAMES[..N_UNITS].iter().copied()),
    )?;
    Ok(())
}
