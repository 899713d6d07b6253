#![warn(missing_docs)]
//! Points of the mechanical system and how they map to generalized coordinates q.
//!
//! Every force-carrying point is a mesh node or a point on a body. Free nodes own three
//! coordinates; nodes and muscle points on the jaw follow its hinge angle θ (one DOF, thesis
//! §2.3); points on the hyoid follow its translation (three DOF); fixed points do not move.
use nalgebra::Vector3;

/// How a point follows the generalized coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointKind {
    /// A free node: coordinates q[dof..dof+3].
    Free {
        /// First of the node's three coordinates (x, y, z, in m).
        dof: usize,
    },
    /// Rigidly on the jaw, rotating about the hinge.
    Jaw,
    /// Rigidly on the hyoid, translating with it.
    Hyoid,
    /// Fixed to the skull or the world.
    Fixed,
}

/// The jaw hinge: condylar axis through `centre`, parallel to z; θ > 0 opens the mouth
/// (rotation about −z, which carries the incisor down and back).
#[derive(Debug, Clone, Copy)]
pub struct Hinge {
    /// A point on the hinge axis (m).
    pub centre: Vector3<f64>,
}

impl Hinge {
    /// Position of a jaw point with rest position `x0` at angle θ.
    #[inline]
    pub fn place(&self, x0: &Vector3<f64>, theta: f64) -> Vector3<f64> {
        let (s, c) = theta.sin_cos();
        let r = x0 - self.centre;
        self.centre + Vector3::new(c * r.x + s * r.y, -s * r.x + c * r.y, r.z)
    }
    /// ∂x/∂θ at current position x: (r_y, −r_x, 0).
    #[inline]
    pub fn tangent(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let r = x - self.centre;
        Vector3::new(r.y, -r.x, 0.0)
    }
    /// ∂²x/∂θ² = −(r_x, r_y, 0).
    #[inline]
    pub fn curvature(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let r = x - self.centre;
        Vector3::new(-r.x, -r.y, 0.0)
    }
}

/// Where the generalized coordinates live.
#[derive(Debug, Clone)]
pub struct DofLayout {
    /// Number of generalized coordinates.
    pub n_dofs: usize,
    /// Index of θ, if the jaw is a body of this system.
    pub jaw: Option<usize>,
    /// First of the three hyoid translation coordinates.
    pub hyoid: Option<usize>,
}

/// All points: rest positions, kinds, lumped masses (kg).
#[derive(Debug, Clone)]
pub struct Points {
    /// Rest position of each point (m).
    pub rest: Vec<Vector3<f64>>,
    /// How each point follows q.
    pub kind: Vec<PointKind>,
    /// Lumped mass of each point (kg).
    pub mass: Vec<f64>,
    /// The jaw hinge the jaw points rotate about.
    pub hinge: Hinge,
    /// Where the generalized coordinates live.
    pub layout: DofLayout,
}

/// One column of a point's Jacobian ∂x_p/∂q: the coordinate it feeds and which basis it uses
/// (0..3 a unit vector, 3 the jaw tangent).
#[derive(Debug, Clone, Copy)]
pub struct Col {
    /// The generalized coordinate the column belongs to.
    pub dof: usize,
    /// Its basis: 0..3 a unit vector along x, y or z; `JAW_COMP` the jaw tangent.
    pub comp: u8,
}

/// `Col::comp` of a jaw-tangent column (∂x/∂θ).
pub const JAW_COMP: u8 = 3;

impl Points {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.rest.len()
    }
    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.rest.is_empty()
    }

    /// The Jacobian columns of point p.
    pub fn cols(&self, p: usize) -> Vec<Col> {
        match self.kind[p] {
            PointKind::Free { dof } => (0..3)
                .map(|c| Col {
                    dof: dof + c,
                    comp: c as u8,
                })
                .collect(),
            PointKind::Hyoid => {
                let h = self.layout.hyoid.expect("hyoid point without hyoid DOF");
                (0..3)
                    .map(|c| Col {
                        dof: h + c,
                        comp: c as u8,
                    })
                    .collect()
            }
            PointKind::Jaw => vec![Col {
                dof: self.layout.jaw.expect("jaw point without jaw DOF"),
                comp: JAW_COMP,
            }],
            PointKind::Fixed => vec![],
        }
    }

    /// Current positions from generalized coordinates.
    pub fn positions(&self, q: &[f64], out: &mut Vec<Vector3<f64>>) {
        out.resize(self.rest.len(), Vector3::zeros());
        let theta = self.layout.jaw.map(|j| q[j]).unwrap_or(0.0);
        let hy = self
            .layout
            .hyoid
            .map(|h| Vector3::new(q[h], q[h + 1], q[h + 2]));
        for (p, x) in out.iter_mut().enumerate() {
            *x = match self.kind[p] {
                PointKind::Free { dof } => Vector3::new(q[dof], q[dof + 1], q[dof + 2]),
                PointKind::Jaw => self.hinge.place(&self.rest[p], theta),
                PointKind::Hyoid => self.rest[p] + hy.unwrap_or_else(Vector3::zeros),
                PointKind::Fixed => self.rest[p],
            };
        }
    }

    /// Generalized coordinates of the rest configuration.
    pub fn rest_q(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.layout.n_dofs];
        for (p, k) in self.kind.iter().enumerate() {
            if let PointKind::Free { dof } = k {
                for c in 0..3 {
                    q[dof + c] = self.rest[p][c];
                }
            }
        }
        q
    }

    /// Diagonal generalized mass: lumped point masses mapped through ∂x/∂q (exact for a hinge
    /// and a translating body: no velocity-product terms arise).
    pub fn generalized_mass(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.layout.n_dofs];
        for p in 0..self.len() {
            let mp = self.mass[p];
            if mp == 0.0 {
                continue;
            }
            for c in self.cols(p) {
                m[c.dof] += if c.comp == JAW_COMP {
                    mp * self.hinge.tangent(&self.rest[p]).norm_squared()
                } else {
                    mp
                };
            }
        }
        m
    }
}
