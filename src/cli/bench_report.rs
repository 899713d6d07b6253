//! What `glossa bench` reports: the serialised report of `--json`, its text printer and the
//! tables of `--markdown` (docs/performance.md).
use serde::Serialize;
use std::collections::BTreeMap;

/// What `glossa bench --json` prints.
#[derive(Debug, Default, Serialize)]
pub struct BenchReport {
    /// With --effects: what each effect costs on the /i/-like closure, level 1.
    pub effects: Option<Vec<EffectsRow>>,
    /// With --acoustics: the tube model's and the area-function extraction's timings.
    pub acoustics: Option<AcousticsBench>,
    /// With --artisynth: the imported ArtiSynth tongue.
    pub artisynth: Option<ArtisynthBench>,
    /// The first level's static equilibrium times (ms).
    pub static_equilibrium_ms: Option<Stats>,
    /// The first level's semi-implicit step times (ms).
    pub dynamic_step_ms: Option<StepMs>,
    /// The first level's real-time factor at dt = 5 ms.
    pub realtime_factor_dt5ms: Option<f64>,
    /// One entry per mesh level measured.
    pub levels: Vec<LevelBench>,
}

/// Median, maximum and count of a set of measurements.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Stats {
    /// The median.
    pub median: f64,
    /// The largest.
    pub max: f64,
    /// How many.
    pub n: usize,
}

impl Stats {
    /// The statistics of `v` (not empty).
    pub fn of(mut v: Vec<f64>) -> Stats {
        v.sort_by(f64::total_cmp);
        Stats {
            median: v[v.len() / 2],
            max: v[v.len() - 1],
            n: v.len(),
        }
    }
}

/// The measurements of one fan-mesh level.
#[derive(Debug, Default, Serialize)]
pub struct LevelBench {
    /// Mesh level.
    pub level: u32,
    /// Hexahedra.
    pub elements: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Static equilibria of the bench patterns from rest, rest cache on (ms).
    pub static_equilibrium_ms: Stats,
    /// Each pattern's fastest of 5 solves from rest (ms): every solve of a pattern does the same
    /// work, so this is its cost without the scheduler's interruptions.
    pub static_equilibrium_fastest_ms: Stats,
    /// Their Newton iterations.
    pub newton_iterations: Stats,
    /// Mean factorisations per solve.
    pub static_factorizations_per_solve: f64,
    /// What the rest cache is.
    pub static_rest_cache: &'static str,
    /// The same solves without the rest cache.
    pub static_cold: StaticCold,
    /// The same solves with every contact pair built.
    pub static_contact: StaticContact,
    /// The scheme of the dynamic figures.
    pub dynamic_scheme: &'static str,
    /// Factorisations of the step matrix over the semi-implicit run.
    pub dynamic_factorizations: Option<usize>,
    /// Semi-implicit step times (ms).
    pub dynamic_step_ms: Option<StepMs>,
    /// Real-time factor of 200 ms at dt = 5 ms from rest (the median run).
    pub realtime_factor_dt5ms: Option<f64>,
    /// The same after the first step.
    pub realtime_factor_dt5ms_steady: Option<f64>,
    /// Runs timed and the range of their real-time factors.
    pub realtime_factor_dt5ms_runs: Option<Runs>,
    /// Real-time factor from each step's fastest time over the runs: every run does the same
    /// work, so this is its cost without the scheduler's interruptions.
    pub realtime_factor_dt5ms_fastest_steps: Option<f64>,
    /// Largest posture-point distance from the static equilibrium after 200 ms (cm).
    pub dynamic_end_to_static_cm: Option<f64>,
    /// What the start cache is.
    pub dynamic_start_cache: &'static str,
    /// A fresh simulator's first run, which factors the start step matrix.
    pub dynamic_cold: Option<ColdRun>,
    /// Semi-implicit with the secant check.
    pub dynamic_tracking: Option<TrackingRun>,
    /// Exact Newton per step.
    pub dynamic_exact_newton: Option<ExactRun>,
    /// Schemes that failed on this mesh, with the error.
    pub dynamic_errors: BTreeMap<String, String>,
}

/// The imported ArtiSynth tongue's measurements: [`LevelBench`]'s keys where they apply.
#[derive(Debug, Default, Serialize)]
pub struct ArtisynthBench {
    /// Always `artisynth`.
    pub mesh: &'static str,
    /// Hexahedra.
    pub elements: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// The units with fibres on this mesh, the ones timed.
    pub units_timed: Vec<&'static str>,
    /// Static equilibria of each timed unit at 0.2 from rest (ms).
    pub static_equilibrium_ms: Stats,
    /// Each unit's fastest of 5 solves from rest (ms).
    pub static_equilibrium_fastest_ms: Stats,
    /// Their Newton iterations.
    pub newton_iterations: Stats,
    /// Mean factorisations per solve.
    pub static_factorizations_per_solve: f64,
    /// The scheme of the dynamic figures.
    pub dynamic_scheme: &'static str,
    /// Factorisations of the step matrix over the semi-implicit run.
    pub dynamic_factorizations: Option<usize>,
    /// Semi-implicit step times (ms; null where the run failed).
    pub dynamic_step_ms: StepMsOrNull,
    /// Real-time factor at dt = 5 ms from rest (the median run).
    pub realtime_factor_dt5ms: Option<f64>,
    /// The same after the first step.
    pub realtime_factor_dt5ms_steady: Option<f64>,
    /// Runs timed and the range of their real-time factors.
    pub realtime_factor_dt5ms_runs: Option<Runs>,
    /// Real-time factor from each step's fastest time over the runs: every run does the same
    /// work, so this is its cost without the scheduler's interruptions.
    pub realtime_factor_dt5ms_fastest_steps: Option<f64>,
    /// Largest posture-point distance from the static equilibrium after 200 ms (cm).
    pub dynamic_end_to_static_cm: Option<f64>,
    /// A fresh simulator's first run.
    pub dynamic_cold: Option<ColdRun>,
    /// Exact Newton per step.
    pub dynamic_exact_newton: Option<ExactRun>,
    /// Schemes that failed on this mesh, with the error.
    pub dynamic_errors: BTreeMap<String, String>,
}

/// Step times of a run (ms).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StepMs {
    /// Median step.
    pub median: f64,
    /// Slowest step.
    pub max: f64,
    /// The first step, which evaluates the tangent and factors the step matrix.
    pub first: f64,
}

/// [`StepMs`] with each figure null when the run failed.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StepMsOrNull {
    /// Median step.
    pub median: Option<f64>,
    /// Slowest step.
    pub max: Option<f64>,
    /// The first step.
    pub first: Option<f64>,
}

/// Runs timed and the range of their real-time factors.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Runs {
    /// Runs timed (the median one is reported).
    pub runs: usize,
    /// Lowest real-time factor.
    pub min: f64,
    /// Highest real-time factor.
    pub max: f64,
}

/// A fresh simulator's first run.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ColdRun {
    /// Median and first step (ms).
    pub step_ms: MedianFirst,
    /// Real-time factor at dt = 5 ms.
    pub realtime_factor_dt5ms: f64,
    /// Distance from the static equilibrium after 200 ms (cm).
    pub end_to_static_cm: f64,
}

/// Median and first step (ms).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct MedianFirst {
    /// Median step.
    pub median: f64,
    /// The first step.
    pub first: f64,
}

/// The semi-implicit run with the secant check.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct TrackingRun {
    /// Step times (ms).
    pub step_ms: StepMs,
    /// Real-time factor at dt = 5 ms.
    pub realtime_factor_dt5ms: f64,
    /// The same after the first step.
    pub realtime_factor_dt5ms_steady: f64,
    /// Distance from the static equilibrium after 200 ms (cm).
    pub end_to_static_cm: f64,
    /// Factorisations of the step matrix over the run.
    pub factorizations: usize,
}

/// The run with exact Newton per step.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ExactRun {
    /// Median and slowest step (ms).
    pub step_ms: MedianMax,
    /// Real-time factor at dt = 5 ms.
    pub realtime_factor_dt5ms: f64,
    /// Distance from the static equilibrium after 200 ms (cm).
    pub end_to_static_cm: f64,
}

/// Median and slowest step (ms).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct MedianMax {
    /// Median step.
    pub median: f64,
    /// Slowest step.
    pub max: f64,
}

/// One configuration of effects and what its static solve costs.
#[derive(Debug, Default, Serialize)]
pub struct EffectsRow {
    /// The effects built, e.g. `+ muscles`.
    pub effects: &'static str,
    /// Median static solve from rest (ms).
    pub static_solve_ms: f64,
    /// Newton iterations of the solve.
    pub newton_iterations: usize,
    /// Each effect's calls, time and queries.
    pub per_effect: Vec<PerEffect>,
}

/// One effect's share of a solve.
#[derive(Debug, Default, Serialize)]
pub struct PerEffect {
    /// The effect.
    pub name: String,
    /// Evaluations.
    pub calls: u64,
    /// Time in it (ms).
    pub ms: f64,
    /// Geometric queries (contact effects).
    pub queries: u64,
}

/// The acoustics timings, as the acoustics modules report them.
#[derive(Debug, Default, Serialize)]
pub struct AcousticsBench {
    /// One 3D area-function extraction.
    pub area_function: serde_json::Value,
    /// The tube model: transfer function, formants, synthesis.
    pub tube: serde_json::Value,
}

/// What the text and markdown tables show of one mesh (a fan level or the ArtiSynth tongue).
struct Row<'a> {
    name: String,
    elements: usize,
    dofs: usize,
    static_ms: Stats,
    static_fastest: Stats,
    contact_fastest_median: Option<f64>,
    cold_static_median: Option<f64>,
    scheme: &'a str,
    step_median: Option<f64>,
    step_first: Option<f64>,
    realtime: Option<f64>,
    runs: Option<Runs>,
    fastest_steps: Option<f64>,
    steady: Option<f64>,
    end_cm: Option<f64>,
    cold: Option<ColdRun>,
    tracking: Option<TrackingRun>,
    exact: Option<ExactRun>,
    errors: &'a BTreeMap<String, String>,
}

impl LevelBench {
    fn row(&self) -> Row<'_> {
        Row {
            name: format!("level {}", self.level),
            elements: self.elements,
            dofs: self.dofs,
            static_ms: self.static_equilibrium_ms,
            static_fastest: self.static_equilibrium_fastest_ms,
            contact_fastest_median: Some(self.static_contact.fastest_ms.median),
            cold_static_median: Some(self.static_cold.equilibrium_ms.median),
            scheme: self.dynamic_scheme,
            step_median: self.dynamic_step_ms.map(|s| s.median),
            step_first: self.dynamic_step_ms.map(|s| s.first),
            realtime: self.realtime_factor_dt5ms,
            runs: self.realtime_factor_dt5ms_runs,
            fastest_steps: self.realtime_factor_dt5ms_fastest_steps,
            steady: self.realtime_factor_dt5ms_steady,
            end_cm: self.dynamic_end_to_static_cm,
            cold: self.dynamic_cold,
            tracking: self.dynamic_tracking,
            exact: self.dynamic_exact_newton,
            errors: &self.dynamic_errors,
        }
    }
}

impl ArtisynthBench {
    fn row(&self) -> Row<'_> {
        Row {
            name: "ArtiSynth tongue".into(),
            elements: self.elements,
            dofs: self.dofs,
            static_ms: self.static_equilibrium_ms,
            static_fastest: self.static_equilibrium_fastest_ms,
            contact_fastest_median: None,
            cold_static_median: None,
            scheme: self.dynamic_scheme,
            step_median: self.dynamic_step_ms.median,
            step_first: self.dynamic_step_ms.first,
            realtime: self.realtime_factor_dt5ms,
            runs: self.realtime_factor_dt5ms_runs,
            fastest_steps: self.realtime_factor_dt5ms_fastest_steps,
            steady: self.realtime_factor_dt5ms_steady,
            end_cm: self.dynamic_end_to_static_cm,
            cold: self.dynamic_cold,
            tracking: None,
            exact: self.dynamic_exact_newton,
            errors: &self.dynamic_errors,
        }
    }
}

/// Static solves with every contact pair built.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StaticContact {
    /// Equilibrium times, first pass (ms).
    pub equilibrium_ms: Stats,
    /// Each pattern's fastest of 5 (ms).
    pub fastest_ms: Stats,
    /// Newton iterations.
    pub newton_iterations: Stats,
}

/// Static cold solves (no rest cache).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StaticCold {
    /// Equilibrium times (ms).
    pub equilibrium_ms: Stats,
    /// Newton iterations.
    pub newton_iterations: Stats,
    /// Mean factorisations per solve.
    pub factorizations_per_solve: f64,
}

impl BenchReport {
    /// The fan levels' rows, then the ArtiSynth tongue's.
    fn rows(&self) -> Vec<Row<'_>> {
        let levels = self.levels.iter().map(LevelBench::row);
        levels
            .chain(self.artisynth.iter().map(|a| a.row()))
            .collect()
    }
}

/// A figure for the text report: a missing or non-finite one as NaN.
fn num(x: Option<f64>) -> f64 {
    x.filter(|v| v.is_finite()).unwrap_or(f64::NAN)
}

/// A count for the text report, `null` when missing.
fn count(x: Option<usize>) -> String {
    x.map_or("null".into(), |n| n.to_string())
}

/// The text printer of `glossa bench`.
pub fn print_text(r: &BenchReport) {
    if let Some(a) = &r.acoustics {
        println!(
            "acoustics: {}",
            serde_json::to_string(a).unwrap_or_default()
        );
    }
    for e in r.effects.iter().flatten() {
        println!(
            "{:<18} static solve {:7.2} ms, {} Newton iterations",
            e.effects, e.static_solve_ms, e.newton_iterations
        );
    }
    for l in r.rows() {
        print_row(&l);
    }
}

fn print_row(l: &Row) {
    println!(
        "{} ({} elements, {} dofs): static equilibrium median {:.2} ms (max {:.2}{}; fastest of 5 per pattern: median {:.2}; with contact {}); {}: step median {:.2} ms (first {:.2}), {:.2}× real time at dt = 5 ms (median of {} runs from rest, {:.2}–{:.2}; {:.2}× after the first step; {:.2}× from each step's fastest run), {:.4} cm from static after 200 ms; exact Newton {:.2}×",
        l.name,
        l.elements,
        l.dofs,
        num(Some(l.static_ms.median)),
        num(Some(l.static_ms.max)),
        match l.cold_static_median.filter(|c| c.is_finite()) {
            Some(c) => format!("; without the rest cache {c:.2}"),
            None => String::new(),
        },
        num(Some(l.static_fastest.median)),
        match l.contact_fastest_median {
            Some(c) => format!("{c:.2} ms"),
            None => "not measured".into(),
        },
        l.scheme,
        num(l.step_median),
        num(l.step_first),
        num(l.realtime),
        count(l.runs.map(|r| r.runs)),
        num(l.runs.map(|r| r.min)),
        num(l.runs.map(|r| r.max)),
        num(l.steady),
        num(l.fastest_steps),
        num(l.end_cm),
        num(l.exact.map(|e| e.realtime_factor_dt5ms)),
    );
    if let Some(c) = &l.cold {
        println!(
            "  a fresh simulator's first run (factors the start step matrix): first step {:.2} ms, {:.2}× real time",
            num(Some(c.step_ms.first)),
            num(Some(c.realtime_factor_dt5ms)),
        );
    }
    if let Some(t) = &l.tracking {
        println!(
            "  with the secant check (tracking): {:.2}× real time, {:.4} cm from static, {} factorisations",
            num(Some(t.realtime_factor_dt5ms)),
            num(Some(t.end_to_static_cm)),
            t.factorizations
        );
    }
    for (k, e) in l.errors {
        println!("  {k} failed: {e}");
    }
}

/// The machine, as a performance table names it: the CPU model (Linux), the cores this process
/// may use, the operating system.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("model name"))
                .map(|l| l.trim_start_matches([' ', '\t', ':']).to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores, {}", std::env::consts::OS)
}

/// A table cell: the figure with `digits` decimals, or "—" where it is missing.
fn cell(x: Option<f64>, digits: usize) -> String {
    match x.filter(|v| v.is_finite()) {
        Some(x) => format!("{x:.digits$}"),
        None => "—".into(),
    }
}

/// `glossa bench --markdown`: the tables of docs/performance.md from the report: one row per
/// mesh level (and the ArtiSynth tongue), then the effects and the acoustics when they were
/// measured.
pub fn markdown(r: &BenchReport) -> String {
    let mut md = format!(
        "Measured by `glossa bench --markdown` on {}, one thread per solve.\n\n",
        machine()
    );
    md += "| mesh | elements / DOFs | static equilibrium from rest, median of the patterns (ms) | \
           the same, each pattern's fastest of 5 (ms) | with every contact pair, fastest of 5 (ms) | \
           without the rest cache (ms) | semi-implicit step, median (ms) | real time, 200 ms from rest \
           (median of 5 runs) | the same from each step's fastest run | a fresh simulator's first run | \
           tracking / exact Newton | end of 200 ms vs static (cm) |\n\
           |---|---|---|---|---|---|---|---|---|---|---|---|\n";
    let rows = r.rows();
    for l in &rows {
        md += &format!(
            "| {} | {} / {} | {} | {} | {} | {} | {} | {}× | {}× | {}× | {}× / {}× | {} |\n",
            l.name,
            l.elements,
            l.dofs,
            cell(Some(l.static_ms.median), 2),
            cell(Some(l.static_fastest.median), 2),
            cell(l.contact_fastest_median, 2),
            cell(l.cold_static_median, 2),
            cell(l.step_median, 3),
            cell(l.realtime, 1),
            cell(l.fastest_steps, 1),
            cell(l.cold.map(|c| c.realtime_factor_dt5ms), 1),
            cell(l.tracking.map(|t| t.realtime_factor_dt5ms), 1),
            cell(l.exact.map(|e| e.realtime_factor_dt5ms), 2),
            cell(l.end_cm, 4),
        );
    }
    // "—" in a row: that scheme failed on that mesh; say how.
    for l in &rows {
        for (k, e) in l.errors {
            md += &format!("\n{}, {k}: {e}\n", l.name);
        }
    }
    if let Some(rows) = &r.effects {
        md += "\nWhat each effect costs: the /i/-like closure, static from rest, level 1.\n\n\
               | effects built | static solve (ms) | Newton iterations |\n|---|---|---|\n";
        for e in rows {
            md += &format!(
                "| {} | {} | {} |\n",
                e.effects,
                cell(Some(e.static_solve_ms), 1),
                e.newton_iterations
            );
        }
    }
    if let Some(a) = &r.acoustics {
        md += &acoustics_markdown(a);
    }
    md
}

/// The acoustics sentence of the markdown report.
fn acoustics_markdown(a: &AcousticsBench) -> String {
    let f = |v: &serde_json::Value, digits: usize| cell(v.as_f64(), digits);
    format!(
        "\nAcoustics (medians): one transfer function of {} sections × {} frequencies {} ms, \
         formants of that tract {} ms, one 3D area-function extraction at level 1 {} ms.\n",
        a.tube["sections"],
        a.tube["frequencies"],
        f(&a.tube["transfer_function_ms"]["median"], 3),
        f(&a.tube["formants_ms"]["median"], 3),
        f(&a.area_function["extraction_ms"]["median"], 3),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_has_a_row_per_level_and_names_the_machine() {
        let level = LevelBench {
            level: 1,
            elements: 240,
            dofs: 949,
            static_equilibrium_ms: Stats {
                median: 3.71,
                ..Default::default()
            },
            static_equilibrium_fastest_ms: Stats {
                median: 3.2,
                ..Default::default()
            },
            static_contact: StaticContact {
                fastest_ms: Stats {
                    median: 9.8,
                    ..Default::default()
                },
                ..Default::default()
            },
            static_cold: StaticCold {
                equilibrium_ms: Stats {
                    median: 5.2,
                    ..Default::default()
                },
                ..Default::default()
            },
            dynamic_step_ms: Some(StepMs {
                median: 0.161,
                ..Default::default()
            }),
            realtime_factor_dt5ms: Some(28.7),
            realtime_factor_dt5ms_fastest_steps: Some(31.4),
            dynamic_cold: Some(ColdRun {
                realtime_factor_dt5ms: 18.6,
                ..Default::default()
            }),
            dynamic_tracking: Some(TrackingRun {
                realtime_factor_dt5ms: 9.2,
                ..Default::default()
            }),
            dynamic_exact_newton: Some(ExactRun {
                realtime_factor_dt5ms: 0.78,
                ..Default::default()
            }),
            dynamic_end_to_static_cm: Some(0.0478),
            ..Default::default()
        };
        let rep = BenchReport {
            levels: vec![level],
            ..Default::default()
        };
        let md = markdown(&rep);
        assert!(md.contains(&machine()), "{md}");
        let row = md
            .lines()
            .find(|l| l.starts_with("| level 1 "))
            .expect("a level-1 row");
        assert_eq!(
            row,
            "| level 1 | 240 / 949 | 3.71 | 3.20 | 9.80 | 5.20 | 0.161 | 28.7× | 31.4× | 18.6× | 9.2× / 0.78× | 0.0478 |"
        );
        assert_eq!(md.lines().filter(|l| l.starts_with("| level")).count(), 1);
    }
}
