//! Replays for recordings: states that a command's engine does not keep, simulated again to be
//! recorded, and the entities those commands add beside the frames (the command line's side of
//! recordings, re-exported by `crate::record` as `record::replay`).
//!
//! Controllers keep a history of (activations, posture) per candidate, and on a simulator that
//! keeps states (`Simulator::keep_states`, set by the commands that record) the configuration of
//! each accepted one: a recording of a reach reads those, so the viewer shows the whole tongue at
//! every controller iteration without solving anything again. A history without states (the
//! auditory loop's corrections) is re-settled in order, one warm-started static solve each, the
//! path the controller took. Rejected candidates are not recorded: they never became the state
//! (they stay in `--history-csv`).
use crate::control::{settle, Iterate};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::record::{Frame, Recorder, SolverStats};
use crate::sim::Simulator;
use std::time::Instant;

/// Replay `history` from the configuration `start_q` (the equilibrium of `start`), recording
/// every accepted iterate on the iteration timeline at `offset + iteration`. The simulator's
/// configuration is restored afterwards. Returns the number of frames recorded.
#[allow(clippy::too_many_arguments)]
pub fn replay_reach(
    rec: &mut Recorder,
    sim: &mut Simulator,
    start_q: &[f64],
    start: &[f64; N_UNITS],
    history: &[Iterate],
    target: &Posture,
    lips: Option<&str>,
    offset: usize,
) -> Result<usize> {
    let saved = sim.q().to_vec();
    sim.set_q(start_q);
    let mut a = *start;
    let mut n = 0;
    let mut frame = |sim: &Simulator, act: &[f64; N_UNITS], it: usize, ms: f64| {
        rec.record(
            Frame::from_sim(sim, act)
                .at_iteration(offset + it)
                .with_target(Some(*target))
                .with_lips(lips.map(str::to_string))
                .with_solver(SolverStats {
                    wall_ms: ms,
                    ..Default::default()
                }),
        );
    };
    frame(sim, &a, 0, 0.0);
    n += 1;
    for it in history.iter().filter(|h| h.iteration > 0 && h.accepted) {
        let t0 = Instant::now();
        match &it.state {
            Some(q) => sim.set_q(q),
            None => {
                if settle(sim, &a, &it.activations).is_err() {
                    break; // the controller solved it once; a second failure ends the replay
                }
            }
        }
        a = it.activations;
        frame(sim, &a, it.iteration, t0.elapsed().as_secs_f64() * 1e3);
        n += 1;
    }
    sim.set_q(&saved);
    Ok(n)
}

/// `glossa speak --record`: the whole utterance on the `sim_time` timeline; and the scalar
/// columns that `reach --formants` adds to its recording. Both write their own entities with
/// [`Recorder::log`], on the recorder's writer thread.
///
/// The engine shows every step of the utterance's dynamics to an observer
/// (`speech::speak_observed`), so the recording reads the run itself and simulates nothing:
/// each step gives the recorder's frame (tongue, jaw, fibres, activations) and, on the
/// acoustics' cadence, the step's area function (with its moving lip tube) and the tract's
/// F1–F4. The utterance itself gives the EPG, the segments, the formants measured per vowel and
/// the sound.
#[cfg(feature = "record")]
pub mod speech {
    use crate::acoustics::area3d::epg::Frame as EpgFrame;
    use crate::error::Result;
    use crate::record::file::{Out, WriteResult};
    use crate::record::state::tract_formants;
    use crate::record::{Acoustics, Frame, RecordArgs, Recorder, SolverStats, TIME_TIMELINE};
    use crate::sim::Simulator;
    use crate::speech::execute::StepView;
    use crate::speech::plan::Plan;
    use crate::speech::{speak_observed, SpeakOptions, Utterance};
    use rerun::components::TensorData;
    use rerun::TimeColumn;

    /// Frames of area functions per message to the writer.
    const AREA_ROWS: usize = 64;
    /// The waveform keeps at most this many values per second of sound: the sample of largest
    /// magnitude in each bucket of `ceil(rate / AUDIO_MAX_HZ)` samples (every sample at 16 kHz).
    pub const AUDIO_MAX_HZ: u32 = 16_000;
    /// Rows of the waveform per chunk.
    const AUDIO_ROWS: usize = 8192;

    /// Scalars of one entity, `per_row` instances a row, as one chunk on the index `at`.
    pub fn scalars(
        out: &mut Out,
        path: &str,
        at: TimeColumn,
        v: Vec<f64>,
        per_row: usize,
    ) -> WriteResult<()> {
        let rows = v.len() / per_row.max(1);
        let cols = rerun::Scalars::new(v).columns(std::iter::repeat_n(per_row, rows))?;
        out.send_columns(path, [at], cols)
    }

    /// `sim_time` index of times `t` (s).
    fn times(t: impl IntoIterator<Item = f64>) -> TimeColumn {
        TimeColumn::new_duration_secs(TIME_TIMELINE, t)
    }

    /// Say `plan` on `sim`, every step of its dynamics to `rec` on `sim_time` as it is made
    /// (with `--record-acoustics-every n` the area function and F1–F4 of the first, each n-th and
    /// the last frame); then the utterance's own entities, and the file finished. Returns the
    /// utterance as [`speak`] does.
    pub fn speak_recorded(
        mut rec: Recorder,
        sim: &mut Simulator,
        plan: &Plan,
        label: &str,
        o: &SpeakOptions,
        flags: &RecordArgs,
    ) -> Result<Utterance> {
        // The recorder's own acoustics use a vowel's fixed lip tube; the steps carry the moving one.
        let every = match flags.options().acoustics {
            Acoustics::Off => None,
            Acoustics::Auto => Some(1),
            Acoustics::Every(n) => Some(n.max(1)),
        };
        if every.is_some() {
            log_area_styles(&mut rec);
        }
        let steps = (plan.duration_s / o.dt_s).round() as usize;
        let mut areas = Areas::default();
        let mut k = 0;
        let u = speak_observed(sim, plan, label, o, &mut |v: StepView| {
            let mut f = Frame::from_sim(v.sim, v.activations).at_time(v.state.t_s);
            f.solver = v.step.map(|s| SolverStats {
                newton_iterations: s.newton_iterations,
                residual: None,
                wall_ms: v.wall_ms,
            });
            rec.record(f);
            if every.is_some_and(|n| k % n == 0 || k == steps) {
                let af = &v.state.area;
                areas.push(v.state.t_s, &af.profile_cm(), &tract_formants(af));
                if areas.t.len() >= AREA_ROWS {
                    areas.send(&mut rec);
                }
            }
            k += 1;
        })?;
        areas.send(&mut rec);
        log_utterance(&mut rec, &u, o.sample_rate);
        crate::record::finish(Some(rec))?;
        Ok(u)
    }

    /// The area-function bars' colour and the formant series' names, once.
    fn log_area_styles(rec: &mut Recorder) {
        rec.log(|out| {
            let blue = rerun::Color::from_rgb(90, 160, 255);
            out.log_static(
                "acoustics/area_function",
                &rerun::BarChart::update_fields().with_color(blue),
            )?;
            let names = rerun::SeriesLines::new().with_names(["F1", "F2", "F3", "F4"]);
            out.log_static("acoustics/formants", &names)
        });
    }

    /// Area functions (cm² per section, section centres and lengths in cm) and F1–F4 (Hz) of some
    /// frames, buffered for one message.
    #[derive(Default)]
    struct Areas {
        t: Vec<f64>,
        values: Vec<TensorData>,
        centres: Vec<TensorData>,
        widths: Vec<f32>,
        lens: Vec<usize>,
        formants: Vec<f64>,
    }

    impl Areas {
        fn push(&mut self, t: f64, profile: &[[f64; 2]], hz: &[f64]) {
            let (x, y, widths) = crate::record::area_bars(profile);
            self.widths.extend(widths);
            self.lens.push(x.len());
            self.values.push(y.as_slice().into());
            self.centres.push(x.as_slice().into());
            let mut f = [f64::NAN; 4];
            for (k, v) in hz.iter().take(4).enumerate() {
                f[k] = *v;
            }
            self.t.push(t);
            self.formants
                .extend(f.map(|v| if v.is_finite() { v } else { 0.0 }));
        }

        /// What is buffered, to the writer as one message.
        fn send(&mut self, rec: &mut Recorder) {
            if self.t.is_empty() {
                return;
            }
            let a = std::mem::take(self);
            rec.log(move |out| {
                let bars = rerun::BarChart::update_fields()
                    .with_many_values(a.values)
                    .with_many_abscissa(a.centres)
                    .columns_of_unit_batches()?;
                let widths = rerun::BarChart::update_fields()
                    .with_widths(a.widths)
                    .columns(a.lens)?;
                let path = "acoustics/area_function";
                out.send_columns(path, [times(a.t.iter().copied())], bars.chain(widths))?;
                scalars(out, "acoustics/formants", times(a.t), a.formants, 4)
            });
        }
    }

    /// Electrode positions of the EPG view: x the column (1–8), y the row (1 front, at the top).
    fn electrodes(frame: &EpgFrame) -> Vec<[f32; 2]> {
        let mut p = Vec::new();
        for (r, row) in frame.rows.iter().enumerate() {
            let first = if row.len() < 8 { 2 } else { 1 };
            for c in 0..row.len() {
                p.push([(c + first) as f32, (r + 1) as f32]);
            }
        }
        p
    }

    /// The EPG frames (electrodes in contact red, the others grey, on `epg`), the segments (a text
    /// entry at each segment's start on `segments`, its start as a marker on `segments/start`), the
    /// formants measured at each vowel's middle (`acoustics/vowel_formants`, held over the vowel)
    /// and the sound (`audio`, Pa at 1 m, see [`AUDIO_MAX_HZ`]).
    fn log_utterance(rec: &mut Recorder, u: &Utterance, sample_rate: u32) {
        let epg = u.epg.clone();
        rec.log(move |out| {
            let Some((_, f0)) = epg.first() else {
                return Ok(());
            };
            let n = electrodes(f0).len();
            let grid = rerun::Points2D::new(electrodes(f0)).with_radii([0.4]);
            out.log_static("epg", &grid)?;
            let (on, off) = (
                rerun::Color::from_rgb(230, 60, 40),
                rerun::Color::from_rgb(70, 70, 70),
            );
            let colours = epg.iter().flat_map(|(_, f)| {
                f.rows
                    .iter()
                    .flatten()
                    .map(move |&c| if c { on } else { off })
            });
            let rows = std::iter::repeat_n(n, epg.len());
            let cols = rerun::Points2D::update_fields()
                .with_colors(colours)
                .columns(rows)?;
            out.send_columns("epg", [times(epg.iter().map(|e| e.0))], cols)
        });
        let segs = u.report.segments.clone();
        rec.log(move |out| {
            let text = segs.iter().map(|s| {
                let what = match (&s.vowel, &s.closure) {
                    (Some(v), _) => format!(
                        "F1–F3 {:.0}/{:.0}/{:.0} Hz, heard as /{}/",
                        v.formants_hz[0], v.formants_hz[1], v.formants_hz[2], v.heard_as
                    ),
                    (_, Some(c)) => format!(
                        "closure at the {} place, {}",
                        c.place.name(),
                        if c.sealed { "sealed" } else { "not sealed" }
                    ),
                    _ => String::new(),
                };
                format!("/{}/ {:.3}–{:.3} s {what}", s.phoneme, s.start_s, s.end_s)
            });
            let text: Vec<String> = text.collect();
            let cols = rerun::TextLog::update_fields()
                .with_many_text(text)
                .columns_of_unit_batches()?;
            let start = || times(segs.iter().map(|s| s.start_s));
            out.send_columns("segments", [start()], cols)?;
            scalars(
                out,
                "segments/start",
                start(),
                segs.iter().map(|_| 1.0).collect(),
                1,
            )?;
            // Each vowel's measured F1–F3 at its start and its end: a level over the vowel.
            let vowels: Vec<_> = segs
                .iter()
                .filter_map(|s| s.vowel.as_ref().map(|v| (s, v)))
                .collect();
            let t = vowels.iter().flat_map(|(s, _)| [s.start_s, s.end_s]);
            let hz = vowels.iter().flat_map(|(_, v)| {
                let f: Vec<f64> = v.formants_hz.iter().take(3).copied().collect();
                [f.clone(), f].concat()
            });
            let names = rerun::SeriesLines::new().with_names(["F1", "F2", "F3"]);
            out.log_static("acoustics/vowel_formants", &names)?;
            scalars(out, "acoustics/vowel_formants", times(t), hz.collect(), 3)
        });
        let stride = sample_rate.div_ceil(AUDIO_MAX_HZ).max(1) as usize;
        let dt = stride as f64 / f64::from(sample_rate);
        let wave: Vec<f64> = u
            .samples
            .chunks(stride)
            .map(|b| {
                b.iter()
                    .copied()
                    .fold(0.0, |m: f64, v| if v.abs() > m.abs() { v } else { m })
            })
            .collect();
        for (k, part) in wave.chunks(AUDIO_ROWS).enumerate() {
            let (part, k0) = (part.to_vec(), k * AUDIO_ROWS);
            rec.log(move |out| {
                let t = (0..part.len()).map(|i| (k0 + i) as f64 * dt);
                scalars(out, "audio", times(t), part, 1)
            });
        }
    }
}
