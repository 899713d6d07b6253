//! Scripted mode: the same session without a terminal. One action per line, each resulting
//! state printed as a JSON line, so sessions can be tested and replayed.
use super::app::{Action, App, Controller, Mode, MuscleSet};
use super::gestures::{target_name, vowel, N_TARGETS};
use super::worker::{Reply, Worker};
use crate::error::{GlossaError, Result};
use crate::muscle::units::{unit_index, UNIT_NAMES};
use std::io::Write;

/// One parsed line: the actions it stands for (`step 10` is ten steps).
pub fn parse_line(line: &str) -> std::result::Result<Vec<Action>, String> {
    let line = line.split('#').next().unwrap_or("").trim();
    let words: Vec<&str> = line.split_whitespace().collect();
    let unit = |w: &str| {
        unit_index(w).ok_or_else(|| {
            format!(
                "unknown muscle unit '{w}' (units: {})",
                UNIT_NAMES.join(" ")
            )
        })
    };
    let one = |a| Ok(vec![a]);
    match words.as_slice() {
        [] => Ok(vec![]),
        ["select", u] => one(Action::Select(unit(u)?)),
        ["next"] => one(Action::Next),
        ["prev"] => one(Action::Prev),
        ["set", u, v] => {
            let i = unit(u)?;
            let v: f64 = v.parse().map_err(|_| format!("'{v}' is not a number"))?;
            if !v.is_finite() || !(0.0..=1.0).contains(&v) {
                return Err(format!("activation {v} is outside [0, 1]"));
            }
            one(Action::Set(i, v))
        }
        ["inc"] => one(Action::Inc),
        ["dec"] => one(Action::Dec),
        ["zero"] => one(Action::Zero),
        ["step"] => one(Action::Step),
        ["run"] => one(Action::ToggleRun),
        ["step", n] => {
            let n: usize = n
                .parse()
                .ok()
                .filter(|n| (1..=10_000).contains(n))
                .ok_or_else(|| format!("step count '{n}': expected an integer in 1..=10000"))?;
            Ok(vec![Action::Step; n])
        }
        ["mode", "static"] => one(Action::SetMode(Mode::Static)),
        ["mode", "dynamic"] => one(Action::SetMode(Mode::Dynamic)),
        ["target", "off"] => one(Action::SetTarget(None)),
        ["target", f] if f.ends_with(".csv") => {
            let p = crate::control::targets::load_target(f).map_err(|e| e.to_string())?;
            one(Action::FileTarget(f.to_string(), p))
        }
        ["target", t] => {
            let n = N_TARGETS;
            let i = t
                .parse::<usize>()
                .ok()
                .filter(|i| (1..=n).contains(i))
                .map(|i| i - 1)
                .or_else(|| (0..n).find(|&i| vowel(i) == Some(t) || target_name(i) == *t))
                .ok_or_else(|| {
                    format!("target '{t}': expected 1..={n}, a vowel a i u e o, or off")
                })?;
            one(Action::SetTarget(Some(i)))
        }
        ["muscles", "all"] => one(Action::SetMuscles(MuscleSet::All)),
        ["muscles", "extrinsic"] => one(Action::SetMuscles(MuscleSet::Extrinsic)),
        ["formants", "off"] => one(Action::SetFormant(None)),
        ["formants", spec] => {
            let means = crate::acoustics::vowel_plane::reference_sets().map_err(|e| e.to_string())?;
            one(Action::SetFormant(Some(super::vowels::parse_choice(spec, &means)?)))
        }
        ["plane", "on"] => one(Action::SetPlane(true)),
        ["plane", "off"] => one(Action::SetPlane(false)),
        ["controller", c] => Controller::parse(c)
            .map(|c| vec![Action::SetController(c)])
            .ok_or_else(|| {
                format!(
                    "controller '{c}': expected manual, qp, feedback, feedforward, integrated or \
                     formants"
                )
            }),
        ["record", "off"] => one(Action::SetRecord(None)),
        ["record", f] => {
            let p = crate::record::resolve_path(f).map_err(|e| e.to_string())?;
            one(Action::SetRecord(Some(p.display().to_string())))
        }
        ["acoustics", "on"] => one(Action::SetAcoustics(true)),
        ["acoustics", "off"] => one(Action::SetAcoustics(false)),
        ["perturb", "on"] => one(Action::SetPerturb(true)),
        ["perturb", "off"] => one(Action::SetPerturb(false)),
        ["speak", "off"] => one(Action::SetSpeak(false)),
        ["speak", "on"] => one(Action::SetSpeak(true)),
        ["speak", "rate", r] => {
            let r: f64 = r.parse().map_err(|_| format!("rate '{r}' is not a number"))?;
            crate::speech::plan::check_rate_f0(r, super::worker::SPEAK_F0_HZ)
                .map_err(|e| e.to_string())?;
            one(Action::SpeakRate(r))
        }
        ["speak", "example", n] => {
            let k = super::speak::EXAMPLES.len();
            let i = n
                .parse::<usize>()
                .ok()
                .filter(|i| (1..=k).contains(i))
                .ok_or_else(|| format!("example '{n}': expected 1..={k}"))?;
            one(Action::SpeakExample(i - 1))
        }
        ["speak", phonemes @ ..] => {
            let text = phonemes.join(" ");
            crate::speech::plan::parse_utterance(&text).map_err(|e| e.to_string())?;
            one(Action::Say(text))
        }
        ["wav"] => one(Action::WriteWav(None)),
        ["wav", f] => one(Action::WriteWav(Some(f.to_string()))),
        ["quit"] => one(Action::Quit),
        _ => Err(format!(
            "cannot read '{line}' (actions: select U, next, prev, set U V, inc, dec, zero, \
                 step [N], run, mode static|dynamic, target 1..10|a|i|u|e|o|FILE.csv|off, \
                 muscles all|extrinsic, controller manual|qp|feedback|feedforward|integrated|formants, \
                 formants F1,F2[,F3]|LABEL|SET/LABEL|off, plane on|off, \
                 acoustics on|off, perturb on|off, record FILE.rrd|off, \
                 speak PHONEMES|example 1..4|rate R|on|off, wav [FILE.wav], quit)"
        )),
    }
}

/// Most steps one `run` line takes (a manual run never stops by itself).
pub const RUN_STEPS: usize = 500;

/// Wait for the worker to answer everything sent so far.
fn settle(app: &mut App, w: &Worker) -> Result<()> {
    while !app.ready() || app.in_flight > 0 {
        let r =
            w.rx.recv()
                .map_err(|_| GlossaError::Solver("simulation thread stopped".into()))?;
        if let Reply::Error(e) = &r {
            // Already a formatted engine error ("solver: …"); pass it on unchanged.
            return Err(GlossaError::Invalid(e.clone()));
        }
        app.on_reply(r);
    }
    Ok(())
}

/// Run a script file; the whole file is checked before anything is solved.
pub fn run(path: &str, level: u32, opts: &super::Options) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(path, e))?;
    let mut lines = Vec::new();
    for (n, l) in text.lines().enumerate() {
        let acts = parse_line(l).map_err(|m| GlossaError::input(path, n + 1, m))?;
        lines.push(acts);
    }
    let startup = opts.startup_actions()?;
    let w = Worker::spawn_opts(level, opts);
    let mut app = App::new();
    settle(&mut app, &w)?;
    for a in startup {
        for c in app.apply(a) {
            w.send(c);
        }
        settle(&mut app, &w)?;
    }
    let mut out = std::io::stdout().lock();
    for acts in lines {
        for a in acts {
            for c in app.apply(a) {
                w.send(c);
            }
            settle(&mut app, &w)?;
            writeln!(out, "{}", app.state_json()).map_err(|e| GlossaError::io("stdout", e))?;
            if app.quit {
                return Ok(());
            }
            // `run`: step as `r` does until the controller stops, one state per step.
            let mut n = 0;
            while app.running && n < RUN_STEPS {
                for c in app.apply(Action::Step) {
                    w.send(c);
                }
                settle(&mut app, &w)?;
                writeln!(out, "{}", app.state_json()).map_err(|e| GlossaError::io("stdout", e))?;
                n += 1;
            }
            app.running = false;
        }
    }
    Ok(())
}
