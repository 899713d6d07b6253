//! The recorder and its writer thread: frames arrive over a channel and are converted, encoded
//! and written off the solver's thread. On SIGINT/SIGTERM every open recording is drained and
//! finished before the process exits (status 130), so a Ctrl-C leaves a complete, valid file.
use super::batch::Batch;
use super::file::{Out, WriteResult};
use super::geometry::{log_static, Scene};
use super::state::acoustics;
use super::{blueprint, Acoustics, Field, Frame, RecordOptions, Summary, AUTO_ACOUSTICS_SHARE};
use crate::error::{GlossaError, Result};
use crate::sim::Simulator;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long the writer naps between looks for frames: from `NAP_MIN` while they come (halved at
/// each look that finds one) to `NAP_MAX` when none come (doubled at each that does not). Polled
/// rather than a blocking `recv`: a receiver asleep in `recv` makes every `record` on the
/// solver's thread pay a futex wake-up, a sizeable part of a fast semi-implicit step.
const NAP_MIN: Duration = Duration::from_millis(1);
const NAP_MAX: Duration = Duration::from_millis(8);

/// A command's own entities, written on the writer thread ([`Recorder::log`]).
type Log = Box<dyn FnOnce(&mut Out) -> WriteResult<()> + Send>;

enum Msg {
    Frame(Box<Frame>),
    Log(Log),
    /// The end: write what is buffered, the last frame's acoustics, the footer.
    Close,
}

/// What the writer thread did: frames written, or why the file is incomplete.
type Outcome = std::result::Result<usize, String>;

/// Set by the writer thread once the file is complete, before it frees what it held (the
/// scene, the buffers, the encoder), so the run does not wait for that; set on a panic too.
#[derive(Default)]
struct Done(Mutex<Option<Outcome>>, Condvar);

impl Done {
    fn set(&self, o: Outcome) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get_or_insert(o);
        self.1.notify_all();
    }
    /// The outcome (None if it did not come within `timeout`).
    fn wait(&self, timeout: Duration) -> Option<Outcome> {
        let g = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let g = self.1.wait_timeout_while(g, timeout, |o| o.is_none());
        g.unwrap_or_else(|e| e.into_inner()).0.clone()
    }
}

/// An open recording, for the signal handler.
#[derive(Clone)]
struct Open {
    id: u64,
    tx: Sender<Msg>,
    done: Arc<Done>,
}
static ACTIVE: Mutex<Vec<Open>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// `auto`'s estimate of an extraction (s) until one has been measured.
const ACOUSTICS_GUESS_S: f64 = 1e-3;

/// `auto`: whether one more extraction fits, `spent` s of them so far, the latest `cost` s, the
/// recording `elapsed` s old — with one more kept in reserve for the last frame.
fn auto_due(spent: f64, cost: f64, elapsed: f64) -> bool {
    spent + 2.0 * cost <= AUTO_ACOUSTICS_SHARE * elapsed
}

/// Finish every open recording, then exit with status 130 (SIGINT/SIGTERM).
fn interrupted() -> ! {
    let open: Vec<Open> = ACTIVE.lock().map(|a| a.clone()).unwrap_or_default();
    for o in &open {
        let _ = o.tx.send(Msg::Close);
    }
    for o in &open {
        o.done.wait(Duration::from_secs(20));
    }
    eprintln!("glossa: interrupted; recording finalised");
    std::process::exit(130);
}

/// Install (once) a thread that finishes every open recording on SIGINT/SIGTERM, then exits.
pub(super) fn install_signal_handler() {
    static ONCE: OnceLock<()> = OnceLock::new();
    #[cfg(unix)]
    ONCE.get_or_init(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            let watch = move || {
                if signals.forever().next().is_some() {
                    interrupted();
                }
            };
            let _ = std::thread::Builder::new()
                .name("glossa-record-signal".into())
                .spawn(watch);
        }
    });
}

/// An open recording. `record` never blocks on rerun: it only moves the frame into a channel.
pub struct Recorder {
    id: u64,
    tx: Sender<Msg>,
    done: Arc<Done>,
    /// Frames sent and not yet taken by the writer (for [`Acoustics::Auto`]).
    queued: Arc<AtomicUsize>,
    /// The writer, until `close`.
    handle: Option<JoinHandle<()>>,
    path: PathBuf,
    sent: usize,
    offered: usize,
    every: usize,
}

impl Recorder {
    /// Check that the file can be written (creating its folder) and start the writer, which
    /// creates the file and writes the layout and the static scene before any frame. The
    /// solver's thread only checks the path and shares the model; the rest runs beside the
    /// simulation.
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
        let model = sim.model().clone();
        let (tx, rx) = channel();
        let done = Arc::new(Done::default());
        let queued = Arc::new(AtomicUsize::new(0));
        let (d2, q2, opts2, file) = (done.clone(), queued.clone(), opts.clone(), path.to_owned());
        let handle = std::thread::Builder::new()
            .name("glossa-record".into())
            .spawn(move || {
                let write = || -> Outcome {
                    let mut out = Out::create(&file).map_err(|e| format!("cannot record: {e}"))?;
                    let mut scene = Scene::build(model);
                    if opts2.field == Field::Activation {
                        scene.find_nearest_units();
                    }
                    let r = log_start(&mut out, &scene, &opts2)
                        .and_then(|_| write_loop(&mut out, &scene, &opts2, &rx, &q2, start));
                    // The footer also after an error: the file is readable up to it.
                    let end = out.finish();
                    let n = r.and_then(|n| end.map(|_| n));
                    n.map_err(|e| format!("writing the file: {e}"))
                };
                let o = std::panic::catch_unwind(std::panic::AssertUnwindSafe(write));
                d2.set(o.unwrap_or_else(|_| Err("the recording thread panicked".into())));
            })
            .map_err(|e| GlossaError::io("recording thread", e))?;
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut a) = ACTIVE.lock() {
            a.push(Open {
                id,
                tx: tx.clone(),
                done: done.clone(),
            });
        }
        install_signal_handler();
        Ok(Recorder {
            id,
            tx,
            done,
            queued,
            handle: Some(handle),
            path: path.to_path_buf(),
            sent: 0,
            offered: 0,
            every: opts.every.max(1),
        })
    }

    /// Where the file goes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames sent so far.
    pub fn frames(&self) -> usize {
        self.sent
    }

    /// Queue one frame (a move into the channel); with `every` = n only each n-th.
    pub fn record(&mut self, f: Frame) {
        self.offered += 1;
        if !(self.offered - 1).is_multiple_of(self.every) {
            return;
        }
        self.sent += 1;
        self.queued.fetch_add(1, Ordering::Relaxed);
        let _ = self.tx.send(Msg::Frame(Box::new(f)));
    }

    /// Queue `log`, run on the writer thread with the file, after the frames queued before it:
    /// how a command adds entities of its own (`Out::send_columns`, `Out::log_static`).
    pub fn log(&mut self, log: impl FnOnce(&mut Out) -> WriteResult<()> + Send + 'static) {
        let _ = self.tx.send(Msg::Log(Box::new(log)));
    }

    /// Write everything queued, close the file and report it.
    pub fn finish(mut self) -> Result<Summary> {
        self.close()
    }

    fn close(&mut self) -> Result<Summary> {
        if let Ok(mut a) = ACTIVE.lock() {
            a.retain(|o| o.id != self.id);
        }
        let _ = self.tx.send(Msg::Close);
        let Some(writer) = self.handle.take() else {
            return Ok(Summary {
                path: self.path.clone(),
                frames: self.sent,
            });
        };
        writer.thread().unpark();
        // `Done` is set when the file is complete, also when the writer panics; a writer gone
        // without setting it is seen by its handle.
        let outcome = loop {
            if let Some(o) = self.done.wait(Duration::from_millis(2)) {
                break o;
            }
            if writer.is_finished() {
                let gone = || Err("the recording thread ended early".into());
                break self.done.wait(Duration::ZERO).unwrap_or_else(gone);
            }
        };
        let name = self.path.display();
        let frames = outcome.map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
        Ok(Summary {
            path: self.path.clone(),
            frames,
        })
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
        let bars =
            rerun::BarChart::update_fields().with_color(rerun::Color::from_rgb(90, 160, 255));
        out.log_static("acoustics/area_function", &bars)?;
        let names = rerun::SeriesLines::new().with_names(["F1", "F2", "F3", "F4"]);
        out.log_static("acoustics/formants", &names)?;
    }
    out.log_static(
        "recording",
        &rerun::TextDocument::new(format!(
            "surface colour: {}; frames: every {} offered; area function and formants: {}",
            format!("{:?}", opts.field).to_lowercase(),
            opts.every.max(1),
            opts.acoustics.describe()
        )),
    )
}

/// The next message, napping between looks (see [`NAP_MIN`]); None once every sender is gone.
fn next(rx: &Receiver<Msg>, nap: &mut Duration) -> Option<Msg> {
    loop {
        match rx.try_recv() {
            Ok(m) => {
                *nap = (*nap / 2).max(NAP_MIN);
                return Some(m);
            }
            Err(TryRecvError::Empty) => {
                std::thread::park_timeout(*nap);
                *nap = (*nap * 2).min(NAP_MAX);
            }
            Err(TryRecvError::Disconnected) => return None,
        }
    }
}

/// Convert and write frames until `Close`; the acoustics on the cadence of `opts.acoustics`,
/// and for the last frame if it has none yet.
fn write_loop(
    out: &mut Out,
    scene: &Scene,
    opts: &RecordOptions,
    rx: &Receiver<Msg>,
    queued: &AtomicUsize,
    start: Instant,
) -> WriteResult<usize> {
    let mut n = 0;
    // The latest frame written without acoustics (the last one gets them at the end).
    let mut bare: Option<Box<Frame>> = None;
    let mut batch = Batch::new(scene);
    let mut nap = NAP_MAX;
    // `auto`'s account: wall time of the extractions so far and of the latest one (s).
    let (mut spent, mut cost) = (0.0, ACOUSTICS_GUESS_S);
    while let Some(m) = next(rx, &mut nap) {
        let f = match m {
            Msg::Frame(f) => f,
            Msg::Log(log) => {
                log(out)?;
                continue;
            }
            Msg::Close => break,
        };
        let waiting = queued.fetch_sub(1, Ordering::Relaxed).saturating_sub(1);
        batch.push(out, scene, &f, opts.field)?;
        let due = match opts.acoustics {
            Acoustics::Off => false,
            // The first frame always (the run's start beside its end), then what fits.
            Acoustics::Auto => {
                n == 0 || (waiting == 0 && auto_due(spent, cost, start.elapsed().as_secs_f64()))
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
    if let Some(f) = bare {
        // Catching a panic here keeps the file complete: the error becomes an entry.
        let a = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| acoustics(scene, &f)))
            .unwrap_or_else(|_| Err("the acoustics of the last frame panicked".into()));
        batch.push_acoustics(out, &f, &a)?;
    }
    batch.finish(out)?;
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
        // Simulated: frames every 0.4 ms, extractions of 1 ms when due; those of the run, plus
        // the reserved last, stay within the share of its time.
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
