//! Adaptation of the feedforward mapping to a perturbed plant (thesis §3.6, §5.4): under the
//! 5 N downward jaw force the mapping's patterns miss; integrated control's feedback stage
//! re-reaches the targets, and its (activation, posture) pairs — valid samples of the perturbed
//! plant — fine-tune the mapping, so that the next feedforward prediction already compensates.
//!
//! Design: the fine-tuned mapping is stored beside the unperturbed one, per condition
//! ([`crate::posture::model_file::AdaptedMapping`]), and chosen by the condition the plant is in.
//! One mapping fine-tuned back and forth would have to unlearn the adaptation when the force is
//! removed (and a few dozen pairs cannot undo what they did elsewhere); thesis §3.6 speaks of a
//! "correctional feedforward model reconstructed through a new learning process" when the
//! environment changes, i.e. a model per environment. The after-effect of the adapted mapping on
//! the unperturbed plant is measured too (notes/feedforward.md).
use super::feedback::FeedbackOptions;
use super::integrated::{self, rest_state};
use super::network::{FineTune, Network};
use super::Iterate;
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::model_file::{AdaptedMapping, PostureModel, K};
use crate::posture::Posture;
use crate::sim::Simulator;
use nalgebra::Vector3;

/// The condition name of a jaw force, as `--perturb` takes it (`jaw:0,-5,0`).
pub fn condition(jaw_force: &Vector3<f64>) -> String {
    format!("jaw:{},{},{}", jaw_force.x, jaw_force.y, jaw_force.z)
}

/// Training pairs (PCA coordinates of the reached posture, activations) of a history; patterns
/// whose equilibrium failed (recorded with D < 0 and the previous posture) are left out.
pub fn pairs(pm: &PostureModel, history: &[Iterate]) -> Vec<([f64; K], [f64; N_UNITS])> {
    history
        .iter()
        .filter(|it| it.distance_cm >= 0.0)
        .map(|it| (pm.project(&it.posture), it.activations))
        .collect()
}

/// Fine-tune `base` on the pairs of `histories` into the mapping for `condition`, adding to the
/// pair count of `previous` (the earlier adaptation it continues, if any).
pub fn fine_tune(
    pm: &PostureModel,
    base: &Network,
    previous: Option<&AdaptedMapping>,
    condition: &str,
    histories: &[&[Iterate]],
    opts: &FineTune,
) -> Result<AdaptedMapping> {
    let p: Vec<_> = histories.iter().flat_map(|h| pairs(pm, h)).collect();
    let xs: Vec<[f64; K]> = p.iter().map(|x| x.0).collect();
    let ys: Vec<[f64; N_UNITS]> = p.iter().map(|x| x.1).collect();
    let network = base.fine_tune(&xs, &ys, opts)?;
    Ok(AdaptedMapping {
        condition: condition.to_string(),
        pairs: previous.map_or(0, |a| a.pairs) + p.len() as u64,
        network,
    })
}

/// One target of the adaptation experiment (all D in cm, feedforward unless said otherwise).
#[derive(Debug, Clone, serde::Serialize)]
pub struct AdaptRow {
    /// Target name.
    pub name: String,
    /// Without the force: the unperturbed mapping as learned from the corpus …
    pub unperturbed_base_cm: f64,
    /// … and after practising the targets without the force (the mapping the force meets).
    pub unperturbed_practised_cm: f64,
    /// Under the force with the practised mapping: what the perturbation does.
    pub perturbed_before_cm: f64,
    /// Integrated control under the force (the feedback stage that produced the pairs).
    pub integrated_cm: f64,
    /// Feedback iterations integrated control spent under the force.
    pub feedback_iterations: usize,
    /// Under the force with the adapted mapping: the next prediction compensates.
    pub perturbed_after_cm: f64,
    /// Without the force with the adapted mapping (its after-effect; removing the force
    /// switches back to the practised mapping, `unperturbed_practised_cm`).
    pub unperturbed_adapted_cm: f64,
}

/// Integrated control of every target from `net` on `sim` (rest `rest_q`), then one fine-tune
/// of `net` on all the pairs: practice (unperturbed plant) or adaptation (perturbed plant).
/// Returns the tuned mapping, the outcomes and the number of pairs.
#[allow(clippy::too_many_arguments)]
pub fn practise(
    sim: &mut Simulator,
    rest_q: &[f64],
    pm: &PostureModel,
    net: &Network,
    targets: &[(String, Posture)],
    threshold: f64,
    fb: &FeedbackOptions,
    tune: &FineTune,
) -> Result<(Network, Vec<integrated::Outcome>, usize)> {
    let mut outs = Vec::new();
    for (_, t) in targets {
        outs.push(integrated::reach(sim, rest_q, pm, net, t, threshold, fb)?);
    }
    let hist: Vec<&[Iterate]> = outs.iter().map(|o| o.history.as_slice()).collect();
    let n_pairs = hist.iter().map(|h| pairs(pm, h).len()).sum();
    let tuned = fine_tune(pm, net, None, "", &hist, tune)?.network;
    Ok((tuned, outs, n_pairs))
}

/// The adaptation experiment (thesis §5.4 with a learned mapping; `perturbed` is the simulator
/// with the force, `plain` without). As in the thesis the targets are first achieved without
/// the force: the base mapping practises them (integrated control, one fine-tune on the
/// loop's pairs). Then the force: integrated control under it from the practised mapping, one
/// fine-tune on those pairs (the adaptation), and every target predicted again with and
/// without the force. Returns the adapted mapping, the rows and the number of pairs it learned.
#[allow(clippy::too_many_arguments)]
pub fn experiment(
    perturbed: &mut Simulator,
    plain: &mut Simulator,
    pm: &PostureModel,
    base: &Network,
    targets: &[(String, Posture)],
    threshold: f64,
    fb: &FeedbackOptions,
    tune: &FineTune,
) -> Result<(Network, Vec<AdaptRow>, usize)> {
    let rest_p = rest_state(perturbed)?;
    let rest_u = rest_state(plain)?;
    let (practised, _, _) = practise(plain, &rest_u, pm, base, targets, threshold, fb, tune)?;
    let (adapted, outs, n_pairs) = practise(
        perturbed, &rest_p, pm, &practised, targets, threshold, fb, tune,
    )?;
    let mut rows = Vec::new();
    for ((name, t), o) in targets.iter().zip(&outs) {
        let ff = |sim: &mut Simulator, rest: &[f64], net: &Network| {
            integrated::feedforward(sim, rest, pm, net, t).2
        };
        rows.push(AdaptRow {
            name: name.clone(),
            unperturbed_base_cm: ff(plain, &rest_u, base),
            unperturbed_practised_cm: ff(plain, &rest_u, &practised),
            perturbed_before_cm: o.feedforward_cm,
            integrated_cm: o.distance_cm,
            feedback_iterations: o.iterations,
            perturbed_after_cm: ff(perturbed, &rest_p, &adapted),
            unperturbed_adapted_cm: ff(plain, &rest_u, &adapted),
        });
    }
    Ok((adapted, rows, n_pairs))
}
