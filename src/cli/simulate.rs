//! `glossa simulate`: one activation pattern to equilibrium (static Newton or dynamic settling).
use crate::acoustics::area3d::epg::{Frame as EpgFrame, Palate, Zone};
use crate::acoustics::area3d::places::{constrictions, narrowest, Constriction, Landmarks};
use crate::acoustics::area3d::Extractor;
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::{parse_activations, N_UNITS, UNIT_NAMES};
use crate::posture::N_POINTS;
use crate::record::Recorder;
use crate::sim::Simulator;
use crate::solve::dynamic::{Integrator, Scheme};
use crate::system::build::{ContactPair, EffectOptions, Incompressibility, MaterialKind};
use crate::system::EffectStats;
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Mode {
    Static,
    Dynamic,
}

/// Drive the default speaker to equilibrium under one activation pattern.
///
/// Examples:
///   glossa simulate --act GGp=0.3,MH=0.1
///   glossa simulate --act JO=0.5 --mode dynamic --duration 0.2 --dt 0.005 --json
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Activations UNIT=VALUE separated by commas, each in [0, 1]; units not named are 0.
    #[arg(long, default_value = "GGp=0.2,MH=0.1")]
    pub act: String,
    #[arg(long, value_enum, default_value = "static")]
    pub mode: Mode,
    /// Simulated time of a dynamic run (s).
    #[arg(long, default_value_t = 0.2)]
    pub duration: f64,
    /// Time step of a dynamic run (s).
    #[arg(long, default_value_t = 0.005)]
    pub dt: f64,
    #[arg(long, value_enum, default_value = "trapezoidal")]
    pub integrator: IntegratorArg,
    /// How each dynamic step is solved: exact (Newton to convergence), semi-implicit (one
    /// iteration on one factorisation: fastest, settles slowly) or tracking (semi-implicit with
    /// the secant renewal: follows exact at level 1).
    #[arg(long, value_enum, default_value = "exact")]
    pub scheme: SchemeArg,
    /// Speaker file (TOML, like data/speaker/default.toml); default: the embedded speaker.
    #[arg(long)]
    pub speaker: Option<std::path::PathBuf>,
    /// Mesh level: 1 = 240 elements; each level halves the spacing.
    #[arg(long, default_value_t = 1)]
    pub level: u32,
    #[arg(long, value_enum, default_value = "neo-hookean")]
    pub material: MaterialArg,
    #[arg(long, value_enum, default_value = "mixed-up")]
    pub incompressibility: IncompArg,
    /// Poisson ratio (overrides the speaker's 0.49).
    #[arg(long)]
    pub poisson: Option<f64>,
    /// Contact pairs: `all`, or a comma list of tongue-palate, tongue-teeth, tongue-pharynx,
    /// tongue-jaw (none by default).
    #[arg(long)]
    pub contact: Option<String>,
    /// Switch gravity off.
    #[arg(long)]
    pub no_gravity: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SchemeArg {
    Exact,
    SemiImplicit,
    Tracking,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum IntegratorArg {
    Trapezoidal,
    BackwardEuler,
}
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MaterialArg {
    NeoHookean,
    MooneyRivlin,
    Linear,
    Corotated,
}
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum IncompArg {
    MixedUp,
    Penalty,
    None,
}

impl SimulateArgs {
    pub fn effect_options(&self) -> Result<EffectOptions> {
        if let Some(nu) = self.poisson {
            if !(nu > -1.0 && nu < 0.5) {
                return Err(GlossaError::Invalid(format!(
                    "--poisson {nu}: must lie in (-1, 0.5)"
                )));
            }
        }
        let contact = match self.contact.as_deref() {
            None => Vec::new(),
            Some("all") => ContactPair::ALL.to_vec(),
            Some(list) => list
                .split(',')
                .map(|p| {
                    ContactPair::parse(p.trim()).ok_or_else(|| {
                        GlossaError::Invalid(format!(
                            "--contact: unknown pair '{}' (pairs: all, tongue-palate, tongue-teeth, tongue-pharynx, tongue-jaw)",
                            p.trim()
                        ))
                    })
                })
                .collect::<Result<Vec<_>>>()?,
        };
        Ok(EffectOptions {
            contact,
            material: match self.material {
                MaterialArg::NeoHookean => MaterialKind::NeoHookean,
                MaterialArg::MooneyRivlin => MaterialKind::MooneyRivlin,
                MaterialArg::Linear => MaterialKind::Linear,
                MaterialArg::Corotated => MaterialKind::Corotated,
            },
            incompressibility: match self.incompressibility {
                IncompArg::MixedUp => Incompressibility::MixedUp,
                IncompArg::Penalty => Incompressibility::Penalty,
                IncompArg::None => Incompressibility::None,
            },
            poisson: self.poisson,
            gravity: !self.no_gravity,
            ..Default::default()
        })
    }
}

/// What `glossa simulate --json` prints.
#[derive(Serialize)]
pub struct SimulateReport {
    /// The 12 posture points (cm), tip → root, then the lower incisor.
    pub posture_cm: [[f64; 2]; N_POINTS],
    /// The tract at the state reached: its length and narrowest section per place.
    pub tract: TractReport,
    /// The EPG frame at the state reached.
    pub epg: EpgReport,
    /// Jaw opening angle (°, positive = open).
    pub jaw_angle_deg: f64,
    /// Iterations, residual and times of the solve.
    pub solver: SolverReport,
    /// `static` or `dynamic`.
    pub mode: String,
    /// Mesh level.
    pub level: u32,
    /// The activation pattern, by unit name.
    pub activations: BTreeMap<String, f64>,
    /// Every effect the run built, with its calls and time.
    pub effects: Vec<EffectStats>,
    /// For the text printer: the mesh's elements, the pattern and the tract read-outs.
    #[serde(skip)]
    text: TextOnly,
}

/// What only the text printer shows.
struct TextOnly {
    elements: usize,
    act: [f64; N_UNITS],
    articulation: Articulation,
    /// Dynamic runs: the time the steps simulate (ms).
    simulated_ms: Option<f64>,
}

/// The tract of [`SimulateReport`]: length glottis → incisors and the constrictions.
#[derive(Serialize)]
pub struct TractReport {
    /// Length glottis → incisors (cm).
    pub length_cm: f64,
    /// The narrowest section per place, glottis first.
    pub constrictions: Vec<Constriction>,
    /// The narrowest of them above the larynx.
    pub narrowest: Option<Constriction>,
}

/// The solver figures of [`SimulateReport`].
#[derive(Serialize)]
pub struct SolverReport {
    /// Newton iterations (summed over the steps of a dynamic run).
    pub iterations: usize,
    /// Largest generalized force left at the end (N).
    pub residual: f64,
    /// Wall time of the whole run, rest equilibrium included (ms).
    pub wall_ms: f64,
    /// Dynamic runs: wall time of the steps alone (ms).
    pub steps_ms: Option<f64>,
    /// Dynamic runs: simulated time over the steps' wall time.
    pub realtime_factor: Option<f64>,
}

/// The EPG frame as `--json` gives it.
#[derive(Serialize)]
pub struct EpgReport {
    /// Row by row (row 1 first), 1 for a contact.
    pub rows: Vec<Vec<u8>>,
    /// Electrodes in contact.
    pub contacts: usize,
    /// Contacts per zone.
    pub zones: EpgZones,
    /// Rows with every electrode in contact (0-based).
    pub full_rows: Vec<usize>,
    /// Whether either side has contact.
    pub lateral_contact: bool,
}

/// Contacts per zone of the palate.
#[derive(Serialize)]
pub struct EpgZones {
    /// Rows 1–2.
    pub alveolar: ZoneCount,
    /// Rows 3–5.
    pub palatal: ZoneCount,
    /// Rows 6–8.
    pub velar: ZoneCount,
}

/// Electrodes on in a zone, of all the zone has.
#[derive(Serialize)]
pub struct ZoneCount {
    /// In contact.
    pub on: usize,
    /// In the zone.
    pub of: usize,
}

/// The checked request: the pattern and the simulator it drives.
struct Request {
    act: [f64; N_UNITS],
    sim: Simulator,
}

fn request(args: &SimulateArgs) -> Result<Request> {
    let act =
        parse_activations(&args.act).map_err(|m| GlossaError::Invalid(format!("--act: {m}")))?;
    if !(args.dt > 0.0 && args.dt.is_finite()) || args.dt > 0.05 {
        return Err(GlossaError::Invalid(format!(
            "--dt {}: must lie in (0, 0.05] s",
            args.dt
        )));
    }
    if !(args.duration > 0.0 && args.duration.is_finite()) || args.duration > 10.0 {
        return Err(GlossaError::Invalid(format!(
            "--duration {}: must lie in (0, 10] s",
            args.duration
        )));
    }
    let opts = args.effect_options()?;
    let model = match &args.speaker {
        Some(p) => Model::build(crate::speaker::anatomy::Speaker::load(p)?, args.level)?,
        None => Model::default_model(args.level)?,
    };
    Ok(Request {
        act,
        sim: Simulator::new(model, &opts),
    })
}

/// What a solve gives: iterations, residual and, for a dynamic run, the steps' own wall time
/// and the time they simulate (ms).
struct Solved {
    iterations: usize,
    residual: f64,
    steps_ms: Option<(f64, f64)>,
}

/// One recording frame at time `t` with its solver figures.
fn frame(
    sim: &Simulator,
    act: &[f64; N_UNITS],
    t: f64,
    its: usize,
    res: Option<f64>,
    ms: f64,
) -> crate::record::Frame {
    crate::record::Frame::from_sim(sim, act)
        .at_time(t)
        .with_solver(crate::record::SolverStats {
            newton_iterations: its,
            residual: res,
            wall_ms: ms,
        })
}

fn solve_static(
    sim: &mut Simulator,
    act: &[f64; N_UNITS],
    rec: &mut Option<Recorder>,
) -> Result<Solved> {
    let st = sim.equilibrate(act, 0.0)?;
    if let Some(r) = rec.as_mut() {
        r.record(frame(
            sim,
            act,
            0.0,
            st.iterations,
            Some(st.residual),
            st.wall_ms,
        ));
    }
    Ok(Solved {
        iterations: st.iterations,
        residual: st.residual,
        steps_ms: None,
    })
}

fn solve_dynamic(
    sim: &mut Simulator,
    act: &[f64; N_UNITS],
    args: &SimulateArgs,
    rec: &mut Option<Recorder>,
) -> Result<Solved> {
    let integrator = match args.integrator {
        IntegratorArg::Trapezoidal => Integrator::Trapezoidal,
        IntegratorArg::BackwardEuler => Integrator::BackwardEuler,
    };
    let scheme = match args.scheme {
        SchemeArg::Exact => Scheme::Exact,
        SchemeArg::SemiImplicit => Scheme::SemiImplicit,
        SchemeArg::Tracking => Scheme::Tracking,
    };
    sim.set_step_options(scheme.step_options(integrator));
    // Settle at rest first, then switch the pattern on at t = 0.
    sim.equilibrate(&[0.0; N_UNITS], 0.0)?;
    let mut st = sim.start_dynamic(act, 0.0)?;
    let steps = (args.duration / args.dt).round().max(1.0) as usize;
    if let Some(r) = rec.as_mut() {
        r.record(frame(sim, act, 0.0, 0, None, 0.0));
    }
    let (mut its, mut stepping) = (0, 0.0);
    for _ in 0..steps {
        let ts = Instant::now();
        let n = sim.step(&mut st, act, args.dt)?.newton_iterations;
        let ms = ts.elapsed().as_secs_f64() * 1e3;
        stepping += ms;
        its += n;
        if let Some(r) = rec.as_mut() {
            r.record(frame(sim, act, st.t, n, None, ms));
        }
    }
    let residual = sim
        .residual(&st.q, act, st.t)
        .map_err(|e| crate::solve::statics::eval_error(e, "final state"))?;
    Ok(Solved {
        iterations: its,
        residual,
        steps_ms: Some((stepping, steps as f64 * args.dt * 1e3)),
    })
}

/// `glossa simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let Request { act, mut sim } = request(args)?;
    let mut rec = args.rec.open(&sim)?;
    let t0 = Instant::now();
    let solved = match args.mode {
        Mode::Static => solve_static(&mut sim, &act, &mut rec)?,
        Mode::Dynamic => solve_dynamic(&mut sim, &act, args, &mut rec)?,
    };
    let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    crate::record::finish(rec)?;
    let rep = report(&sim, args, act, &solved, wall_ms)?;
    super::print_report(&rep, args.json, print_text)
}

fn report(
    sim: &Simulator,
    args: &SimulateArgs,
    act: [f64; N_UNITS],
    solved: &Solved,
    wall_ms: f64,
) -> Result<SimulateReport> {
    let posture = sim.posture();
    if posture.to_vec().iter().any(|v| !v.is_finite()) {
        return Err(GlossaError::Solver("non-finite posture".into()));
    }
    let articulation = Articulation::of(sim)?;
    Ok(SimulateReport {
        posture_cm: posture.0,
        tract: articulation.tract_report(),
        epg: articulation.epg_report(),
        jaw_angle_deg: sim.jaw_angle_deg(),
        solver: SolverReport {
            iterations: solved.iterations,
            residual: solved.residual,
            wall_ms,
            steps_ms: solved.steps_ms.map(|(ms, _)| ms),
            realtime_factor: solved.steps_ms.map(|(ms, sim_ms)| sim_ms / ms),
        },
        mode: format!("{:?}", args.mode).to_lowercase(),
        level: args.level,
        activations: activation_map(&act),
        effects: sim.effect_stats().to_vec(),
        text: TextOnly {
            elements: sim.model().elements.len(),
            act,
            articulation,
            simulated_ms: solved.steps_ms.map(|(_, sim_ms)| sim_ms),
        },
    })
}

/// The activations by unit name (every unit, zeros included).
pub fn activation_map(act: &[f64; N_UNITS]) -> BTreeMap<String, f64> {
    UNIT_NAMES
        .iter()
        .zip(act.iter())
        .map(|(n, a)| (n.to_string(), *a))
        .collect()
}

/// The text printer of `glossa simulate`.
fn print_text(r: &SimulateReport) {
    let mode = if r.mode == "static" {
        "Static"
    } else {
        "Dynamic"
    };
    println!(
        "glossa simulate — level {} ({} elements), {mode}",
        r.level, r.text.elements
    );
    println!("activations: {}", super::format_activations(&r.text.act));
    super::print_posture(&crate::posture::Posture(r.posture_cm));
    println!("jaw opening: {:+.3}°", r.jaw_angle_deg);
    r.text.articulation.print();
    let s = &r.solver;
    println!(
        "solver: {} iterations, residual {:.2e}, {:.1} ms",
        s.iterations, s.residual, s.wall_ms
    );
    if let (Some(ms), Some(simulated_ms)) = (s.steps_ms, r.text.simulated_ms) {
        println!(
            "steps: {ms:.1} ms for {simulated_ms:.0} ms simulated ({:.1}× real time; \
             the rest equilibrium before them is in the total)",
            simulated_ms / ms
        );
    }
}

/// What the tract looks like at the state reached: the narrowest section per place and the EPG
/// frame (thesis §2.5.2's area function; the Reading palate of [`crate::acoustics::area3d::epg`]).
pub struct Articulation {
    pub length_cm: f64,
    pub constrictions: Vec<Constriction>,
    pub epg: EpgFrame,
}

impl Articulation {
    pub fn of(sim: &Simulator) -> Result<Articulation> {
        let ext = Extractor::new(sim.model());
        let tract = ext.extract_sim(sim)?;
        let lm = Landmarks::new(&sim.model().speaker);
        let epg = Palate::new(&sim.model().speaker).frame(&ext.surface, &sim.positions());
        Ok(Articulation {
            length_cm: tract.length_cm(),
            constrictions: constrictions(&tract, &lm),
            epg,
        })
    }

    /// The tract's length and constrictions, with the narrowest above the larynx.
    pub fn tract_report(&self) -> TractReport {
        TractReport {
            length_cm: self.length_cm,
            constrictions: self.constrictions.clone(),
            narrowest: narrowest(&self.constrictions),
        }
    }

    /// The EPG frame: rows, contact counts per zone, full rows, lateral contact.
    pub fn epg_report(&self) -> EpgReport {
        let zone = |z: Zone| {
            let (on, of) = self.epg.zone_count(z);
            ZoneCount { on, of }
        };
        EpgReport {
            rows: self
                .epg
                .rows
                .iter()
                .map(|r| r.iter().map(|&c| c as u8).collect())
                .collect(),
            contacts: self.epg.count(),
            zones: EpgZones {
                alveolar: zone(Zone::Alveolar),
                palatal: zone(Zone::Palatal),
                velar: zone(Zone::Velar),
            },
            full_rows: self.epg.full_rows(),
            lateral_contact: self.epg.lateral_contact(),
        }
    }

    pub fn print(&self) {
        println!(
            "tract: {:.2} cm glottis → incisors; narrowest section per place:",
            self.length_cm
        );
        for c in &self.constrictions {
            let closed = if c.closed_cm > 0.0 {
                format!(", closed over {:.2} cm", c.closed_cm)
            } else {
                String::new()
            };
            println!(
                "  {:<9} {:6.3} cm² at {:5.1} cm from the glottis{closed}",
                c.place.name(),
                c.min_area_cm2,
                c.at_cm
            );
        }
        println!(
            "EPG (Reading 62, row 1 = alveolar at top; {} contacts):",
            self.epg.count()
        );
        for line in self.epg.palatogram().lines() {
            println!("  {line}");
        }
    }
}
