//! Hex8 mesh quality: Jacobian determinants, Verdict-style scaled Jacobian, volumes.
//!
//! Trilinear shape functions on the reference cube [−1,1]³ with the node order of
//! [`HexMesh`]: N_a(ξ,η,ζ) = ⅛(1+ξ_a ξ)(1+η_a η)(1+ζ_a ζ). The Jacobian J = Σ_a x_a ⊗ ∇N_a has
//! the columns ∂x/∂ξ, ∂x/∂η, ∂x/∂ζ. An element is usable by a FEM solver only if det J > 0
//! everywhere; we sample the 8 corners and the 8 Gauss points of the 2×2×2 rule the solver uses.
use crate::speaker::mesh::HexMesh;
use nalgebra::Vector3;
use serde::Serialize;

pub use crate::fem::hex8::{jacobian, CORNERS};

/// Default near-inverted threshold on the scaled Jacobian. 0.2 means the worst corner has lost
/// 80% of a right angle's "volume" (for a corner with two right angles, the third is ≈ 12°):
/// such elements still integrate, but they lock and are the first to invert under the
/// compression a tongue undergoes, which stalls an implicit solver. Verdict's acceptable range
/// for hexes starts at 0.5; 0.2 flags the ones that need attention first.
pub const NEAR_INVERTED: f64 = 0.2;

/// Quality of one element.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElementQuality {
    /// det J at the 8 corners (node order).
    pub corner_det: [f64; 8],
    /// det J at the 8 Gauss points ((±1/√3)³, corner order).
    pub gauss_det: [f64; 8],
    /// min over corners of det J / (|∂x/∂ξ| |∂x/∂η| |∂x/∂ζ|) = det of the three unit edge vectors
    /// leaving the corner: 1 for a box, ≤ 0 for an inverted corner.
    pub scaled_jacobian: f64,
    /// Volume by 2×2×2 Gauss quadrature (exact for trilinear hexes: det J is at most degree 2
    /// in each local coordinate).
    pub volume: f64,
}

impl ElementQuality {
    /// det J ≤ 0 at a sampled point: the element is inverted or collapsed somewhere.
    pub fn degenerate(&self) -> bool {
        self.corner_det
            .iter()
            .chain(&self.gauss_det)
            .any(|&d| d <= 0.0)
    }
}

/// Quality of the hex with corner positions `x`.
pub fn element_quality(x: &[Vector3<f64>; 8]) -> ElementQuality {
    let g = 1.0 / 3f64.sqrt();
    let mut corner_det = [0.0; 8];
    let mut gauss_det = [0.0; 8];
    let mut scaled_jacobian = f64::INFINITY;
    for (k, c) in CORNERS.iter().enumerate() {
        let j = jacobian(x, *c);
        corner_det[k] = j.determinant();
        let norms = j.column(0).norm() * j.column(1).norm() * j.column(2).norm();
        let sj = if norms > 0.0 {
            corner_det[k] / norms
        } else {
            0.0
        };
        scaled_jacobian = scaled_jacobian.min(sj);
        gauss_det[k] = jacobian(x, [c[0] * g, c[1] * g, c[2] * g]).determinant();
    }
    let volume = gauss_det.iter().sum(); // weights are 1 for the 2-point rule
    ElementQuality {
        corner_det,
        gauss_det,
        scaled_jacobian,
        volume,
    }
}

/// Corner positions of hex `e`.
pub fn hex_nodes(mesh: &HexMesh, e: usize) -> [Vector3<f64>; 8] {
    mesh.hexes[e].map(|n| mesh.nodes[n])
}

/// Counts of elements per scaled-Jacobian bin: `edges[i] ≤ s < edges[i+1]` (last bin closed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram {
    /// Bin edges (scaled Jacobian), increasing.
    pub edges: Vec<f64>,
    /// Number of elements in each bin.
    pub counts: Vec<usize>,
}

/// Mesh-wide summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityReport {
    /// Number of elements.
    pub n_elements: usize,
    /// Sum of element volumes (m³).
    pub volume_m3: f64,
    /// Smallest element volume, m³.
    pub min_element_volume_m3: f64,
    /// Largest element volume, m³.
    pub max_element_volume_m3: f64,
    /// Smallest scaled Jacobian over the mesh.
    pub min_scaled_jacobian: f64,
    /// Element with the smallest scaled Jacobian.
    pub worst_element: usize,
    /// Elements with det J ≤ 0 at a corner or Gauss point.
    pub degenerate: Vec<usize>,
    /// Elements not degenerate but with scaled Jacobian below `threshold`.
    pub near_inverted: Vec<usize>,
    /// The near-inversion threshold used ([`NEAR_INVERTED`] by default).
    pub threshold: f64,
    /// Scaled Jacobian histogram: one bin below 0, then ten bins of 0.1 up to 1.
    pub histogram: Histogram,
    /// Per-element quality, hex order.
    #[serde(skip)]
    pub elements: Vec<ElementQuality>,
}

/// Quality of every element of `mesh`; `threshold` is the near-inverted limit (see
/// [`NEAR_INVERTED`]).
pub fn quality_report(mesh: &HexMesh, threshold: f64) -> QualityReport {
    let elements: Vec<ElementQuality> = (0..mesh.hexes.len())
        .map(|e| element_quality(&hex_nodes(mesh, e)))
        .collect();
    let mut edges = vec![-1.0];
    edges.extend((0..=10).map(|i| i as f64 / 10.0));
    let mut counts = vec![0usize; edges.len() - 1];
    let (mut degenerate, mut near_inverted) = (Vec::new(), Vec::new());
    let (mut worst_element, mut min_sj) = (0, f64::INFINITY);
    for (e, q) in elements.iter().enumerate() {
        let s = q.scaled_jacobian;
        let bin = if s < 0.0 {
            0
        } else {
            ((s * 10.0).floor() as usize + 1).min(counts.len() - 1)
        };
        counts[bin] += 1;
        if q.degenerate() {
            degenerate.push(e);
        } else if s < threshold {
            near_inverted.push(e);
        }
        if s < min_sj {
            (worst_element, min_sj) = (e, s);
        }
    }
    let vols = elements.iter().map(|q| q.volume);
    QualityReport {
        n_elements: elements.len(),
        volume_m3: vols.clone().sum(),
        min_element_volume_m3: vols.clone().fold(f64::INFINITY, f64::min),
        max_element_volume_m3: vols.fold(f64::NEG_INFINITY, f64::max),
        min_scaled_jacobian: min_sj,
        worst_element,
        degenerate,
        near_inverted,
        threshold,
        histogram: Histogram { edges, counts },
        elements,
    }
}
