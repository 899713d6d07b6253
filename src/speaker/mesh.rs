//! Hexahedral volume meshes as plain data (SI: metres).
use nalgebra::Vector3;

/// A hex8 mesh. Node order of each hexahedron follows ANSYS/ArtiSynth and the usual trilinear
/// convention: bottom face 0-1-2-3 counter-clockwise seen from inside-top, top face 4-5-6-7 above
/// it, i.e. local coordinates (ξ,η,ζ) = (−−−),(+−−),(++−),(−+−),(−−+),(+−+),(+++),(−++).
#[derive(Debug, Clone, Default)]
pub struct HexMesh {
    pub nodes: Vec<Vector3<f64>>,
    pub hexes: Vec<[usize; 8]>,
}

impl HexMesh {
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }
    pub fn n_elements(&self) -> usize {
        self.hexes.len()
    }
}

/// A rigid triangle surface (vocal-tract wall, bone outlines, palate), metres.
#[derive(Debug, Clone, Default)]
pub struct TriSurface {
    pub vertices: Vec<Vector3<f64>>,
    pub triangles: Vec<[usize; 3]>,
}
