#![warn(missing_docs)]
//! Trilinear hexahedron (hex8) with 2×2×2 Gauss quadrature, total-Lagrangian precomputation.
use nalgebra::{Matrix3, Vector3};

/// Local corner coordinates in the node order documented on [`crate::speaker::mesh::HexMesh`].
pub const CORNERS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// Trilinear shape functions N_a(ξ).
pub fn shape(xi: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, c) in CORNERS.iter().enumerate() {
        n[a] = 0.125 * (1.0 + c[0] * xi[0]) * (1.0 + c[1] * xi[1]) * (1.0 + c[2] * xi[2]);
    }
    n
}

/// Derivatives ∂N_a/∂ξ_j.
pub fn shape_grad(xi: [f64; 3]) -> [Vector3<f64>; 8] {
    let mut g = [Vector3::zeros(); 8];
    for (a, c) in CORNERS.iter().enumerate() {
        let (p, q, r) = (1.0 + c[0] * xi[0], 1.0 + c[1] * xi[1], 1.0 + c[2] * xi[2]);
        g[a] = Vector3::new(
            0.125 * c[0] * q * r,
            0.125 * p * c[1] * r,
            0.125 * p * q * c[2],
        );
    }
    g
}

/// The eight 2×2×2 Gauss points (weights all 1).
pub fn gauss_points() -> [[f64; 3]; 8] {
    let g = 1.0 / 3f64.sqrt();
    let mut pts = [[0.0; 3]; 8];
    for (a, c) in CORNERS.iter().enumerate() {
        pts[a] = [c[0] * g, c[1] * g, c[2] * g];
    }
    pts
}

/// Reference-configuration data of one element at its Gauss points: material gradients
/// G_a = ∂N_a/∂X and the quadrature weight w·det(∂X/∂ξ).
#[derive(Debug, Clone)]
pub struct Hex8Ref {
    /// The element's eight node (point) indices, in the reference corner order.
    pub nodes: [usize; 8],
    /// `grads[q][a]`: material gradient G_a = ∂N_a/∂X of node a at Gauss point q (1/m).
    pub grads: [[Vector3<f64>; 8]; 8],
    /// Quadrature weight w·det(∂X/∂ξ) of each Gauss point (m³).
    pub weights: [f64; 8],
    /// Reference volume V_e (m³), the sum of the weights.
    pub volume: f64,
}

/// Jacobian ∂x/∂ξ of a hex at ξ for the given node positions.
pub fn jacobian(x: &[Vector3<f64>; 8], xi: [f64; 3]) -> Matrix3<f64> {
    let g = shape_grad(xi);
    let mut j = Matrix3::zeros();
    for a in 0..8 {
        j += x[a] * g[a].transpose();
    }
    j
}

impl Hex8Ref {
    /// Precompute from rest positions; fails (returns the bad det) if any Gauss point has det ≤ 0.
    pub fn new(nodes: [usize; 8], rest: &[Vector3<f64>]) -> Result<Self, f64> {
        let x: [Vector3<f64>; 8] = std::array::from_fn(|a| rest[nodes[a]]);
        let mut grads = [[Vector3::zeros(); 8]; 8];
        let mut weights = [0.0; 8];
        for (q, xi) in gauss_points().iter().enumerate() {
            let dn = shape_grad(*xi);
            let j = jacobian(&x, *xi);
            let det = j.determinant();
            if det <= 0.0 || !det.is_finite() {
                return Err(det);
            }
            let jinv_t = j.try_inverse().ok_or(det)?.transpose();
            for a in 0..8 {
                grads[q][a] = jinv_t * dn[a];
            }
            weights[q] = det;
        }
        let volume = weights.iter().sum();
        Ok(Hex8Ref {
            nodes,
            grads,
            weights,
            volume,
        })
    }

    /// Deformation gradient F = Σ_a x_a ⊗ G_a at Gauss point q.
    #[inline]
    pub fn deformation_gradient(&self, x: &[Vector3<f64>; 8], q: usize) -> Matrix3<f64> {
        // Nine running sums over plain arrays: the hottest loop of every evaluation.
        let g = &self.grads[q];
        let mut m = [0.0; 9];
        for a in 0..8 {
            let (xa, ga) = (&x[a], &g[a]);
            for i in 0..3 {
                for j in 0..3 {
                    m[3 * i + j] += xa[i] * ga[j];
                }
            }
        }
        Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_of_unity_and_gradients_sum_to_zero() {
        let xi = [0.3, -0.2, 0.7];
        let n: f64 = shape(xi).iter().sum();
        assert!((n - 1.0).abs() < 1e-14);
        let g: Vector3<f64> = shape_grad(xi).iter().sum();
        assert!(g.norm() < 1e-14);
    }

    #[test]
    fn unit_cube_volume_and_identity_gradient() {
        let rest: Vec<Vector3<f64>> = CORNERS
            .iter()
            .map(|c| Vector3::new(c[0] + 1.0, c[1] + 1.0, c[2] + 1.0) * 0.5)
            .collect();
        let e = Hex8Ref::new([0, 1, 2, 3, 4, 5, 6, 7], &rest).unwrap();
        assert!((e.volume - 1.0).abs() < 1e-14);
        let x: [Vector3<f64>; 8] = std::array::from_fn(|a| rest[a]);
        for q in 0..8 {
            assert!((e.deformation_gradient(&x, q) - Matrix3::identity()).norm() < 1e-13);
        }
    }
}
