//! The simulation thread: owns the `Simulator`, answers commands with plain data (`Snapshot`,
//! stats) so the UI thread can redraw while a solve runs.
use super::gestures::{GESTURES, N_TARGETS};
use crate::acoustics::area3d::{neutral_lips, Extractor};
use crate::acoustics::{formants, LipTable, TractOptions};
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::network::Network;
use crate::control::qp::{self, QpOptions};
use crate::control::targets::{load_target, VOWELS};
use crate::control::ReachOptions;
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::{parse_activations, N_UNITS};
use crate::posture::model_file::PostureModel;
use crate::posture::Posture;
use crate::record::{Frame, RecordOptions, Recorder, SolverStats};
use crate::sim::Simulator;
use crate::solve::dynamic::DynState;
use crate::system::build::EffectOptions;
use nalgebra::Vector3;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;
use std::time::Instant;

pub use super::messages::{
    Acoustics, Command, ControlKind, FormantStep, ModelStatus, QpStep, Reply, Scene, SpeechFrame,
    Update, VowelSpace, MODEL_PATHS,
};
use super::vowels::{self, VowelSpaceInput};
use crate::acoustics::auditory::FormantTarget;
use crate::control::auditory::{AuditoryLoop, AuditoryOptions, Plan as AuditoryPlan};
use crate::control::target_generator::TargetGenerator;
use crate::control::vowel_space::Sample;

mod speak;
pub use speak::F0_HZ as SPEAK_F0_HZ;

/// Time step of one dynamic step (s).
pub const DT: f64 = 0.005;
/// Downward jaw force of the `p` perturbation (N).
pub const PERTURB_N: f64 = 5.0;

/// The simulation thread and its two channels.
pub struct Worker {
    /// Commands to the thread.
    pub tx: Sender<Command>,
    /// Its replies.
    pub rx: Receiver<Reply>,
    handle: Option<JoinHandle<()>>,
}

impl Worker {
    /// Start the thread at mesh level `level`, with the default posture model.
    pub fn spawn(level: u32) -> Worker {
        Worker::spawn_with(level, None)
    }

    /// Spawn with an explicit posture-model file (its feedforward mapping inside it).
    pub fn spawn_with(level: u32, model: Option<PathBuf>) -> Worker {
        let opts = super::Options {
            model,
            ..Default::default()
        };
        Worker::spawn_opts(level, &opts)
    }

    /// Spawn with the session's options: the posture model, and the vowel space — read from
    /// the given samples, or sampled on a thread of its own (`vowels::spawn_sampler`) while
    /// the dashboard already runs.
    pub fn spawn_opts(level: u32, opts: &super::Options) -> Worker {
        let (tx, crx) = channel();
        let (rtx, rx) = channel();
        let model = opts.model.clone();
        let mut fm = Formants::default();
        match opts.vowel_space.clone() {
            Some(VowelSpaceInput::Samples { source, samples }) => {
                let _ = rtx.send(Reply::VowelSpace(vowels::space_of(&samples, &source)));
                fm.samples = Some(samples);
            }
            Some(VowelSpaceInput::Report {
                source,
                hull,
                tracts,
            }) => {
                let fixed = VowelSpace {
                    hull,
                    tracts,
                    source,
                    progress: Some((0, opts.sample_postures)),
                    table_ready: false,
                };
                let _ = rtx.send(Reply::VowelSpace(fixed.clone()));
                fm.pending = Some(vowels::spawn_sampler(
                    opts.sample_postures,
                    Some(fixed),
                    rtx.clone(),
                ));
            }
            None => {
                let _ = rtx.send(Reply::VowelSpace(VowelSpace {
                    source: "background sample".into(),
                    progress: Some((0, opts.sample_postures)),
                    ..Default::default()
                }));
                fm.pending = Some(vowels::spawn_sampler(
                    opts.sample_postures,
                    None,
                    rtx.clone(),
                ));
            }
        }
        let handle = std::thread::Builder::new()
            .name("glossa-sim".into())
            .spawn(move || {
                if let Err(e) = run(level, model, fm, &crx, &rtx) {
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
    /// Send a command (ignored once the thread has ended).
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
    let opts = options(perturbed, sim.model().jaw_com);
    sim.with_effects(&opts)
}

/// An accepted-candidate path of the feedback loop, revealed one iteration per step.
struct Plan {
    acts: VecDeque<[f64; N_UNITS]>,
    reason: String,
    solves: usize,
}

struct State {
    /// Frames recorded so far also number the `iteration` timeline.
    recorder: Option<Recorder>,
    target: Option<Posture>,
    pm: Option<PostureModel>,
    net: Option<Network>,
    rest_q: Vec<f64>,
    plan: Option<Plan>,
    /// The pattern of the current state (what a recording's first frame shows).
    last_act: [f64; N_UNITS],
    time: f64,
    dyn_state: Option<DynState>,
    perturbed: bool,
    /// Lip tube while acoustics is on.
    lips: Option<String>,
    extractor: Extractor,
    lip_table: LipTable,
    /// The utterance of speak mode, while one is loaded.
    speech: Option<speak::Speech>,
}

impl State {
    /// The recording in progress: its file and the frames written so far.
    fn recording(&self) -> Option<(String, usize)> {
        self.recorder
            .as_ref()
            .map(|r| (r.path().display().to_string(), r.frames()))
    }
}

fn update(
    sim: &Simulator,
    st: &mut State,
    act: &[f64; N_UNITS],
    stats: (usize, Option<f64>, f64),
    stepped: bool,
) -> Update {
    if stepped {
        if let Some(r) = st.recorder.as_mut() {
            let n = r.frames();
            r.record(frame(
                sim,
                act,
                st.time,
                n,
                st.target,
                st.lips.clone(),
                stats,
            ));
        }
    }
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
        formant: None,
        recording: st.recording(),
        speech: None,
    }
}

/// A recording frame of the current state, on both timelines.
fn frame(
    sim: &Simulator,
    act: &[f64; N_UNITS],
    time: f64,
    iteration: usize,
    target: Option<Posture>,
    lips: Option<String>,
    stats: (usize, Option<f64>, f64),
) -> Frame {
    Frame::from_sim(sim, act)
        .at_time(time)
        .at_iteration(iteration)
        .with_target(target)
        .with_lips(lips)
        .with_solver(SolverStats {
            newton_iterations: stats.0,
            residual: stats.1,
            wall_ms: stats.2,
        })
}

/// Load the posture model and its feedforward network, or say why not and how to make one.
fn load_models(model: Option<PathBuf>) -> (Option<PostureModel>, Option<Network>, ModelStatus) {
    let paths: Vec<PathBuf> = match model {
        Some(p) => vec![p],
        None => MODEL_PATHS.iter().map(PathBuf::from).collect(),
    };
    let Some(path) = paths.iter().find(|p| p.exists()) else {
        let why = format!(
            "no posture model at {}: make one with `glossa demo` (caches runs/demo/posture-model.json)",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(" or ")
        );
        let status = ModelStatus {
            posture: Err(why.clone()),
            network: Err("needs the posture model first".into()),
        };
        return (None, None, status);
    };
    let pm = match crate::cli::reach::load_model(Some(path)) {
        Ok(pm) => pm,
        Err(e) => {
            let status = ModelStatus {
                posture: Err(e.to_string()),
                network: Err("needs the posture model first".into()),
            };
            return (None, None, status);
        }
    };
    // The mapping lives inside the posture model file (format v2).
    let name = path.display().to_string();
    let net = pm.feedforward(&name).cloned();
    let network = match &net {
        Ok(_) => Ok(format!("{name} (mapping)")),
        Err(e) => Err(e.to_string()),
    };
    let status = ModelStatus {
        posture: Ok(path.display().to_string()),
        network,
    };
    (Some(pm), net.ok(), status)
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
        let af = st.extractor.tract_with_lips(sim, &tube)?;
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

fn run(
    level: u32,
    model_path: Option<PathBuf>,
    mut fm: Formants,
    rx: &Receiver<Command>,
    tx: &Sender<Reply>,
) -> Result<()> {
    let model = Model::default_model(level)?;
    let scene = Scene::from_model(&model);
    let extractor = Extractor::new(&model);
    let mut sim = Simulator::new(model, &EffectOptions::default());
    let zero = [0.0; N_UNITS];
    let t0 = Instant::now();
    let first = sim.equilibrate(&zero, 0.0)?;
    let rest_ms = t0.elapsed().as_secs_f64() * 1e3;
    let rest_q = sim.q().to_vec();
    let lip_table = LipTable::builtin()?;
    let mut targets = Vec::with_capacity(N_TARGETS);
    for g in &GESTURES {
        let act = parse_activations(g.act).map_err(GlossaError::Invalid)?;
        sim.set_q(&rest_q);
        sim.equilibrate(&act, 0.0)?;
        targets.push(sim.posture());
    }
    for v in VOWELS {
        targets.push(load_target(v)?);
    }
    let (pm, net, models) = load_models(model_path);
    sim.set_q(&rest_q);
    let mut st = State {
        recorder: None,
        target: None,
        pm,
        net,
        rest_q,
        plan: None,
        last_act: zero,
        time: 0.0,
        dyn_state: None,
        perturbed: false,
        lips: None,
        extractor,
        lip_table,
        speech: None,
    };
    let initial = update(
        &sim,
        &mut st,
        &zero,
        (first.iterations, Some(first.residual), rest_ms),
        false,
    );
    if tx
        .send(Reply::Ready {
            scene: Box::new(scene),
            targets,
            initial: Box::new(initial),
            level,
            models,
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
                st.plan = None;
                // A fresh system needs a fresh dynamic start (at rest from the current q).
                st.dyn_state = None;
                Reply::Update(Box::new(update(
                    &sim,
                    &mut st,
                    &zero,
                    (0, None, 0.0),
                    false,
                )))
            }
            Command::Acoustics(lips) => {
                st.lips = lips;
                Reply::Update(Box::new(update(
                    &sim,
                    &mut st,
                    &zero,
                    (0, None, 0.0),
                    false,
                )))
            }
            Command::Record(path) => match record(&sim, &mut st, path) {
                Ok(()) => Reply::Update(Box::new(update(
                    &sim,
                    &mut st,
                    &zero,
                    (0, None, 0.0),
                    false,
                ))),
                Err(e) => Reply::Error(e.to_string()),
            },
            Command::SpeakStart { .. }
            | Command::SpeakStep
            | Command::SpeakWav(_)
            | Command::SpeakEnd => speak_command(&sim, &mut st, cmd),
            Command::Control {
                kind,
                act,
                target,
                enabled,
                restart,
            } => {
                st.target = Some(*target);
                match control_step(&mut sim, &mut st, kind, &act, &target, enabled, restart) {
                    Ok(u) => Reply::Update(Box::new(u)),
                    Err(e) => Reply::Error(e.to_string()),
                }
            }
            Command::Formant {
                target,
                enabled,
                restart,
            } => {
                st.plan = None;
                match formant_step(&mut sim, &mut st, &mut fm, level, &target, enabled, restart) {
                    Ok(u) => Reply::Update(Box::new(u)),
                    Err(e) => Reply::Error(e.to_string()),
                }
            }
            Command::Reach {
                act,
                target,
                enabled,
                trust,
            } => {
                st.target = Some(*target);
                st.plan = None;
                match reach_once(&mut sim, &mut st, &act, &target, enabled, trust) {
                    Ok(u) => Reply::Update(Box::new(u)),
                    Err(e) => Reply::Error(e.to_string()),
                }
            }
            Command::Step {
                act,
                dynamic,
                target,
            } => {
                st.target = target.map(|t| *t);
                st.plan = None;
                match step(&mut sim, &mut st, &act, dynamic) {
                    Ok(u) => Reply::Update(Box::new(u)),
                    Err(e) => {
                        // Keep the thread alive: the user can change activations and try again.
                        st.dyn_state = None;
                        Reply::Error(e.to_string())
                    }
                }
            }
        };
        if tx.send(reply).is_err() {
            break;
        }
    }
    // Quitting with a recording open still closes a complete file.
    if let Some(r) = st.recorder.take() {
        r.finish()?;
    }
    Ok(())
}

/// A speak-mode command: start an utterance, step it, write its WAV, or leave (the
/// dashboard's own state is shown again). Errors leave the worker alive.
fn speak_command(sim: &Simulator, st: &mut State, cmd: Command) -> Reply {
    let t = Instant::now();
    let r = match cmd {
        Command::SpeakStart { utterance, rate } => {
            st.speech = None;
            speak::Speech::start(&utterance, rate).map(|s| st.speech = Some(s))
        }
        Command::SpeakStep => speech_mut(st).and_then(|s| s.step()),
        Command::SpeakWav(path) => speech_mut(st).and_then(|s| s.write_wav(&path)),
        _ => {
            st.speech = None;
            let act = st.last_act;
            return Reply::Update(Box::new(update(sim, st, &act, (0, None, 0.0), false)));
        }
    };
    let ms = t.elapsed().as_secs_f64() * 1e3;
    match (r, &st.speech) {
        (Ok(()), Some(s)) => Reply::Update(Box::new(s.update(st, ms))),
        (Ok(()), None) => Reply::Error("speak mode: no utterance".into()),
        (Err(e), _) => Reply::Error(e.to_string()),
    }
}

fn speech_mut(st: &mut State) -> Result<&mut speak::Speech> {
    st.speech.as_mut().ok_or_else(|| {
        GlossaError::Invalid("speak mode: no utterance yet (type one with e, or pick 1–4)".into())
    })
}

/// Start (record the current state as the first frame) or stop a recording.
fn record(sim: &Simulator, st: &mut State, path: Option<PathBuf>) -> Result<()> {
    if let Some(r) = st.recorder.take() {
        r.finish()?;
    }
    if let Some(p) = path {
        let mut r = Recorder::create(&p, sim, &RecordOptions::default())?;
        r.record(frame(
            sim,
            &st.last_act,
            st.time,
            0,
            st.target,
            st.lips.clone(),
            (0, None, 0.0),
        ));
        st.recorder = Some(r);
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
    st.last_act = *act;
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
    st.last_act = r.activations;
    let mut u = update(sim, st, &r.activations, (0, None, ms), true);
    u.qp = Some(QpStep {
        activations: r.activations,
        accepted,
        solves: r.solves,
        stop: None,
    });
    Ok(u)
}

/// D below which the feedback and integrated controllers stop (cm), as the app's QP threshold.
const CONTROL_THRESHOLD: f64 = 0.05;

/// One iteration of a learned-model controller:
/// * feedforward — predict the pattern from the target's PCA coordinates (thesis §4.3) and
///   settle it from rest: one network evaluation and one simulation, then done;
/// * feedback — the loop of thesis Fig. 4.4 runs to its stop from the current state on the
///   first step (it keeps step bounds and failure counts across iterations, so it cannot be
///   restarted per iteration); each step then settles its next accepted candidate, so the
///   display follows the loop's path one controller iteration at a time;
/// * integrated — the feedforward step first, then the feedback loop from its pattern (Fig. 5.9).
fn control_step(
    sim: &mut Simulator,
    st: &mut State,
    kind: ControlKind,
    act: &[f64; N_UNITS],
    target: &Posture,
    enabled: [bool; N_UNITS],
    restart: bool,
) -> Result<Update> {
    let t = Instant::now();
    st.dyn_state = None;
    let Some(pm) = st.pm.as_ref() else {
        return Err(GlossaError::Invalid(
            "the feedback, feedforward and integrated controllers need a posture model: \
             run `glossa demo` first (or start with --model FILE)"
                .into(),
        ));
    };
    let feedforward =
        kind == ControlKind::Feedforward || (kind == ControlKind::Integrated && restart);
    if restart {
        st.plan = None;
    }
    let (a, solves, stop) = if feedforward {
        let Some(net) = st.net.as_ref() else {
            return Err(GlossaError::Invalid(
                "no feedforward network: make it with `glossa learn --corpus runs/demo/corpus \
                 --model runs/demo/posture-model.json`"
                    .into(),
            ));
        };
        let pred = net.predict(&pm.project(target));
        let a: [f64; N_UNITS] = std::array::from_fn(|u| if enabled[u] { pred[u] } else { 0.0 });
        sim.set_q(&st.rest_q);
        crate::control::settle(sim, &[0.0; N_UNITS], &a)?;
        let d = sim.posture().distance(target);
        let stop = (kind == ControlKind::Feedforward || d < CONTROL_THRESHOLD)
            .then(|| format!("feedforward (D {d:.3} cm)"));
        (a, 1, stop)
    } else {
        if st.plan.is_none() {
            let q0 = sim.q().to_vec();
            let opts = FeedbackOptions {
                reach: crate::control::ReachOptions {
                    threshold: CONTROL_THRESHOLD,
                    max_iterations: 300,
                    enabled,
                },
                ..Default::default()
            };
            let r = feedback::reach(sim, pm, target, act, &opts)?;
            sim.set_q(&q0);
            st.plan = Some(Plan {
                acts: r
                    .history
                    .iter()
                    .filter(|h| h.iteration > 0 && h.accepted)
                    .map(|h| h.activations)
                    .collect(),
                reason: r.stop_reason.as_str().to_string(),
                solves: r.solves,
            });
        }
        let plan = st.plan.as_mut().expect("plan");
        let solves = std::mem::take(&mut plan.solves) + 1;
        match plan.acts.pop_front() {
            Some(a) => {
                crate::control::settle(sim, act, &a)?;
                let stop = plan.acts.is_empty().then(|| plan.reason.clone());
                (a, solves, stop)
            }
            None => (*act, 0, Some(plan.reason.clone())),
        }
    };
    let ms = t.elapsed().as_secs_f64() * 1e3;
    st.last_act = a;
    let mut u = update(sim, st, &a, (0, None, ms), true);
    u.qp = Some(QpStep {
        activations: a,
        accepted: true,
        solves,
        stop,
    });
    Ok(u)
}

/// The formant-target mode's worker state: the vowel-space samples (given, or on their way
/// from the background sample), the target generator built from them on first use, the
/// auditory loop's own simulator (contact on, as `glossa reach --formants`) with its rest
/// state and extractor, and the loop in progress.
#[derive(Default)]
struct Formants {
    samples: Option<Vec<Sample>>,
    pending: Option<Receiver<Vec<Sample>>>,
    generator: Option<TargetGenerator>,
    sim: Option<(Simulator, Vec<f64>, Extractor)>,
    auditory: Option<AuditoryLoop>,
}

/// One auditory iteration toward `target`: on `restart` the generator's first guess reached
/// from rest (`AuditoryLoop::start`), else one correction (`AuditoryLoop::step`), on the
/// loop's own simulator. The state shown is the loop's accepted one; the dashboard's simulator
/// takes its configuration too, so manual stepping goes on from there. The first call waits
/// for the background sample if it has not finished, then builds the generator.
fn formant_step(
    sim: &mut Simulator,
    st: &mut State,
    fm: &mut Formants,
    level: u32,
    target: &FormantTarget,
    enabled: [bool; N_UNITS],
    restart: bool,
) -> Result<Update> {
    let t = Instant::now();
    if level != 1 {
        return Err(GlossaError::Invalid(format!(
            "formant mode: the auditory loop runs at mesh level 1 (the posture model's), not \
             {level}; start with --level 1"
        )));
    }
    let Some(pm) = st.pm.as_ref() else {
        return Err(GlossaError::Invalid(
            "formant mode needs a posture model: run `glossa demo` first (or start with \
             --model FILE)"
                .into(),
        ));
    };
    if fm.generator.is_none() {
        let samples = match (fm.samples.take(), fm.pending.take()) {
            (Some(s), _) => s,
            (None, Some(rx)) => rx.recv().map_err(|_| {
                GlossaError::Solver("the background vowel-space sample failed".into())
            })?,
            (None, None) => {
                return Err(GlossaError::Invalid(
                    "formant mode: no vowel-space table (start with --vowel-space PATH)".into(),
                ))
            }
        };
        fm.generator = Some(TargetGenerator::new(&samples, pm)?);
    }
    if fm.sim.is_none() {
        let mut s = crate::cli::reach::reach_simulator([true; N_UNITS], None)?;
        let zero = [0.0; N_UNITS];
        crate::control::settle(&mut s, &zero, &zero)?;
        pm.check_rest(&s.posture(), 1e-3)?;
        let rest = s.q().to_vec();
        let ext = Extractor::new(s.model());
        fm.sim = Some((s, rest, ext));
    }
    let (fsim, rest_q, ext) = fm.sim.as_mut().expect("formant simulator");
    let plan = AuditoryPlan {
        pm,
        generator: fm.generator.as_ref().expect("target generator"),
        mapping: None,
    };
    let fresh = restart || fm.auditory.is_none();
    let solves_before = if fresh {
        0
    } else {
        fm.auditory.as_ref().map_or(0, |l| l.solves())
    };
    if fresh {
        fm.auditory = None;
        let mut opts = AuditoryOptions::default();
        opts.feedback.reach.enabled = enabled;
        fm.auditory = Some(AuditoryLoop::start(
            fsim, rest_q, ext, &plan, target, &opts,
        )?);
    } else if let Some(l) = fm.auditory.as_mut() {
        l.step(fsim, ext, &plan)?;
    }
    let l = fm.auditory.as_ref().expect("auditory loop");
    let last = l.steps().last().expect("the first reach is a step");
    let a = l.activations();
    let target_posture = pm.reconstruct(&l.target_coords());
    let stop = l.stop_reason().map(|s| s.as_str().to_string());
    let solves = l.solves() - solves_before;
    let formant = FormantStep {
        target_hz: l.target().hz.clone(),
        iteration: l.iterations(),
        accepted: last.accepted,
        formants_hz: l.formants_hz(),
        candidate_hz: last.formants_hz,
        error_pct: l.target().error_pct(&l.formants_hz()),
        cost: l.cost(),
        candidate_cost: last.cost,
        lips: l.lips(),
        target_posture,
        stop: stop.clone(),
    };
    // The dashboard's simulator follows (same mesh; it has no contact, so its next solve
    // settles from here without it).
    if sim.q().len() == fsim.q().len() {
        sim.set_q(fsim.q());
    }
    st.dyn_state = None;
    st.target = Some(target_posture);
    st.last_act = a;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let mut u = update(fsim, st, &a, (0, None, ms), true);
    u.qp = Some(QpStep {
        activations: a,
        accepted: last.accepted,
        solves,
        stop,
    });
    u.formant = Some(formant);
    Ok(u)
}
