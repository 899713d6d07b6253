//! App state and the one place actions change it. Keys and script lines both become `Action`s,
//! so the interactive and scripted sessions run the same code.
use super::gestures::{target_name, vowel, N_TARGETS};
use super::speak::SpeakMode;
use super::vowels::{mean_choice, mean_list, parse_choice, FormantChoice};
use super::worker::{
    Command, ControlKind, FormantStep, ModelStatus, Reply, Scene, Update, VowelSpace,
};
use crate::acoustics::vowel_plane::{reference_sets, MeanSet};
use crate::muscle::units::{EXTRINSIC, N_UNITS, UNIT_NAMES};
use crate::posture::Posture;

/// Activation change of one `+`/`-` press.
pub const DELTA: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
/// Whether a step solves the equilibrium or advances time.
pub enum Mode {
    /// One static equilibrium per step (simulated time does not advance).
    Static,
    /// One time step of dt per step.
    Dynamic,
}

impl Mode {
    /// The mode as the status line and the script's JSON name it.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Static => "static",
            Mode::Dynamic => "dynamic",
        }
    }
}

/// Who sets the activations: the user (manual) or a controller (one iteration per step): the
/// QP inverse, the feedback loop (thesis Fig. 4.4), the learned feedforward mapping (§4.3) or
/// integrated control (feedforward, then feedback; Fig. 5.9), or the auditory loop toward a
/// formant target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Controller {
    /// The user sets the activations.
    Manual,
    /// The bounded QP inverse (`control::qp`).
    Qp,
    /// The feedback error learning loop (thesis Fig. 4.4).
    Feedback,
    /// The learned feedforward mapping (§4.3).
    Feedforward,
    /// Feedforward, then the feedback loop from its prediction (Fig. 5.9).
    Integrated,
    /// The auditory loop (`control::auditory`): formant target → articulatory target → reach.
    Formants,
}

impl Controller {
    /// The controller as the status line and the script name it.
    pub fn name(self) -> &'static str {
        match self {
            Controller::Manual => "manual",
            Controller::Qp => "qp",
            Controller::Feedback => "feedback",
            Controller::Feedforward => "feedforward",
            Controller::Integrated => "integrated",
            Controller::Formants => "formants",
        }
    }
    /// The order `c` cycles through.
    pub fn next(self) -> Controller {
        match self {
            Controller::Manual => Controller::Qp,
            Controller::Qp => Controller::Feedback,
            Controller::Feedback => Controller::Feedforward,
            Controller::Feedforward => Controller::Integrated,
            Controller::Integrated => Controller::Formants,
            Controller::Formants => Controller::Manual,
        }
    }
    /// The controller of that name (`manual`, `qp`, `feedback`, `feedforward`, `integrated`,
    /// `formants`).
    pub fn parse(s: &str) -> Option<Controller> {
        [
            Controller::Manual,
            Controller::Qp,
            Controller::Feedback,
            Controller::Feedforward,
            Controller::Integrated,
            Controller::Formants,
        ]
        .into_iter()
        .find(|c| c.name() == s)
    }
    fn kind(self) -> Option<ControlKind> {
        match self {
            Controller::Feedback => Some(ControlKind::Feedback),
            Controller::Feedforward => Some(ControlKind::Feedforward),
            Controller::Integrated => Some(ControlKind::Integrated),
            _ => None,
        }
    }
    /// Whether it needs the learned models (posture model; network for ff / integrated).
    pub fn needs_model(self) -> bool {
        self.kind().is_some() || self == Controller::Formants
    }
}

/// D below which `r` stops the QP controller (cm), as `ReachOptions::threshold`.
pub const QP_THRESHOLD: f64 = 0.05;
/// Starting trust radius of a QP iteration, halved after each rejected step; below
/// `QP_MIN_TRUST` the controller has stalled (no progress), as in `qp::reach`.
pub const QP_TRUST: f64 = 0.2;
/// Trust radius below which the QP controller has stalled.
pub const QP_MIN_TRUST: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
/// Which units may be active: all 18, or the extrinsic ones only (thesis Fig. 5.4).
pub enum MuscleSet {
    /// All 18 units.
    All,
    /// The extrinsic units only (GGa GGm GGp HG SG GH MH JO JC).
    Extrinsic,
}

impl MuscleSet {
    /// The set as the status line and the script name it.
    pub fn name(self) -> &'static str {
        match self {
            MuscleSet::All => "all",
            MuscleSet::Extrinsic => "extrinsic",
        }
    }
    /// Whether unit `unit` may be active in this set.
    pub fn allows(self, unit: usize) -> bool {
        self == MuscleSet::All || EXTRINSIC.contains(&UNIT_NAMES[unit])
    }
}

/// What the status-line prompt is typing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PromptKind {
    /// A target CSV path (`T`).
    TargetFile,
    /// A formant target `F1,F2[,F3]` or a vowel mean (`F`).
    Formants,
    /// An utterance for speak mode (`u`, `e`): phonemes separated by spaces.
    Utterance,
}

#[derive(Debug, Clone, PartialEq)]
/// What a key or a script line asks for; `App::apply` turns it into worker commands.
pub enum Action {
    /// Select unit `i`.
    Select(usize),
    /// Select the next unit (wraps).
    Next,
    /// Select the previous unit (wraps).
    Prev,
    /// Raise the selected unit's activation by `DELTA`.
    Inc,
    /// Lower the selected unit's activation by `DELTA`.
    Dec,
    /// Set unit `i`'s activation (and select it).
    Set(usize, f64),
    /// Set every activation to zero.
    Zero,
    /// One step, or one controller iteration.
    Step,
    /// Start or pause continuous stepping.
    ToggleRun,
    /// Switch between static and dynamic.
    ToggleMode,
    /// Set the mode.
    SetMode(Mode),
    /// Select the next target (gestures, vowels, the file target, off).
    CycleTarget,
    /// Index into the targets (gestures, then vowels; see `gestures::target_name`), or none.
    SetTarget(Option<usize>),
    /// A 12-point target read from a CSV (as `glossa reach --target FILE.csv`): its name and
    /// posture; it becomes target 11 and is selected.
    FileTarget(String, Posture),
    /// `T`: type a target file name on the status line (Enter loads it, Esc cancels).
    OpenPrompt,
    /// Close the prompt without using what was typed.
    ClosePrompt,
    /// Enter in the prompt: load the typed target file, or set the typed formant target.
    SubmitPrompt(String),
    /// `F`: type a formant target on the status line (`F1,F2[,F3]` Hz, or a vowel mean).
    OpenFormantPrompt,
    /// `f`: the next published vowel mean as the formant target (after the last: none); it
    /// selects the formant controller.
    CycleFormant,
    /// Set the formant target (and select the formant controller), or clear it.
    SetFormant(Option<FormantChoice>),
    /// `v`: show or hide the F1–F2 panel (the formant controller shows it).
    TogglePlane,
    /// Show or hide the F1–F2 panel.
    SetPlane(bool),
    /// Load a target CSV now (from the prompt); an unreadable file is shown as an error.
    LoadTargetFile(String),
    /// `s`: start recording to a new file under recordings/, or stop.
    ToggleRecord,
    /// Start recording to this file, or stop (None).
    SetRecord(Option<String>),
    /// Select the next controller.
    CycleController,
    /// Set the controller.
    SetController(Controller),
    /// Switch the acoustics panel on or off.
    ToggleAcoustics,
    /// Set the acoustics panel on or off.
    SetAcoustics(bool),
    /// Switch the muscle set between all and extrinsic.
    ToggleMuscles,
    /// Set the muscle set.
    SetMuscles(MuscleSet),
    /// Switch the 5 N downward jaw force on or off.
    TogglePerturb,
    /// Set the jaw force on or off.
    SetPerturb(bool),
    /// `u`: enter speak mode (the utterance prompt opens), or leave it.
    ToggleSpeak,
    /// Enter or leave speak mode.
    SetSpeak(bool),
    /// `e`: type an utterance on the status line (enters speak mode).
    OpenUtterancePrompt,
    /// `1`–`4`: say shipped example `i` (`speak::EXAMPLES`; enters speak mode).
    SpeakExample(usize),
    /// Say this utterance (phonemes separated by spaces; enters speak mode).
    Say(String),
    /// Syllables per second of the next utterance (enters speak mode).
    SpeakRate(f64),
    /// `w`: write the finished utterance's WAV to this path (default
    /// `speak::default_wav_path`).
    WriteWav(Option<String>),
    /// Show or hide the keys.
    ToggleHelp,
    /// Quit (an open recording is finished).
    Quit,
}

/// The dashboard's state: what the user chose and what the worker last reported; the views
/// only read it.
pub struct App {
    /// Mesh level of the model.
    pub level: u32,
    /// The model's drawing (outlines, rest contour), once the worker has sent it.
    pub scene: Option<Scene>,
    /// Target postures: the gestures, the vowels, then a file target.
    pub targets: Vec<Posture>,
    /// The selected target (index into `targets`), if any.
    pub target: Option<usize>,
    /// The selected unit.
    pub selected: usize,
    /// What the user set; `effective()` applies the muscle set.
    pub activations: [f64; N_UNITS],
    /// The muscle set in force.
    pub muscles: MuscleSet,
    /// Static or dynamic.
    pub mode: Mode,
    /// Whether continuous stepping is on.
    pub running: bool,
    /// Whether the 5 N jaw force is on.
    pub perturbed: bool,
    /// Whether the keys overlay is shown.
    pub show_help: bool,
    /// Whether the session is to end.
    pub quit: bool,
    /// The controller in force.
    pub controller: Controller,
    /// QP iterations since the controller or target was chosen, and the current trust radius.
    pub qp_iterations: usize,
    /// The current QP trust radius.
    pub qp_trust: f64,
    /// Why the QP run stopped (`threshold`, `no-progress`), or what the last step did.
    pub qp_status: String,
    /// Whether the acoustics panel is on.
    pub acoustics: bool,
    /// The worker's last report.
    pub last: Option<Update>,
    /// Wall time of the last static equilibrium and of the last dynamic step (ms).
    pub eq_ms: Option<f64>,
    /// Wall time of the last dynamic step (ms).
    pub step_ms: Option<f64>,
    /// Steps taken.
    pub steps: usize,
    /// (step, D cm) since the target was chosen.
    pub history: Vec<(f64, f64)>,
    /// Commands sent and not yet answered.
    pub in_flight: usize,
    /// The last error, shown on the status line until the next action.
    pub error: Option<String>,
    /// Measured UI frame time (ms) and frames per second, shown in the stats panel.
    pub frame_ms: f64,
    /// Frames per second of the UI.
    pub fps: f64,
    /// Which learned models the worker found.
    pub models: ModelStatus,
    /// Name of the file target (target 11), if one was loaded.
    pub file_target: Option<String>,
    /// The target-file prompt being typed (`T`), if open.
    pub prompt: Option<String>,
    /// The open recording (path) and its frames, as the worker last reported.
    pub recording: Option<(String, usize)>,
    /// Solves and accepted/rejected iterations since the controller or target was chosen.
    pub ctl_solves: usize,
    /// Accepted controller iterations.
    pub ctl_accepted: usize,
    /// Rejected controller iterations.
    pub ctl_rejected: usize,
    /// D before and after the last controller iteration (cm).
    pub ctl_last: Option<(f64, f64)>,
    /// What the open prompt is for.
    pub prompt_kind: PromptKind,
    /// The published vowel means (`data/vowels/means.toml`), in file order.
    pub means: Vec<MeanSet>,
    /// The formant target, if one is chosen.
    pub formant_target: Option<FormantChoice>,
    /// The auditory loop's last report since the formant target or controller was chosen.
    pub formant: Option<FormantStep>,
    /// (F1, F2) of the loop's accepted states, in order (the F1–F2 panel's trajectory).
    pub formant_path: Vec<[f64; 2]>,
    /// The reachable vowel space, as the worker or its background sample last reported.
    pub vowel_space: VowelSpace,
    /// Whether the F1–F2 panel is shown.
    pub show_plane: bool,
    /// Speak mode, while it is on.
    pub speak: Option<SpeakMode>,
}

impl Default for App {
    fn default() -> Self {
        App::new()
    }
}

impl App {
    /// The state at start: level 1, manual, static, no target.
    pub fn new() -> App {
        App {
            level: 1,
            scene: None,
            targets: Vec::new(),
            target: None,
            selected: 0,
            activations: [0.0; N_UNITS],
            muscles: MuscleSet::All,
            mode: Mode::Static,
            running: false,
            perturbed: false,
            show_help: false,
            quit: false,
            controller: Controller::Manual,
            qp_iterations: 0,
            qp_trust: QP_TRUST,
            qp_status: String::new(),
            acoustics: false,
            last: None,
            eq_ms: None,
            step_ms: None,
            steps: 0,
            history: Vec::new(),
            in_flight: 0,
            error: None,
            frame_ms: 0.0,
            fps: 0.0,
            models: ModelStatus::default(),
            file_target: None,
            prompt: None,
            recording: None,
            ctl_solves: 0,
            ctl_accepted: 0,
            ctl_rejected: 0,
            ctl_last: None,
            prompt_kind: PromptKind::TargetFile,
            // The shipped file is parsed by a unit test; an empty list only hides the means.
            means: reference_sets().unwrap_or_default(),
            formant_target: None,
            formant: None,
            formant_path: Vec::new(),
            vowel_space: VowelSpace::default(),
            show_plane: false,
            speak: None,
        }
    }

    /// Display name of target `i`: gesture, vowel, or the file target.
    pub fn target_label(&self, i: usize) -> String {
        if i >= N_TARGETS {
            format!("file {}", self.file_target.as_deref().unwrap_or("?"))
        } else {
            target_name(i)
        }
    }

    /// The posture D is measured to: the selected target, or under the formant controller the
    /// auditory loop's last accepted articulatory target.
    pub fn target_ref(&self) -> Option<&Posture> {
        if self.controller == Controller::Formants {
            return self.formant.as_ref().map(|f| &f.target_posture);
        }
        self.targets.get(self.target?)
    }

    fn target_posture(&self) -> Option<Box<Posture>> {
        self.target
            .and_then(|i| self.targets.get(i))
            .map(|t| Box::new(*t))
    }

    /// Whether the worker has reported a state yet.
    pub fn ready(&self) -> bool {
        self.last.is_some()
    }

    /// Activations sent to the engine: units outside the muscle set are forced to 0.
    pub fn effective(&self) -> [f64; N_UNITS] {
        std::array::from_fn(|i| {
            if self.muscles.allows(i) {
                self.activations[i]
            } else {
                0.0
            }
        })
    }

    /// The worker command one step sends under the current state.
    pub fn step_command(&self) -> Command {
        Command::Step {
            act: self.effective(),
            dynamic: self.mode == Mode::Dynamic,
            target: self.target_posture(),
        }
    }

    /// Apply an action; returns the commands to send to the worker.
    pub fn apply(&mut self, a: Action) -> Vec<Command> {
        let mut out = Vec::new();
        match a {
            Action::Select(i) => self.selected = i.min(N_UNITS - 1),
            Action::Next => self.selected = (self.selected + 1) % N_UNITS,
            Action::Prev => self.selected = (self.selected + N_UNITS - 1) % N_UNITS,
            Action::Inc => self.bump(DELTA),
            Action::Dec => self.bump(-DELTA),
            Action::Set(i, v) => {
                self.selected = i.min(N_UNITS - 1);
                self.activations[self.selected] = v.clamp(0.0, 1.0);
            }
            Action::Zero => self.activations = [0.0; N_UNITS],
            Action::ToggleSpeak
            | Action::SetSpeak(_)
            | Action::OpenUtterancePrompt
            | Action::SpeakExample(_)
            | Action::Say(_)
            | Action::SpeakRate(_)
            | Action::WriteWav(_) => out = self.apply_speak(a),
            Action::Step if self.speak.is_some() => out = self.speak_step(),
            Action::Step => match (self.controller, self.target_posture()) {
                (Controller::Manual, _) => out.push(self.step_command()),
                (Controller::Formants, _) => out.extend(self.formant_command()),
                (c, None) => {
                    self.running = false;
                    self.error = Some(format!(
                        "the {} controller needs a target: press t",
                        c.name()
                    ));
                }
                (Controller::Qp, Some(t)) => out.push(Command::Reach {
                    act: self.effective(),
                    target: t,
                    enabled: std::array::from_fn(|u| self.muscles.allows(u)),
                    trust: self.qp_trust,
                }),
                (c, Some(t)) => match self.model_missing(c) {
                    Some(why) => {
                        self.running = false;
                        self.error = Some(why);
                    }
                    None => out.push(Command::Control {
                        kind: c.kind().expect("a learned-model controller"),
                        act: self.effective(),
                        target: t,
                        enabled: std::array::from_fn(|u| self.muscles.allows(u)),
                        restart: self.qp_iterations == 0,
                    }),
                },
            },
            Action::CycleController => self.set_controller(self.controller.next()),
            Action::FileTarget(name, p) => {
                self.targets.truncate(N_TARGETS);
                if self.targets.len() == N_TARGETS {
                    self.targets.push(p);
                    self.file_target = Some(name);
                    out.extend(self.set_target(Some(N_TARGETS)));
                } else {
                    self.error = Some("targets not loaded yet".into());
                }
            }
            Action::OpenPrompt => {
                self.prompt = Some(String::new());
                self.prompt_kind = PromptKind::TargetFile;
            }
            Action::OpenFormantPrompt => {
                self.prompt = Some(String::new());
                self.prompt_kind = PromptKind::Formants;
            }
            Action::ClosePrompt => self.prompt = None,
            Action::SubmitPrompt(text) => match self.prompt_kind {
                PromptKind::TargetFile => return self.apply(Action::LoadTargetFile(text)),
                PromptKind::Utterance => return self.apply(Action::Say(text)),
                PromptKind::Formants => {
                    self.prompt = None;
                    match parse_choice(&text, &self.means) {
                        Ok(c) => self.set_formant(Some(c)),
                        Err(e) => self.error = Some(e),
                    }
                }
            },
            Action::CycleFormant => {
                let n = mean_list(&self.means).len();
                let next = match self.formant_target.as_ref().and_then(|c| c.mean) {
                    None => Some(0),
                    Some(k) if k + 1 < n => Some(k + 1),
                    Some(_) => None,
                };
                let c = next.and_then(|k| mean_choice(&self.means, k));
                self.set_formant(c);
            }
            Action::SetFormant(c) => self.set_formant(c),
            Action::TogglePlane => self.show_plane = !self.show_plane,
            Action::SetPlane(on) => self.show_plane = on,
            Action::LoadTargetFile(path) => {
                self.prompt = None;
                match crate::control::targets::load_target(&path) {
                    Ok(p) => return self.apply(Action::FileTarget(path, p)),
                    Err(e) => self.error = Some(e.to_string()),
                }
            }
            Action::ToggleRecord => {
                let path = match self.recording {
                    Some(_) => None,
                    None => Some(default_recording_name()),
                };
                out.push(Command::Record(path.map(Into::into)));
            }
            Action::SetRecord(p) => out.push(Command::Record(p.map(Into::into))),
            Action::SetController(c) => self.set_controller(c),
            Action::ToggleAcoustics => out.push(self.acoustics_command(!self.acoustics)),
            Action::SetAcoustics(on) => out.push(self.acoustics_command(on)),
            Action::ToggleRun => self.running = !self.running,
            Action::ToggleMode => {
                self.mode = match self.mode {
                    Mode::Static => Mode::Dynamic,
                    Mode::Dynamic => Mode::Static,
                }
            }
            Action::SetMode(m) => self.mode = m,
            Action::CycleTarget => {
                let t = match self.target {
                    None => Some(0),
                    Some(i) if i + 1 < self.targets.len().max(N_TARGETS) => Some(i + 1),
                    Some(_) => None,
                };
                out.extend(self.set_target(t));
            }
            Action::SetTarget(t) => out.extend(self.set_target(t)),
            Action::ToggleMuscles => {
                self.muscles = match self.muscles {
                    MuscleSet::All => MuscleSet::Extrinsic,
                    MuscleSet::Extrinsic => MuscleSet::All,
                }
            }
            Action::SetMuscles(m) => self.muscles = m,
            Action::TogglePerturb => out.push(Command::Perturb(!self.perturbed)),
            Action::SetPerturb(on) => out.push(Command::Perturb(on)),
            Action::ToggleHelp => self.show_help = !self.show_help,
            Action::Quit => {
                self.quit = true;
                self.running = false;
            }
        }
        match out.last() {
            Some(Command::Perturb(on)) => self.perturbed = *on,
            Some(Command::Acoustics(l)) => self.acoustics = l.is_some(),
            _ => {}
        }
        self.in_flight += out.len();
        out
    }

    fn bump(&mut self, d: f64) {
        let a = &mut self.activations[self.selected];
        // Round to the 0.05 grid so repeated presses stay exact in the display and JSON.
        *a = ((*a + d).clamp(0.0, 1.0) * 1e6).round() / 1e6;
    }

    fn set_controller(&mut self, c: Controller) {
        self.controller = c;
        self.running = false;
        if c == Controller::Formants {
            self.show_plane = true;
        }
        self.reset_history();
    }

    /// Choose the formant target (selecting the formant controller), or clear it.
    fn set_formant(&mut self, c: Option<FormantChoice>) {
        let on = c.is_some();
        self.formant_target = c;
        if on {
            self.set_controller(Controller::Formants);
        } else {
            self.running = false;
            self.reset_history();
        }
    }

    /// The worker command of one auditory iteration, or the reason there is none.
    fn formant_command(&mut self) -> Option<Command> {
        let why = match (
            &self.formant_target,
            self.model_missing(Controller::Formants),
        ) {
            (None, _) => Some(
                "the formants controller needs a formant target: press f (a vowel mean) or F \
                 (type F1,F2)"
                    .to_string(),
            ),
            (Some(_), Some(why)) => Some(why),
            (Some(_), None) => None,
        };
        if let Some(why) = why {
            self.running = false;
            self.error = Some(why);
            return None;
        }
        if let Some(stop) = self.formant.as_ref().and_then(|f| f.stop.as_deref()) {
            self.running = false;
            self.error = Some(format!(
                "the auditory loop has stopped ({stop}): pick another formant target (f / F)"
            ));
            return None;
        }
        let c = self.formant_target.as_ref().expect("a formant target");
        Some(Command::Formant {
            target: c.target.clone(),
            enabled: std::array::from_fn(|u| self.muscles.allows(u)),
            restart: self.qp_iterations == 0,
        })
    }

    /// The largest |error| over the given formants of the loop's accepted state, %.
    pub fn formant_error_pct(&self) -> Option<f64> {
        let f = self.formant.as_ref()?;
        Some(f.error_pct.iter().fold(0.0, |m: f64, e| m.max(e.abs())))
    }

    /// The y value of the curve panel: the formant error (%) under the formant controller,
    /// else D (cm).
    pub fn curve_value(&self) -> Option<f64> {
        match self.controller {
            Controller::Formants => self.formant_error_pct(),
            _ => self.distance(),
        }
    }

    /// The lip tube of the acoustics: the vowel's for a vowel target, else neutral.
    pub fn lips(&self) -> String {
        self.target.and_then(vowel).unwrap_or("neutral").to_string()
    }

    fn acoustics_command(&self, on: bool) -> Command {
        Command::Acoustics(on.then(|| self.lips()))
    }

    /// The x value of the distance curve: the auditory iteration under the formant controller,
    /// controller iterations under the others, else steps.
    fn x(&self) -> f64 {
        match self.controller {
            Controller::Manual => self.steps as f64,
            Controller::Formants => self.formant.as_ref().map_or(0.0, |f| f.iteration as f64),
            _ => self.qp_iterations as f64,
        }
    }

    /// Why controller `c` cannot run here (no posture model / network), with how to make one.
    pub fn model_missing(&self, c: Controller) -> Option<String> {
        if !c.needs_model() {
            return None;
        }
        if let Err(e) = &self.models.posture {
            return Some(format!("{} controller: {e}", c.name()));
        }
        match (&self.models.network, c) {
            (Err(e), Controller::Feedforward | Controller::Integrated) => {
                Some(format!("{} controller: {e}", c.name()))
            }
            _ => None,
        }
    }

    fn reset_history(&mut self) {
        self.ctl_solves = 0;
        self.ctl_accepted = 0;
        self.ctl_rejected = 0;
        self.ctl_last = None;
        self.qp_iterations = 0;
        self.qp_trust = QP_TRUST;
        self.qp_status.clear();
        self.formant = None;
        self.formant_path.clear();
        self.history.clear();
        if let Some(d) = self.curve_value() {
            self.history.push((self.x(), d));
        }
    }

    fn set_target(&mut self, t: Option<usize>) -> Option<Command> {
        self.target = t.filter(|&i| i < self.targets.len().max(N_TARGETS));
        self.reset_history();
        // The lip tube follows the target.
        self.acoustics.then(|| self.acoustics_command(true))
    }

    /// Distance D (Eq. 4.5, cm) from the current posture to the target.
    pub fn distance(&self) -> Option<f64> {
        let t = self.target_ref()?;
        Some(self.last.as_ref()?.snapshot.posture_cm.distance(t))
    }

    /// Take a reply from the worker into the state.
    pub fn on_reply(&mut self, r: Reply) {
        match r {
            Reply::Ready {
                scene,
                targets,
                initial,
                level,
                models,
            } => {
                self.models = models;
                self.scene = Some(*scene);
                self.targets = targets;
                self.level = level;
                self.eq_ms = Some(initial.wall_ms);
                self.last = Some(*initial);
            }
            Reply::Update(u) => {
                self.in_flight = self.in_flight.saturating_sub(1);
                if u.stepped {
                    self.steps += 1;
                    if u.dynamic {
                        self.step_ms = Some(u.wall_ms);
                    } else {
                        self.eq_ms = Some(u.wall_ms);
                    }
                }
                self.perturbed = u.perturbed;
                self.recording.clone_from(&u.recording);
                self.error = None;
                let d_before = self.distance();
                let qp = u.qp.clone();
                if let Some(sf) = &u.speech {
                    self.on_speech(sf.clone());
                }
                if let Some(fs) = &u.formant {
                    if fs.accepted {
                        self.formant_path
                            .push([fs.formants_hz[0], fs.formants_hz[1]]);
                    }
                    self.formant = Some(fs.clone());
                }
                self.last = Some(*u);
                if let Some(q) = qp {
                    // The controller's pattern becomes the manual one too (the bars show it).
                    self.activations = q.activations;
                    self.qp_iterations += 1;
                    self.ctl_solves += q.solves;
                    if q.accepted {
                        self.ctl_accepted += 1;
                    } else {
                        self.ctl_rejected += 1;
                    }
                    if !q.accepted && self.controller == Controller::Qp {
                        self.qp_trust *= 0.5;
                    }
                    let d = self.distance().unwrap_or(f64::INFINITY);
                    if let Some(b) = d_before {
                        self.ctl_last = Some((b, d));
                    }
                    if let Some(reason) = &q.stop {
                        self.running = false;
                        self.qp_status = reason.clone();
                    } else if self.controller == Controller::Formants {
                        let what = if q.accepted { "accepted" } else { "rejected" };
                        self.qp_status = format!(
                            "iteration {} {what} ({} solves)",
                            self.qp_iterations - 1,
                            q.solves
                        );
                    } else if self.controller != Controller::Qp {
                        self.qp_status = if d < QP_THRESHOLD {
                            self.running = false;
                            "threshold".into()
                        } else {
                            format!("iteration {} ({} solves)", self.qp_iterations, q.solves)
                        };
                    } else {
                        self.qp_status = if d < QP_THRESHOLD {
                            "threshold".into()
                        } else if self.qp_trust < QP_MIN_TRUST {
                            "no-progress".into()
                        } else if q.accepted {
                            format!("accepted ({} solves)", q.solves)
                        } else {
                            format!("rejected, trust {:.3}", self.qp_trust)
                        };
                        if d < QP_THRESHOLD || self.qp_trust < QP_MIN_TRUST {
                            self.running = false;
                        }
                    }
                }
                if let Some(d) = self.curve_value() {
                    self.history.push((self.x(), d));
                }
            }
            Reply::VowelSpace(vs) => self.vowel_space = vs,
            Reply::Error(e) => {
                self.in_flight = self.in_flight.saturating_sub(1);
                self.running = false;
                self.error = Some(e);
            }
        }
    }

    /// The state as one JSON object (script mode): [`StateReport`] serialised.
    pub fn state_json(&self) -> serde_json::Value {
        serde_json::to_value(self.state_report()).unwrap_or(serde_json::Value::Null)
    }

    /// What script mode prints of the state after each command.
    pub fn state_report(&self) -> StateReport<'_> {
        let last = self.last.as_ref();
        // Read only when acoustics are on (`acoustics` below is None otherwise).
        let ac = last.and_then(|u| u.acoustics.as_ref());
        let manual = self.controller == Controller::Manual;
        let vs = &self.vowel_space;
        StateReport {
            step: self.steps,
            time_s: last.map(|u| u.snapshot.time),
            mode: self.mode.name(),
            target: self.target.map(|i| self.target_label(i)),
            controller: self.controller.name(),
            distance_cm: self.distance(),
            muscles: self.muscles.name(),
            perturbed: self.perturbed,
            activations: UNIT_NAMES.iter().copied().zip(self.effective()).collect(),
            posture_cm: last.map(|u| u.snapshot.posture_cm.0),
            jaw_angle_deg: last.map(|u| u.snapshot.jaw_angle_deg),
            newton_iterations: last.map(|u| u.newton_iterations),
            recording: self.recording.as_ref().map(|r| r.0.as_str()),
            error: self.error.as_deref(),
            controller_iterations: (!manual).then_some(self.qp_iterations),
            controller_status: (!manual).then_some(self.qp_status.as_str()),
            formant_target: self.formant_target.as_ref().map(|c| c.label.as_str()),
            formant_target_hz: self.formant_target.as_ref().map(|c| c.target.hz.as_slice()),
            formant: self.formant.as_ref().map(FormantReport::of),
            speak: self.speak_report(),
            vowel_space: VowelSpaceReport {
                source: &vs.source,
                tracts: vs.tracts,
                hull_points: vs.hull.len(),
                postures_sampled: vs.progress.map(|p| p.0),
                table_ready: vs.table_ready,
            },
            acoustics: self.acoustics.then(|| AcousticsReport {
                formants_hz: ac
                    .and_then(|a| a.as_ref().ok())
                    .map(|a| a.formants_hz.as_slice()),
                acoustics_ms: ac.and_then(|a| a.as_ref().ok()).map(|a| a.wall_ms),
                lips: self.lips(),
                acoustics_error: ac.and_then(|a| a.as_ref().err()).map(String::as_str),
            }),
        }
    }
}

/// The dashboard's state as script mode prints it (`glossa tui --script`). Optional parts are
/// left out when they do not apply (no error, manual control, no formant target, no speak mode).
#[derive(Debug, serde::Serialize)]
pub struct StateReport<'a> {
    /// Steps taken.
    pub step: usize,
    /// Simulated time of the last state, s.
    pub time_s: Option<f64>,
    /// The run mode (static or dynamic).
    pub mode: &'static str,
    /// The target chosen, by name.
    pub target: Option<String>,
    /// The controller in use.
    pub controller: &'static str,
    /// Distance D of the posture to the target, cm.
    pub distance_cm: Option<f64>,
    /// Which muscle set the sliders drive.
    pub muscles: &'static str,
    /// Whether the perturbation is on.
    pub perturbed: bool,
    /// Activation in force of every unit.
    pub activations: std::collections::BTreeMap<&'static str, f64>,
    /// The 12-point posture of the last state, cm.
    pub posture_cm: Option<[[f64; 2]; 12]>,
    /// Jaw angle of the last state, degrees.
    pub jaw_angle_deg: Option<f64>,
    /// Newton iterations of the last solve.
    pub newton_iterations: Option<usize>,
    /// The recording being written, if any.
    pub recording: Option<&'a str>,
    /// The last error, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<&'a str>,
    /// The controller's iterations (not under manual control).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller_iterations: Option<usize>,
    /// The controller's status (not under manual control).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller_status: Option<&'a str>,
    /// The formant target's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formant_target: Option<&'a str>,
    /// The formant target, Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formant_target_hz: Option<&'a [f64]>,
    /// The auditory loop's last step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formant: Option<FormantReport<'a>>,
    /// The speak mode's state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speak: Option<crate::tui::speak::SpeakState<'a>>,
    /// The reachable vowel space panel's data.
    pub vowel_space: VowelSpaceReport<'a>,
    /// The acoustics of the last state (when acoustics are on), flattened into the state.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub acoustics: Option<AcousticsReport<'a>>,
}

/// The auditory loop's last step in [`StateReport`].
#[derive(Debug, serde::Serialize)]
pub struct FormantReport<'a> {
    /// Loop iteration.
    pub iteration: usize,
    /// Whether the candidate was accepted.
    pub accepted: bool,
    /// Reached formants, Hz.
    pub formants_hz: [f64; 4],
    /// The candidate's formants, Hz.
    pub candidate_hz: [f64; 4],
    /// Error of each given formant, %.
    pub error_pct: &'a [f64],
    /// The loop's cost now.
    pub cost: f64,
    /// The candidate's cost.
    pub candidate_cost: f64,
    /// The lip tube.
    pub lips: crate::acoustics::LipTube,
    /// Why the loop stopped, if it did.
    pub stop_reason: Option<&'a str>,
}

impl<'a> FormantReport<'a> {
    fn of(f: &'a FormantStep) -> Self {
        FormantReport {
            iteration: f.iteration,
            accepted: f.accepted,
            formants_hz: f.formants_hz,
            candidate_hz: f.candidate_hz,
            error_pct: &f.error_pct,
            cost: f.cost,
            candidate_cost: f.candidate_cost,
            lips: f.lips,
            stop_reason: f.stop.as_deref(),
        }
    }
}

/// The vowel-space panel's data in [`StateReport`].
#[derive(Debug, serde::Serialize)]
pub struct VowelSpaceReport<'a> {
    /// Where the table came from.
    pub source: &'a str,
    /// Tracts in the table.
    pub tracts: usize,
    /// Points on the reachable hull.
    pub hull_points: usize,
    /// Postures sampled so far, while sampling.
    pub postures_sampled: Option<u64>,
    /// Whether the table is ready.
    pub table_ready: bool,
}

/// The last state's acoustics in [`StateReport`].
#[derive(Debug, serde::Serialize)]
pub struct AcousticsReport<'a> {
    /// F1–F4 of the tract, Hz (null when the acoustics failed).
    pub formants_hz: Option<&'a [f64]>,
    /// Wall time of the acoustics, ms.
    pub acoustics_ms: Option<f64>,
    /// The lip tube, as the panel names it.
    pub lips: String,
    /// Why the acoustics failed, if they did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acoustics_error: Option<&'a str>,
}

/// The file `s` records to: `recordings/tui-<unix seconds>.rrd`.
pub fn default_recording_name() -> String {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    format!("recordings/tui-{t}.rrd")
}
