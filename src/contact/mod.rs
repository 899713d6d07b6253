//! Contact between the tongue and the rigid walls: surfaces and the unilateral penalty effect.
pub mod effect;
pub mod surface;

use crate::speaker::mesh::HexMesh;
use std::collections::HashMap;

/// Nodes on the boundary of a hex mesh (on faces that belong to one element only).
pub fn boundary_nodes(mesh: &HexMesh) -> Vec<usize> {
    const FACES: [[usize; 4]; 6] = [
        [0, 1, 2, 3],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    let mut count: HashMap<[usize; 4], (u32, [usize; 4])> = HashMap::new();
    for h in &mesh.hexes {
        for f in FACES {
            let face = [h[f[0]], h[f[1]], h[f[2]], h[f[3]]];
            let mut key = face;
            key.sort_unstable();
            count.entry(key).or_insert((0, face)).0 += 1;
        }
    }
    let mut on = vec![false; mesh.nodes.len()];
    for (_, (c, face)) in count {
        if c == 1 {
            for n in face {
                on[n] = true;
            }
        }
    }
    (0..mesh.nodes.len()).filter(|&n| on[n]).collect()
}
