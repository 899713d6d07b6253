//! Rigid walls as solids: a closed midsagittal polygon swept laterally, optionally vaulted (the
//! palate falls toward the teeth: y − v(z), v = depth·(z/hw)²). A point inside the solid
//! penetrates by its distance to the nearest boundary point; because a node can enter the solid
//! only through its surface, the penetration — and so the contact force — never jumps.
use nalgebra::{Matrix3, Vector2, Vector3};

/// A rigid wall as a solid: a closed midsagittal polygon swept laterally, optionally vaulted.
#[derive(Debug, Clone)]
pub struct ContactSurface {
    /// Closed polygon in the body's rest frame (m); the last point connects to the first.
    pub pts: Vec<Vector2<f64>>,
    /// Lateral scale of the vault (m).
    pub half_width: f64,
    /// Vault depth at |z| = half_width (m); the wall keeps falling beyond it.
    pub vault: f64,
    lo: Vector2<f64>,
    hi: Vector2<f64>,
}

/// Signed distance (negative = penetrating), its gradient and Hessian at a point.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Signed distance, m (negative inside the solid).
    pub d: f64,
    /// Gradient of `d` with respect to the point.
    pub grad: Vector3<f64>,
    /// Hessian of `d` with respect to the point, 1/m.
    pub hess: Matrix3<f64>,
}

impl ContactSurface {
    /// The solid of the closed polygon `pts` (m) with vault `vault` (m) at `half_width` (m).
    pub fn new(pts: Vec<Vector2<f64>>, half_width: f64, vault: f64) -> ContactSurface {
        let mut lo = Vector2::repeat(f64::INFINITY);
        let mut hi = Vector2::repeat(f64::NEG_INFINITY);
        for p in &pts {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        ContactSurface {
            pts,
            half_width,
            vault,
            lo,
            hi,
        }
    }

    /// The vault offset v(z) and its derivatives.
    #[inline]
    fn vault_at(&self, z: f64) -> (f64, f64, f64) {
        if self.vault > 0.0 {
            let hw = self.half_width;
            let t = z / hw;
            (
                self.vault * t * t,
                2.0 * self.vault * t / hw,
                2.0 * self.vault / (hw * hw),
            )
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// Cheap rejection (bounding box of the polygon in the vaulted frame).
    #[inline]
    pub fn near(&self, p: &Vector3<f64>) -> bool {
        let y = p.y + self.vault_at(p.z).0;
        p.x >= self.lo.x && p.x <= self.hi.x && y >= self.lo.y && y <= self.hi.y
    }

    fn inside(&self, q: &Vector2<f64>) -> bool {
        let n = self.pts.len();
        let mut c = false;
        for i in 0..n {
            let (a, b) = (self.pts[i], self.pts[(i + 1) % n]);
            if (a.y > q.y) != (b.y > q.y) {
                let x = a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if q.x < x {
                    c = !c;
                }
            }
        }
        c
    }

    /// Signed distance of p to the wall's boundary in the vaulted frame (m; negative inside),
    /// the measure [`ContactSurface::query`] uses for a penetration, extended to the free side.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        let q = Vector2::new(p.x, p.y + self.vault_at(p.z).0);
        let n = self.pts.len();
        let mut dist = f64::INFINITY;
        for i in 0..n {
            let (a, b) = (self.pts[i], self.pts[(i + 1) % n]);
            let e = b - a;
            let len2 = e.norm_squared();
            let t = if len2 > 0.0 {
                ((q - a).dot(&e) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            dist = dist.min((q - a - e * t).norm());
        }
        if self.inside(&q) {
            -dist
        } else {
            dist
        }
    }

    /// Whether p lies inside the wall or within `gap` (m) of it ([`Self::signed_distance`]);
    /// a point farther than `gap` from the bounding box is rejected without the polygon walk.
    pub fn is_within(&self, p: &Vector3<f64>, gap: f64) -> bool {
        let q = Vector2::new(p.x, p.y + self.vault_at(p.z).0);
        let off_box = (self.lo - q).sup(&(q - self.hi)).sup(&Vector2::zeros());
        off_box.norm() <= gap && self.signed_distance(p) <= gap
    }

    /// The penetration of p, if it lies inside the wall.
    pub fn query(&self, p: &Vector3<f64>) -> Option<Hit> {
        if !self.near(p) {
            return None;
        }
        let (v, dv, ddv) = self.vault_at(p.z);
        let q = Vector2::new(p.x, p.y + v);
        if !self.inside(&q) {
            return None;
        }
        // Nearest boundary point.
        let n = self.pts.len();
        let mut best = (f64::INFINITY, Vector2::zeros(), false);
        for i in 0..n {
            let (a, b) = (self.pts[i], self.pts[(i + 1) % n]);
            let e = b - a;
            let len2 = e.norm_squared();
            if len2 == 0.0 {
                continue;
            }
            let t = ((q - a).dot(&e) / len2).clamp(0.0, 1.0);
            let c = a + e * t;
            let dist = (q - c).norm();
            if dist < best.0 {
                best = (dist, c, t > 0.0 && t < 1.0);
            }
        }
        let (dist, c, on_edge) = best;
        if !(dist > 1e-15) {
            return None;
        }
        // d = −|q − c|; ∇d = (c − q)/|q − c| (outward); on an edge the distance is linear in q
        // (zero Hessian), at a vertex ∇²d = −(I − uuᵀ)/dist.
        let u = (c - q) / dist;
        let mut h2 = Matrix3::zeros();
        if !on_edge {
            h2[(0, 0)] = -(1.0 - u.x * u.x) / dist;
            h2[(0, 1)] = u.x * u.y / dist;
            h2[(1, 0)] = u.x * u.y / dist;
            h2[(1, 1)] = -(1.0 - u.y * u.y) / dist;
        }
        let grad = Vector3::new(u.x, u.y, u.y * dv);
        let j = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, dv, 0.0, 0.0, 0.0);
        let mut hess = j.transpose() * h2 * j;
        hess[(2, 2)] += u.y * ddv;
        Some(Hit {
            d: -dist,
            grad,
            hess,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> ContactSurface {
        // The solid below y = 0 (a floor), 2 m wide and 1 m deep.
        let pts = vec![
            Vector2::new(-1.0, 0.0),
            Vector2::new(-1.0, -1.0),
            Vector2::new(1.0, -1.0),
            Vector2::new(1.0, 0.0),
        ];
        ContactSurface::new(pts, 1.0, 0.0)
    }

    #[test]
    fn signed_distance_agrees_with_the_penetration_and_extends_outside() {
        let s = square();
        let inside = Vector3::new(0.2, -0.03, 0.1);
        let d = s.signed_distance(&inside);
        assert!((d - s.query(&inside).unwrap().d).abs() < 1e-15);
        assert!((s.signed_distance(&Vector3::new(0.0, 0.05, 0.0)) - 0.05).abs() < 1e-15);
        assert!((s.signed_distance(&Vector3::new(1.3, 0.4, 0.0)) - 0.5).abs() < 1e-12);
        assert!(s.is_within(&inside, 0.0) && s.is_within(&Vector3::new(0.0, 0.05, 0.0), 0.06));
        assert!(!s.is_within(&Vector3::new(1.3, 0.4, 0.0), 0.49));
    }

    #[test]
    fn floor_distance_and_sign() {
        let s = square();
        assert!(
            s.query(&Vector3::new(0.0, 0.05, 0.0)).is_none(),
            "free side"
        );
        let h = s.query(&Vector3::new(0.0, -0.02, 0.3)).unwrap();
        assert!((h.d + 0.02).abs() < 1e-15);
        assert!((h.grad - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let pts = vec![
            Vector2::new(0.02, 0.0),
            Vector2::new(0.0, 0.005),
            Vector2::new(-0.03, 0.006),
            Vector2::new(-0.03, 0.03),
            Vector2::new(0.02, 0.03),
        ];
        let s = ContactSurface::new(pts, 0.02, 0.01);
        for p in [
            Vector3::new(-0.01, 0.008, 0.008),
            Vector3::new(0.001, 0.009, -0.005),
            Vector3::new(0.01, 0.006, 0.003),
            Vector3::new(0.0001, 0.0057, 0.0),
        ] {
            let h = s.query(&p).expect("penetrating");
            let eps = 1e-7;
            for c in 0..3 {
                let mut pp = p;
                pp[c] += eps;
                let mut pm = p;
                pm[c] -= eps;
                let (hp, hm) = (s.query(&pp).unwrap(), s.query(&pm).unwrap());
                assert!(
                    ((hp.d - hm.d) / (2.0 * eps) - h.grad[c]).abs() < 1e-6,
                    "grad {c}"
                );
                let dg = (hp.grad - hm.grad) / (2.0 * eps);
                for r in 0..3 {
                    assert!(
                        (dg[r] - h.hess[(r, c)]).abs() < 1e-3 * (1.0 + h.hess[(r, c)].abs()),
                        "H[{r},{c}]"
                    );
                }
            }
        }
    }
}
