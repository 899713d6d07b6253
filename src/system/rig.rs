#![warn(missing_docs)]
//! Test rigs: a bare hexahedral block with chosen nodes fixed and forces applied, using the same
//! effects, assembly and solvers as the tongue. Verification tests and benchmarks build on it.
use super::points::{DofLayout, Hinge, PointKind, Points};
use super::System;
use crate::body::forces::PointForceEffect;
use crate::effect::Effect;
use crate::fem::hex8::Hex8Ref;
use crate::fem::incompressibility::MeanDilatationEffect;
use crate::fem::material::{Material, Volumetric};
use crate::fem::tissue::TissueEffect;
use crate::speaker::mesh::HexMesh;
use nalgebra::Vector3;
use std::sync::Arc;

/// A structured box mesh [0,lx]×[0,ly]×[0,lz] with nx×ny×nz hex8 elements; `jiggle` moves interior
/// nodes by that fraction of the spacing (deterministically) to make distorted elements.
pub fn box_mesh(l: [f64; 3], n: [usize; 3], jiggle: f64) -> HexMesh {
    let idx = |i: usize, j: usize, k: usize| (i * (n[1] + 1) + j) * (n[2] + 1) + k;
    let mut m = HexMesh::default();
    for i in 0..=n[0] {
        for j in 0..=n[1] {
            for k in 0..=n[2] {
                let mut p = Vector3::new(
                    l[0] * i as f64 / n[0] as f64,
                    l[1] * j as f64 / n[1] as f64,
                    l[2] * k as f64 / n[2] as f64,
                );
                let interior = i > 0 && i < n[0] && j > 0 && j < n[1] && k > 0 && k < n[2];
                if interior && jiggle != 0.0 {
                    let h = (i * 7 + j * 13 + k * 29) as f64;
                    p += Vector3::new(
                        (h * 0.37).sin() * l[0] / n[0] as f64,
                        (h * 0.71).cos() * l[1] / n[1] as f64,
                        (h * 1.13).sin() * l[2] / n[2] as f64,
                    ) * jiggle;
                }
                m.nodes.push(p);
            }
        }
    }
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                m.hexes.push([
                    idx(i, j, k),
                    idx(i + 1, j, k),
                    idx(i + 1, j + 1, k),
                    idx(i, j + 1, k),
                    idx(i, j, k + 1),
                    idx(i + 1, j, k + 1),
                    idx(i + 1, j + 1, k + 1),
                    idx(i, j + 1, k + 1),
                ]);
            }
        }
    }
    m
}

/// How a rig node is held: free, fixed, or with some coordinates prescribed (fixed at rest).
pub struct Rig {
    /// The hex8 elements of the rig's mesh, shared with the effects built on it.
    pub elements: Arc<Vec<Hex8Ref>>,
    /// The rig's points (mesh nodes) and their coordinates.
    pub points: Points,
    /// Coordinates of each node (None where fixed).
    pub dof_of: Vec<Option<usize>>,
}

impl Rig {
    /// Nodes for which `fixed` is true do not move; all others are free.
    pub fn new(
        mesh: &HexMesh,
        fixed: impl Fn(usize, &Vector3<f64>) -> bool,
    ) -> Result<Rig, String> {
        let mut elements = Vec::new();
        for (e, h) in mesh.hexes.iter().enumerate() {
            elements.push(
                Hex8Ref::new(*h, &mesh.nodes)
                    .map_err(|d| format!("element {e} inverted (det {d:.3e})"))?,
            );
        }
        let mut kind = Vec::new();
        let mut dof_of = Vec::new();
        let mut nd = 0;
        for (i, x) in mesh.nodes.iter().enumerate() {
            if fixed(i, x) {
                kind.push(PointKind::Fixed);
                dof_of.push(None);
            } else {
                kind.push(PointKind::Free { dof: nd });
                dof_of.push(Some(nd));
                nd += 3;
            }
        }
        let points = Points {
            rest: mesh.nodes.clone(),
            kind,
            mass: vec![0.0; mesh.nodes.len()],
            hinge: Hinge {
                centre: Vector3::zeros(),
            },
            layout: DofLayout {
                n_dofs: nd,
                jaw: None,
                hyoid: None,
            },
        };
        Ok(Rig {
            elements: Arc::new(elements),
            points,
            dof_of,
        })
    }

    /// A system with tissue, optional mixed u–P incompressibility and point forces.
    pub fn system(
        &self,
        material: Arc<dyn Material>,
        volumetric: Option<(Volumetric, bool)>,
        forces: &[(usize, Vector3<f64>)],
    ) -> System {
        let mut effects: Vec<Box<dyn Effect>> = Vec::new();
        let penalty = volumetric.and_then(|(v, mixed)| (!mixed).then_some(v));
        effects.push(Box::new(TissueEffect::new(
            self.elements.clone(),
            material,
            penalty,
        )));
        if let Some((v, true)) = volumetric {
            effects.push(Box::new(MeanDilatationEffect::new(
                self.elements.clone(),
                v,
            )));
        }
        for (i, &(p, f)) in forces.iter().enumerate() {
            effects.push(Box::new(PointForceEffect {
                label: format!("load {i}"),
                point: p,
                force: f,
                t_on: 0.0,
            }));
        }
        System::new(self.points.clone(), effects, &[], 0.0, 0.0)
    }
}
