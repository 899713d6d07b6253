//! Harder open sets for the feedforward evaluation (thesis §5.2 tests on its own 30% split).
//! The corpus's sparse patterns (§4.1.2) leave 92% of the held-out postures within 0.25 cm of
//! rest, so the fractions of that split say little; two harder sets:
//! * `far` — the held-out records farther than a distance from rest (no target met by doing
//!   nothing);
//! * `dense` — new patterns, never in any corpus, at higher levels and with more units than the
//!   corpus samples (3–6 units, each U[0.1, 0.8]; a weaker antagonist of a strong pair drops to
//!   U[0, 0.05] as in the corpus), simulated with the evaluation's own simulator (contact on).
use crate::muscle::units::{unit_index, N_UNITS};
use crate::posture::corpus::{SplitMix64, ANTAGONISTS, STRONG};
use crate::posture::Posture;
use crate::sim::Simulator;

/// Pattern `index` of the dense set under `seed` (deterministic, independent per index).
pub fn dense_pattern(seed: u64, index: u64) -> [f64; N_UNITS] {
    let mut rng = SplitMix64::for_record(seed ^ 0xD3E5_0000, index);
    let k = 3 + rng.below(4);
    let mut a = [0.0; N_UNITS];
    let mut chosen = 0;
    while chosen < k {
        let u = rng.below(N_UNITS);
        if a[u] == 0.0 {
            a[u] = 0.1 + 0.7 * rng.f64();
            chosen += 1;
        }
    }
    for (p, q) in ANTAGONISTS {
        let (p, q) = (unit_index(p).unwrap(), unit_index(q).unwrap());
        if a[p] > STRONG && a[q] > STRONG {
            let weak = if a[p] < a[q] { p } else { q };
            a[weak] = STRONG * rng.f64();
        }
    }
    a
}

/// Up to `n` dense targets: the equilibria (from rest `rest_q`) of dense patterns 1, 2, …;
/// patterns whose equilibrium does not converge are skipped (at most 2n tried).
pub fn dense_targets(
    sim: &mut Simulator,
    rest_q: &[f64],
    n: usize,
    seed: u64,
) -> Vec<([f64; N_UNITS], Posture)> {
    let zero = [0.0; N_UNITS];
    let mut out = Vec::new();
    for i in 1..=(2 * n as u64) {
        if out.len() >= n {
            break;
        }
        let a = dense_pattern(seed, i);
        sim.set_q(rest_q);
        if let Ok(p) = super::settle(sim, &zero, &a) {
            out.push((a, p));
        }
    }
    out
}
