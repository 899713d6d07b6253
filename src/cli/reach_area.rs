//! `glossa reach --area-function FILE.csv`: articulatory inversion of a measured tract
//! ([`crate::control::tract`]), printed as a table or one JSON object.
use super::reach::{parse_muscles, reach_simulator, ReachArgs};
use crate::acoustics::area3d::places::{constrictions, Constriction, Landmarks};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::{read_area_csv, LipTube};
use crate::control::targets::seed_patterns;
use crate::control::tract::{reach_tract, TractReach, TractReachOptions, TractTarget};
use crate::error::{GlossaError, Result};
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// What `--json` prints.
#[derive(Debug, serde::Serialize)]
pub struct TractReachReport {
    /// The target file.
    pub target: String,
    /// The reached pattern (units above 0).
    pub activations: BTreeMap<String, f64>,
    /// The reached lip tube.
    pub lips: LipTube,
    /// The reached tract, lip tube included: [distance_from_glottis_cm, area_cm2].
    pub area_function: Vec<[f64; 2]>,
    /// F1–F4 of the reached tract.
    pub formants_hz: Vec<f64>,
    /// F1–F4 of the target through the same tube model.
    pub target_formants_hz: Vec<f64>,
    /// Per formant given by both: (reached − target) / target, %.
    pub formant_error_pct: Vec<f64>,
    /// RMS of ln(A_reached / A_target) over the normalised length.
    pub log_area_rms: f64,
    /// The objective J at the end (see `control::tract`).
    pub objective: f64,
    /// The 12 posture points (cm), tip → root, then the lower incisor.
    pub posture_cm: [[f64; 2]; 12],
    /// The narrowest section at each place, reached and target.
    pub constrictions: Vec<Constriction>,
    /// The target's narrowest section.
    pub target_constrictions: Vec<TargetConstriction>,
    /// Gauss–Newton iterations.
    pub iterations: usize,
    /// Static solves in all.
    pub solves: usize,
    /// Why the search stopped.
    pub stop_reason: String,
    /// Wall time of the reach (ms).
    pub wall_ms: f64,
}

/// The target's narrowest section (its place is not known: given as distance from the glottis
/// on the normalised length, for comparison with the reached tract's).
#[derive(Debug, serde::Serialize)]
pub struct TargetConstriction {
    /// Smallest area beyond the first 2 cm (cm²).
    pub min_area_cm2: f64,
    /// Its distance from the glottis (cm).
    pub at_cm: f64,
    /// The same as a fraction of the target's length.
    pub at_fraction: f64,
    /// Length at the area floor (cm).
    pub closed_cm: f64,
}

/// Validated request.
struct Request {
    name: String,
    target: TractTarget,
    options: TractReachOptions,
}

fn request(args: &ReachArgs, path: &Path) -> Result<Request> {
    if !(args.max_activation > 0.0 && args.max_activation <= 1.0) {
        return Err(GlossaError::Invalid(format!(
            "--max-activation {}: must lie in (0, 1]",
            args.max_activation
        )));
    }
    if args.perturb.is_some() || args.adapt || args.rec.record.is_some() {
        return Err(GlossaError::Invalid(
            "--area-function: --perturb, --adapt and --record apply to posture targets".into(),
        ));
    }
    let af = read_area_csv(path)?;
    let name = path.display().to_string();
    let sections: Vec<(f64, f64)> = af
        .sections
        .iter()
        .map(|s| (s.length_m * 100.0, s.area_m2 * 1e4))
        .collect();
    let target =
        TractTarget::new(sections).map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
    let options = TractReachOptions {
        enabled: parse_muscles(&args.muscles)?,
        a_max: args.max_activation,
        max_iterations: args.max_iterations.min(60),
        seeds: seed_patterns(),
        ..Default::default()
    };
    Ok(Request {
        name,
        target,
        options,
    })
}

fn target_constriction(t: &TractTarget) -> TargetConstriction {
    let total = t.length_cm();
    let (mut pos, mut best, mut at, mut closed) = (0.0, f64::INFINITY, 0.0, 0.0);
    // The larynx's first 2 cm are not a place of articulation.
    for &(l, a) in &t.sections {
        if pos >= 2.0 && a < best {
            best = a;
            at = pos + 0.5 * l;
        }
        if a <= crate::acoustics::AREA_FLOOR_CM2 * 1.0001 {
            closed += l;
        }
        pos += l;
    }
    TargetConstriction {
        min_area_cm2: best,
        at_cm: at,
        at_fraction: at / total,
        closed_cm: closed,
    }
}

/// Reach the tract and build the report.
pub fn reach_report(args: &ReachArgs, path: &Path) -> Result<TractReachReport> {
    let req = request(args, path)?;
    let t0 = Instant::now();
    let mut sim = match &args.speaker {
        None => reach_simulator(req.options.enabled, None)?,
        Some(p) => {
            let model = crate::model::Model::build(crate::speaker::anatomy::Speaker::load(p)?, 1)?;
            crate::sim::Simulator::new(
                model,
                &crate::system::build::EffectOptions {
                    units: req.options.enabled,
                    contact: crate::system::build::ContactPair::ALL.to_vec(),
                    ..Default::default()
                },
            )
        }
    };
    let ext = Extractor::new(sim.model());
    let r: TractReach = reach_tract(&mut sim, &ext, &req.target, &req.options)?;
    let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    let lm = Landmarks::new(&sim.model().speaker);
    let tract = ext.extract_sim(&sim)?;
    let formant_error_pct = r
        .formants_hz
        .iter()
        .zip(&r.target_formants_hz)
        .take(3)
        .map(|(m, t)| 100.0 * (m - t) / t)
        .collect();
    Ok(TractReachReport {
        target: req.name,
        activations: (0..N_UNITS)
            .filter(|&u| r.activations[u] > 0.0)
            .map(|u| (UNIT_NAMES[u].to_string(), r.activations[u]))
            .collect(),
        lips: r.lips,
        area_function: r.area_function,
        formants_hz: r.formants_hz,
        target_formants_hz: r.target_formants_hz,
        formant_error_pct,
        log_area_rms: r.log_area_rms,
        objective: r.objective,
        posture_cm: r.posture.0,
        constrictions: constrictions(&tract, &lm),
        target_constrictions: vec![target_constriction(&req.target)],
        iterations: r.iterations,
        solves: r.solves,
        stop_reason: r.stop_reason.as_str().to_string(),
        wall_ms,
    })
}

/// Reach the tract of `path` and print the report (table or `--json`).
pub fn run(args: &ReachArgs, path: &Path) -> Result<()> {
    let rep = reach_report(args, path)?;
    super::print_report(&rep, args.json, print_report)
}

fn print_report(r: &TractReachReport) {
    println!("glossa reach --area-function {}", r.target);
    super::print_pattern_and_lips(&r.activations, &r.lips, "");
    let fmt = super::hz_list;
    println!(
        "formants: {} Hz (target {} Hz)",
        fmt(&r.formants_hz),
        fmt(&r.target_formants_hz)
    );
    println!(
        "log-area RMS {:.3}, objective {:.4}",
        r.log_area_rms, r.objective
    );
    for c in &r.constrictions {
        println!(
            "  {:<9} narrowest {:.2} cm² at {:.1} cm from the glottis, closed over {:.2} cm",
            c.place.name(),
            c.min_area_cm2,
            c.at_cm,
            c.closed_cm
        );
    }
    for t in &r.target_constrictions {
        println!(
            "  target    narrowest {:.2} cm² at {:.1} cm ({:.0} % of its length), closed over {:.2} cm",
            t.min_area_cm2,
            t.at_cm,
            100.0 * t.at_fraction,
            t.closed_cm
        );
    }
    println!(
        "{} iterations, {} solves, {:.0} ms, stop: {}",
        r.iterations, r.solves, r.wall_ms, r.stop_reason
    );
}
