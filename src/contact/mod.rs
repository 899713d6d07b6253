//! Contact between the tongue and the rigid walls: surfaces and the unilateral penalty effect.
#![warn(missing_docs)]
pub mod effect;
pub mod surface;

use crate::speaker::mesh::HexMesh;

/// Nodes on the boundary of a hex mesh (on faces that belong to one element only).
pub fn boundary_nodes(mesh: &HexMesh) -> Vec<usize> {
    mesh.boundary_nodes()
}
