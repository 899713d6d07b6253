//! The articulatory target generator of thesis Fig. 3.1's motor plan, learned from the corpus:
//! formants → a 6-D PCA posture target and a lip tube, the auditory loop's first
//! guess; and the local sensitivity of the formants to that target, its first model of how a
//! target change sounds.
//!
//! Memory-based: the table is the vowel-space samples (`control::vowel_space`: corpus patterns
//! solved with contact, each under several lip tubes), each stored as (PCA coordinates of its
//! posture, ln lip area, lip length) → ln F1–F3. The guess is the inverse-distance mean of the
//! [`NEIGHBOURS`] entries nearest the target in log-Hz over the given formants; the sensitivity
//! is a ridge regression of ln F on the 8 target parameters over the [`LOCAL`] entries nearest
//! a point in standardised target space. Nearest neighbours rather than a network: the map from
//! formants to posture is many-to-one (Atal et al. 1978), and the mean of near neighbours stays
//! among postures the model made, where a fitted inverse would average distant solutions.
use super::vowel_space::Sample;
use crate::acoustics::auditory::FormantTarget;
use crate::acoustics::LipTube;
use crate::error::{GlossaError, Result};
use crate::posture::model_file::{PostureModel, K};
use crate::posture::pca::from_pca_vector;
use nalgebra::{DMatrix, DVector};

/// Target parameters: the K PCA coordinates, ln(lip area / cm²), lip length (cm).
pub const NP: usize = K + 2;
/// Entries averaged by a guess.
pub const NEIGHBOURS: usize = 8;
/// Entries of a local sensitivity fit.
pub const LOCAL: usize = 80;
/// Fewest usable samples a generator is built from.
pub const MIN_ENTRIES: usize = 2 * LOCAL;

#[derive(Debug, Clone)]
struct Entry {
    z: [f64; NP],
    lnf: [f64; 3],
}

/// The generator: the table and the spread of each target parameter over it.
#[derive(Debug, Clone)]
pub struct TargetGenerator {
    entries: Vec<Entry>,
    scale: [f64; NP],
    lo: [f64; NP],
    hi: [f64; NP],
}

/// A first guess.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Guess {
    /// The 6-D PCA coordinates of the guessed posture target.
    pub coords: [f64; K],
    /// The guessed lip tube (cm², cm).
    pub lips: LipTube,
    /// Log-Hz RMS distance of the nearest table entry from the target (0: the table has it).
    pub nearest_log_rms: f64,
}

/// Target parameters of a PCA point and a lip tube.
pub fn params(coords: &[f64; K], lips: &LipTube) -> [f64; NP] {
    std::array::from_fn(|k| match k {
        k if k < K => coords[k],
        k if k == K => lips.area_cm2.ln(),
        _ => lips.length_cm,
    })
}

/// The PCA point and lip tube of target parameters `z`.
pub fn split(z: &[f64; NP]) -> ([f64; K], LipTube) {
    (
        std::array::from_fn(|k| z[k]),
        LipTube {
            area_cm2: z[K].exp(),
            length_cm: z[K + 1],
        },
    )
}

impl TargetGenerator {
    /// From vowel-space samples, projected into `pm`'s PCA basis (samples without F3 skipped).
    pub fn new(samples: &[Sample], pm: &PostureModel) -> Result<TargetGenerator> {
        let entries: Vec<Entry> = samples
            .iter()
            .filter(|s| s.usable())
            .map(|s| Entry {
                z: params(&pm.project(&from_pca_vector(&s.posture)), &s.lips),
                lnf: std::array::from_fn(|k| s.formants_hz[k].ln()),
            })
            .collect();
        if entries.len() < MIN_ENTRIES {
            return Err(GlossaError::Invalid(format!(
                "target generator: {} usable samples, need {MIN_ENTRIES}",
                entries.len()
            )));
        }
        let n = entries.len() as f64;
        let mut lo = [f64::INFINITY; NP];
        let mut hi = [f64::NEG_INFINITY; NP];
        let mut scale = [0.0; NP];
        for k in 0..NP {
            let mean = entries.iter().map(|e| e.z[k]).sum::<f64>() / n;
            let var = entries.iter().map(|e| (e.z[k] - mean).powi(2)).sum::<f64>() / n;
            scale[k] = var.sqrt().max(1e-9);
            for e in &entries {
                lo[k] = lo[k].min(e.z[k]);
                hi[k] = hi[k].max(e.z[k]);
            }
        }
        Ok(TargetGenerator {
            entries,
            scale,
            lo,
            hi,
        })
    }

    /// Entries in the table.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the table is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Standard deviation of each target parameter over the table (the loop's step scale).
    pub fn scale(&self) -> [f64; NP] {
        self.scale
    }

    /// The range of each target parameter over the table (the loop keeps targets inside it).
    pub fn bounds(&self) -> ([f64; NP], [f64; NP]) {
        (self.lo, self.hi)
    }

    /// Indices of the `n` entries smallest by `dist`, nearest first.
    fn nearest(&self, n: usize, dist: impl Fn(&Entry) -> f64) -> Vec<(usize, f64)> {
        let mut d: Vec<(usize, f64)> = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| (i, dist(e)))
            .collect();
        let n = n.min(d.len());
        d.select_nth_unstable_by(n - 1, |a, b| a.1.total_cmp(&b.1));
        d.truncate(n);
        d.sort_by(|a, b| a.1.total_cmp(&b.1));
        d
    }

    /// The first guess for `target`.
    pub fn guess(&self, target: &FormantTarget) -> Guess {
        let lt: Vec<f64> = target.hz.iter().map(|f| f.ln()).collect();
        let near = self.nearest(NEIGHBOURS, |e| {
            let s: f64 = lt.iter().zip(&e.lnf).map(|(t, f)| (f - t).powi(2)).sum();
            (s / lt.len() as f64).sqrt()
        });
        let w: Vec<f64> = near.iter().map(|(_, d)| 1.0 / (d + 1e-3)).collect();
        let wsum: f64 = w.iter().sum();
        let z: [f64; NP] = std::array::from_fn(|k| {
            near.iter()
                .zip(&w)
                .map(|((i, _), w)| w * self.entries[*i].z[k])
                .sum::<f64>()
                / wsum
        });
        let (coords, lips) = split(&z);
        Guess {
            coords,
            lips,
            nearest_log_rms: near[0].1,
        }
    }

    /// ∂ ln F_i / ∂ z_k near `z` (rows F1–F3): ridge regression over the nearest entries.
    pub fn sensitivity(&self, z: &[f64; NP]) -> [[f64; NP]; 3] {
        let near = self.nearest(LOCAL, |e| {
            (0..NP)
                .map(|k| ((e.z[k] - z[k]) / self.scale[k]).powi(2))
                .sum::<f64>()
        });
        let n = near.len();
        // Columns: 1, then the standardised offsets; ridge 1e-2 on the slopes only.
        let x = DMatrix::from_fn(n, NP + 1, |r, c| {
            if c == 0 {
                1.0
            } else {
                (self.entries[near[r].0].z[c - 1] - z[c - 1]) / self.scale[c - 1]
            }
        });
        let mut xtx = x.transpose() * &x;
        for c in 1..=NP {
            xtx[(c, c)] += 1e-2 * n as f64;
        }
        let Some(chol) = xtx.cholesky() else {
            return [[0.0; NP]; 3];
        };
        std::array::from_fn(|i| {
            let y = DVector::from_fn(n, |r, _| self.entries[near[r].0].lnf[i]);
            let b = chol.solve(&(x.transpose() * y));
            std::array::from_fn(|k| b[k + 1] / self.scale[k])
        })
    }
}
