//! Why the activation error of the mapping cannot approach the thesis's 0.003 on this corpus:
//! the inverse problem is many-to-one (18 activations → 6 posture coordinates), and the corpus
//! holds different patterns for nearly the same posture. For each test pair the training pair
//! with the nearest posture (Eq. 4.5) is found; the activation RMS between the two patterns is
//! what a perfect interpolator of the training data would still get wrong at that target.
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;

/// Nearest-posture statistics of a test set against a training set.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Ambiguity {
    /// Test pairs with a training posture within `close_cm`.
    pub close_cm: f64,
    /// Number of test pairs with a training posture within `close_cm`.
    pub n_close: usize,
    /// Mean activation RMS (over the 18 units) between such a test pattern and the pattern of
    /// its nearest training posture.
    pub close_activation_rms: f64,
    /// The same over all test pairs (the nearest-neighbour predictor's activation error).
    pub nn_activation_rms: f64,
    /// Mean posture distance to the nearest training posture (cm).
    pub nn_distance_cm: f64,
    /// The close pair whose patterns differ most: (test index, train index, D cm, activation RMS).
    pub example: Option<(usize, usize, f64, f64)>,
}

/// Per-unit RMS error of `pred` against `truth` — where the activation error comes from.
pub fn per_unit_rms(pred: &[[f64; N_UNITS]], truth: &[[f64; N_UNITS]]) -> [f64; N_UNITS] {
    let n = pred.len().max(1) as f64;
    std::array::from_fn(|u| {
        (pred
            .iter()
            .zip(truth)
            .map(|(p, t)| (p[u] - t[u]).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    })
}

fn act_rms(a: &[f64; N_UNITS], b: &[f64; N_UNITS]) -> f64 {
    ((0..N_UNITS).map(|u| (a[u] - b[u]).powi(2)).sum::<f64>() / N_UNITS as f64).sqrt()
}

/// Nearest-posture ambiguity of `test` against `train` (posture, pattern) pairs.
pub fn ambiguity(
    train: &[(Posture, [f64; N_UNITS])],
    test: &[(Posture, [f64; N_UNITS])],
    close_cm: f64,
) -> Ambiguity {
    let (mut n_close, mut close_sum, mut all_sum, mut d_sum) = (0, 0.0, 0.0, 0.0);
    let mut example: Option<(usize, usize, f64, f64)> = None;
    for (i, (p, a)) in test.iter().enumerate() {
        let Some((j, d)) = train
            .iter()
            .enumerate()
            .map(|(j, (q, _))| (j, p.distance(q)))
            .min_by(|x, y| x.1.total_cmp(&y.1))
        else {
            continue;
        };
        let e = act_rms(a, &train[j].1);
        all_sum += e;
        d_sum += d;
        if d <= close_cm {
            n_close += 1;
            close_sum += e;
            if example.is_none_or(|x| e > x.3) {
                example = Some((i, j, d, e));
            }
        }
    }
    let n = test.len().max(1) as f64;
    Ambiguity {
        close_cm,
        n_close,
        close_activation_rms: close_sum / n_close.max(1) as f64,
        nn_activation_rms: all_sum / n,
        nn_distance_cm: d_sum / n,
        example,
    }
}
