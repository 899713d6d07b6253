//! From a file's axes to glossa's: x anterior, y superior, z lateral (left +), z = 0 midsagittal.
//!
//! What the ArtiSynth tongue files show (checked by the tests, see `tests/import_artisynth.rs`):
//! * file z is vertical, up: jaw attachments sit 1.1 cm and hyoid attachments 1.3 cm below the
//!   centroid, the palate (`palate1.obj`, same frame) lies above the dorsum;
//! * file x is posterior: the jaw (mandible, front) attachments are 1.0 cm at −x of the centroid,
//!   the hyoid (back, below) ones 1.6 cm at +x; the tip is at small x;
//! * file y is lateral, right +: every `_L` bundle of `CreateMuscles.mac` / `Fibers.mac` lies at
//!   y < 0; the mesh is mirror-symmetric about y = 0 to 4 µm (120 nodes exactly on it).
//!
//! So glossa = (−x, z, −(y − y_mid)). That map has determinant −1: the file frame
//! (posterior, right, up) is right-handed and glossa's (anterior, up, left) is left-handed. A
//! reflection turns every element inside out, so [`FrameMap::apply_hex`] reorders each hex's
//! corners (0,3,2,1,4,7,6,5: mirror the bottom and the top face about the 0–2 diagonal) to keep
//! volumes positive in the convention of [`crate::speaker::mesh::HexMesh`].
use crate::speaker::mesh::{HexMesh, TriSurface};
use nalgebra::{Matrix3, Vector3};

/// An affine map `glossa = rot · (file − origin) · scale`, `rot` a signed permutation.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMap {
    /// Signed permutation from file axes to glossa's.
    pub rot: Matrix3<f64>,
    /// File point that maps to glossa's origin (file units).
    pub origin: Vector3<f64>,
    /// File units to metres (1 for metres, 1e-3 for millimetres).
    pub scale: f64,
}

impl FrameMap {
    /// The ArtiSynth tongue's map, with the midsagittal plane at file `y = y_mid`.
    pub fn artisynth(y_mid: f64) -> Self {
        #[rustfmt::skip]
        let rot = Matrix3::new(
            -1.0, 0.0, 0.0,
            0.0, 0.0, 1.0,
            0.0, -1.0, 0.0,
        );
        FrameMap {
            rot,
            origin: Vector3::new(0.0, y_mid, 0.0),
            scale: 1.0,
        }
    }

    /// True if the map mirrors (determinant −1), so element and face orders must flip.
    pub fn is_reflection(&self) -> bool {
        self.rot.determinant() < 0.0
    }

    /// The glossa position (m) of a file point.
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * (p - self.origin) * self.scale
    }

    /// Maps node positions and, for a reflection, reorders corners to keep volumes positive.
    pub fn apply_hex(&self, mesh: &mut HexMesh) {
        for p in &mut mesh.nodes {
            *p = self.point(p);
        }
        if self.is_reflection() {
            for h in &mut mesh.hexes {
                *h = [h[0], h[3], h[2], h[1], h[4], h[7], h[6], h[5]];
            }
        }
    }

    /// Maps vertices and, for a reflection, reverses winding to keep normals pointing outwards.
    pub fn apply_tri(&self, surf: &mut TriSurface) {
        for p in &mut surf.vertices {
            *p = self.point(p);
        }
        if self.is_reflection() {
            for t in &mut surf.triangles {
                t.swap(1, 2);
            }
        }
    }
}

/// The mid-plane of `axis` and the largest distance from a node's mirror image (about that
/// plane) to the nearest node: 0 for an exactly symmetric mesh. The plane is the mean coordinate:
/// for a mirror-symmetric node set that is the average over mirror pairs, which is less
/// sensitive to rounding than the bounding-box centre (the tongue's differ by 25 nm).
pub fn mirror_plane(nodes: &[Vector3<f64>], axis: usize) -> (f64, f64) {
    let mid = nodes.iter().map(|p| p[axis]).sum::<f64>() / nodes.len().max(1) as f64;
    let worst = nodes
        .iter()
        .map(|p| {
            let mut q = *p;
            q[axis] = 2.0 * mid - q[axis];
            nodes
                .iter()
                .map(|r| (r - q).norm_squared())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
        .sqrt();
    (mid, worst)
}
