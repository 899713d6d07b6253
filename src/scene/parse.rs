//! Strict scene parsing: TOML syntax, unknown keys and wrong types are caught by `toml`/serde
//! (with their spans); names and ranges are checked here on `Spanned` values. Every failure is
//! one `SceneError` naming file:line:column. Pure: no file system access beyond `load`.
use super::error::{Pos, SceneError};
use super::schedule::{Schedule, Segment, Shape};
use super::schema::*;
use super::*;
use crate::muscle::units::{unit_index, EXTRINSIC, N_UNITS, UNIT_NAMES};
use crate::solve::dynamic::{Integrator, StepOptions};
use crate::solve::statics::NewtonOptions;
use std::path::Path;
use toml::Spanned;

const EXAMPLE: &str = "see data/scenes/example.toml";
/// Longest dynamic step and run accepted (same bounds as `glossa simulate`).
pub const MAX_DT: f64 = 0.05;
pub const MAX_DURATION: f64 = 10.0;
/// Default simulated time of a dynamic scene (s).
pub const DEFAULT_DURATION: f64 = 0.2;
/// Default dynamic time step (s).
pub const DEFAULT_DT: f64 = 0.005;
/// Slack when comparing schedule times, so a ramp may end exactly where the next segment starts.
const TIME_EPS: f64 = 1e-12;

/// Read and parse a scene file. An unreadable file is a whole-file error (line 0).
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        Pos::default().error(&file, format!("cannot read scene: {e}"), "check the path")
    })?;
    parse_bytes(&bytes, &file)
}

/// Parse raw bytes; invalid UTF-8 is reported at the first bad byte.
pub fn parse_bytes(bytes: &[u8], file: &str) -> Result<Scene, SceneError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => parse(text, file),
        Err(e) => {
            let good = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
            Err(Pos::of(good, good.len()).error(
                file,
                "the scene is not valid UTF-8",
                "save the file as UTF-8 text",
            ))
        }
    }
}

/// Parse and validate scene text; `file` is used in messages only.
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        let pos = e.span().map(|s| Pos::of(text, s.start)).unwrap_or_default();
        let msg = e.message().to_string();
        let hint = hint_for(&msg);
        pos.error(file, msg, hint)
    })?;
    Checker { text, file }.scene(raw)
}

/// A hint for serde/toml's own messages, which already say what was expected.
fn hint_for(msg: &str) -> String {
    if msg.contains("unknown field") {
        format!("remove the key or fix its spelling; {EXAMPLE}")
    } else if msg.contains("unknown variant") {
        "use one of the values listed".into()
    } else if msg.contains("missing field") {
        format!("add the key; {EXAMPLE}")
    } else if msg.contains("invalid type") || msg.contains("invalid length") {
        format!("check the value's type; {EXAMPLE}")
    } else if msg.contains("duplicate") {
        "write each key once".into()
    } else {
        format!("check the TOML syntax near here; {EXAMPLE}")
    }
}

/// Where schedule values sit in the text, for checks made after the schedule is built.
#[derive(Default)]
struct Spots {
    /// Each unit named in a `to` table.
    uses: Vec<(usize, Pos)>,
    /// Each segment's `at_s`.
    at: Vec<Pos>,
}

struct Checker<'a> {
    text: &'a str,
    file: &'a str,
}

impl Checker<'_> {
    fn pos<T>(&self, s: &Spanned<T>) -> Pos {
        Pos::of(self.text, s.span().start)
    }
    fn err<T>(
        &self,
        s: &Spanned<T>,
        msg: impl Into<String>,
        hint: impl Into<String>,
    ) -> SceneError {
        self.pos(s).error(self.file, msg, hint)
    }

    /// A finite number in an open/closed range described by `ok` and `range` (for the message).
    fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        ok: impl Fn(f64) -> bool,
        range: &str,
    ) -> Result<f64, SceneError> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.err(
                v,
                format!("{key} = {x} is outside {range}"),
                format!("{key} must be a finite number in {range}"),
            ))
        }
    }

    fn count(&self, v: &Spanned<i64>, key: &str, lo: i64, hi: i64) -> Result<usize, SceneError> {
        let x = *v.get_ref();
        if (lo..=hi).contains(&x) {
            Ok(x as usize)
        } else {
            Err(self.err(
                v,
                format!("{key} = {x} is outside {lo}..={hi}"),
                format!("{key} must be an integer from {lo} to {hi}"),
            ))
        }
    }

    fn scene(&self, raw: RawScene) -> Result<Scene, SceneError> {
        let model = self.model(raw.model)?;
        let (schedule, spots) = self.schedule(raw.schedule)?;
        let effects = self.effects(raw.effects, &schedule, &spots.uses)?;
        let solver = self.solver(raw.solver, &schedule, &spots)?;
        let o = raw.outputs;
        Ok(Scene {
            file: self.file.to_string(),
            model,
            effects,
            schedule,
            solver,
            outputs: OutputSpec {
                posture: o.posture.unwrap_or(true),
                area_function: o.area_function.unwrap_or(false),
                acoustics: o.acoustics.unwrap_or(false),
                recording: o.recording,
            },
        })
    }

    fn model(&self, m: RawModel) -> Result<ModelSpec, SceneError> {
        let speaker = m
            .speaker
            .as_ref()
            .map(|s| (s.get_ref().clone(), self.pos(s)));
        let source = match (&m.artisynth, speaker) {
            (Some(a), speaker) => {
                if let Some(l) = &m.level {
                    return Err(self.err(
                        l,
                        "level does not apply to an imported mesh",
                        "remove level, or remove artisynth to mesh the speaker",
                    ));
                }
                ModelSource::ArtiSynth {
                    dir: a.get_ref().clone(),
                    pos: self.pos(a),
                    speaker,
                }
            }
            (None, Some((path, pos))) => ModelSource::Speaker { path, pos },
            (None, None) => ModelSource::Embedded,
        };
        let level = match (&source, &m.level) {
            (ModelSource::ArtiSynth { .. }, _) => None,
            (_, Some(l)) => Some(self.count(l, "model.level", 1, 4)? as u32),
            (_, None) => Some(1),
        };
        let poisson = m
            .poisson
            .as_ref()
            .map(|p| self.number(p, "model.poisson", |x| x > -1.0 && x < 0.5, "(-1, 0.5)"))
            .transpose()?;
        Ok(ModelSpec {
            source,
            level,
            material: m.material.unwrap_or(MaterialKind::NeoHookean),
            incompressibility: m.incompressibility.unwrap_or(Incompressibility::MixedUp),
            poisson,
        })
    }

    fn unit(&self, name: &Spanned<String>) -> Result<usize, SceneError> {
        unit_index(name.get_ref()).ok_or_else(|| {
            self.err(
                name,
                format!("unknown muscle unit '{}'", name.get_ref()),
                format!("units are {}", UNIT_NAMES.join(" ")),
            )
        })
    }

    /// The schedule, and where each unit is named (for "activated but not built" errors).
    fn schedule(&self, raw: Vec<RawSegment>) -> Result<(Schedule, Spots), SceneError> {
        let mut segments: Vec<Segment> = Vec::with_capacity(raw.len());
        let mut spots = Spots::default();
        for s in raw {
            let at = self.number(&s.at_s, "schedule.at_s", |x| x >= 0.0, "[0, ∞)")?;
            spots.at.push(self.pos(&s.at_s));
            if let Some(prev) = segments.last() {
                if !(at > prev.at) {
                    return Err(self.err(
                        &s.at_s,
                        format!(
                            "schedule times not increasing: at_s = {at} after a segment at {}",
                            prev.at
                        ),
                        "list segments in strictly increasing at_s",
                    ));
                }
                if at + TIME_EPS < prev.end() {
                    return Err(self.err(
                        &s.at_s,
                        format!(
                            "segment at_s = {at} starts before the previous ramp ends ({} s)",
                            prev.end()
                        ),
                        "start the segment at or after at_s + over_s of the ramp before it",
                    ));
                }
            }
            let shape = match (*s.kind.get_ref(), &s.over_s) {
                (SegmentKind::Ramp, Some(o)) => Shape::Ramp {
                    over: self.number(o, "schedule.over_s", |x| x > 0.0, "(0, ∞)")?,
                },
                (SegmentKind::Ramp, None) => {
                    return Err(self.err(
                        &s.kind,
                        "a ramp needs over_s",
                        "add over_s = SECONDS, the ramp's duration",
                    ))
                }
                (_, Some(o)) => {
                    return Err(self.err(
                        o,
                        "over_s applies to ramps only",
                        "remove over_s, or set kind = \"ramp\"",
                    ))
                }
                (SegmentKind::Hold, None) => Shape::Hold,
                (SegmentKind::Step, None) => Shape::Step,
            };
            let mut to = Vec::new();
            match &s.to {
                Some(map) => {
                    for (name, v) in map.get_ref() {
                        let u = self.unit(name)?;
                        spots.uses.push((u, self.pos(name)));
                        let a = self.number(
                            v,
                            &format!("activation of {}", name.get_ref()),
                            |x| (0.0..=1.0).contains(&x),
                            "[0, 1]",
                        )?;
                        to.push((u, a));
                    }
                }
                None if shape != Shape::Hold => {
                    return Err(self.err(
                        &s.kind,
                        "a step or ramp needs `to`",
                        "add to = { GGp = 0.3 } with the target activations",
                    ))
                }
                None => {}
            }
            segments.push(Segment { at, shape, to });
        }
        Ok((Schedule { segments }, spots))
    }

    fn effects(
        &self,
        e: RawEffects,
        schedule: &Schedule,
        uses: &[(usize, Pos)],
    ) -> Result<EffectsSpec, SceneError> {
        let named = schedule.named_units();
        let units = match &e.muscles {
            // Not given: build exactly the units the schedule drives.
            None => named,
            Some(m) => {
                let mut units = [false; N_UNITS];
                match m.get_ref() {
                    RawMuscles::Set(s) if s == "all" => units = [true; N_UNITS],
                    RawMuscles::Set(s) if s == "extrinsic" => {
                        for n in EXTRINSIC {
                            units[unit_index(n).expect("extrinsic units exist")] = true;
                        }
                    }
                    RawMuscles::Set(s) => {
                        return Err(self.err(
                            m,
                            format!("effects.muscles = \"{s}\" is not a set of units"),
                            "write \"all\", \"extrinsic\" or a list such as [\"GGp\", \"SG\"]",
                        ))
                    }
                    RawMuscles::List(names) => {
                        for n in names {
                            units[self.unit(n)?] = true;
                        }
                    }
                }
                units
            }
        };
        if e.muscles.is_some() {
            if let Some(&(u, pos)) = uses.iter().find(|(u, _)| !units[*u]) {
                return Err(pos.error(
                    self.file,
                    format!(
                        "the schedule activates {} but effects.muscles does not build it",
                        UNIT_NAMES[u]
                    ),
                    format!("add \"{}\" to effects.muscles", UNIT_NAMES[u]),
                ));
            }
        }
        let mut contact = Vec::new();
        for c in &e.contact {
            let pair = ContactPair::from_name(c.get_ref()).ok_or_else(|| {
                self.err(
                    c,
                    format!("unknown contact pair '{}'", c.get_ref()),
                    format!(
                        "pairs are {}",
                        ContactPair::ALL.map(ContactPair::name).join(" ")
                    ),
                )
            })?;
            if contact.contains(&pair) {
                return Err(self.err(
                    c,
                    format!("contact pair '{}' listed twice", pair.name()),
                    "list each pair once",
                ));
            }
            contact.push(pair);
        }
        let mut forces: Vec<ForceSpec> = Vec::new();
        for f in &e.force {
            let v = f.force_n.get_ref();
            if v.iter().any(|c| !c.is_finite()) {
                return Err(self.err(
                    &f.force_n,
                    "force_n has a non-finite component",
                    "force_n = [fx, fy, fz] in newtons, finite",
                ));
            }
            let on = match &f.on_s {
                Some(t) => self.number(t, "effects.force.on_s", |x| x >= 0.0, "[0, ∞)")?,
                None => 0.0,
            };
            let base = match f.body {
                BodyName::Jaw => "jaw",
                BodyName::Hyoid => "hyoid",
            };
            let n = forces.iter().filter(|g| g.body == f.body).count();
            let label = if n == 0 {
                base.to_string()
            } else {
                format!("{base} {}", n + 1)
            };
            forces.push(ForceSpec {
                label,
                body: f.body,
                force: Vector3::new(v[0], v[1], v[2]),
                on,
            });
        }
        Ok(EffectsSpec {
            gravity: e.gravity.unwrap_or(true),
            units,
            damping: e.damping.unwrap_or(true),
            contact,
            forces,
        })
    }

    fn solver(
        &self,
        s: RawSolver,
        schedule: &Schedule,
        spots: &Spots,
    ) -> Result<SolverSpec, SceneError> {
        let mode = s.mode.unwrap_or_default();
        let dt = match &s.dt_s {
            Some(v) => self.number(v, "solver.dt_s", |x| x > 0.0 && x <= MAX_DT, "(0, 0.05] s")?,
            None => DEFAULT_DT,
        };
        let duration = match &s.duration_s {
            Some(v) => Some(self.number(
                v,
                "solver.duration_s",
                |x| x > 0.0 && x <= MAX_DURATION,
                "(0, 10] s",
            )?),
            None if mode == Mode::Dynamic => Some(DEFAULT_DURATION),
            None => None,
        };
        if let (Some(d), Some(v)) = (duration, &s.dt_s) {
            if dt > d {
                return Err(self.err(
                    v,
                    format!("dt_s = {dt} is longer than duration_s = {d}"),
                    "choose dt_s ≤ duration_s",
                ));
            }
        }
        if let Some(d) = duration {
            if let Some(last) = schedule.segments.last() {
                if last.at > d + TIME_EPS {
                    let pos = spots.at.last().copied().unwrap_or_default();
                    return Err(pos.error(
                        self.file,
                        format!(
                            "the schedule has a segment at {} s, after the end of the run ({d} s)",
                            last.at
                        ),
                        "lengthen duration_s or drop the late segment",
                    ));
                }
            }
        }
        let mut newton = NewtonOptions::default();
        let mut stepping = StepOptions::default();
        if let Some(v) = &s.tol_force {
            newton.tol_force = self.number(v, "solver.tol_force", |x| x > 0.0, "(0, ∞) N")?;
        }
        if let Some(v) = &s.tol_step {
            let t = self.number(v, "solver.tol_step", |x| x > 0.0, "(0, ∞) m")?;
            newton.tol_step = t;
            stepping.tol_step = t;
        }
        if let Some(v) = &s.max_iterations {
            newton.max_iterations = self.count(v, "solver.max_iterations", 1, 10_000)?;
        }
        if let Some(v) = &s.max_newton {
            stepping.max_newton = self.count(v, "solver.max_newton", 1, 1000)?;
        }
        if let Some(v) = &s.max_halvings {
            stepping.max_halvings = self.count(v, "solver.max_halvings", 0, 20)? as u32;
        }
        stepping.integrator = s.integrator.unwrap_or(Integrator::Trapezoidal);
        Ok(SolverSpec {
            mode,
            dt,
            duration,
            newton,
            stepping,
        })
    }
}
