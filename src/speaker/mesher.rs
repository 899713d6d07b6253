//! The structured tongue mesher (thesis §2.3.1): hexahedra fanning from the genioglossus origin
//! to the dorsum — at level 1, 11 fanning layers × 7 layers across × 5 lateral layers of nodes =
//! 240 hex8 — and refined levels that halve the spacing in every direction.
//!
//! Every node has parametric coordinates (s, r, w): s the fan position from the tip (0) to the root
//! (1), r the depth from the GG origin (0) to the surface (1), w the lateral fraction (−1 right,
//! +1 left). Fibre points given in (s, r, w) embed into the element that holds them at any level.
use super::anatomy::TongueSpec;
use super::mesh::HexMesh;
use crate::error::{GlossaError, Result};
use nalgebra::{Vector2, Vector3};

/// One centimetre in metres (the speaker file's unit).
pub const CM: f64 = 0.01;

/// The mesher's structured tongue: a hex mesh on an (s, r, w) lattice (fan position, depth,
/// lateral), with node (i, j, k) at index `(i·nr + j)·nw + k`.
#[derive(Debug, Clone)]
pub struct TongueMesh {
    /// The hex mesh at rest, m.
    pub mesh: HexMesh,
    /// Nodes along s (fan position).
    pub ns: usize,
    /// Nodes along r (depth).
    pub nr: usize,
    /// Nodes along w (lateral).
    pub nw: usize,
    /// Whether the lateral order was reversed to keep element volumes positive.
    pub flipped: bool,
}

/// A smooth curve through control points (Catmull–Rom), parametrised by normalised arc length.
pub struct ArcCurve {
    pts: Vec<Vector2<f64>>,
    cum: Vec<f64>,
}

impl ArcCurve {
    /// The curve through `ctrl` (cm).
    pub fn new(ctrl: &[[f64; 2]]) -> ArcCurve {
        let c: Vec<Vector2<f64>> = ctrl.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        let n = c.len();
        let mut pts = Vec::new();
        for i in 0..n - 1 {
            let p0 = if i == 0 { 2.0 * c[0] - c[1] } else { c[i - 1] };
            let p3 = if i + 2 >= n {
                2.0 * c[n - 1] - c[n - 2]
            } else {
                c[i + 2]
            };
            let (p1, p2) = (c[i], c[i + 1]);
            for k in 0..32 {
                let t = k as f64 / 32.0;
                let (t2, t3) = (t * t, t * t * t);
                let p = 0.5
                    * ((2.0 * p1)
                        + (p2 - p0) * t
                        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3);
                pts.push(p);
            }
        }
        pts.push(c[n - 1]);
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            cum.push(cum.last().unwrap() + (w[1] - w[0]).norm());
        }
        ArcCurve { pts, cum }
    }
    /// Arc length of the curve (cm).
    pub fn length(&self) -> f64 {
        *self.cum.last().unwrap()
    }
    /// Point at normalised arc length s ∈ [0, 1].
    pub fn at(&self, s: f64) -> Vector2<f64> {
        let target = s.clamp(0.0, 1.0) * self.length();
        let i = self
            .cum
            .partition_point(|&c| c < target)
            .clamp(1, self.pts.len() - 1);
        let (c0, c1) = (self.cum[i - 1], self.cum[i]);
        let t = if c1 > c0 {
            (target - c0) / (c1 - c0)
        } else {
            0.0
        };
        self.pts[i - 1] * (1.0 - t) + self.pts[i] * t
    }
}

/// The parametric map (s, r, w) → rest position (cm).
pub struct TongueMap<'a> {
    spec: &'a TongueSpec,
    surface: ArcCurve,
}

impl<'a> TongueMap<'a> {
    /// The map of one tongue spec.
    pub fn new(spec: &'a TongueSpec) -> Self {
        TongueMap {
            spec,
            surface: ArcCurve::new(&spec.surface),
        }
    }
    fn half_width(&self, s: f64) -> f64 {
        let hw = &self.spec.half_width;
        let x = s.clamp(0.0, 1.0) * (hw.len() - 1) as f64;
        let i = (x.floor() as usize).min(hw.len() - 2);
        let t = x - i as f64;
        hw[i] * (1.0 - t) + hw[i + 1] * t
    }
    /// Rest position (cm) of the tongue point at fan position `s` (tip 0 → root 1), depth `r`
    /// (origin 0 → surface 1) and lateral fraction `w` (−1 … 1).
    pub fn position_cm(&self, s: f64, r: f64, w: f64) -> Vector3<f64> {
        let o = Vector2::new(self.spec.attachment[0], self.spec.attachment[1]);
        let c = self.surface.at(s);
        let dir = (c - o).normalize();
        let inner = o + dir * self.spec.inner_radius;
        let shrink = 1.0 - self.spec.dome * w * w;
        let p = inner + (c - inner) * (r * shrink);
        let blend = {
            let t = (r / 0.35).clamp(0.0, 1.0);
            t * t * (3.0 - 2.0 * t)
        };
        let z = w
            * (self.spec.inner_half_width
                + (self.half_width(s) - self.spec.inner_half_width) * blend);
        Vector3::new(p.x, p.y, z)
    }
}

impl TongueMesh {
    /// Index of lattice node (i, j, k) along s, r, w.
    pub fn node(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.nr + j) * self.nw + k
    }

    /// Lattice coordinates of node n.
    pub fn ijk(&self, n: usize) -> (usize, usize, usize) {
        (
            n / (self.nr * self.nw),
            (n / self.nw) % self.nr,
            n % self.nw,
        )
    }

    /// Parametric coordinates (s, r, w) of node n.
    pub fn param(&self, n: usize) -> [f64; 3] {
        let (i, j, k) = self.ijk(n);
        [
            i as f64 / (self.ns - 1) as f64,
            j as f64 / (self.nr - 1) as f64,
            -1.0 + 2.0 * k as f64 / (self.nw - 1) as f64,
        ]
    }

    /// Nodes and trilinear weights of the material point (s, r, w) (zero weights dropped).
    pub fn embed(&self, s: f64, r: f64, w: f64) -> Vec<(usize, f64)> {
        let locate = |v: f64, n: usize| -> (usize, f64) {
            let x = v.clamp(0.0, 1.0) * (n - 1) as f64;
            let i = (x.floor() as usize).min(n - 2);
            (i, x - i as f64)
        };
        let (i, ts) = locate(s, self.ns);
        let (j, tr) = locate(r, self.nr);
        let (k, tw) = locate((w + 1.0) * 0.5, self.nw);
        let mut out = Vec::with_capacity(8);
        for (di, wi) in [(0, 1.0 - ts), (1, ts)] {
            for (dj, wj) in [(0, 1.0 - tr), (1, tr)] {
                for (dk, wk) in [(0, 1.0 - tw), (1, tw)] {
                    let wt = wi * wj * wk;
                    if wt > 1e-12 {
                        out.push((self.node(i + di, j + dj, k + dk), wt));
                    }
                }
            }
        }
        out
    }

    /// Build the level-`level` mesh (level 1: 240 elements; each level halves the spacing).
    pub fn build(spec: &TongueSpec, level: u32) -> Result<TongueMesh> {
        if !(1..=4).contains(&level) {
            return Err(GlossaError::Invalid(format!(
                "mesh level {level} is not in 1..=4"
            )));
        }
        let f = 1usize << (level - 1);
        let (ns, nr, nw) = (10 * f + 1, 6 * f + 1, 4 * f + 1);
        let map = TongueMap::new(spec);
        let mut tm = TongueMesh {
            mesh: HexMesh::default(),
            ns,
            nr,
            nw,
            flipped: false,
        };
        tm.mesh.nodes = Vec::with_capacity(ns * nr * nw);
        for i in 0..ns {
            for j in 0..nr {
                for k in 0..nw {
                    let s = i as f64 / (ns - 1) as f64;
                    let r = j as f64 / (nr - 1) as f64;
                    let w = -1.0 + 2.0 * k as f64 / (nw - 1) as f64;
                    tm.mesh.nodes.push(map.position_cm(s, r, w) * CM);
                }
            }
        }
        let corner = |tm: &TongueMesh, i: usize, j: usize, k: usize, flip: bool| -> [usize; 8] {
            let (k0, k1) = if flip { (k + 1, k) } else { (k, k + 1) };
            [
                tm.node(i, j, k0),
                tm.node(i + 1, j, k0),
                tm.node(i + 1, j + 1, k0),
                tm.node(i, j + 1, k0),
                tm.node(i, j, k1),
                tm.node(i + 1, j, k1),
                tm.node(i + 1, j + 1, k1),
                tm.node(i, j + 1, k1),
            ]
        };
        // Orientation from a mid element.
        let probe = corner(&tm, ns / 2, nr / 2, nw / 2, false);
        let xs: [Vector3<f64>; 8] = std::array::from_fn(|a| tm.mesh.nodes[probe[a]]);
        let flip = crate::fem::hex8::jacobian(&xs, [0.0; 3]).determinant() < 0.0;
        tm.flipped = flip;
        for i in 0..ns - 1 {
            for j in 0..nr - 1 {
                for k in 0..nw - 1 {
                    tm.mesh.hexes.push(corner(&tm, i, j, k, flip));
                }
            }
        }
        Ok(tm)
    }
}
