//! Rerun recordings (`.rrd`): every simulating command can stream its states for offline 3D
//! inspection in the rerun viewer.
//!
//! The solver's thread only copies plain data out of the `Simulator` into a [`Frame`] and moves
//! it into a channel; a writer thread turns frames into columnar chunks beside the static scene
//! and the viewer layout, and encodes them with rerun's own `.rrd` encoder (docs/design/record.md).
//! The engine never depends on this module. The writer needs the `record` cargo feature (on by
//! default); without it the types stay, so commands keep their flags, and opening a recording
//! fails with one line ([`available`]). The 3D view is in cm, in the model's frame.
#![warn(missing_docs)]

#[cfg(feature = "record")]
mod batch;
#[cfg(feature = "record")]
pub use batch::area_bars;
#[cfg(feature = "record")]
pub mod blueprint;
#[cfg(feature = "record")]
mod columns;
#[cfg(feature = "record")]
pub mod file;
#[cfg(feature = "record")]
pub mod geometry;
#[cfg(feature = "record")]
pub mod state;
#[cfg(feature = "record")]
mod writer;

use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use nalgebra::Vector3;
use std::path::PathBuf;

/// The command line's side of recordings: the flags, where a name goes, what is printed at the
/// end (commands name them here, beside the recorder they open).
pub use crate::cli::record_flags::{finish, open, resolve_path, RecordArgs};
/// Replays of what commands do not keep (a controller's accepted candidates, an utterance's
/// states), recorded frame by frame: the command line's side too.
pub use crate::cli::record_replay as replay;
#[cfg(feature = "record")]
pub use blueprint::warm_up;
#[cfg(feature = "record")]
pub use writer::Recorder;

/// Timeline of simulated time (seconds, a duration).
pub const TIME_TIMELINE: &str = "sim_time";
/// Timeline of controller iterations (a sequence).
pub const ITERATION_TIMELINE: &str = "iteration";
/// Application id stored in the file (the viewer groups recordings by it).
pub const APP_ID: &str = "glossa";

/// What a build without the `record` feature says when asked to record.
pub const NO_RECORDINGS: &str =
    "this glossa was built without recordings (cargo feature `record`); rebuild with default features";

/// Whether this build can write recordings: an error naming the missing feature if not.
pub fn available() -> Result<()> {
    if cfg!(feature = "record") {
        Ok(())
    } else {
        Err(GlossaError::Invalid(NO_RECORDINGS.into()))
    }
}

/// Get ready for a recording this command will make: fails with [`NO_RECORDINGS`] in a build
/// without the feature, else starts the warm-up ([`warm_up`]: the viewer layout made and encoded
/// beside the model's loading rather than beside the run's first steps).
pub fn prepare() -> Result<()> {
    available()?;
    #[cfg(feature = "record")]
    warm_up();
    Ok(())
}

/// What colours the tongue surface's vertices.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Field {
    /// |x − X| per node, 0 … 1 cm.
    #[default]
    Displacement,
    /// Von Mises equivalent Green–Lagrange strain, mean of the node's elements, 0 … 0.3.
    Strain,
    /// Activation of the unit whose fibres pass nearest the node at rest, 0 … 1.
    Activation,
}

/// Which frames get the area function and formants. An extraction costs several fast
/// semi-implicit steps on the writer thread, so on the fast path "every frame" would make the
/// run wait for the writer; `Auto` bounds their share of the run's time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Acoustics {
    /// None (`--record-no-acoustics`).
    Off,
    /// The first frame, then those that fit in [`AUTO_ACOUSTICS_SHARE`] of the run's wall time
    /// (one kept in reserve for the last frame), and the last frame: the start and the end on
    /// the fast path, most frames of slow controller or TUI steps.
    #[default]
    Auto,
    /// The first frame, each n-th after it, and the last (deterministic).
    Every(usize),
}

/// `Auto`: the share of the run's wall time the area functions and formants may take.
pub const AUTO_ACOUSTICS_SHARE: f64 = 0.02;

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

/// Options of a recording (the default: displacement, `auto` acoustics, every frame).
#[derive(Debug, Clone, Default)]
pub struct RecordOptions {
    /// What colours the tongue surface.
    pub field: Field,
    /// Which frames get the area function and formants (on the writer thread). Lip tube: the
    /// frame's `lips`, else the neutral tube.
    pub acoustics: Acoustics,
    /// Keep every n-th frame offered (0 and 1: all).
    pub every: usize,
}

/// Solver statistics of one frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolverStats {
    /// Newton iterations of the solve or step.
    pub newton_iterations: usize,
    /// Static residual (N); dynamic steps report none.
    pub residual: Option<f64>,
    /// Wall time of the solve or step (ms).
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
    /// Jaw opening angle (rad, positive = open).
    pub jaw_angle_rad: f64,
    /// The 18 activations, in thesis order.
    pub activations: [f64; N_UNITS],
    /// The 12-point posture (cm).
    pub posture: Posture,
    /// The target posture, if any (its points and the distance D are recorded).
    pub target: Option<Posture>,
    /// Solver statistics, if any.
    pub solver: Option<SolverStats>,
    /// Lip tube of the acoustics (`neutral` or a vowel); None = neutral.
    pub lips: Option<String>,
    /// Whether a controller kept this candidate (None outside controllers).
    pub accepted: Option<bool>,
}

impl Frame {
    /// The simulator's current state under `act`. The posture comes from the same positions
    /// (`Simulator::posture` would compute them again).
    pub fn from_sim(sim: &Simulator, act: &[f64; N_UNITS]) -> Frame {
        let x = sim.positions();
        Frame {
            time_s: None,
            iteration: None,
            posture: Posture::from_points(&x, &sim.model().posture_points),
            x,
            jaw_angle_rad: sim.jaw_angle_deg().to_radians(),
            activations: *act,
            target: None,
            solver: None,
            lips: None,
            accepted: None,
        }
    }
    /// Stamped at simulated time `t` (s).
    pub fn at_time(mut self, t: f64) -> Frame {
        self.time_s = Some(t);
        self
    }
    /// Stamped at controller iteration `i`.
    pub fn at_iteration(mut self, i: usize) -> Frame {
        self.iteration = Some(i as i64);
        self
    }
    /// With a target posture (or none).
    pub fn with_target(mut self, t: Option<Posture>) -> Frame {
        self.target = t;
        self
    }
    /// With solver statistics.
    pub fn with_solver(mut self, s: SolverStats) -> Frame {
        self.solver = Some(s);
        self
    }
    /// With the lip tube of its acoustics.
    pub fn with_lips(mut self, lips: Option<String>) -> Frame {
        self.lips = lips;
        self
    }
}

/// What a finished recording holds.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Where the file is.
    pub path: PathBuf,
    /// Frames written.
    pub frames: usize,
}

/// A build without the `record` feature has no recorder: the type exists (so that callers
/// compile unchanged) but has no value, since [`Recorder::create`] always fails.
#[cfg(not(feature = "record"))]
pub enum Recorder {}

#[cfg(not(feature = "record"))]
impl Recorder {
    /// Always [`NO_RECORDINGS`].
    pub fn create(_: &std::path::Path, _: &Simulator, _: &RecordOptions) -> Result<Recorder> {
        Err(GlossaError::Invalid(NO_RECORDINGS.into()))
    }
    /// Where the file goes.
    pub fn path(&self) -> &std::path::Path {
        match *self {}
    }
    /// Frames sent so far.
    pub fn frames(&self) -> usize {
        match *self {}
    }
    /// Queue one frame.
    pub fn record(&mut self, _f: Frame) {
        match *self {}
    }
    /// Write everything queued, close the file and report it.
    pub fn finish(self) -> Result<Summary> {
        match self {}
    }
}
