//! The writer thread: frames arrive over a channel and are converted, encoded and written off
//! the solver's thread ([`super::file`]). On
//! SIGINT/SIGTERM every open recording is drained and finalised before the process exits
//! (status 130), so a Ctrl-C leaves a complete, valid file.
use super::batch::Batch;
use super::file::{Out, WriteResult};
use super::geometry::{log_static, Scene};
use super::state::{acoustics, log_acoustics_error, tract, tract_formants, FrameAcoustics};
use super::{blueprint, Acoustics, Field, Frame, RecordOptions};
use crate::error::{GlossaError, Result};
use crate::sim::Simulator;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often a closing recorder looks whether its writer has gone.
const POLL: Duration = Duration::from_millis(2);
/// How long the writer naps between looks for frames: from `NAP_MIN` while they come (halved at
/// each look that finds one) to `NAP_MAX` when none come (doubled at each that does not). The
/// frames that queue during a nap are what the writer must still convert when the run ends:
/// with 2 ms naps, 7–16 frames of 1 s fast speech (measured), ≈ 0.5 ms after the last step;
/// 1 ms halves that without more wake-ups than a fast run's frames bring (0.5 ms cost ≈ 1 ms more
/// of the writer's CPU per second of speech, 0.2 ms ≈ 2 ms: each wake-up is dear on this VM).
const NAP_MIN: Duration = Duration::from_millis(1);
const NAP_MAX: Duration = Duration::from_millis(8);

enum Msg {
    Frame(Box<Frame>),
    /// The end (Ctrl-C, from the signal thread): the writer computes the last frame's
    /// acoustics itself.
    Finish,
    /// The end (`Recorder::finish`), with the last frame when the recorder held it back;
    /// `follow`: its area function and formants come from the solver's thread, as
    /// [`Msg::AreaFunction`] then [`Msg::Formants`], while the writer sends its partial batches.
    Close {
        last: Option<Box<Frame>>,
        follow: bool,
    },
    /// The last frame's area function (cm from the glottis, cm²), or why its tract could not be
    /// extracted (then no formants follow).
    AreaFunction(std::result::Result<Vec<[f64; 2]>, String>),
    /// The last frame's F1–F4 (Hz), or why they could not be computed.
    Formants(std::result::Result<Vec<f64>, String>),
}

/// The latest frame, held back by a recorder with acoustics until the next one comes, so that
/// at the end the solver's thread has it and starts on its area function and formants at once
/// (it waited for the writer to wake and hand it back: 0.2–1.3 ms, measured).
type Held = Arc<Mutex<Option<Box<Frame>>>>;

fn take_held(h: &Held) -> Option<Box<Frame>> {
    h.lock().unwrap_or_else(|e| e.into_inner()).take()
}

/// What the writer thread did: frames written, or why the file is incomplete.
type Outcome = std::result::Result<usize, String>;

/// Set when the writer thread has written everything and the file is complete, with its
/// outcome — before the thread frees what it held (the scene, the buffers, the file handle):
/// the run waits neither for that nor for the thread's exit to wake it.
#[derive(Default)]
struct Done {
    outcome: Mutex<Option<Outcome>>,
    cv: Condvar,
}

impl Done {
    fn set(&self, o: Outcome) {
        let mut g = self.outcome.lock().unwrap_or_else(|e| e.into_inner());
        g.get_or_insert(o);
        self.cv.notify_all();
    }
    /// The outcome (None if it did not come within `timeout`).
    fn wait(&self, timeout: Duration) -> Option<Outcome> {
        let g = self.outcome.lock().unwrap_or_else(|e| e.into_inner());
        let (g, _) = self
            .cv
            .wait_timeout_while(g, timeout, |o| o.is_none())
            .unwrap_or_else(|e| e.into_inner());
        g.clone()
    }
}

/// Sets [`Done`] when the writer thread unwinds before it has.
struct SetOnPanic(Arc<Done>);

impl Drop for SetOnPanic {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.set(Err("the recording thread panicked".into()));
        }
    }
}

/// An open recording, for the signal handler.
#[derive(Clone)]
struct Open {
    id: u64,
    tx: Sender<Msg>,
    done: Arc<Done>,
    held: Held,
    queued: Arc<AtomicUsize>,
}
type Active = Mutex<Vec<Open>>;
fn active() -> &'static Active {
    static A: OnceLock<Active> = OnceLock::new();
    A.get_or_init(|| Mutex::new(Vec::new()))
}
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// `auto`: the share of the run's wall time (since the recording started) that the area function
/// and formants may take on the writer thread after the first frame's, one extraction kept for
/// the last frame. One is ≈ 6.3 M instructions (≈ 0.5–0.6 ms at level 1, 3–4 fast steps), a
/// small part of what the run may spend on its recording: a fast 200-step run (25–35 ms) gets the
/// first and the last frame's only, exact Newton (≈ 6 ms per step) 29–30 frames of 200
/// (measured), slow controller or TUI steps each.
pub const AUTO_ACOUSTICS_SHARE: f64 = 0.02;
/// `auto`'s estimate of an extraction (s) until one has been measured.
const ACOUSTICS_GUESS_S: f64 = 1e-3;

/// `auto`: whether one more extraction fits, `spent` s of them so far, the latest `cost` s, the
/// recording `elapsed` s old — with one more kept in reserve for the last frame.
fn auto_due(spent: f64, cost: f64, elapsed: f64) -> bool {
    spent + 2.0 * cost <= AUTO_ACOUSTICS_SHARE * elapsed
}

/// Install (once) a thread that finalises every open recording on SIGINT/SIGTERM, then exits.
pub(super) fn install_signal_handler() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
                let _ = std::thread::Builder::new()
                    .name("glossa-record-signal".into())
                    .spawn(move || {
                        if signals.forever().next().is_some() {
                            let open: Vec<Open> =
                                active().lock().map(|a| a.clone()).unwrap_or_default();
                            for o in &open {
                                // The held-back frame first: it is part of the run.
                                if let Some(f) = take_held(&o.held) {
                                    o.queued.fetch_add(1, Ordering::Relaxed);
                                    let _ = o.tx.send(Msg::Frame(f));
                                }
                                let _ = o.tx.send(Msg::Finish);
                            }
                            for o in &open {
                                o.done.wait(Duration::from_secs(20));
                            }
                            eprintln!("glossa: interrupted; recording finalised");
                            std::process::exit(130);
                        }
                    });
            }
        }
    });
}

/// What a finished recording holds.
#[derive(Debug, Clone)]
pub struct Summary {
    pub path: PathBuf,
    pub frames: usize,
}

/// An open recording. `record` never blocks on rerun: it only sends the frame to the writer.
pub struct Recorder {
    id: u64,
    tx: Sender<Msg>,
    done: Arc<Done>,
    /// Frames sent and not yet taken by the writer (for [`Acoustics::Auto`]).
    queued: Arc<AtomicUsize>,
    /// The writer, until `close`; it then ends on its own, after the run has its answer.
    handle: Option<JoinHandle<()>>,
    /// The scene, from the writer once it has derived it (for the last frame's acoustics).
    scene: Receiver<Arc<Scene>>,
    held: Held,
    acoustics: Acoustics,
    path: PathBuf,
    sent: usize,
    offered: usize,
    every: usize,
}

impl Recorder {
    /// Check that the file can be written (creating its folder) and start the writer, which
    /// creates the file, then writes the blueprint and the static scene first. The solver's
    /// thread only opens the file and shares the model (0.16–0.22 ms, most of it creating the
    /// file and spawning the thread): replacing a previous recording (truncating
    /// one of a few MB took 2.4–3.2 ms on this VM, 15–20 fast steps), writing the stream's start
    /// and deriving the scene (0.3–0.7 ms) happen on the writer while the simulation runs.
    pub fn create(path: &Path, sim: &Simulator, opts: &RecordOptions) -> Result<Recorder> {
        let name = path.display().to_string();
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| GlossaError::io(dir.display().to_string(), e))?;
        }
        // Opened without truncating: the error, if any, is the one creating it would give.
        std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| GlossaError::Invalid(format!("{name}: cannot record: {e}")))?;
        let start = Instant::now();
        let model = sim.model.clone();
        let (tx, rx) = channel();
        let (scene_tx, scene_rx) = sync_channel(1);
        let done = Arc::new(Done::default());
        let d2 = done.clone();
        let queued = Arc::new(AtomicUsize::new(0));
        let q2 = queued.clone();
        let every = opts.every.max(1);
        let mode = opts.acoustics;
        let opts = opts.clone();
        let file = path.to_path_buf();
        let handle = std::thread::Builder::new()
            .name("glossa-record".into())
            .spawn(move || {
                let _guard = SetOnPanic(d2.clone());
                let mut out = match Out::create(&file) {
                    Ok(out) => out,
                    Err(e) => {
                        d2.set(Err(format!("cannot record: {e}")));
                        return;
                    }
                };
                // The scene, the layout and what is searched once from it, on this thread
                // rather than the solver's (≈ 6 M instructions with the activation field's
                // nearest-unit search).
                let mut scene = Scene::build(model);
                if opts.field == Field::Activation {
                    scene.find_nearest_units();
                }
                let scene = Arc::new(scene);
                if opts.acoustics != Acoustics::Off {
                    let _ = scene_tx.send(scene.clone());
                }
                let r = log_start(&mut out, &scene, &opts)
                    .and_then(|_| write_loop(&mut out, &scene, &opts, &rx, &q2, start));
                // The end-of-stream marker and the footer, also after an error: the file is
                // readable up to it.
                let end = out.finish();
                d2.set(match (r, end) {
                    (Ok(n), Ok(())) => Ok(n),
                    (Err(e), _) | (Ok(_), Err(e)) => Err(format!("writing the file: {e}")),
                });
                // The scene and the channels are freed here, after the run has its answer.
            })
            .map_err(|e| GlossaError::io("recording thread", e))?;
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        let held = Held::default();
        if let Ok(mut a) = active().lock() {
            a.push(Open {
                id,
                tx: tx.clone(),
                done: done.clone(),
                held: held.clone(),
                queued: queued.clone(),
            });
        }
        install_signal_handler();
        Ok(Recorder {
            id,
            tx,
            done,
            queued,
            handle: Some(handle),
            scene: scene_rx,
            held,
            acoustics: mode,
            path: path.to_path_buf(),
            sent: 0,
            offered: 0,
            every,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames sent so far.
    pub fn frames(&self) -> usize {
        self.sent
    }

    /// Queue one frame (cheap: a move into the channel); with `every` = n only each n-th. With
    /// acoustics the frame is held back until the next one comes ([`Held`]).
    pub fn record(&mut self, f: Frame) {
        self.offered += 1;
        if !(self.offered - 1).is_multiple_of(self.every) {
            return;
        }
        self.sent += 1;
        let f = Box::new(f);
        let ready = if self.acoustics == Acoustics::Off {
            Some(f)
        } else {
            self.held
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .replace(f)
        };
        if let Some(f) = ready {
            self.queued.fetch_add(1, Ordering::Relaxed);
            let _ = self.tx.send(Msg::Frame(f));
        }
    }

    /// Write everything queued, close the file and report it.
    pub fn finish(mut self) -> Result<Summary> {
        self.close()
    }

    fn close(&mut self) -> Result<Summary> {
        if let Ok(mut a) = active().lock() {
            a.retain(|o| o.id != self.id);
        }
        // The last frame's area function and formants on this thread, which would otherwise
        // wait, while the writer sends its partial batches: a thread spawned for them at the
        // end started only when the writer was done (the idle vCPU wakes late, measured). The
        // writer has the frame; this thread a copy, once.
        let last = take_held(&self.held);
        let follow = last.is_some()
            && match self.acoustics {
                Acoustics::Off => false,
                Acoustics::Auto => true,
                // Else the writer's own, as for every k-th frame.
                Acoustics::Every(k) => !(self.sent - 1).is_multiple_of(k.max(1)),
            };
        let copy = last.as_ref().filter(|_| follow).cloned();
        let _ = self.tx.send(Msg::Close { last, follow });
        if let Some(h) = &self.handle {
            h.thread().unpark();
        }
        if let Some(f) = copy {
            match self.scene.recv() {
                Ok(scene) => send_last_acoustics(&scene, &f, &self.tx),
                Err(_) => {
                    let e = "the recording ended before its scene was made";
                    let _ = self.tx.send(Msg::AreaFunction(Err(e.into())));
                }
            }
        }
        let name = self.path.display().to_string();
        let Some(writer) = self.handle.take() else {
            return Ok(Summary {
                path: self.path.clone(),
                frames: self.sent,
            });
        };
        // The file is complete when `Done` is set, which the writer also does when it panics;
        // a writer gone without setting it (not expected) is seen by its handle. Blocking, not
        // polled: the solver's thread spinning (yielding) through the writer's end showed no gain
        // in alternations (`notes/record.md`, Session 8) and keeps both vCPUs busy, which on
        // this VM went with phases of a slower solver (Session 7).
        let outcome = loop {
            if let Some(o) = self.done.wait(POLL) {
                break o;
            }
            if writer.is_finished() {
                break self
                    .done
                    .wait(Duration::ZERO)
                    .unwrap_or_else(|| Err("the recording thread ended early".into()));
            }
        };
        let frames = outcome.map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
        Ok(Summary {
            path: self.path.clone(),
            frames,
        })
    }
}

/// The last frame's area function and formants: always an answer (a writer may be waiting for
/// it), also if the extraction panics — then an acoustics error entry in the file.
fn last_acoustics(scene: &Scene, f: &Frame) -> FrameAcoustics {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| acoustics(scene, f)))
        .unwrap_or_else(|_| Err(LAST_PANICKED.into()))
}

const LAST_PANICKED: &str = "the acoustics of the last frame panicked";

/// [`last_acoustics`] in two messages, from the solver's thread: the area function as soon as
/// it is extracted, so that the writer sends its chunk (≈ 0.2 ms, timed) while the formants are
/// computed (≈ 0.2 ms), then the formants.
fn send_last_acoustics(scene: &Scene, f: &Frame, tx: &Sender<Msg>) {
    use std::panic::{catch_unwind, AssertUnwindSafe};
    let af = catch_unwind(AssertUnwindSafe(|| tract(scene, f)))
        .unwrap_or_else(|_| Err(LAST_PANICKED.into()));
    match af {
        Err(e) => {
            let _ = tx.send(Msg::AreaFunction(Err(e)));
        }
        Ok(af) => {
            let _ = tx.send(Msg::AreaFunction(Ok(af.profile_cm())));
            let hz = catch_unwind(AssertUnwindSafe(|| tract_formants(&af)))
                .map_err(|_| LAST_PANICKED.to_string());
            let _ = tx.send(Msg::Formants(hz));
        }
    }
}

/// The next message `pick` takes, skipping others (None once the channel has closed).
fn wait_for<T>(rx: &Receiver<Msg>, pick: impl Fn(Msg) -> Option<T>) -> Option<T> {
    loop {
        if let Some(t) = pick(rx.recv().ok()?) {
            return Some(t);
        }
    }
}

impl Drop for Recorder {
    /// A recorder dropped on an error path still leaves a complete file.
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.close();
        }
    }
}

/// The blueprint, the static entities and the `recording` note, before any frame; the static
/// styles of the acoustics' entities only when the recording has acoustics.
fn log_start(out: &mut Out, scene: &Scene, opts: &RecordOptions) -> WriteResult<()> {
    blueprint::send(out)?;
    log_static(out, scene)?;
    if opts.acoustics != Acoustics::Off {
        // The bars' colour (batch.rs sends the bars per frame) and the formants' series names.
        out.log_static(
            "acoustics/area_function",
            &rerun::BarChart::update_fields().with_color(rerun::Color::from_rgb(90, 160, 255)),
        )?;
        out.log_static(
            "acoustics/formants",
            &rerun::SeriesLines::new().with_names(["F1", "F2", "F3", "F4"]),
        )?;
    }
    out.log_static(
        "recording",
        &rerun::TextDocument::new(format!(
            "surface colour: {}; frames: every {} offered; area function and formants: {}",
            opts.field.name(),
            opts.every.max(1),
            opts.acoustics.describe()
        )),
    )
}

/// Convert and log frames until `Close` or `Finish`; the acoustics on the cadence of
/// `opts.acoustics` (the last frame always gets them, logged at its own time stamps after the
/// loop).
fn write_loop(
    out: &mut Out,
    scene: &Arc<Scene>,
    opts: &RecordOptions,
    rx: &Receiver<Msg>,
    queued: &AtomicUsize,
    start: Instant,
) -> WriteResult<usize> {
    let mut n = 0;
    // The latest frame logged without acoustics (the last one gets them at the end).
    let mut bare: Option<Box<Frame>> = None;
    let mut batch = Batch::new(scene);
    // Polled, not a blocking `recv`: a sleeping receiver makes every `record` on the solver's
    // thread pay a futex wake-up (≈ 0.03 ms per frame measured on this VM, 7 % of a fast step).
    // Parked between polls, so that `finish` can wake it at once (unpark) instead of the run
    // waiting out the rest of a poll interval. (Spinning instead while frames come fast saved
    // the ≈ 1 ms an unpark takes to be seen on this VM, but with both vCPUs busy the VM fell
    // into phases where the solver ran 35–40 % slower: `notes/record.md`, Session 7.)
    // Before parking, the manifest's parts that stay once its columns do (`Out::prepare`:
    // nothing, once they have been made, until a chunk brings a new column), and, when the
    // last frame will get its area function and formants at the end, those parts as they will
    // be with them (`Out::speculate`: their columns are new at the end of a fast run).
    let mut nap = NAP_MAX;
    let mut next = |out: &mut Out, bare: Option<&Frame>| loop {
        match rx.try_recv() {
            Ok(m) => return Some(m),
            Err(TryRecvError::Empty) => {
                out.prepare();
                if let Some(f) = bare {
                    let _ = out.speculate(|out| Batch::speculate_acoustics(out, f));
                }
                if let Ok(m) = rx.try_recv() {
                    return Some(m);
                }
                std::thread::park_timeout(nap);
                match rx.try_recv() {
                    Ok(m) => {
                        nap = (nap / 2).max(NAP_MIN);
                        return Some(m);
                    }
                    Err(TryRecvError::Empty) => nap = (nap * 2).min(NAP_MAX),
                    Err(TryRecvError::Disconnected) => return None,
                }
            }
            Err(TryRecvError::Disconnected) => return None,
        }
    };
    // `auto`'s account: wall time of the extractions so far and of the latest one (s).
    let mut spent = 0.0;
    let mut cost = ACOUSTICS_GUESS_S;
    // The end: `Close` (with the last frame, if the solver's thread computes its acoustics),
    // or `Finish` or a closed channel (None).
    let mut close: Option<Option<Box<Frame>>> = None;
    while let Some(m) = next(out, bare.as_deref()) {
        match m {
            Msg::Frame(f) => {
                let waiting = queued.fetch_sub(1, Ordering::Relaxed).saturating_sub(1);
                batch.push(out, scene, &f, opts.field)?;
                let due = match opts.acoustics {
                    Acoustics::Off => false,
                    // The first frame always (the run's start beside its end; and its cost is then
                    // measured, not guessed), then what fits in the share.
                    Acoustics::Auto => {
                        n == 0
                            || (waiting == 0
                                && auto_due(spent, cost, start.elapsed().as_secs_f64()))
                    }
                    Acoustics::Every(k) => n % k.max(1) == 0,
                };
                if due {
                    let t = Instant::now();
                    batch.push_acoustics(out, &f, &acoustics(scene, &f))?;
                    cost = t.elapsed().as_secs_f64();
                    spent += cost;
                    bare = None;
                } else if opts.acoustics != Acoustics::Off {
                    bare = Some(f);
                }
                n += 1;
                batch.send(out, false)?;
            }
            Msg::Finish => break,
            Msg::Close { last, follow } => {
                let mut followed = None;
                if let Some(f) = last {
                    batch.push(out, scene, &f, opts.field)?;
                    n += 1;
                    if follow {
                        followed = Some(f);
                    } else if opts.acoustics != Acoustics::Off {
                        batch.push_acoustics(out, &f, &last_acoustics(scene, &f))?;
                    }
                }
                close = Some(followed);
                break;
            }
            Msg::AreaFunction(_) | Msg::Formants(_) => {}
        }
    }
    // The partial batches and the ends of held runs, then the last frame's area function and
    // formants: after `Close` from the solver's thread, which computes them beside the partial
    // batches and sends the area function first (timed in a process's first recording at level
    // 1, from the close: partial batches done 0.3–0.5 ms, area function 0.38–0.41, its chunk
    // sent by 0.54–0.75, formants 0.59–0.64, file complete 0.78–0.95); after Ctrl-C here.
    batch.finish(out)?;
    match close {
        Some(Some(f)) => {
            // What is buffered goes to the file while the acoustics are computed (up to 64 kB,
            // of the ≈ 0.2 MB the end writes with the footer).
            out.flush()?;
            // As the solver's thread sends them (or has gone: then without).
            let area = wait_for(rx, |m| match m {
                Msg::AreaFunction(a) => Some(a),
                _ => None,
            });
            match area {
                Some(Ok(profile)) => {
                    batch.send_area_function(out, &f, &profile)?;
                    let hz = wait_for(rx, |m| match m {
                        Msg::Formants(hz) => Some(hz),
                        _ => None,
                    });
                    match hz {
                        Some(Ok(hz)) => batch.send_formants(out, &f, &hz)?,
                        Some(Err(e)) => log_acoustics_error(out, &f, &e)?,
                        None => {}
                    }
                }
                Some(Err(e)) => log_acoustics_error(out, &f, &e)?,
                None => {}
            }
        }
        // Had them, or needs none.
        Some(None) => {}
        None => {
            if let Some(f) = bare {
                batch.push_acoustics(out, &f, &last_acoustics(scene, &f))?;
                batch.send_acoustics(out)?;
            }
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_acoustics_stay_within_their_share() {
        // Nothing spent, the guessed 1 ms: the first extraction (and the reserved last) fit
        // once the recording is 2 × 1 ms / 2 % = 100 ms old.
        assert!(!auto_due(0.0, ACOUSTICS_GUESS_S, 0.099));
        assert!(auto_due(0.0, ACOUSTICS_GUESS_S, 0.1));
        // 1 ms spent on one 2 ms extraction: the next fits at (1 + 4) ms / 2 % = 250 ms.
        assert!(!auto_due(1e-3, 2e-3, 0.249));
        assert!(auto_due(1e-3, 2e-3, 0.25));
        // Simulated: frames every 0.4 ms (the fast path), extractions of 1 ms on the writer when
        // due; those of the run, plus the reserved last, stay within the share of its time.
        let (mut spent, mut cost, mut n) = (0.0, ACOUSTICS_GUESS_S, 0);
        let mut t = 0.0;
        for _ in 0..2000 {
            t += 0.4e-3;
            if auto_due(spent, cost, t) {
                cost = 1e-3;
                spent += cost;
                n += 1;
            }
        }
        assert!(
            spent + cost <= AUTO_ACOUSTICS_SHARE * t + 1e-12,
            "{spent} of {t}"
        );
        assert!(n > 1, "some frames get them: {n}");
    }
}
