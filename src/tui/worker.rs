//! The simulation thread: owns the `Simulator`, answers commands with plain data (`Snapshot`,
//! stats) so the UI thread can redraw while a solve runs.
use super::gestures::{GESTURES, N_TARGETS};
use crate::acoustics::area3d::{neutral_lips, Extractor};
use crate::acoustics::{formants, LipTable, TractOptions};
use crate::control::qp::{self, QpOptions};
use crate::control::targets::{load_target, VOWELS};
use crate::control::ReachOptions;
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::{parse_activations, N_UNITS};
use crate::posture::Posture;
use crate::sim::{Simulator, Snapshot};
use crate::solve::dynamic::DynState;
use crate::system::build::EffectOptions;
use crate::system::EffectStats;
use nalgebra::Vector3;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;
use std::time::Instant;

/// Time step of one dynamic step (s).
pub const DT: f64 = 0.005;
/// Downward jaw force of the `p` perturbation (N).
pub const PERTURB_N: f64 = 5.0;

#[derive(Debug, Clone)]
pub enum Command {
    /// One static equilibrium (`dynamic == false`) or one dynamic step of `DT`.
    Step {
        act: [f64; N_UNITS],
        dynamic: bool,
    },
    /// Rebuild the simulator with or without the jaw force, keeping the configuration.
    Perturb(bool),
    /// One QP controller iteration (`qp::reach` with `max_iterations = 1`) from the current
    /// state, the equilibrium of `act`, toward `target`.
    Reach {
        act: [f64; N_UNITS],
        target: Box<Posture>,
        enabled: [bool; N_UNITS],
        trust: f64,
    },
    /// Acoustics off (`None`) or on with this lip tube (`"neutral"` or a vowel). When on, every
    /// later state carries its formants and area function; the current state is analysed now.
    Acoustics(Option<String>),
    Quit,
}

/// Formants and area function of one state (plain data).
#[derive(Debug, Clone, Default)]
pub struct Acoustics {
    /// Lip tube used: `neutral` or a vowel.
    pub lips: String,
    pub formants_hz: Vec<f64>,
    /// `[distance from glottis cm, area cm²]` per section, lip tube included.
    pub profile: Vec<[f64; 2]>,
    pub wall_ms: f64,
}

/// What one QP controller iteration did.
#[derive(Debug, Clone, Copy)]
pub struct QpStep {
    /// The pattern now in force (the candidate if accepted, else the start).
    pub activations: [f64; N_UNITS],
    pub accepted: bool,
    /// Static solves (finite-difference probes + the candidate).
    pub solves: usize,
}

/// Static outlines for the midsagittal view (cm).
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub roof: Vec<[f64; 2]>,
    pub pharynx: Vec<[f64; 2]>,
    pub larynx: Vec<[f64; 2]>,
    pub jaw: Vec<[f64; 2]>,
    pub hinge: [f64; 2],
    pub rest_tongue: Vec<[f64; 2]>,
}

impl Scene {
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
    pub snapshot: Snapshot,
    pub dynamic: bool,
    pub newton_iterations: usize,
    /// Static residual (force inf-norm); dynamic steps report none.
    pub residual: Option<f64>,
    pub wall_ms: f64,
    pub effects: Vec<EffectStats>,
    pub perturbed: bool,
    /// True when this update answers a `Step` or `Reach` (false for a rebuild).
    pub stepped: bool,
    /// Present while acoustics is on (or an error message if the extraction failed).
    pub acoustics: Option<std::result::Result<Acoustics, String>>,
    /// Present when this update answers a `Reach`.
    pub qp: Option<QpStep>,
}

#[derive(Debug, Clone)]
pub enum Reply {
    Ready {
        scene: Scene,
        targets: Vec<Posture>,
        initial: Box<Update>,
        level: u32,
    },
    Update(Box<Update>),
    Error(String),
}

pub struct Worker {
    pub tx: Sender<Command>,
    pub rx: Receiver<Reply>,
    handle: Option<JoinHandle<()>>,
}

impl Worker {
    pub fn spawn(level: u32) -> Worker {
        let (tx, crx) = channel();
        let (rtx, rx) = channel();
        let handle = std::thread::Builder::new()
            .name("glossa-sim".into())
            .spawn(move || {
                if let Err(e) = run(level, &crx, &rtx) {
                    let _ = rtx.send(Reply::Error(e.to_string()));
                }
            })
            .expect("spawn simulation thread");
        Worker {
            tx,
            rx,
            handle: Some(handle),
        }
    }
    pub fn send(&self, c: Command) {
        let _ = self.tx.send(c);
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        let _ = self.tx.send(Command::Quit);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

fn options(perturbed: bool, jaw_com: usize) -> EffectOptions {
    let mut o = EffectOptions::default();
    if perturbed {
        o.forces = vec![(
            "jaw".into(),
            jaw_com,
            Vector3::new(0.0, -PERTURB_N, 0.0),
            0.0,
        )];
    }
    o
}

/// Rebuild honestly (the engine has no run-time force switch), keeping q and solver settings.
fn rebuild(sim: Simulator, perturbed: bool) -> Simulator {
    let Simulator {
        model,
        q,
        newton,
        stepping,
        ..
    } = sim;
    let opts = options(perturbed, model.jaw_com);
    let mut s = Simulator::new(model, &opts);
    s.q = q;
    s.newton = newton;
    s.stepping = stepping;
    s
}

struct State {
    time: f64,
    dyn_state: Option<DynState>,
    perturbed: bool,
    /// Lip tube while acoustics is on.
    lips: Option<String>,
    extractor: Extractor,
    lip_table: LipTable,
}

fn update(
    sim: &Simulator,
    st: &State,
    act: &[f64; N_UNITS],
    stats: (usize, Option<f64>, f64),
    stepped: bool,
) -> Update {
    Update {
        snapshot: sim.snapshot(st.time, act),
        dynamic: st.dyn_state.is_some(),
        newton_iterations: stats.0,
        residual: stats.1,
        wall_ms: stats.2,
        effects: sim.effect_stats().to_vec(),
        perturbed: st.perturbed,
        stepped,
        acoustics: st.lips.as_ref().map(|l| analyse(sim, st, l)),
        qp: None,
    }
}

/// Area function (3D extraction) and formants of the current state with lip tube `lips`.
fn analyse(sim: &Simulator, st: &State, lips: &str) -> std::result::Result<Acoustics, String> {
    let t = Instant::now();
    let r = (|| -> Result<Acoustics> {
        let tube = if lips == "neutral" {
            neutral_lips(&st.lip_table)?
        } else {
            st.lip_table.get(lips)?
        };
        let af = st
            .extractor
            .extract_sim(sim)?
            .area_function()?
            .with_lips(&tube, 0.5)?;
        let fm = formants(&af, &TractOptions::default());
        Ok(Acoustics {
            lips: lips.to_string(),
            formants_hz: fm.iter().map(|f| f.freq_hz).collect(),
            profile: af.profile_cm(),
            wall_ms: 0.0,
        })
    })();
    r.map(|mut a| {
        a.wall_ms = t.elapsed().as_secs_f64() * 1e3;
        a
    })
    .map_err(|e| e.to_string())
}

fn run(level: u32, rx: &Receiver<Command>, tx: &Sender<Reply>) -> Result<()> {
    let model = Model::default_model(level)?;
    let scene = Scene::from_model(&model);
    let extractor = Extractor::new(&model);
    let mut sim = Simulator::new(model, &EffectOptions::default());
    let zero = [0.0; N_UNITS];
    let t0 = Instant::now();
    let first = sim.equilibrate(&zero, 0.0)?;
    let rest_ms = t0.elapsed().as_secs_f64() * 1e3;
    let rest_q = sim.q.clone();
    let lip_table = LipTable::builtin()?;
    let mut targets = Vec::with_capacity(N_TARGETS);
    for g in &GESTURES {
        let act = parse_activations(g.act).map_err(GlossaError::Invalid)?;
        sim.q.clone_from(&rest_q);
        sim.equilibrate(&act, 0.0)?;
        targets.push(sim.posture());
    }
    for v in VOWELS {
        targets.push(load_target(v)?);
    }
    sim.q = rest_q;
    let mut st = State {
        time: 0.0,
        dyn_state: None,
        perturbed: false,
        lips: None,
        extractor,
        lip_table,
    };
    let initial = update(
        &sim,
        &st,
        &zero,
        (first.iterations, Some(first.residual), rest_ms),
        false,
    );
    if tx
        .send(Reply::Ready {
            scene,
            targets,
            initial: Box::new(initial),
            level,
        })
        .is_err()
    {
        return Ok(());
    }
    while let Ok(cmd) = rx.recv() {
        let reply = match cmd {
            Command::Quit => break,
            Command::Perturb(on) => {
                sim = rebuild(sim, on);
                st.perturbed = on;
                // A fresh system needs a fresh dynamic start (at rest from the current q).
                st.dyn_state = None;
                Reply::Update(Box::new(update(&sim, &st, &zero, (0, None, 0.0), false)))
            }
            Command::Acoustics(lips) => {
                st.lips = lips;
                Reply::Update(Box::new(update(&sim, &st, &zero, (0, None, 0.0), false)))
            }
            Command::Reach {
                act,
                target,
                enabled,
                trust,
            } => match reach_once(&mut sim, &mut st, &act, &target, enabled, trust) {
                Ok(u) => Reply::Update(Box::new(u)),
                Err(e) => Reply::Error(e.to_string()),
            },
            Command::Step { act, dynamic } => match step(&mut sim, &mut st, &act, dynamic) {
                Ok(u) => Reply::Update(Box::new(u)),
                Err(e) => {
                    // Keep the thread alive: the user can change activations and try again.
                    st.dyn_state = None;
                    Reply::Error(e.to_string())
                }
            },
        };
        if tx.send(reply).is_err() {
            break;
        }
    }
    Ok(())
}

fn step(
    sim: &mut Simulator,
    st: &mut State,
    act: &[f64; N_UNITS],
    dynamic: bool,
) -> Result<Update> {
    let t = Instant::now();
    let stats = if dynamic {
        if st.dyn_state.is_none() {
            st.dyn_state = Some(sim.start_dynamic(act, st.time)?);
        }
        let ds = st.dyn_state.as_mut().expect("dynamic state");
        let s = sim.step(ds, act, DT)?;
        st.time = ds.t;
        (s.newton_iterations, None)
    } else {
        st.dyn_state = None;
        let s = sim.equilibrate(act, st.time)?;
        (s.iterations, Some(s.residual))
    };
    let ms = t.elapsed().as_secs_f64() * 1e3;
    Ok(update(sim, st, act, (stats.0, stats.1, ms), true))
}

/// One QP iteration: `qp::reach` capped at one candidate simulation. The trust radius is the
/// caller's (the app halves it after a rejected step, as `qp::reach` does internally).
fn reach_once(
    sim: &mut Simulator,
    st: &mut State,
    act: &[f64; N_UNITS],
    target: &Posture,
    enabled: [bool; N_UNITS],
    trust: f64,
) -> Result<Update> {
    let t = Instant::now();
    st.dyn_state = None;
    let opts = QpOptions {
        reach: ReachOptions {
            max_iterations: 1,
            threshold: 0.0,
            enabled,
        },
        trust,
        ..QpOptions::default()
    };
    let r = qp::reach(sim, target, act, &opts)?;
    let accepted = r
        .history
        .last()
        .is_some_and(|i| i.iteration > 0 && i.accepted);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let mut u = update(sim, st, &r.activations, (0, None, ms), true);
    u.qp = Some(QpStep {
        activations: r.activations,
        accepted,
        solves: r.solves,
    });
    Ok(u)
}
