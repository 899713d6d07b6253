//! App state and the one place actions change it. Keys and script lines both become `Action`s,
//! so the interactive and scripted sessions run the same code.
use super::gestures::GESTURES;
use super::worker::{Command, Reply, Scene, Update};
use crate::muscle::units::{EXTRINSIC, N_UNITS, UNIT_NAMES};
use crate::posture::Posture;
use serde_json::json;

/// Activation change of one `+`/`-` press.
pub const DELTA: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Static,
    Dynamic,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Static => "static",
            Mode::Dynamic => "dynamic",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleSet {
    All,
    Extrinsic,
}

impl MuscleSet {
    pub fn name(self) -> &'static str {
        match self {
            MuscleSet::All => "all",
            MuscleSet::Extrinsic => "extrinsic",
        }
    }
    pub fn allows(self, unit: usize) -> bool {
        self == MuscleSet::All || EXTRINSIC.contains(&UNIT_NAMES[unit])
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    Select(usize),
    Next,
    Prev,
    Inc,
    Dec,
    Set(usize, f64),
    Zero,
    Step,
    ToggleRun,
    ToggleMode,
    SetMode(Mode),
    CycleTarget,
    /// Index into `GESTURES`, or none.
    SetTarget(Option<usize>),
    ToggleMuscles,
    SetMuscles(MuscleSet),
    TogglePerturb,
    SetPerturb(bool),
    ToggleHelp,
    Quit,
}

pub struct App {
    pub level: u32,
    pub scene: Option<Scene>,
    pub targets: Vec<Posture>,
    pub target: Option<usize>,
    pub selected: usize,
    /// What the user set; `effective()` applies the muscle set.
    pub activations: [f64; N_UNITS],
    pub muscles: MuscleSet,
    pub mode: Mode,
    pub running: bool,
    pub perturbed: bool,
    pub show_help: bool,
    pub quit: bool,
    pub last: Option<Update>,
    /// Wall time of the last static equilibrium and of the last dynamic step (ms).
    pub eq_ms: Option<f64>,
    pub step_ms: Option<f64>,
    pub steps: usize,
    /// (step, D cm) since the target was chosen.
    pub history: Vec<(f64, f64)>,
    /// Commands sent and not yet answered.
    pub in_flight: usize,
    pub error: Option<String>,
    /// Measured UI frame time (ms) and frames per second, shown in the stats panel.
    pub frame_ms: f64,
    pub fps: f64,
}

impl Default for App {
    fn default() -> Self {
        App::new()
    }
}

impl App {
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
            last: None,
            eq_ms: None,
            step_ms: None,
            steps: 0,
            history: Vec::new(),
            in_flight: 0,
            error: None,
            frame_ms: 0.0,
            fps: 0.0,
        }
    }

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

    pub fn step_command(&self) -> Command {
        Command::Step {
            act: self.effective(),
            dynamic: self.mode == Mode::Dynamic,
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
            Action::Step => out.push(self.step_command()),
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
                    Some(i) if i + 1 < GESTURES.len() => Some(i + 1),
                    Some(_) => None,
                };
                self.set_target(t);
            }
            Action::SetTarget(t) => self.set_target(t),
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
        if let Some(Command::Perturb(on)) = out.last() {
            self.perturbed = *on;
        }
        self.in_flight += out.len();
        out
    }

    fn bump(&mut self, d: f64) {
        let a = &mut self.activations[self.selected];
        // Round to the 0.05 grid so repeated presses stay exact in the display and JSON.
        *a = ((*a + d).clamp(0.0, 1.0) * 1e6).round() / 1e6;
    }

    fn set_target(&mut self, t: Option<usize>) {
        self.target = t.filter(|&i| i < GESTURES.len());
        self.history.clear();
        if let Some(d) = self.distance() {
            self.history.push((self.steps as f64, d));
        }
    }

    /// Distance D (Eq. 4.5, cm) from the current posture to the target.
    pub fn distance(&self) -> Option<f64> {
        let t = self.targets.get(self.target?)?;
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
            } => {
                self.scene = Some(scene);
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
                self.error = None;
                self.last = Some(*u);
                if let Some(d) = self.distance() {
                    self.history.push((self.steps as f64, d));
                }
            }
            Reply::Error(e) => {
                self.in_flight = self.in_flight.saturating_sub(1);
                self.running = false;
                self.error = Some(e);
            }
        }
    }

    /// The state as one JSON object (script mode).
    pub fn state_json(&self) -> serde_json::Value {
        let acts: serde_json::Map<String, serde_json::Value> = UNIT_NAMES
            .iter()
            .zip(self.effective().iter())
            .map(|(n, a)| (n.to_string(), json!(a)))
            .collect();
        let last = self.last.as_ref();
        json!({
            "step": self.steps,
            "time_s": last.map(|u| u.snapshot.time),
            "mode": self.mode.name(),
            "target": self.target.map(|i| GESTURES[i].name),
            "distance_cm": self.distance(),
            "muscles": self.muscles.name(),
            "perturbed": self.perturbed,
            "activations": acts,
            "posture_cm": last.map(|u| u.snapshot.posture_cm.0),
            "jaw_angle_deg": last.map(|u| u.snapshot.jaw_angle_deg),
            "newton_iterations": last.map(|u| u.newton_iterations),
        })
    }
}
