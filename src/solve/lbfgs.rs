#![warn(missing_docs)]
//! Limited-memory BFGS corrections on top of a factorised tangent (Nocedal & Wright 2006,
//! Alg. 7.4, with H₀ = K₀⁻¹ as in Liu, Bouaziz & Kavan 2017): a stale factorisation plus the last
//! few secant pairs approximates the current inverse tangent, so Newton can keep one
//! factorisation for many iterations instead of refactoring whenever the residual contracts
//! slowly.

/// The last `memory` secant pairs (s = q₊ − q, y = g₊ − g with g = −Q the energy gradient).
pub struct Lbfgs {
    memory: usize,
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    /// Index of the oldest pair in the ring; `len` pairs are stored.
    head: usize,
    len: usize,
}

impl Lbfgs {
    /// An empty history of at most `memory` pairs for `n` coordinates.
    pub fn new(n: usize, memory: usize) -> Lbfgs {
        Lbfgs {
            memory,
            s: vec![vec![0.0; n]; memory],
            y: vec![vec![0.0; n]; memory],
            rho: vec![0.0; memory],
            alpha: vec![0.0; memory],
            head: 0,
            len: 0,
        }
    }

    /// Forgets every stored pair.
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// The most pairs kept.
    pub fn memory(&self) -> usize {
        self.memory
    }

    /// Pairs stored now.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no pair is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Store the pair from q₀ → q₁ with forces Q₀ → Q₁ (y = Q₀ − Q₁). A pair without positive
    /// curvature (sᵀy ≤ 1e-12 |s||y|: the energy is not convex along s) is skipped, which keeps
    /// the update positive definite (N&W §6.1). Returns whether it was stored.
    pub fn push(&mut self, q0: &[f64], q1: &[f64], f0: &[f64], f1: &[f64]) -> bool {
        if self.memory == 0 {
            return false;
        }
        let slot = (self.head + self.len) % self.memory;
        let (mut sy, mut ss, mut yy) = (0.0, 0.0, 0.0);
        {
            let (s, y) = (&mut self.s[slot], &mut self.y[slot]);
            for i in 0..q0.len() {
                s[i] = q1[i] - q0[i];
                y[i] = f0[i] - f1[i];
                sy += s[i] * y[i];
                ss += s[i] * s[i];
                yy += y[i] * y[i];
            }
        }
        if !(sy > 1e-12 * (ss * yy).sqrt()) || !sy.is_finite() {
            return false;
        }
        self.rho[slot] = 1.0 / sy;
        if self.len < self.memory {
            self.len += 1;
        } else {
            self.head = (self.head + 1) % self.memory;
        }
        true
    }

    /// v ← H v by the two-loop recursion, with `h0` applying H₀ in place (a triangular solve).
    pub fn apply(&mut self, v: &mut [f64], mut h0: impl FnMut(&mut [f64])) {
        let m = self.memory.max(1);
        for k in (0..self.len).rev() {
            let i = (self.head + k) % m;
            let a = self.rho[i] * dot(&self.s[i], v);
            self.alpha[i] = a;
            for (vj, yj) in v.iter_mut().zip(&self.y[i]) {
                *vj -= a * yj;
            }
        }
        h0(v);
        for k in 0..self.len {
            let i = (self.head + k) % m;
            let b = self.rho[i] * dot(&self.y[i], v);
            let c = self.alpha[i] - b;
            for (vj, sj) in v.iter_mut().zip(&self.s[i]) {
                *vj += c * sj;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a quadratic with H₀ = I the updated inverse satisfies the secant condition H y = s for
    /// the newest pair (N&W Eq. 6.17).
    #[test]
    fn secant_condition_on_a_quadratic() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let grad = |x: &[f64]| -> Vec<f64> {
            (0..3)
                .map(|i| -(0..3).map(|j| a[i][j] * x[j]).sum::<f64>())
                .collect()
        };
        let mut l = Lbfgs::new(3, 3);
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 1.0, 1.0],
        ];
        for w in pts.windows(2) {
            assert!(l.push(&w[0], &w[1], &grad(&w[0]), &grad(&w[1])));
        }
        // Newest pair: H y = s.
        let (s, f0, f1) = ([0.0, 0.0, 1.0], grad(&pts[2]), grad(&pts[3]));
        let mut y: Vec<f64> = (0..3).map(|i| f0[i] - f1[i]).collect();
        l.apply(&mut y, |_| {});
        for i in 0..3 {
            assert!((y[i] - s[i]).abs() < 1e-12, "{y:?}");
        }
    }

    /// Steps along A-conjugate directions (coordinate axes of a diagonal A): after n pairs the
    /// two-loop recursion with H₀ = I applies A⁻¹ exactly (N&W Thm 6.4, quadratic termination).
    #[test]
    fn conjugate_pairs_reproduce_the_inverse() {
        let a = [4.0, 0.5, 2.0];
        let force = |x: &[f64]| -> Vec<f64> { (0..3).map(|i| -a[i] * x[i]).collect() };
        let mut l = Lbfgs::new(3, 3);
        let pts = [
            [0.3, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 2.0, 0.0],
            [1.0, 2.0, -1.0],
        ];
        for w in pts.windows(2) {
            assert!(l.push(&w[0], &w[1], &force(&w[0]), &force(&w[1])));
        }
        let mut e = vec![1.0, -2.0, 0.5];
        l.apply(&mut e, |_| {});
        for i in 0..3 {
            let want = [1.0, -2.0, 0.5][i] / a[i];
            assert!((e[i] - want).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn a_pair_without_positive_curvature_is_skipped() {
        let mut l = Lbfgs::new(2, 4);
        // Force grows along the step (negative curvature): sᵀy < 0.
        assert!(!l.push(&[0.0, 0.0], &[1.0, 0.0], &[0.0, 0.0], &[1.0, 0.0]));
        assert!(l.is_empty());
    }
}
