//! The plain-data messages between the UI (or a script) and the simulation thread: commands
//! in, updates and replies out. Nothing here touches the engine's internals.
use crate::acoustics::area3d::epg::Frame as EpgFrame;
use crate::acoustics::auditory::FormantTarget;
use crate::acoustics::vowel_plane::Pt;
use crate::acoustics::LipTube;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Snapshot;
use crate::speech::SpeakReport;
use crate::system::EffectStats;
use std::path::PathBuf;

#[derive(Debug, Clone)]
/// What the UI (or a script) asks of the simulation thread.
pub enum Command {
    /// One static equilibrium (`dynamic == false`) or one dynamic step of `DT`.
    Step {
        /// The activations to solve under.
        act: [f64; N_UNITS],
        /// Whether to take a dynamic step rather than solve the equilibrium.
        dynamic: bool,
        /// The selected target (for recordings: target points and distance).
        target: Option<Box<Posture>>,
    },
    /// Rebuild the simulator with or without the jaw force, keeping the configuration.
    Perturb(bool),
    /// One QP controller iteration (`qp::reach` with `max_iterations = 1`) from the current
    /// state, the equilibrium of `act`, toward `target`.
    Reach {
        /// The start pattern of the iteration.
        act: [f64; N_UNITS],
        /// The posture to reach.
        target: Box<Posture>,
        /// Which units the controller may use.
        enabled: [bool; N_UNITS],
        /// The QP trust radius (the app halves it after a rejected step).
        trust: f64,
    },
    /// One iteration of the feedback, feedforward or integrated controller toward `target`
    /// (`restart`: the first since the controller or target was chosen). See `control_step`.
    Control {
        /// Which controller.
        kind: ControlKind,
        /// The start pattern of the iteration.
        act: [f64; N_UNITS],
        /// The posture to reach.
        target: Box<Posture>,
        /// Which units the controller may use.
        enabled: [bool; N_UNITS],
        /// Whether this is the first iteration since the controller or target was chosen.
        restart: bool,
    },
    /// One iteration of the auditory loop toward `target` (`restart`: the first since the
    /// formant target or the controller was chosen — the generator's first guess reached from
    /// rest; later ones are corrections). See `worker::formant_step`.
    Formant {
        /// The formants to reach.
        target: FormantTarget,
        /// Which units the somatosensory loop may use.
        enabled: [bool; N_UNITS],
        /// Whether this is the first iteration since the target or controller was chosen.
        restart: bool,
    },
    /// Start recording to this .rrd file (`Some`) or stop and close the file (`None`).
    Record(Option<PathBuf>),
    /// Acoustics off (`None`) or on with this lip tube (`"neutral"` or a vowel). When on, every
    /// later state carries its formants and area function; the current state is analysed now.
    Acoustics(Option<String>),
    /// Speak mode: plan `utterance` (phonemes separated by spaces) at `rate` syllables/s on a
    /// fresh speaking simulator and show its start state (rest, t = 0).
    SpeakStart {
        /// The phonemes, e.g. "a k a".
        utterance: String,
        /// Syllables per second.
        rate: f64,
    },
    /// Speak mode: the next step of the speech dynamics (the last one also synthesises the
    /// sound, as `glossa speak` does).
    SpeakStep,
    /// Speak mode: write the finished utterance's sound to this WAV file.
    SpeakWav(PathBuf),
    /// Leave speak mode: drop the utterance and show the dashboard's own state again.
    SpeakEnd,
    /// End the worker (an open recording is finished).
    Quit,
}

/// One state of an utterance in speak mode (plain data from `speech::execute::Execution`).
#[derive(Debug, Clone)]
pub struct SpeechFrame {
    /// The phonemes said, separated by spaces.
    pub utterance: String,
    /// Syllables per second.
    pub rate: f64,
    /// Time of this state, s (0: the rest state before the first step).
    pub t_s: f64,
    /// Length of the utterance, s (edges of rest included).
    pub duration_s: f64,
    /// Steps taken and in all.
    pub step: usize,
    /// Steps the utterance takes.
    pub steps: usize,
    /// The phoneme whose command is in force at `t_s` and its command interval, s (None: rest).
    pub phoneme: Option<(String, [f64; 2])>,
    /// The activations in force (after the activation dynamics).
    pub activations: [f64; N_UNITS],
    /// Tongue–palate contact on the 62 electrodes.
    pub epg: EpgFrame,
    /// The area function, glottis → lips: `[distance from glottis cm, area cm²]` per section.
    pub area: Vec<[f64; 2]>,
    /// The narrowest section above the larynx: its place, area and distance from the glottis.
    pub narrowest: Option<crate::acoustics::area3d::places::Constriction>,
    /// The finished utterance's report (segments, synthesis), once every step is taken.
    pub report: Option<Box<SpeakReport>>,
    /// Samples of the finished utterance's sound.
    pub samples: usize,
    /// The WAV file last written.
    pub wav: Option<String>,
}

impl SpeechFrame {
    /// Whether every step has been taken (and the sound synthesised).
    pub fn finished(&self) -> bool {
        self.report.is_some()
    }
}

/// Formants and area function of one state (plain data).
#[derive(Debug, Clone, Default)]
pub struct Acoustics {
    /// Lip tube used: `neutral` or a vowel.
    pub lips: String,
    /// F1–F4 (Hz).
    pub formants_hz: Vec<f64>,
    /// `[distance from glottis cm, area cm²]` per section, lip tube included.
    pub profile: Vec<[f64; 2]>,
    /// Wall time of the extraction and the formants (ms).
    pub wall_ms: f64,
}

/// What one auditory-loop iteration did (plain data from `control::auditory::AuditoryLoop`).
#[derive(Debug, Clone)]
pub struct FormantStep {
    /// The given formants, Hz.
    pub target_hz: Vec<f64>,
    /// Auditory iterations so far (0: the first guess reached from rest).
    pub iteration: usize,
    /// Whether this iteration's candidate was kept (the first reach always is).
    pub accepted: bool,
    /// F1–F4 of the accepted state with its lip tube, Hz (what the loop now stands on).
    pub formants_hz: [f64; 4],
    /// F1–F4 of the candidate this iteration tried, Hz.
    pub candidate_hz: [f64; 4],
    /// (accepted − target) / target per given formant, %.
    pub error_pct: Vec<f64>,
    /// Mean square log-Hz error of the accepted state (the loop's objective).
    pub cost: f64,
    /// The same for the candidate.
    pub candidate_cost: f64,
    /// The accepted lip tube.
    pub lips: LipTube,
    /// The last accepted articulatory (PCA) target, as a posture: D is measured to it.
    pub target_posture: Posture,
    /// Why the loop stopped (`tolerance`, `no-improvement`, `max-iterations`), once it has.
    pub stop: Option<String>,
}

/// The reachable vowel space as the F1–F2 panel draws it.
#[derive(Debug, Clone, Default)]
pub struct VowelSpace {
    /// Convex hull of the sampled tracts' (F1, F2), counter-clockwise, Hz.
    pub hull: Vec<Pt>,
    /// Tracts with F1–F3 behind the hull.
    pub tracts: usize,
    /// Where it comes from: a file, or the background sample.
    pub source: String,
    /// Postures sampled so far and in all, while the background sample runs.
    pub progress: Option<(u64, u64)>,
    /// Whether the auditory loop's table (the target generator's) is ready.
    pub table_ready: bool,
}

/// The controllers that need the learned models (`QP` and manual do not).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlKind {
    /// The feedback error learning loop.
    Feedback,
    /// The learned feedforward mapping.
    Feedforward,
    /// Feedforward, then feedback.
    Integrated,
}

/// What one controller iteration did.
#[derive(Debug, Clone)]
pub struct QpStep {
    /// The pattern now in force (the candidate if accepted, else the start).
    pub activations: [f64; N_UNITS],
    /// Whether the iteration's candidate was kept.
    pub accepted: bool,
    /// Static solves (finite-difference probes + the candidate).
    pub solves: usize,
    /// Set when the controller has finished (its stop reason); the app then stops running.
    pub stop: Option<String>,
}

/// Which learned models the worker found (path) or why not (how to make one).
#[derive(Debug, Clone)]
pub struct ModelStatus {
    /// The posture model's path, or how to make one.
    pub posture: std::result::Result<String, String>,
    /// The feedforward network's source, or how to learn one.
    pub network: std::result::Result<String, String>,
}

impl Default for ModelStatus {
    fn default() -> Self {
        ModelStatus {
            posture: Err("not loaded".into()),
            network: Err("not loaded".into()),
        }
    }
}

/// Where the worker looks for a posture model (with its mapping) when `--model` is not given:
/// the default model that `glossa demo`, `reach` and `evaluate` build and cache.
pub const MODEL_PATHS: [&str; 1] = ["runs/demo/posture-model.json"];

/// Static outlines for the midsagittal view (cm).
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// The hard palate and velum.
    pub roof: Vec<[f64; 2]>,
    /// The posterior pharyngeal wall.
    pub pharynx: Vec<[f64; 2]>,
    /// The larynx.
    pub larynx: Vec<[f64; 2]>,
    /// The jaw's outline at rest.
    pub jaw: Vec<[f64; 2]>,
    /// The condylar hinge.
    pub hinge: [f64; 2],
    /// The tongue's midsagittal contour at rest.
    pub rest_tongue: Vec<[f64; 2]>,
}

impl Scene {
    /// The outlines of `m`'s speaker.
    pub fn from_model(m: &Model) -> Scene {
        let s = &m.speaker;
        Scene {
            roof: s.wall.roof.clone(),
            pharynx: s.wall.pharynx.clone(),
            larynx: s.wall.larynx.clone(),
            jaw: s.jaw.outline.clone(),
            hinge: s.jaw.hinge,
            rest_tongue: s.tongue.surface.clone(),
        }
    }
}

/// Result of one command, plain data.
#[derive(Debug, Clone)]
pub struct Update {
    /// The state after the command.
    pub snapshot: Snapshot,
    /// Whether it was a dynamic step.
    pub dynamic: bool,
    /// Newton iterations of the solve or step.
    pub newton_iterations: usize,
    /// Static residual (force inf-norm); dynamic steps report none.
    pub residual: Option<f64>,
    /// Wall time of the solve or step (ms).
    pub wall_ms: f64,
    /// Every built effect with its calls and time.
    pub effects: Vec<EffectStats>,
    /// Whether the jaw force is on.
    pub perturbed: bool,
    /// True when this update answers a `Step` or `Reach` (false for a rebuild).
    pub stepped: bool,
    /// Present while acoustics is on (or an error message if the extraction failed).
    pub acoustics: Option<std::result::Result<Acoustics, String>>,
    /// Present when this update answers a `Reach`, a `Control` or a `Formant`.
    pub qp: Option<QpStep>,
    /// Present when this update answers a `Formant`.
    pub formant: Option<FormantStep>,
    /// The open recording and the frames sent to it.
    pub recording: Option<(String, usize)>,
    /// Present when this update answers a speak-mode command.
    pub speech: Option<SpeechFrame>,
}

#[derive(Debug, Clone)]
/// What the simulation thread answers.
pub enum Reply {
    /// The start-up: the drawing, the targets, the rest state and the learned models found.
    Ready {
        /// The static outlines.
        scene: Box<Scene>,
        /// The target postures (gestures, then vowels).
        targets: Vec<Posture>,
        /// The rest equilibrium.
        initial: Box<Update>,
        /// Mesh level.
        level: u32,
        /// Which learned models were found.
        models: ModelStatus,
    },
    /// The answer to a command.
    Update(Box<Update>),
    /// A command that could not be carried out (the worker stays alive).
    Error(String),
    /// The reachable vowel space, or news of its background sample. Not the answer to a
    /// command.
    VowelSpace(VowelSpace),
}
