//! `glossa run SCENE`: run one scene file (data/scenes/*.toml) and print its summary, or with
//! `--json` one object in the shape of `glossa simulate --json` plus what the scene built.
use crate::acoustics::area3d::TractAreas;
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::N_POINTS;
use crate::scene::runner::StepRecord;
use crate::scene::{self, runner, Mode, Scene};
use crate::sim::Simulator;
use crate::system::EffectStats;
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Run a scene file: its model, effects, activation schedule, solver and outputs.
///
/// Examples:
///   glossa run data/scenes/rest.toml
///   glossa run data/scenes/jaw_perturbation.toml --json
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scene file (TOML; see data/scenes/example.toml).
    pub scene: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// (`--record` overrides the scene's `[outputs] recording`.)
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

/// What `glossa run --json` prints: the shape of `glossa simulate --json` plus what the scene
/// built.
#[derive(Serialize)]
pub struct RunReport {
    /// The scene file's name.
    pub scene: String,
    /// The 12 posture points at the end (cm).
    pub posture_cm: [[f64; 2]; N_POINTS],
    /// Jaw opening angle at the end (°).
    pub jaw_angle_deg: f64,
    /// Iterations, residual and wall time of the run.
    pub solver: RunSolver,
    /// `static` or `dynamic`.
    pub mode: &'static str,
    /// The scene's mesh level, if it names one.
    pub level: Option<u32>,
    /// Simulated end time (s).
    pub time_s: f64,
    /// The activations at the end, by unit name.
    pub activations: BTreeMap<String, f64>,
    /// Every effect the run built, with its calls, time and read-outs.
    pub effects: Vec<EffectStats>,
    /// Outputs the scene asks for that this build cannot give.
    pub outputs_not_available: Vec<&'static str>,
    /// Dynamic runs: every step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<Vec<StepRecord>>,
    /// `[outputs] area_function`: [distance of the section centre from the glottis (cm), area
    /// (cm²)] per section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub area_function: Option<Vec<[f64; 2]>>,
    /// `[outputs] acoustics`: F1–F4 with the neutral lip tube (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formants_hz: Option<Vec<f64>>,
    /// Their −3 dB bandwidths (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bandwidths_hz: Option<Vec<f64>>,
    /// For the text printer.
    #[serde(skip)]
    text: TextOnly,
}

/// The solver figures of [`RunReport`].
#[derive(Serialize)]
pub struct RunSolver {
    /// Newton iterations (summed over the steps of a dynamic run).
    pub iterations: usize,
    /// Largest generalized force left at the end (N).
    pub residual: f64,
    /// Wall time of the run (ms).
    pub wall_ms: f64,
}

/// What only the text printer shows.
struct TextOnly {
    elements: usize,
    act: [f64; N_UNITS],
    /// Sections and length (cm) of the extracted tract, when the scene asks for it.
    tract: Option<(usize, f64)>,
}

/// `glossa run`.
pub fn run(args: &RunArgs) -> Result<()> {
    let sc = scene::load(&args.scene)?;
    let name = args.rec.record.as_ref().or(sc.outputs.recording.as_ref());
    if name.is_some() {
        // (Also when only the scene asks for a recording: see `cli::main`.)
        crate::record::prepare()?;
    }
    let mut sim = runner::simulator(&sc)?;
    let mut rec = crate::record::open(name.map(String::as_str), &sim, &args.rec.options())?;
    let rep = runner::run_observed(&sc, &mut sim, &mut |sim, t, act, its| {
        if let Some(r) = rec.as_mut() {
            r.record(
                crate::record::Frame::from_sim(sim, act)
                    .at_time(t)
                    .with_solver(crate::record::SolverStats {
                        newton_iterations: its,
                        ..Default::default()
                    }),
            );
        }
    })?;
    crate::record::finish(rec)?;
    let report = report(&sc, &sim, rep)?;
    super::print_report(&report, args.json, print_text)
}

/// The report of a finished run: the final state, and the tract and formants the scene asks for
/// (effects and outputs on demand: nothing is extracted otherwise).
fn report(sc: &Scene, sim: &Simulator, rep: runner::RunReport) -> Result<RunReport> {
    let name = Path::new(&sc.file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| sc.file.clone());
    let tract = if sc.outputs.area_function || sc.outputs.acoustics {
        let ex = crate::acoustics::area3d::Extractor::new(sim.model());
        Some(ex.extract_sim(sim)?)
    } else {
        None
    };
    let formants = match (&tract, sc.outputs.acoustics) {
        (Some(t), true) => Some(neutral_formants(t)?),
        _ => None,
    };
    let area = tract.as_ref().filter(|_| sc.outputs.area_function);
    let dynamic = sc.solver.mode == Mode::Dynamic;
    let (formants_hz, bandwidths_hz) = formants.unzip();
    Ok(RunReport {
        scene: name,
        posture_cm: sim.posture().0,
        jaw_angle_deg: sim.jaw_angle_deg(),
        solver: RunSolver {
            iterations: rep.iterations,
            residual: rep.residual,
            wall_ms: rep.wall_ms,
        },
        mode: if dynamic { "dynamic" } else { "static" },
        level: sc.model.level,
        time_s: rep.time_s,
        activations: super::simulate::activation_map(&rep.activations),
        effects: sim.effect_stats().to_vec(),
        outputs_not_available: sc.outputs.not_available(),
        steps: dynamic.then_some(rep.steps),
        area_function: area.map(section_centres),
        formants_hz,
        bandwidths_hz,
        text: TextOnly {
            elements: sim.model().elements.len(),
            act: rep.activations,
            tract: area.map(|t| (t.sections_cm().len(), t.length_cm())),
        },
    })
}

/// Formants and bandwidths (Hz) of the tract with the neutral lip tube.
fn neutral_formants(t: &TractAreas) -> Result<(Vec<f64>, Vec<f64>)> {
    let lips = crate::acoustics::area3d::neutral_lips(&crate::acoustics::LipTable::builtin()?)?;
    let af = t
        .area_function()?
        .with_lips(&lips, crate::acoustics::LIP_SECTION_CM)?;
    let f = crate::acoustics::formants(&af, &crate::acoustics::TractOptions::default());
    Ok((
        f.iter().map(|x| x.freq_hz).collect(),
        f.iter().map(|x| x.bandwidth_hz).collect(),
    ))
}

/// [distance of the section centre from the glottis (cm), area (cm²)] per section.
fn section_centres(t: &TractAreas) -> Vec<[f64; 2]> {
    let mut at = 0.0;
    t.sections_cm()
        .iter()
        .map(|(len, a)| {
            at += len;
            [at - 0.5 * len, *a]
        })
        .collect()
}

/// The text printer of `glossa run`.
fn print_text(r: &RunReport) {
    println!(
        "glossa run {} — {}, {} elements, t = {:.4} s",
        r.scene, r.mode, r.text.elements, r.time_s
    );
    let effects: Vec<&str> = r.effects.iter().map(|e| e.name.as_str()).collect();
    println!("effects: {}", effects.join(", "));
    println!(
        "activations at the end: {}",
        super::format_activations(&r.text.act)
    );
    super::print_posture(&crate::posture::Posture(r.posture_cm));
    println!("jaw opening: {:+.3}°", r.jaw_angle_deg);
    if let Some(steps) = &r.steps {
        println!("steps: {}", steps.len());
    }
    println!(
        "solver: {} iterations, residual {:.2e}, {:.1} ms",
        r.solver.iterations, r.solver.residual, r.solver.wall_ms
    );
    if let Some((n, len)) = r.text.tract {
        println!("area function: {n} sections, {len:.2} cm glottis → incisors");
    }
    if let Some(f) = &r.formants_hz {
        let f: Vec<String> = f.iter().map(|x| format!("{x:.0}")).collect();
        println!("formants (neutral lips): {} Hz", f.join(" / "));
    }
    if !r.outputs_not_available.is_empty() {
        println!(
            "outputs not available yet: {}",
            r.outputs_not_available.join(", ")
        );
    }
}
