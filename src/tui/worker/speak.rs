//! Speak mode on the simulation thread: the utterance's own simulator (contact on, as
//! `glossa speak` builds it) driven one step of the speech dynamics per command through
//! `speech::execute::Execution`; after the last step the sound is synthesised as
//! `glossa speak` does, so the WAV written here equals the command's for the same options.
use super::{State, Update};
use crate::error::{GlossaError, Result};
use crate::sim::Simulator;
use crate::speech::execute::{speaking_simulator, Execution};
use crate::speech::plan::{parse_utterance, plan_utterance, Plan};
use crate::speech::{voice, SpeakOptions, Utterance};
use crate::tui::messages::SpeechFrame;
use std::path::Path;
use std::time::Instant;

/// F0 of an utterance said in the dashboard, Hz (`glossa speak`'s default).
pub const F0_HZ: f64 = 120.0;

/// An utterance being said: its simulator, the execution in progress (None once finished)
/// and, at the end, what saying produced.
pub(super) struct Speech {
    sim: Simulator,
    plan: Plan,
    run: Option<Execution>,
    label: String,
    rate: f64,
    opts: SpeakOptions,
    clock: Instant,
    said: Option<Utterance>,
    /// The state last shown (kept when the execution is finished into a trace).
    frame: SpeechFrame,
    wav: Option<String>,
    /// Newton iterations of the last step.
    newton: usize,
}

impl Speech {
    /// Plan `text` at `rate` on a fresh speaking simulator (as each `glossa speak` run has) and
    /// stand at its start.
    pub(super) fn start(text: &str, rate: f64) -> Result<Speech> {
        let ps = parse_utterance(text)?;
        let plan = plan_utterance(&ps, rate, F0_HZ)?;
        let opts = SpeakOptions::default();
        let mut sim = speaking_simulator()?;
        let run = Execution::start(&mut sim, &plan, opts.dt_s)?;
        let label = ps.join(" ");
        let frame = frame_of(&run, &label, rate);
        Ok(Speech {
            sim,
            plan,
            run: Some(run),
            label,
            rate,
            opts,
            clock: Instant::now(),
            said: None,
            frame,
            wav: None,
            newton: 0,
        })
    }

    /// The next step; the last one synthesises the sound. Nothing once finished.
    pub(super) fn step(&mut self) -> Result<()> {
        let Some(run) = self.run.as_mut() else {
            return Ok(());
        };
        run.step(&mut self.sim)?;
        self.newton = run.view(&self.sim).step.map_or(0, |s| s.newton_iterations);
        self.frame = frame_of(run, &self.label, self.rate);
        if run.finished() {
            let trace = self.run.take().expect("the execution").finish();
            let u = voice(&self.plan, trace, &self.label, &self.opts, self.clock)?;
            self.frame.report = Some(Box::new(u.report.clone()));
            self.frame.samples = u.samples.len();
            self.said = Some(u);
        }
        Ok(())
    }

    /// Write the finished utterance's sound to `path` (its folder made if missing).
    pub(super) fn write_wav(&mut self, path: &Path) -> Result<()> {
        let Some(u) = &self.said else {
            return Err(GlossaError::Invalid(format!(
                "\"{}\" is not finished yet: run it to the end (r) before writing the WAV",
                self.label
            )));
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            let name = dir.display().to_string();
            std::fs::create_dir_all(dir).map_err(|e| GlossaError::io(&name, e))?;
        }
        crate::cli::speak::write_sound(path, &u.samples, self.opts.sample_rate)?;
        self.wav = Some(path.display().to_string());
        Ok(())
    }

    /// The worker's answer: the speaking simulator's state with the speech frame.
    pub(super) fn update(&self, st: &State, wall_ms: f64) -> Update {
        let mut frame = self.frame.clone();
        frame.wav.clone_from(&self.wav);
        Update {
            snapshot: self.sim.snapshot(frame.t_s, &frame.activations),
            dynamic: true,
            newton_iterations: self.newton,
            residual: None,
            wall_ms,
            effects: self.sim.effect_stats().to_vec(),
            perturbed: st.perturbed,
            stepped: false,
            acoustics: None,
            qp: None,
            formant: None,
            recording: st.recording(),
            speech: Some(frame),
        }
    }
}

/// The speech frame of the execution's latest state.
fn frame_of(run: &Execution, label: &str, rate: f64) -> SpeechFrame {
    let s = run.state();
    let plan = run.plan();
    SpeechFrame {
        utterance: label.to_string(),
        rate,
        t_s: s.t_s,
        duration_s: plan.duration_s,
        step: run.steps_done(),
        steps: run.steps_total(),
        phoneme: plan
            .command_at(s.t_s)
            .map(|c| (c.phoneme.clone(), [c.onset_s, c.offset_s])),
        activations: *run.activations(),
        epg: s.epg.clone(),
        area: s.area.profile_cm(),
        narrowest: crate::acoustics::area3d::places::narrowest(&s.constrictions),
        report: None,
        samples: 0,
        wav: None,
    }
}
