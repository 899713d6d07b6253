//! PCA of the 24-D posture (thesis §4.1.1, Eq. 4.1–4.3): covariance matrix, its eigenpairs
//! sorted by variance, projection to the first K components and back.
//!
//! Vector order is the thesis's `Pos = [TX1..TX11, JX, TY1..TY11, JY]` (all x, then all y) —
//! `Posture::to_vec` interleaves instead; everything in `posture::{corpus, pca, fits, workspace,
//! model_file}` uses the thesis order via `to_pca_vector`.
use crate::error::{GlossaError, Result};
use crate::posture::{Posture, N_POINTS};
use nalgebra::{DMatrix, SymmetricEigen};

/// Length of a posture vector: x then y of each point (thesis order).
pub const DIM: usize = 2 * N_POINTS;

/// Posture → thesis-ordered 24-vector (cm).
pub fn to_pca_vector(p: &Posture) -> [f64; DIM] {
    std::array::from_fn(|k| {
        if k < N_POINTS {
            p.0[k][0]
        } else {
            p.0[k - N_POINTS][1]
        }
    })
}

/// Thesis-ordered 24-vector → posture.
pub fn from_pca_vector(v: &[f64; DIM]) -> Posture {
    Posture(std::array::from_fn(|i| [v[i], v[i + N_POINTS]]))
}

/// Principal components of a set of posture vectors (thesis §4.1.2).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pca {
    /// Mean posture vector (cm).
    pub mean: Vec<f64>,
    /// Unit eigenvectors, largest variance first; each has its largest-|.| entry positive so the
    /// basis is reproducible.
    pub components: Vec<Vec<f64>>,
    /// Eigenvalues (cm²), descending; tiny negative round-off is clamped to 0.
    pub variances: Vec<f64>,
}

impl Pca {
    /// Covariance (denominator n − 1, Eq. 4.1) eigen-decomposition (Eq. 4.2–4.3).
    pub fn fit(data: &[[f64; DIM]]) -> Result<Pca> {
        if data.len() < 2 {
            return Err(GlossaError::Invalid(format!(
                "PCA needs at least 2 converged postures, got {}",
                data.len()
            )));
        }
        let n = data.len() as f64;
        let mut mean = [0.0; DIM];
        for v in data {
            for k in 0..DIM {
                mean[k] += v[k] / n;
            }
        }
        let mut c = DMatrix::<f64>::zeros(DIM, DIM);
        for v in data {
            for i in 0..DIM {
                let di = v[i] - mean[i];
                for j in 0..=i {
                    c[(i, j)] += di * (v[j] - mean[j]);
                }
            }
        }
        for i in 0..DIM {
            for j in 0..=i {
                c[(i, j)] /= n - 1.0;
                c[(j, i)] = c[(i, j)];
            }
        }
        let eig = SymmetricEigen::new(c);
        let mut order: Vec<usize> = (0..DIM).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let components = order
            .iter()
            .map(|&k| {
                let mut v: Vec<f64> = eig.eigenvectors.column(k).iter().copied().collect();
                let big = v
                    .iter()
                    .fold(0.0f64, |m, x| if x.abs() > m.abs() { *x } else { m });
                if big < 0.0 {
                    v.iter_mut().for_each(|x| *x = -*x);
                }
                v
            })
            .collect();
        let variances = order.iter().map(|&k| eig.eigenvalues[k].max(0.0)).collect();
        Ok(Pca {
            mean: mean.to_vec(),
            components,
            variances,
        })
    }

    /// Fraction of the total variance of each component, largest first (sums to 1).
    pub fn explained_ratio(&self) -> Vec<f64> {
        let t: f64 = self.variances.iter().sum();
        self.variances
            .iter()
            .map(|v| if t > 0.0 { v / t } else { 0.0 })
            .collect()
    }

    /// Coordinates on the first `k` components of a thesis-ordered vector.
    pub fn project_vec(&self, v: &[f64; DIM], k: usize) -> Vec<f64> {
        self.components[..k]
            .iter()
            .map(|c| (0..DIM).map(|i| c[i] * (v[i] - self.mean[i])).sum())
            .collect()
    }

    /// Vector from coordinates on the first `coords.len()` components.
    pub fn reconstruct_vec(&self, coords: &[f64]) -> [f64; DIM] {
        let mut v: [f64; DIM] = std::array::from_fn(|i| self.mean[i]);
        for (c, a) in self.components.iter().zip(coords) {
            for i in 0..DIM {
                v[i] += a * c[i];
            }
        }
        v
    }

    /// Mean, sd and max over `data` of the Eq. 4.5 distance between each posture and its
    /// reconstruction from `k` components (thesis: 6 components, mean 0.039 cm, sd 0.024).
    pub fn reconstruction_error(&self, data: &[[f64; DIM]], k: usize) -> ErrorStats {
        let d: Vec<f64> = data
            .iter()
            .map(|v| {
                let r = self.reconstruct_vec(&self.project_vec(v, k));
                from_pca_vector(v).distance(&from_pca_vector(&r))
            })
            .collect();
        ErrorStats::of(&d)
    }
}

/// Summary of a set of distances.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorStats {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1).
    pub sd: f64,
    /// Largest value.
    pub max: f64,
}

impl ErrorStats {
    /// Mean, sample sd (n − 1) and max of `d`.
    pub fn of(d: &[f64]) -> ErrorStats {
        let n = d.len().max(1) as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        ErrorStats {
            mean,
            sd: var.sqrt(),
            max: d.iter().copied().fold(0.0, f64::max),
        }
    }
}
