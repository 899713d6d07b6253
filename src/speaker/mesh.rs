//! Hexahedral volume meshes as plain data (SI: metres).
use nalgebra::Vector3;

/// A hex8 mesh. Node order of each hexahedron follows ANSYS/ArtiSynth and the usual trilinear
/// convention: bottom face 0-1-2-3 counter-clockwise seen from inside-top, top face 4-5-6-7 above
/// it, i.e. local coordinates (ξ,η,ζ) = (−−−),(+−−),(++−),(−+−),(−−+),(+−+),(+++),(−++).
#[derive(Debug, Clone, Default)]
pub struct HexMesh {
    /// Node positions, m.
    pub nodes: Vec<Vector3<f64>>,
    /// The hexahedra as 8 node indices each, in the order above.
    pub hexes: Vec<[usize; 8]>,
}

impl HexMesh {
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// Number of hexahedra.
    pub fn n_elements(&self) -> usize {
        self.hexes.len()
    }

    /// Faces that belong to one element only (the outer surface), with the element's local
    /// winding, sorted for a deterministic order. Contact and the area function both use them.
    pub fn boundary_quads(&self) -> Vec<[usize; 4]> {
        const FACES: [[usize; 4]; 6] = [
            [0, 1, 2, 3],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ];
        let mut count: std::collections::HashMap<[usize; 4], (u32, [usize; 4])> =
            std::collections::HashMap::new();
        for h in &self.hexes {
            for f in FACES {
                let face = [h[f[0]], h[f[1]], h[f[2]], h[f[3]]];
                let mut key = face;
                key.sort_unstable();
                count.entry(key).or_insert((0, face)).0 += 1;
            }
        }
        let mut quads: Vec<[usize; 4]> = count
            .into_values()
            .filter(|(c, _)| *c == 1)
            .map(|(_, f)| f)
            .collect();
        quads.sort_unstable();
        quads
    }

    /// Nodes on the outer surface, ascending.
    pub fn boundary_nodes(&self) -> Vec<usize> {
        let mut on = vec![false; self.nodes.len()];
        for q in self.boundary_quads() {
            for n in q {
                on[n] = true;
            }
        }
        (0..self.nodes.len()).filter(|&n| on[n]).collect()
    }
}

/// A rigid triangle surface (vocal-tract wall, bone outlines, palate), metres.
#[derive(Debug, Clone, Default)]
pub struct TriSurface {
    /// Vertex positions, m.
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as vertex-index triples.
    pub triangles: Vec<[usize; 3]>,
}
