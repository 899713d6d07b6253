//! The articulatory posture (thesis §3.5, Fig. 3.6): 11 midsagittal tongue points from tip to
//! root and the lower incisor — 24 numbers in cm — and the distance D of Eq. 4.5.
#![warn(missing_docs)]
use nalgebra::Vector3;

pub mod corpus;
pub mod fits;
pub mod model_file;
pub mod pca;
pub mod workspace;

/// Points of a posture: 11 tongue points tip → root, then the lower incisor.
pub const N_POINTS: usize = 12;

/// A posture: (x, y) of each of the [`N_POINTS`] points, cm, midsagittal (thesis Fig. 3.6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Posture(pub [[f64; 2]; N_POINTS]);

impl Posture {
    /// Read the posture from point positions (m) at the given point indices.
    pub fn from_points(x: &[Vector3<f64>], idx: &[usize; N_POINTS]) -> Posture {
        Posture(std::array::from_fn(|i| {
            [x[idx[i]].x * 100.0, x[idx[i]].y * 100.0]
        }))
    }
    /// Mean Euclidean distance between corresponding points, cm (Eq. 4.5).
    pub fn distance(&self, other: &Posture) -> f64 {
        self.0
            .iter()
            .zip(other.0.iter())
            .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
            .sum::<f64>()
            / N_POINTS as f64
    }
    /// Largest single-point distance, cm.
    pub fn max_distance(&self, other: &Posture) -> f64 {
        self.0
            .iter()
            .zip(other.0.iter())
            .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
            .fold(0.0, f64::max)
    }
    /// The 24 coordinates interleaved (x1, y1, x2, y2, …), cm.
    pub fn to_vec(&self) -> Vec<f64> {
        self.0.iter().flat_map(|p| p.iter().copied()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn distance_is_mean_of_point_distances() {
        let a = Posture([[0.0, 0.0]; 12]);
        let mut b = a;
        b.0[0] = [3.0, 4.0];
        assert!((a.distance(&b) - 5.0 / 12.0).abs() < 1e-15);
        assert_eq!(a.max_distance(&b), 5.0);
    }
}
