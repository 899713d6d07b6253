//! `glossa bench`: what equilibria and time steps cost (one thread), per mesh level.
use crate::error::Result;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::sim::Simulator;
use crate::solve::dynamic::StepOptions;
use crate::speaker::anatomy::Speaker;
use crate::system::build::EffectOptions;
use clap::Args;
use std::collections::BTreeMap;
use std::time::Instant;

use super::bench_report::{
    markdown, print_text, AcousticsBench, ArtisynthBench, BenchReport, ColdRun, EffectsRow,
    ExactRun, LevelBench, MedianFirst, MedianMax, PerEffect, Runs, StaticCold, StaticContact,
    Stats, StepMs, StepMsOrNull, TrackingRun,
};

/// Benchmark static equilibria and dynamic steps (single thread).
///
/// Example: glossa bench --json
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Mesh levels to measure.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub levels: Vec<u32>,
    /// Also measure what each effect costs (tissue + gravity → + muscles → + mixed u–P →
    /// + contact) on the /i/-like closure.
    #[arg(long)]
    pub effects: bool,
    /// Also time the acoustics: one transfer function and formant extraction (80 sections ×
    /// 1024 frequencies), one area-function extraction of the 3D model, and one second of
    /// time-domain synthesis of a moving tract at 16 and 44.1 kHz.
    #[arg(long)]
    pub acoustics: bool,
    /// Also benchmark the imported ArtiSynth tongue found in this folder.
    #[arg(long)]
    pub artisynth: Option<std::path::PathBuf>,
    /// Speaker file (default: the built-in speaker), e.g. one with the thesis's muscle law.
    #[arg(long)]
    pub speaker: Option<std::path::PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Print the result as the tables of docs/performance.md, with the machine named.
    #[arg(long, conflicts_with = "json")]
    pub markdown: bool,
}

/// The patterns timed: each unit alone at 0.2, plus three mixtures.
pub fn bench_patterns() -> Vec<[f64; N_UNITS]> {
    let mut pats = Vec::new();
    for u in 0..N_UNITS {
        let mut a = [0.0; N_UNITS];
        a[u] = 0.2;
        pats.push(a);
    }
    for mix in [
        [(2, 0.3), (15, 0.2)],
        [(3, 0.2), (16, 0.3)],
        [(4, 0.2), (5, 0.1)],
    ] {
        let mut a = [0.0; N_UNITS];
        for (u, v) in mix {
            a[u] = v;
        }
        pats.push(a);
    }
    pats
}

/// The `glossa bench` measurements of one mesh level of a speaker.
pub fn bench_level(speaker: &Speaker, level: u32) -> Result<LevelBench> {
    let model = Model::build(speaker.clone(), level)?;
    let n_el = model.elements.len();
    let mut sim = Simulator::new(model, &EffectOptions::default());
    let rest = sim.rest_q();
    // Cold: no rest cache (every solve factors its own first tangent); then the default solver,
    // whose first solve from rest caches the rest factorisation the others start from.
    let pats = bench_patterns();
    sim.quasi_newton_mut().rest_cache = false;
    let cold = time_statics(&mut sim, &rest, &pats)?;
    sim.quasi_newton_mut().rest_cache = true;
    sim.clear_rest_cache();
    let warm = time_statics(&mut sim, &rest, &pats)?;
    // The same solves with every contact pair built (tongue against palate, velum, pharynx,
    // teeth), the configuration closures are made in.
    let with_contact = {
        let opts = EffectOptions {
            contact: crate::system::build::ContactPair::ALL.to_vec(),
            ..Default::default()
        };
        let mut sim = Simulator::new(sim.model().clone(), &opts);
        time_statics(&mut sim, &rest, &pats)?
    };
    // Dynamics: settle at rest, then 200 ms of GGp = 0.3 at dt = 5 ms, with the semi-implicit
    // scheme (one Newton iteration per step on one factorisation), the same with the secant
    // check (tracking) and exact Newton per step; each ends compared with the static equilibrium.
    let (a, target) = dynamic_target(&mut sim, &rest)?;
    // The fast path starts on a passive step matrix cached per start state and dt: a fresh
    // simulator's first run factors it (cold), every later run from rest reuses it.
    sim.clear_start_cache();
    // A scheme that fails on this mesh is reported (`dynamic_errors`, null figures), as for the
    // ArtiSynth tongue, instead of discarding the other measurements.
    let mut errors = BTreeMap::new();
    let mut time = |name: &str, opts, runs| {
        time_dynamics(&mut sim, &rest, &a, opts, &target, runs)
            .map_err(|e| errors.insert(name.to_string(), e.to_string()))
            .ok()
    };
    let dyn_cold = time("semi_implicit_cold", StepOptions::semi_implicit(), 1);
    let fast = time("semi_implicit", StepOptions::semi_implicit(), 5);
    let track = time("tracking", StepOptions::semi_implicit_tracking(), 1);
    let exact = time("exact_newton", StepOptions::default(), 1);
    Ok(LevelBench {
        level,
        elements: n_el,
        dofs: sim.n_dofs(),
        static_equilibrium_ms: Stats::of(warm.ms),
        static_equilibrium_fastest_ms: Stats::of(warm.fastest_ms),
        static_contact: StaticContact {
            equilibrium_ms: Stats::of(with_contact.ms),
            fastest_ms: Stats::of(with_contact.fastest_ms),
            newton_iterations: Stats::of(with_contact.iterations),
        },
        newton_iterations: Stats::of(warm.iterations),
        static_factorizations_per_solve: warm.factorizations,
        static_rest_cache: "the first solve from rest caches the factorised rest tangent (zero activation); the others start from it",
        static_cold: StaticCold {
            equilibrium_ms: Stats::of(cold.ms),
            newton_iterations: Stats::of(cold.iterations),
            factorizations_per_solve: cold.factorizations,
        },
        dynamic_scheme: SEMI_IMPLICIT,
        dynamic_factorizations: fast.as_ref().map(|t| t.factorizations),
        dynamic_step_ms: fast.as_ref().map(DynTiming::step_ms),
        realtime_factor_dt5ms: fast.as_ref().map(|t| t.realtime),
        realtime_factor_dt5ms_steady: fast.as_ref().map(|t| t.realtime_steady),
        realtime_factor_dt5ms_runs: fast.as_ref().map(DynTiming::runs),
        realtime_factor_dt5ms_fastest_steps: fast.as_ref().map(|t| t.realtime_fastest_steps),
        dynamic_end_to_static_cm: fast.as_ref().map(|t| t.end_cm),
        dynamic_start_cache: "runs from the rest state reuse its factorised passive step matrix (cached per start state, time and dt); `dynamic_cold` is a fresh simulator's first run, which factors it",
        dynamic_cold: dyn_cold.as_ref().map(DynTiming::cold),
        dynamic_tracking: track.as_ref().map(DynTiming::tracking),
        dynamic_exact_newton: exact.as_ref().map(DynTiming::exact),
        dynamic_errors: errors,
    })
}

/// The scheme of the dynamic figures.
const SEMI_IMPLICIT: &str = "semi-implicit (trapezoidal, 1 Newton iteration, reused factorisation)";

/// Static solves of the bench patterns from rest: wall times, iterations, mean factorisations.
struct StaticTiming {
    /// The first pass's wall time per pattern (ms).
    ms: Vec<f64>,
    /// Each pattern's fastest of [`STATIC_PASSES`] solves (ms).
    fastest_ms: Vec<f64>,
    iterations: Vec<f64>,
    factorizations: f64,
}

/// Passes over the static patterns. Every pass does the same work (the solves are
/// deterministic), so a pattern's fastest time is its cost without the scheduler's interruptions.
const STATIC_PASSES: usize = 5;

fn time_statics(
    sim: &mut Simulator,
    rest: &[f64],
    pats: &[[f64; N_UNITS]],
) -> Result<StaticTiming> {
    let mut t = StaticTiming {
        ms: Vec::new(),
        fastest_ms: vec![f64::INFINITY; pats.len()],
        iterations: Vec::new(),
        factorizations: 0.0,
    };
    for pass in 0..STATIC_PASSES {
        for (i, a) in pats.iter().enumerate() {
            sim.set_q(rest);
            let t0 = Instant::now();
            let st = sim.equilibrate(a, 0.0)?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            t.fastest_ms[i] = t.fastest_ms[i].min(ms);
            if pass == 0 {
                t.ms.push(ms);
                t.iterations.push(st.iterations as f64);
                t.factorizations += st.factorizations as f64 / pats.len() as f64;
            }
        }
    }
    Ok(t)
}

/// The pattern the dynamic runs apply (GGp = 0.3) and its static equilibrium from rest, the
/// posture each run ends compared with.
fn dynamic_target(
    sim: &mut Simulator,
    rest: &[f64],
) -> Result<([f64; N_UNITS], crate::posture::Posture)> {
    let mut a = [0.0; N_UNITS];
    a[2] = 0.3;
    sim.set_q(rest);
    sim.equilibrate(&a, 0.0)?;
    Ok((a, sim.posture()))
}

/// Timings of 40 steps of 5 ms (200 ms) from the rest equilibrium under `a`.
struct DynTiming {
    median: f64,
    max: f64,
    /// The first step, which evaluates the tangent and factors the step matrix (ms).
    first: f64,
    realtime: f64,
    /// Real-time factor of the 39 steps after the first.
    realtime_steady: f64,
    /// Largest posture-point distance from the static equilibrium at the end (cm).
    end_cm: f64,
    /// Factorisations of the step matrix over the run.
    factorizations: usize,
    /// Runs timed (the one with the median real-time factor is reported) and the range of their
    /// real-time factors.
    runs: usize,
    realtime_min: f64,
    realtime_max: f64,
    /// Real-time factor from each step's fastest time over the runs.
    realtime_fastest_steps: f64,
}

impl DynTiming {
    fn step_ms(&self) -> StepMs {
        StepMs {
            median: self.median,
            max: self.max,
            first: self.first,
        }
    }
    fn runs(&self) -> Runs {
        Runs {
            runs: self.runs,
            min: self.realtime_min,
            max: self.realtime_max,
        }
    }
    fn cold(&self) -> ColdRun {
        ColdRun {
            step_ms: MedianFirst {
                median: self.median,
                first: self.first,
            },
            realtime_factor_dt5ms: self.realtime,
            end_to_static_cm: self.end_cm,
        }
    }
    fn tracking(&self) -> TrackingRun {
        TrackingRun {
            step_ms: self.step_ms(),
            realtime_factor_dt5ms: self.realtime,
            realtime_factor_dt5ms_steady: self.realtime_steady,
            end_to_static_cm: self.end_cm,
            factorizations: self.factorizations,
        }
    }
    fn exact(&self) -> ExactRun {
        ExactRun {
            step_ms: MedianMax {
                median: self.median,
                max: self.max,
            },
            realtime_factor_dt5ms: self.realtime,
            end_to_static_cm: self.end_cm,
        }
    }
}

/// 40 steps of 5 ms from the rest equilibrium under `a`, `runs` times (all from the same rest
/// state): the run with the median real-time factor, with the range over all of them (a single
/// short run is at the mercy of the scheduler; the median of several less so), and the factor
/// from each step's fastest time over the runs (every run does the same work, so that is its
/// cost without the scheduler's interruptions).
fn time_dynamics(
    sim: &mut Simulator,
    rest: &[f64],
    a: &[f64; N_UNITS],
    opts: StepOptions,
    target: &crate::posture::Posture,
    runs: usize,
) -> Result<DynTiming> {
    let saved = *sim.step_options();
    let mut one = || -> Result<(DynTiming, Vec<f64>)> {
        sim.set_q(rest);
        sim.equilibrate(&[0.0; N_UNITS], 0.0)?;
        sim.set_step_options(opts);
        let mut st = sim.start_dynamic(a, 0.0)?;
        let (mut steps, mut factorizations) = (Vec::new(), 0);
        for _ in 0..40 {
            let t0 = Instant::now();
            factorizations += sim.step(&mut st, a, 0.005)?.factorizations;
            steps.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        let total: f64 = steps.iter().sum();
        let first = steps[0];
        let mut sorted = steps.clone();
        sorted.sort_by(f64::total_cmp);
        let timing = DynTiming {
            median: sorted[sorted.len() / 2],
            max: sorted[sorted.len() - 1],
            first,
            realtime: 200.0 / total,
            realtime_steady: 195.0 / (total - first),
            end_cm: sim.posture().max_distance(target),
            factorizations,
            runs: 1,
            realtime_min: 200.0 / total,
            realtime_max: 200.0 / total,
            realtime_fastest_steps: 200.0 / total,
        };
        Ok((timing, steps))
    };
    let all = (0..runs.max(1)).map(|_| one()).collect::<Result<Vec<_>>>();
    sim.set_step_options(saved);
    let (mut all, steps): (Vec<DynTiming>, Vec<Vec<f64>>) = all?.into_iter().unzip();
    let fastest_total: f64 = (0..steps[0].len())
        .map(|k| steps.iter().map(|s| s[k]).fold(f64::INFINITY, f64::min))
        .sum();
    all.sort_by(|x, y| x.realtime.total_cmp(&y.realtime));
    let (lo, hi) = (all[0].realtime, all[all.len() - 1].realtime);
    let mut mid = all.swap_remove(all.len() / 2);
    mid.runs = all.len() + 1;
    mid.realtime_min = lo;
    mid.realtime_max = hi;
    mid.realtime_fastest_steps = 200.0 / fastest_total;
    Ok(mid)
}

/// What each effect costs: the same /i/-like pattern solved with a growing set of effects; per
/// configuration the static solve time (median of 5) and each effect's share.
pub fn bench_effects(speaker: &Speaker, level: u32) -> Result<Vec<EffectsRow>> {
    let a = crate::muscle::units::parse_activations("GGp=1,Ta=1,Tm=1,Tp=1,MH=1,JC=0.5")
        .map_err(crate::error::GlossaError::Invalid)?;
    let mut rows = Vec::new();
    for (label, opts) in effect_configs() {
        let mut sim = Simulator::new(Model::build(speaker.clone(), level)?, &opts);
        let mut times = Vec::new();
        let mut iters = 0;
        for _ in 0..5 {
            sim.reset_to_rest();
            sim.reset_stats();
            let t0 = Instant::now();
            iters = sim.equilibrate(&a, 0.0)?.iterations;
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let per_effect = sim
            .effect_stats()
            .iter()
            .map(|e| PerEffect {
                name: e.name.clone(),
                calls: e.calls,
                ms: e.ms,
                queries: e.queries,
            })
            .collect();
        rows.push(EffectsRow {
            effects: label,
            static_solve_ms: times[2],
            newton_iterations: iters,
            per_effect,
        });
    }
    Ok(rows)
}

/// The effect sets of [`bench_effects`], each adding one effect to the one before.
fn effect_configs() -> [(&'static str, EffectOptions); 4] {
    use crate::system::build::{ContactPair, Incompressibility};
    [
        (
            "tissue + gravity",
            EffectOptions {
                units: [false; N_UNITS],
                incompressibility: Incompressibility::None,
                ..Default::default()
            },
        ),
        (
            "+ muscles",
            EffectOptions {
                incompressibility: Incompressibility::None,
                ..Default::default()
            },
        ),
        ("+ mixed u-P", EffectOptions::default()),
        (
            "+ contact",
            EffectOptions {
                contact: ContactPair::ALL.to_vec(),
                ..Default::default()
            },
        ),
    ]
}

/// `glossa bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    let speaker = match &args.speaker {
        Some(path) => Speaker::load(path)?,
        None => Speaker::default_speaker(),
    };
    let levels = args
        .levels
        .iter()
        .map(|&l| bench_level(&speaker, l))
        .collect::<Result<Vec<_>>>()?;
    let artisynth = args.artisynth.as_deref().map(artisynth_bench).transpose()?;
    let effects = args
        .effects
        .then(|| bench_effects(&speaker, 1))
        .transpose()?;
    let acoustics = args.acoustics.then(|| AcousticsBench {
        tube: crate::acoustics::bench::bench(),
        area_function: crate::acoustics::area3d::bench::bench(),
    });
    let first = levels.first();
    let rep = BenchReport {
        effects,
        acoustics,
        artisynth,
        static_equilibrium_ms: first.map(|l| l.static_equilibrium_ms),
        dynamic_step_ms: first.and_then(|l| l.dynamic_step_ms),
        realtime_factor_dt5ms: first.and_then(|l| l.realtime_factor_dt5ms),
        levels,
    };
    if args.markdown {
        print!("{}", markdown(&rep));
        return Ok(());
    }
    super::print_report(&rep, args.json, print_text)
}

/// [`artisynth_bench`] as the JSON `glossa bench --json` gives under `artisynth`.
pub fn bench_artisynth(dir: &std::path::Path) -> Result<serde_json::Value> {
    serde_json::to_value(artisynth_bench(dir)?)
        .map_err(|e| crate::error::GlossaError::Invalid(e.to_string()))
}

/// [`bench_level`] for the imported ArtiSynth tongue in `dir` (default speaker's bones), with the
/// same keys, so the real 740-hex mesh can be compared with the fan meshes. Only units that
/// have fibres on this mesh are timed (a unit without fibres would time an empty solve).
pub fn artisynth_bench(dir: &std::path::Path) -> Result<ArtisynthBench> {
    let model = crate::speaker::import::model::artisynth_model(dir, &Speaker::default_speaker())?;
    let n_el = model.elements.len();
    let with_fibres: Vec<usize> = (0..N_UNITS)
        .filter(|&u| !model.units[u].is_empty())
        .collect();
    let mut sim = Simulator::new(model, &EffectOptions::default());
    let rest = sim.rest_q();
    let pats: Vec<[f64; N_UNITS]> = with_fibres
        .iter()
        .map(|&u| std::array::from_fn(|k| if k == u { 0.2 } else { 0.0 }))
        .collect();
    let statics = time_statics(&mut sim, &rest, &pats)?;
    let (a, target) = dynamic_target(&mut sim, &rest)?;
    // A failing run is part of what this benchmark measures on this mesh: it is reported in the
    // JSON (`dynamic_errors`, null figures) instead of discarding the static timings.
    // Cold (a fresh start-state factorisation) then warm, as for the fan meshes.
    sim.clear_start_cache();
    let semi = StepOptions::semi_implicit();
    let mut errors = BTreeMap::new();
    let mut time = |name: &str, opts, runs| {
        time_dynamics(&mut sim, &rest, &a, opts, &target, runs)
            .map_err(|e| errors.insert(name.to_string(), e.to_string()))
            .ok()
    };
    let cold = time("semi_implicit_cold", semi, 1);
    let fast = cold.as_ref().and_then(|_| time("semi_implicit", semi, 3));
    let exact = time("exact_newton", StepOptions::default(), 1);
    let fast = fast.as_ref();
    Ok(ArtisynthBench {
        mesh: "artisynth",
        elements: n_el,
        dofs: sim.n_dofs(),
        units_timed: with_fibres
            .iter()
            .map(|&u| crate::muscle::units::UNIT_NAMES[u])
            .collect(),
        static_equilibrium_ms: Stats::of(statics.ms),
        static_equilibrium_fastest_ms: Stats::of(statics.fastest_ms),
        newton_iterations: Stats::of(statics.iterations),
        static_factorizations_per_solve: statics.factorizations,
        dynamic_scheme: SEMI_IMPLICIT,
        dynamic_factorizations: fast.map(|t| t.factorizations),
        dynamic_step_ms: StepMsOrNull {
            median: fast.map(|t| t.median),
            max: fast.map(|t| t.max),
            first: fast.map(|t| t.first),
        },
        realtime_factor_dt5ms: fast.map(|t| t.realtime),
        realtime_factor_dt5ms_steady: fast.map(|t| t.realtime_steady),
        realtime_factor_dt5ms_runs: fast.map(DynTiming::runs),
        realtime_factor_dt5ms_fastest_steps: fast.map(|t| t.realtime_fastest_steps),
        dynamic_end_to_static_cm: fast.map(|t| t.end_cm),
        dynamic_cold: cold.as_ref().map(DynTiming::cold),
        dynamic_exact_newton: exact.as_ref().map(DynTiming::exact),
        dynamic_errors: errors,
    })
}
