//! Rerun recordings (`.rrd`, issue 8): every simulating command can stream its states for
//! offline 3D inspection in the rerun viewer. The solver thread only copies plain data out of
//! the `Simulator`'s public API into a [`Frame`] and sends it down a channel (and at the end
//! computes the last frame's area function and formants while the writer closes); a writer thread
//! ([`sink`]) turns frames into rerun archetypes ([`state`]) next to the static scene
//! ([`geometry`]) and the viewer layout ([`blueprint`]). The engine never depends on this module.
//!
//! Units: the 3D view is in cm (like postures at the edges), in the model's own frame — x
//! anterior, y superior, z lateral (left +); the view looks at the midsagittal plane from the
//! speaker's left (anterior to the right), see [`geometry::log_static`].
mod batch;
pub mod blueprint;
mod columns;
mod file;
pub mod geometry;
mod manifest;
mod pool;
pub mod replay;
pub mod sink;
pub mod state;

use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

pub use blueprint::warm_up;
pub use file::blueprints_reused;
pub use sink::{Recorder, Summary};

/// Timeline of simulated time (seconds, a duration) and of controller iterations (sequence).
pub const TIME_TIMELINE: &str = "sim_time";
pub const ITERATION_TIMELINE: &str = "iteration";
/// Application id stored in the file (the viewer groups recordings by it).
pub const APP_ID: &str = "glossa";

/// What colours the tongue surface's vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Field {
    /// |x − X| per node, 0 … 1 cm.
    Displacement,
    /// Von Mises equivalent Green–Lagrange strain, mean of the node's elements, 0 … 0.3.
    Strain,
    /// Activation of the unit whose fibres pass nearest the node at rest, 0 … 1.
    Activation,
}

impl Field {
    pub fn name(self) -> &'static str {
        match self {
            Field::Displacement => "displacement",
            Field::Strain => "strain",
            Field::Activation => "activation",
        }
    }
}

/// Which frames get the area function and formants. Their extraction costs ≈ 6.3 M instructions
/// (≈ 0.5–0.6 ms) per frame on the writer thread, 1.3 lagged semi-implicit steps (≈ 4.7 M), so
/// on the fast path "every frame" would make the run wait for the writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Acoustics {
    /// None (`--record-no-acoustics`).
    Off,
    /// The first frame, then within a share of the run's time ([`sink::AUTO_ACOUSTICS_SHARE`],
    /// 2 %): a frame gets them when no later frame is waiting and the extractions so far, with
    /// this one and one kept for the last frame, took at most that share of the wall time since
    /// the recording started; the last frame always. So the start and the end on the fast
    /// path, most frames of slow controller or TUI steps.
    Auto,
    /// The first frame, each n-th after it, and the last (deterministic).
    Every(usize),
}

impl Acoustics {
    /// How the recording states the cadence (`recording` text entity).
    pub fn describe(self) -> String {
        match self {
            Acoustics::Off => "none".into(),
            Acoustics::Auto => {
                "auto: the first, those within 2 % of the run's wall time, and the last".into()
            }
            Acoustics::Every(1) => "every frame".into(),
            Acoustics::Every(n) => format!("the first frame, every {n}-th after it, and the last"),
        }
    }
}

/// `--record-acoustics-every N|auto`.
fn parse_acoustics_every(s: &str) -> std::result::Result<Acoustics, String> {
    if s == "auto" {
        return Ok(Acoustics::Auto);
    }
    match s.parse::<usize>() {
        Ok(n) if (1..=100_000).contains(&n) => Ok(Acoustics::Every(n)),
        _ => Err(format!(
            "expected 'auto' or a whole number 1…100000, got '{s}'"
        )),
    }
}

/// Options of a recording.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    pub field: Field,
    /// Which frames get the area function and formants (on the writer thread). Lip tube: the
    /// frame's `lips`, else the neutral tube.
    pub acoustics: Acoustics,
    /// Keep every n-th frame offered (1 = all): for runs whose steps are much cheaper than a
    /// frame's conversion (the lagged semi-implicit path), so the writer keeps up.
    pub every: usize,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            field: Field::Displacement,
            acoustics: Acoustics::Auto,
            every: 1,
        }
    }
}

/// Solver statistics of one frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolverStats {
    pub newton_iterations: usize,
    /// Static residual (N); dynamic steps report none.
    pub residual: Option<f64>,
    pub wall_ms: f64,
}

/// One state to record: plain data copied from the simulator, stamped on one or both timelines.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Simulated time (s), for the `sim_time` timeline.
    pub time_s: Option<f64>,
    /// Controller iteration, for the `iteration` timeline.
    pub iteration: Option<i64>,
    /// Every point's position (m): mesh nodes first, then body points (`Simulator::positions`).
    pub x: Vec<Vector3<f64>>,
    pub jaw_angle_rad: f64,
    pub activations: [f64; N_UNITS],
    pub posture: Posture,
    pub target: Option<Posture>,
    pub solver: Option<SolverStats>,
    /// Lip tube of the acoustics (`neutral` or a vowel); None = neutral.
    pub lips: Option<String>,
    /// Whether a controller kept this candidate (None outside controllers).
    pub accepted: Option<bool>,
}

impl Frame {
    /// The simulator's current state under `act`, through its public API only.
    /// (The posture from the same positions: `Simulator::posture` would compute them again,
    /// half of this copy's cost on the solver thread. The positions go into a buffer of
    /// [`pool`], which they return to when the frame drops.)
    pub fn from_sim(sim: &Simulator, act: &[f64; N_UNITS]) -> Frame {
        let mut x = pool::take();
        sim.positions_into(&mut x);
        Frame {
            time_s: None,
            iteration: None,
            posture: Posture::from_points(&x, &sim.model.posture_points),
            x,
            jaw_angle_rad: sim.jaw_angle_deg().to_radians(),
            activations: *act,
            target: None,
            solver: None,
            lips: None,
            accepted: None,
        }
    }
    pub fn at_time(mut self, t: f64) -> Frame {
        self.time_s = Some(t);
        self
    }
    pub fn at_iteration(mut self, i: usize) -> Frame {
        self.iteration = Some(i as i64);
        self
    }
    pub fn with_target(mut self, t: Option<Posture>) -> Frame {
        self.target = t;
        self
    }
    pub fn with_solver(mut self, s: SolverStats) -> Frame {
        self.solver = Some(s);
        self
    }
    pub fn with_lips(mut self, lips: Option<String>) -> Frame {
        self.lips = lips;
        self
    }
}

impl Drop for Frame {
    /// The positions' memory back to [`pool`], for a later frame.
    fn drop(&mut self) {
        pool::give(std::mem::take(&mut self.x));
    }
}

/// Where `--record FILE` writes: a bare file name goes under `recordings/`, a path with a folder
/// (relative or absolute) as given. The name must end in `.rrd` (what the viewer opens).
pub fn resolve_path(name: &str) -> Result<PathBuf> {
    let p = Path::new(name);
    if name.trim().is_empty() || p.file_name().is_none() {
        return Err(GlossaError::Invalid(format!(
            "recording '{name}': expected a file name ending in .rrd"
        )));
    }
    if p.extension().and_then(|e| e.to_str()) != Some("rrd") {
        return Err(GlossaError::Invalid(format!(
            "recording {name}: the file name must end in .rrd"
        )));
    }
    let bare = p.parent().is_none_or(|d| d.as_os_str().is_empty());
    Ok(if bare {
        Path::new("recordings").join(p)
    } else {
        p.to_path_buf()
    })
}

/// Open a recording for `--record NAME` (None: no recording), with the scene of `sim`.
pub fn open(name: Option<&str>, sim: &Simulator, opts: &RecordOptions) -> Result<Option<Recorder>> {
    name.map(|n| Recorder::create(&resolve_path(n)?, sim, opts))
        .transpose()
}

/// Finish an optional recording and say where it went (stderr, so `--json` stays clean).
pub fn finish(rec: Option<Recorder>) -> Result<()> {
    if let Some(r) = rec {
        let s = r.finish()?;
        eprintln!(
            "recording: {} ({} frames, view with `rerun {}`)",
            s.path.display(),
            s.frames,
            s.path.display()
        );
    }
    Ok(())
}

/// The `--record FILE.rrd` flags every simulating command flattens into its arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RecordArgs {
    /// Stream the run to a rerun recording (a bare name goes to recordings/); view with
    /// `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<String>,
    /// Field that colours the tongue surface in the recording.
    #[arg(long, value_enum, default_value = "displacement")]
    pub record_field: Field,
    /// Leave the area function and formants out of the recording (saves ≈ 0.5 ms per frame that
    /// would have them).
    #[arg(long)]
    pub record_no_acoustics: bool,
    /// Which frames get the area function and formants: `auto` (the first, as many as fit in 2 %
    /// of the run's time, and the last) or N (the first, every N-th after it, and the last).
    #[arg(long, value_name = "N|auto", default_value = "auto", value_parser = parse_acoustics_every)]
    pub record_acoustics_every: Acoustics,
    /// Record every N-th step only (the first and each N-th after it).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub record_every: u64,
}

impl RecordArgs {
    pub fn options(&self) -> RecordOptions {
        RecordOptions {
            field: self.record_field,
            acoustics: if self.record_no_acoustics {
                Acoustics::Off
            } else {
                self.record_acoustics_every
            },
            every: self.record_every as usize,
        }
    }
    /// Open the recording if `--record` was given.
    pub fn open(&self, sim: &Simulator) -> Result<Option<Recorder>> {
        open(self.record.as_deref(), sim, &self.options())
    }
}
