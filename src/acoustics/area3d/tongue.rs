//! The tongue's boundary as triangles (each boundary quad of the hex mesh split in two) and its
//! cuts by planes: a grid plane gives segments in the plane's (v, z) coordinates, the
//! midsagittal plane z = 0 gives the tongue contour in (x, y).
use super::geom::P2;
use super::section::CONTACT_GAP;
use crate::contact::surface::ContactSurface;
use crate::speaker::mesh::HexMesh;
use nalgebra::Vector3;

/// Boundary triangles of a hex mesh (node indices into the mesh's nodes, which come first in
/// `Simulator::positions()`). Orientation is irrelevant: cross-sections are classified by
/// crossing parity, not by winding.
#[derive(Debug, Clone)]
pub struct TongueSurface {
    /// Triangles as node-index triples.
    pub triangles: Vec<[usize; 3]>,
}

/// A cut segment in plane coordinates: (v, z) pairs of both ends.
#[derive(Debug, Clone, Copy)]
pub struct Seg {
    /// (v, z) of one end (m).
    pub a: [f64; 2],
    /// (v, z) of the other end (m).
    pub b: [f64; 2],
    /// The segment lies on a triangle in contact with the roof ([`TongueSurface::on_roof`]).
    pub on_roof: bool,
}

impl TongueSurface {
    /// The boundary quads of `mesh`, each split in two.
    pub fn new(mesh: &HexMesh) -> TongueSurface {
        let quads = mesh.boundary_quads();
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TongueSurface { triangles }
    }

    /// Cut by the plane through `o` (z = 0) with unit normal `t` (in xy): segments in
    /// (v, z) = ((p − o)·n, p.z). A vertex exactly on the plane counts as on the positive side
    /// (simulation of simplicity), so every cut polygon closes.
    pub fn cut_plane(&self, x: &[Vector3<f64>], o: &P2, t: &P2, n: &P2, out: &mut Vec<Seg>) {
        self.cut_plane_marked(x, o, t, n, &[], out);
    }

    /// [`TongueSurface::cut_plane`], each segment marked when its triangle is flagged in
    /// `on_roof` (one flag per triangle, or empty for none).
    pub fn cut_plane_marked(
        &self,
        x: &[Vector3<f64>],
        o: &P2,
        t: &P2,
        n: &P2,
        on_roof: &[bool],
        out: &mut Vec<Seg>,
    ) {
        out.clear();
        let d = |p: &Vector3<f64>| (p.x - o.x) * t.x + (p.y - o.y) * t.y;
        let vz = |p: &Vector3<f64>| [(p.x - o.x) * n.x + (p.y - o.y) * n.y, p.z];
        cut(&self.triangles, x, d, vz, on_roof, out);
    }

    /// Cut by the midsagittal plane z = 0: segments in (x, y).
    pub fn cut_midsagittal(&self, x: &[Vector3<f64>], out: &mut Vec<Seg>) {
        out.clear();
        cut(&self.triangles, x, |p| p.z, |p| [p.x, p.y], &[], out);
    }

    /// Per triangle: all three corners lie within [`CONTACT_GAP`] of the roof solid (or inside
    /// it). The flat face between nodes pressed against the vaulted palate stands off it by the
    /// sagitta (up to ≈ 1 mm at level 1, more than the gap); the tissue it discretises lies on
    /// the roof, as the finer mesh, whose faces do reach it, shows for the same activations.
    pub fn on_roof(&self, x: &[Vector3<f64>], roof: &ContactSurface) -> Vec<bool> {
        let mut near: Vec<Option<bool>> = vec![None; x.len()];
        let mut touches =
            |i: usize| *near[i].get_or_insert_with(|| roof.is_within(&x[i], CONTACT_GAP));
        self.triangles
            .iter()
            .map(|t| touches(t[0]) && touches(t[1]) && touches(t[2]))
            .collect()
    }
}

/// The signed distances are taken once per point, not once per triangle corner (each point is
/// a corner of about six): the triangle loop then only compares signs, which matters because
/// only about one triangle in sixteen is cut by a given plane.
fn cut(
    tris: &[[usize; 3]],
    x: &[Vector3<f64>],
    d: impl Fn(&Vector3<f64>) -> f64,
    coords: impl Fn(&Vector3<f64>) -> [f64; 2],
    on_roof: &[bool],
    out: &mut Vec<Seg>,
) {
    let ds: Vec<f64> = x.iter().map(d).collect();
    for (ti, tri) in tris.iter().enumerate() {
        let s = [ds[tri[0]], ds[tri[1]], ds[tri[2]]];
        let pos = [s[0] >= 0.0, s[1] >= 0.0, s[2] >= 0.0];
        if pos[0] == pos[1] && pos[1] == pos[2] {
            continue;
        }
        let p = [&x[tri[0]], &x[tri[1]], &x[tri[2]]];
        let mut ends = [[0.0; 2]; 2];
        let mut k = 0;
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            if pos[i] != pos[j] && k < 2 {
                let f = s[i] / (s[i] - s[j]);
                let q = p[i] + (p[j] - p[i]) * f;
                ends[k] = coords(&q);
                k += 1;
            }
        }
        out.push(Seg {
            a: ends[0],
            b: ends[1],
            on_roof: on_roof.get(ti).copied().unwrap_or(false),
        });
    }
}

/// The midsagittal tongue contour as 2D segments (for the midline's guide rays).
pub fn contour_points(segs: &[Seg]) -> Vec<(P2, P2)> {
    segs.iter()
        .map(|s| (P2::new(s.a[0], s.a[1]), P2::new(s.b[0], s.b[1])))
        .collect()
}
