//! Feedforward and integrated control (thesis §4.3, §5.3, Fig. 4.5 and 5.9): the learned
//! mapping predicts a pattern in one network evaluation and one simulation; where the reached
//! posture is still farther than TH from the target (Eq. 4.5), the feedback loop of Fig. 4.4
//! refines it starting from the prediction rather than from rest — so the loop only has the
//! last millimetres to do.
use super::feedback::{self, FeedbackOptions};
use super::network::Network;
use super::{settle, Iterate, StopReason};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::model_file::PostureModel;
use crate::posture::Posture;
use crate::sim::Simulator;
use std::time::Instant;

/// Outcome of one target.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    /// The 18 unit activations reached, in [0, 1].
    pub activations: [f64; N_UNITS],
    /// The reached 12-point posture, cm.
    pub posture: Posture,
    /// Eq. 4.5 distance of the reached posture from the target, cm.
    pub distance_cm: f64,
    /// Feedforward alone: its distance and wall time (network + one simulation).
    pub feedforward_cm: f64,
    /// Feedforward wall time, ms.
    pub feedforward_ms: f64,
    /// Whether the feedback loop ran (D_feedforward > TH).
    pub refined: bool,
    /// Feedback iterations spent (0 if not refined).
    pub iterations: usize,
    /// Total wall time (feedforward + refinement).
    pub ms: f64,
    /// Why the feedback stage stopped (None if it did not run or failed outright).
    pub stop_reason: Option<StopReason>,
    /// Static solves (1 for the feedforward pattern, plus the loop's).
    pub solves: usize,
    /// Every simulated pattern: the feedforward one (iteration 0), then the loop's — the new
    /// (activation, posture) pairs that adaptation learns from.
    #[serde(skip)]
    pub history: Vec<Iterate>,
}

/// A simulator's rest equilibrium, to restart each target "from rest" (static, thesis Fig. 5.7).
pub fn rest_state(sim: &mut Simulator) -> Result<Vec<f64>> {
    sim.reset_to_rest();
    let zero = [0.0; N_UNITS];
    settle(sim, &zero, &zero)?;
    Ok(sim.q().to_vec())
}

/// Feedforward only: predict, simulate from rest, measure D. A pattern whose equilibrium does
/// not converge leaves the model at rest (D of the rest posture), as a failed reach would.
pub fn feedforward(
    sim: &mut Simulator,
    rest_q: &[f64],
    pm: &PostureModel,
    net: &Network,
    target: &Posture,
) -> ([f64; N_UNITS], Posture, f64) {
    let zero = [0.0; N_UNITS];
    sim.set_q(rest_q);
    let a = net.predict(&pm.project(target));
    match settle(sim, &zero, &a) {
        Ok(p) => {
            let d = p.distance(target);
            (a, p, d)
        }
        Err(_) => {
            let p = sim.posture();
            (zero, p, p.distance(target))
        }
    }
}

/// Integrated control: feedforward, then the feedback loop from the predicted pattern where
/// D > `threshold` (which is also the loop's stopping threshold, as in Fig. 5.9). The loop
/// keeps the best pattern it simulated, starting with the prediction, so D never gets worse.
pub fn reach(
    sim: &mut Simulator,
    rest_q: &[f64],
    pm: &PostureModel,
    net: &Network,
    target: &Posture,
    threshold: f64,
    fb: &FeedbackOptions,
) -> Result<Outcome> {
    let t0 = Instant::now();
    let (a, p, d) = feedforward(sim, rest_q, pm, net, target);
    let ff_ms = t0.elapsed().as_secs_f64() * 1e3;
    let mut out = Outcome {
        activations: a,
        posture: p,
        distance_cm: d,
        feedforward_cm: d,
        feedforward_ms: ff_ms,
        refined: false,
        iterations: 0,
        ms: ff_ms,
        stop_reason: None,
        solves: 1,
        history: vec![Iterate {
            iteration: 0,
            activations: a,
            posture: p,
            distance_cm: d,
            accepted: true,
            state: None,
        }],
    };
    if d > threshold {
        let mut opts = fb.clone();
        opts.reach.threshold = threshold;
        out.refined = true;
        // A loop that fails outright leaves the feedforward pattern standing (one bad target
        // must not end an evaluation of hundreds).
        if let Ok(r) = feedback::reach(sim, pm, target, &a, &opts) {
            out.iterations = r.iterations;
            out.solves += r.solves;
            out.stop_reason = Some(r.stop_reason);
            out.history = r.history;
            if r.distance_cm <= d {
                out.activations = r.activations;
                out.posture = r.posture;
                out.distance_cm = r.distance_cm;
            }
        }
        out.ms = t0.elapsed().as_secs_f64() * 1e3;
    }
    Ok(out)
}

/// Summary of a set of distances: fractions within 0.25 and 0.16 cm (the thesis's two
/// thresholds, §5.2–5.3), mean D and mean wall time per target.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Summary {
    /// Fraction of targets with D ≤ 0.25 cm.
    pub within_0_25: f64,
    /// Fraction of targets with D ≤ 0.16 cm.
    pub within_0_16: f64,
    /// Mean Eq. 4.5 distance D, cm.
    pub mean_cm: f64,
    /// Mean wall time per target, ms.
    pub ms_per_target: f64,
}

impl Summary {
    /// Summarises distances `d` (cm) and wall times `ms` (ms), one per target.
    pub fn of(d: &[f64], ms: &[f64]) -> Summary {
        let n = d.len().max(1) as f64;
        Summary {
            within_0_25: d.iter().filter(|&&x| x <= 0.25).count() as f64 / n,
            within_0_16: d.iter().filter(|&&x| x <= 0.16).count() as f64 / n,
            mean_cm: d.iter().sum::<f64>() / n,
            // (An empty f64 sum is −0.0; report no timing as 0.)
            ms_per_target: if ms.is_empty() {
                0.0
            } else {
                ms.iter().sum::<f64>() / ms.len() as f64
            },
        }
    }
}

/// The D distributions as CSV (thesis Fig. 5.8): bins of `bin_cm` up to the largest D, per
/// series the count and the cumulative fraction at the bin's upper edge.
pub fn distribution_csv(series: &[(&str, &[f64])], bin_cm: f64) -> String {
    let max = series
        .iter()
        .flat_map(|(_, d)| d.iter().cloned())
        .fold(0.0, f64::max);
    let nb = ((max / bin_cm).floor() as usize + 1).max(1);
    let mut s = String::from("bin_lo_cm,bin_hi_cm");
    for (name, _) in series {
        s.push_str(&format!(",{name}_count,{name}_cumulative"));
    }
    s.push('\n');
    let mut cum = vec![0usize; series.len()];
    for b in 0..nb {
        let (lo, hi) = (b as f64 * bin_cm, (b + 1) as f64 * bin_cm);
        s.push_str(&format!("{lo:.4},{hi:.4}"));
        for (k, (_, d)) in series.iter().enumerate() {
            let c = d
                .iter()
                .filter(|&&x| x >= lo && (x < hi || (b + 1 == nb && x <= hi)))
                .count();
            cum[k] += c;
            s.push_str(&format!(
                ",{c},{:.6}",
                cum[k] as f64 / d.len().max(1) as f64
            ));
        }
        s.push('\n');
    }
    s
}
