//! Rigid contact surfaces as the speaker describes them: a midsagittal polyline swept laterally,
//! optionally vaulted (the palate's height falls toward the teeth: y − v(z), v = depth·(z/hw)²).
//! The free side (air) is to the left of the polyline's direction of travel.
use nalgebra::{Matrix3, Vector2, Vector3};

#[derive(Debug, Clone)]
pub struct ContactSurface {
    /// Polyline in the body's rest frame (m), free side on the left.
    pub pts: Vec<Vector2<f64>>,
    /// Lateral scale of the vault (m): the wall is lowered by vault·(z/half_width)², and keeps
    /// falling beyond it (the palate runs down into the teeth), so the wall has no lateral edge
    /// where a penetrating node could suddenly lose or gain its force.
    pub half_width: f64,
    /// Vault depth at |z| = half_width (m).
    pub vault: f64,
    /// How far behind the surface a point still counts as penetrating (m).
    pub band: f64,
    lo: Vector2<f64>,
    hi: Vector2<f64>,
}

/// Signed distance (negative = penetrating), its gradient and Hessian at a point.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    pub d: f64,
    pub grad: Vector3<f64>,
    pub hess: Matrix3<f64>,
}

impl ContactSurface {
    pub fn new(pts: Vec<Vector2<f64>>, half_width: f64, vault: f64, band: f64) -> ContactSurface {
        let mut lo = Vector2::repeat(f64::INFINITY);
        let mut hi = Vector2::repeat(f64::NEG_INFINITY);
        for p in &pts {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // The vault can lower the wall by more than `vault` laterally; the band covers the rest.
        let m = band + 4.0 * vault;
        ContactSurface {
            pts,
            half_width,
            vault,
            band,
            lo: lo - Vector2::repeat(m),
            hi: hi + Vector2::repeat(m),
        }
    }

    /// Cheap rejection before the exact query.
    #[inline]
    pub fn near(&self, p: &Vector3<f64>) -> bool {
        p.x >= self.lo.x && p.x <= self.hi.x && p.y >= self.lo.y && p.y <= self.hi.y
    }

    /// The penetration of p, if any (d < 0 within the band).
    pub fn query(&self, p: &Vector3<f64>) -> Option<Hit> {
        if !self.near(p) {
            return None;
        }
        let hw = self.half_width;
        let (v, dv, ddv) = if self.vault > 0.0 {
            let t = p.z / hw;
            (
                self.vault * t * t,
                2.0 * self.vault * t / hw,
                2.0 * self.vault / (hw * hw),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        let q = Vector2::new(p.x, p.y + v);
        if q.y < self.lo.y || q.y > self.hi.y {
            return None;
        }
        // Closest feature of the polyline.
        let mut best: Option<(f64, f64, Vector2<f64>, Matrix3<f64>)> = None; // (|dist|, d, grad2, hess2)
        let n = self.pts.len();
        for i in 0..n - 1 {
            let (a, b) = (self.pts[i], self.pts[i + 1]);
            let e = b - a;
            let len2 = e.norm_squared();
            if len2 == 0.0 {
                continue;
            }
            let t = (q - a).dot(&e) / len2;
            let normal = Vector2::new(-e.y, e.x) / len2.sqrt();
            let (dist, d, g, h) = if (0.0..=1.0).contains(&t) {
                let d = normal.dot(&(q - a));
                (d.abs(), d, normal, Matrix3::zeros())
            } else if (t < 0.0 && i == 0) || (t > 1.0 && i == n - 2) {
                // Beyond an open end of the wall: no contact (a signed distance there would jump).
                continue;
            } else {
                // Vertex region: distance to the shared vertex, signed by the side of the segment.
                let c = if t < 0.0 { a } else { b };
                let r = q - c;
                let rn = r.norm();
                if rn < 1e-15 {
                    continue;
                }
                let s = if normal.dot(&r) >= 0.0 { 1.0 } else { -1.0 };
                let u = r / rn;
                let mut h = Matrix3::zeros();
                h[(0, 0)] = (1.0 - u.x * u.x) / rn;
                h[(0, 1)] = -u.x * u.y / rn;
                h[(1, 0)] = -u.x * u.y / rn;
                h[(1, 1)] = (1.0 - u.y * u.y) / rn;
                (rn, s * rn, s * u, s * h)
            };
            if best.as_ref().is_none_or(|b| dist < b.0) {
                best = Some((dist, d, g, h));
            }
        }
        let (_, d, g2, h2) = best?;
        if d >= 0.0 || d < -self.band {
            return None;
        }
        // Chain rule through (x, y + v(z)).
        let grad = Vector3::new(g2.x, g2.y, g2.y * dv);
        let j = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, dv, 0.0, 0.0, 0.0);
        let mut hess = j.transpose() * h2 * j;
        hess[(2, 2)] += g2.y * ddv;
        Some(Hit { d, grad, hess })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_distance_and_sign() {
        // Floor y = 0 traversed in −x: free side (left) is −y?  Left of (−1, 0) is (0, −1).
        let s = ContactSurface::new(
            vec![Vector2::new(1.0, 0.0), Vector2::new(-1.0, 0.0)],
            1.0,
            0.0,
            0.1,
        );
        assert!(
            s.query(&Vector3::new(0.0, -0.05, 0.0)).is_none(),
            "free side"
        );
        let h = s.query(&Vector3::new(0.0, 0.02, 0.0)).unwrap();
        assert!((h.d + 0.02).abs() < 1e-15);
        assert!((h.grad - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let s = ContactSurface::new(
            vec![
                Vector2::new(0.02, 0.0),
                Vector2::new(0.0, 0.005),
                Vector2::new(-0.03, 0.006),
            ],
            0.02,
            0.01,
            0.02,
        );
        for p in [
            Vector3::new(-0.01, 0.0064, 0.008),
            Vector3::new(0.001, 0.0046, -0.005),
            Vector3::new(0.01, 0.0035, 0.003),
        ] {
            let h = s.query(&p).expect("penetrating");
            let eps = 1e-7;
            for c in 0..3 {
                let mut pp = p;
                pp[c] += eps;
                let mut pm = p;
                pm[c] -= eps;
                let (hp, hm) = (s.query(&pp).unwrap(), s.query(&pm).unwrap());
                assert!(((hp.d - hm.d) / (2.0 * eps) - h.grad[c]).abs() < 1e-6);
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
