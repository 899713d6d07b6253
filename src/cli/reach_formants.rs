//! `glossa reach --formants F1,F2[,F3]`: the auditory loop ([`crate::control::auditory`]) on
//! the default speaker, printed as a table or one JSON object.
use super::reach::{load_named, parse_muscles, reach_simulator, Controller, Mode, ReachArgs};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::auditory::{FormantTarget, TOLERANCE_PCT};
use crate::acoustics::{nearest_vowel, LipTable, LipTube};
use crate::control::auditory::{reach_formants, AuditoryOptions, AuditoryStep, Plan};
use crate::control::target_generator::{Guess, TargetGenerator};
use crate::control::Iterate;
use crate::error::{GlossaError, Result};
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::posture::model_file::K;
use std::collections::BTreeMap;
use std::time::Instant;

/// What `--json` prints.
#[derive(Debug, serde::Serialize)]
pub struct FormantReachReport {
    /// The given formants, Hz.
    pub target_hz: Vec<f64>,
    /// F1–F4 of the reached tract with its lip tube, Hz (0: no such resonance below 5 kHz).
    pub formants_hz: Vec<f64>,
    /// (reached − target) / target per given formant, %.
    pub error_pct: Vec<f64>,
    /// The tolerance (%).
    pub tolerance_pct: f64,
    /// Whether every given formant is within it.
    pub met: bool,
    /// The reached pattern (units above 0).
    pub activations: BTreeMap<String, f64>,
    /// The reached lip tube.
    pub lips: LipTube,
    /// `auto` (fitted) or the vowel whose tube was held.
    pub lips_mode: String,
    /// The 12 posture points (cm), tip → root, then the lower incisor.
    pub posture_cm: [[f64; 2]; 12],
    /// The last accepted 6-D PCA target.
    pub target_coords: [f64; K],
    /// The target generator's first guess.
    pub guess: Guess,
    /// The nearest Japanese vowel mean (thesis Table 5.3) to the reached F1, F2.
    pub nearest_vowel: String,
    /// Mean square log-Hz error of the given formants.
    pub cost: f64,
    /// Auditory iterations (somatosensory reaches after the first).
    pub iterations: usize,
    /// Static solves in all.
    pub solves: usize,
    /// tolerance, no-improvement or max-iterations.
    pub stop_reason: String,
    /// feedback or integrated.
    pub mode: String,
    /// Wall time of the reach (ms), the first use's table and model builds excluded.
    pub wall_ms: f64,
    /// The auditory iterations.
    pub steps: Vec<AuditoryStep>,
}

/// Validated request.
struct Request {
    target: FormantTarget,
    options: AuditoryOptions,
    lips_vowel: Option<String>,
    integrated: bool,
}

fn request(args: &ReachArgs, spec: &str) -> Result<Request> {
    let target = FormantTarget::parse(spec)?;
    if args.perturb.is_some() || args.adapt || args.controller != Controller::Feedback {
        return Err(GlossaError::Invalid(
            "--formants: --perturb, --adapt and --controller apply to posture targets".into(),
        ));
    }
    if args.mode == Mode::Feedforward {
        return Err(GlossaError::Invalid(
            "--formants: --mode feedback or integrated (the auditory loop needs the feedback loop)"
                .into(),
        ));
    }
    if !(args.threshold > 0.0 && args.threshold.is_finite()) {
        return Err(GlossaError::Invalid(format!(
            "--threshold {}: must be a positive number of cm",
            args.threshold
        )));
    }
    let lips_vowel = args.lips.clone().filter(|v| v != "auto");
    let fixed_lips = lips_vowel
        .as_deref()
        .map(|v| LipTable::builtin()?.get(v))
        .transpose()?;
    let mut options = AuditoryOptions {
        threshold: args.threshold,
        fixed_lips,
        ..Default::default()
    };
    options.feedback.reach.enabled = parse_muscles(&args.muscles)?;
    options.feedback.reach.max_iterations = args.max_iterations.min(120);
    options.correction_iterations = options.correction_iterations.min(args.max_iterations);
    Ok(Request {
        target,
        options,
        lips_vowel,
        integrated: args.mode == Mode::Integrated,
    })
}

/// Reach the formants of `spec`, record the accepted patterns if asked, build the report.
fn reach_report(args: &ReachArgs, spec: &str) -> Result<FormantReachReport> {
    let req = request(args, spec)?;
    let (model_path, pm) = load_named(args.model.as_deref(), req.integrated)?;
    let samples = super::vowel_space::default_samples(args.vowel_space.as_deref())?;
    let generator = TargetGenerator::new(&samples, &pm)?;
    let name = model_path.display().to_string();
    let mapping = if req.integrated {
        Some(pm.mapping_for(&name, None)?.0)
    } else {
        None
    };
    let t0 = Instant::now();
    let mut sim = reach_simulator(req.options.feedback.reach.enabled, None)?;
    let zero = [0.0; N_UNITS];
    crate::control::settle(&mut sim, &zero, &zero)?;
    // A recording reads the accepted steps' states instead of solving them again.
    sim.keep_states(args.rec.record.is_some());
    pm.check_rest(&sim.posture(), 1e-3)?;
    let rest_q = sim.q().to_vec();
    let ext = Extractor::new(sim.model());
    let plan = Plan {
        pm: &pm,
        generator: &generator,
        mapping,
    };
    let r = reach_formants(&mut sim, &rest_q, &ext, &plan, &req.target, &req.options)?;
    let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    let error_pct = req.target.error_pct(&r.formants_hz);
    let rep = FormantReachReport {
        target_hz: req.target.hz.clone(),
        formants_hz: r.formants_hz.to_vec(),
        met: req.target.met(&r.formants_hz, TOLERANCE_PCT),
        error_pct,
        tolerance_pct: TOLERANCE_PCT,
        activations: (0..N_UNITS)
            .filter(|&u| r.activations[u] > 0.0)
            .map(|u| (UNIT_NAMES[u].to_string(), r.activations[u]))
            .collect(),
        lips: r.lips,
        lips_mode: req.lips_vowel.unwrap_or_else(|| "auto".into()),
        posture_cm: r.posture.0,
        target_coords: r.target_coords,
        guess: r.guess,
        nearest_vowel: nearest_vowel(r.formants_hz[0], r.formants_hz[1]).into(),
        cost: r.cost,
        iterations: r.iterations,
        solves: r.solves,
        stop_reason: r.stop_reason.as_str().into(),
        mode: if req.integrated {
            "integrated"
        } else {
            "feedback"
        }
        .into(),
        wall_ms,
        steps: r.steps,
    };
    let target = pm.reconstruct(&r.target_coords);
    record(args, &mut sim, &rest_q, &rep, &req.target, &target)?;
    Ok(rep)
}

/// With `--record`: the accepted auditory iterations, replayed from rest toward `target`, and
/// their formants beside the formant target ([`log_formants`]).
fn record(
    args: &ReachArgs,
    sim: &mut crate::sim::Simulator,
    rest_q: &[f64],
    rep: &FormantReachReport,
    formants: &FormantTarget,
    target: &crate::posture::Posture,
) -> Result<()> {
    let mut rec = args.rec.open(sim)?;
    if let Some(rr) = rec.as_mut() {
        let accepted: Vec<Iterate> = rep
            .steps
            .iter()
            .filter(|s| s.accepted)
            .map(|s| Iterate {
                iteration: s.iteration + 1,
                activations: s.activations,
                posture: crate::posture::Posture(rep.posture_cm),
                distance_cm: s.distance_cm,
                accepted: true,
                state: s.state.clone(),
            })
            .collect();
        let lips = (rep.lips_mode != "auto").then_some(rep.lips_mode.as_str());
        let zero = [0.0; N_UNITS];
        crate::record::replay::replay_reach(rr, sim, rest_q, &zero, &accepted, target, lips, 0)?;
        #[cfg(feature = "record")]
        log_formants(rr, &rep.steps, formants);
        #[cfg(not(feature = "record"))]
        let _ = formants; // a recorder does not exist without the feature
    }
    crate::record::finish(rec)
}

/// On the `iteration` timeline of the replayed frames (an accepted step `i` at `i + 1`): the
/// reached formants (`formants/reached`, one instance per given formant), the target
/// (`formants/target`), the errors (`formants/error_pct`, %), and the F1–F2 path so far as
/// points (F2 across, F1 down, Hz; `f1_f2/path`) beside the target (`f1_f2/target`).
#[cfg(feature = "record")]
fn log_formants(rec: &mut crate::record::Recorder, steps: &[AuditoryStep], target: &FormantTarget) {
    use super::record_replay::speech::scalars;
    let steps: Vec<AuditoryStep> = steps.iter().filter(|s| s.accepted).cloned().collect();
    let target = target.clone();
    rec.log(move |out| {
        let n = target.hz.len();
        let at = || {
            let it = steps.iter().map(|s| s.iteration as i64 + 1);
            rerun::TimeColumn::new_sequence(crate::record::ITERATION_TIMELINE, it)
        };
        let named = |suffix: &str| {
            let names = (1..=n).map(|k| format!("F{k}{suffix}"));
            rerun::SeriesLines::new().with_names(names)
        };
        out.log_static("formants/reached", &named(""))?;
        out.log_static("formants/target", &named(" target"))?;
        out.log_static("formants/error_pct", &named(" error %"))?;
        let reached = steps.iter().flat_map(|s| s.formants_hz[..n].to_vec());
        scalars(out, "formants/reached", at(), reached.collect(), n)?;
        let goal = steps.iter().flat_map(|_| target.hz.clone());
        scalars(out, "formants/target", at(), goal.collect(), n)?;
        let err = steps.iter().flat_map(|s| target.error_pct(&s.formants_hz));
        scalars(out, "formants/error_pct", at(), err.collect(), n)?;
        let point = |f: &[f64]| [f[1] as f32, f[0] as f32];
        out.log_static(
            "f1_f2/target",
            &rerun::Points2D::new([point(&target.hz)])
                .with_radii([12.0])
                .with_colors([rerun::Color::from_rgb(230, 60, 40)]),
        )?;
        let path = (1..=steps.len()).flat_map(|k| steps[..k].iter().map(|s| point(&s.formants_hz)));
        let radii = rerun::Points2D::update_fields().with_radii([8.0]);
        out.log_static("f1_f2/path", &radii)?;
        let cols = rerun::Points2D::update_fields()
            .with_positions(path)
            .columns(1..=steps.len())?;
        out.send_columns("f1_f2/path", [at()], cols)
    });
}

/// The auditory steps as CSV: one row per iteration (the first guess is 0).
pub fn steps_csv(steps: &[AuditoryStep]) -> String {
    let mut s =
        String::from("iteration,accepted,cost,distance_cm,f1,f2,f3,f4,lip_area_cm2,lip_length_cm");
    for k in 1..=K {
        s.push_str(&format!(",c{k}"));
    }
    s.push('\n');
    for st in steps {
        s.push_str(&format!(
            "{},{},{:?},{:?}",
            st.iteration, st.accepted as u8, st.cost, st.distance_cm
        ));
        for v in st
            .formants_hz
            .iter()
            .chain([&st.lips.area_cm2, &st.lips.length_cm])
            .chain(&st.target_coords)
        {
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    s
}

/// `glossa reach --formants`: reach, write the history, print.
pub fn run(args: &ReachArgs, spec: &str) -> Result<()> {
    let rep = reach_report(args, spec)?;
    if let Some(path) = &args.history_csv {
        std::fs::write(path, steps_csv(&rep.steps))
            .map_err(|e| GlossaError::Invalid(format!("{}: {e}", path.display())))?;
    }
    super::print_report(&rep, args.json, print_report)
}

fn print_report(r: &FormantReachReport) {
    let fmt = super::hz_list;
    println!(
        "target {} Hz → reached {} Hz (F1–F4), nearest Japanese vowel /{}/",
        fmt(&r.target_hz),
        fmt(&r.formants_hz),
        r.nearest_vowel
    );
    let errs: Vec<String> = r.error_pct.iter().map(|e| format!("{e:+.1} %")).collect();
    println!(
        "error {} (tolerance {} %: {})",
        errs.join(", "),
        r.tolerance_pct,
        if r.met { "met" } else { "missed" }
    );
    super::print_pattern_and_lips(&r.activations, &r.lips, &format!(" ({})", r.lips_mode));
    println!(
        "{} auditory iterations ({} accepted), {} solves, {:.0} ms, mode {}, stop: {}",
        r.iterations,
        r.steps
            .iter()
            .filter(|s| s.accepted)
            .count()
            .saturating_sub(1),
        r.solves,
        r.wall_ms,
        r.mode,
        r.stop_reason
    );
}
