//! What recording costs (issue 8: at most 10 % of the simulation's time). The same dynamic run
//! (level 1, GGp 0.2 + MH 0.1, `STEPS` steps of 5 ms = 1 s of speech) without and with a
//! recording of every step, alternating, `REPEATS` times; medians of the wall time including
//! the recorder's creation and finish (the file is complete when the run returns), and of the
//! finish alone (what the run waits for after its last step). Exact Newton (≈ 9 ms/step) and the
//! lagged semi-implicit fast path (≈ 0.2 ms/step); area function and formants on the default
//! `auto` cadence, on every frame, or off.
//!
//!     cargo run --release --example record_bench
//!
//! Wall times need a free second core (the writer's); on a loaded machine count instructions
//! per thread instead (the writer's chunking does not depend on timing):
//!
//!     valgrind --tool=callgrind --separate-threads=yes \
//!         target/release/examples/record_bench once on lagged
//!
//! `REPEATS=21` alternates more often (the VM's speed drifts by up to 2× over seconds; each row
//! also gives the median and quartiles of each recorded run against the run just before it),
//! `CADENCE=off|auto|every` runs only that row.
//! (`first [lagged] [no-acoustics|every-frame] [with-equilibrium] [cold-layout]`: one run without
//! and one with the process's first recording, after a warm-up — what a single command pays (no
//! recording written before in the process); run it in a loop of processes for a median. `with-equilibrium`: the
//! rest equilibrium from the unloaded state first, timed too, as `glossa simulate --mode
//! dynamic` runs it after opening its recorder. `cold-layout`: the layout not made and encoded
//! ahead, beside the model's loading, as the commands do — see `record::warm_up`.)
//! (`once off|on [lagged] [no-acoustics|every-frame]`: a single run of `STEPS` steps;
//! `lagged` or `exact` alone: only that stepping.) Each row also gives the CPU time of the
//! solver thread and of all other threads (the writer) per run, from
//! `getrusage`: unlike wall times these hardly depend on the load, and the recording keeps up
//! with the run on a free core when the other threads' CPU is below the solver's.
use glossa::model::Model;
use glossa::muscle::units::{parse_activations, N_UNITS};
use glossa::record::{Acoustics, Field, Frame, RecordOptions, Recorder};
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use std::time::Instant;

/// Steps per run: 200 (1 s of speech), or the `STEPS` environment variable.
fn steps() -> usize {
    std::env::var("STEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}
/// Alternations per row: 5, or the `REPEATS` environment variable.
fn repeats() -> usize {
    std::env::var("REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5)
}

/// `struct rusage` on 64-bit Linux: user and system time (s, µs each), then 14 counters, the
/// fifth of them the minor page faults.
#[cfg(target_os = "linux")]
#[repr(C)]
struct Rusage {
    times: [i64; 4],
    counters: [i64; 14],
}

/// `getrusage` for this thread (1, `RUSAGE_THREAD`) or the process (0).
#[cfg(target_os = "linux")]
fn rusage(who: i32) -> Option<Rusage> {
    extern "C" {
        fn getrusage(who: i32, usage: *mut Rusage) -> i32;
    }
    let mut r = Rusage {
        times: [0; 4],
        counters: [0; 14],
    };
    // SAFETY: getrusage writes one `struct rusage` (the layout above on 64-bit Linux).
    (unsafe { getrusage(who, &mut r) } == 0).then_some(r)
}

/// CPU seconds of this thread and of the whole process (`getrusage`, Linux), so the time
/// the recording's threads used is the difference.
#[cfg(target_os = "linux")]
fn cpu_s() -> (f64, f64) {
    let get = |who: i32| {
        rusage(who).map_or(f64::NAN, |r| {
            let t = r.times.map(|v| v as f64);
            t[0] + t[1] * 1e-6 + t[2] + t[3] * 1e-6
        })
    };
    (get(1), get(0))
}

/// Minor page faults of this thread so far (`getrusage`, Linux).
#[cfg(target_os = "linux")]
fn faults() -> i64 {
    rusage(1).map_or(0, |r| r.counters[4])
}

#[cfg(not(target_os = "linux"))]
fn faults() -> i64 {
    0
}

#[cfg(not(target_os = "linux"))]
fn cpu_s() -> (f64, f64) {
    (f64::NAN, f64::NAN)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// What one run measured (ms).
struct Run {
    wall: f64,
    /// Solver thread creating the recorder (checking the path, sharing the model, spawning the
    /// writer).
    create: f64,
    /// Solver thread handing frames over (`Frame::from_sim` + the channel send).
    hand: f64,
    /// Of which `Frame::from_sim`.
    copy: f64,
    /// Minor page faults of the solver thread from the recorder's creation to the end.
    faults: i64,
    /// In `finish`, after the last step: what the run waits for.
    finish: f64,
    /// CPU of the solver thread and of every other thread.
    cpu_solver: f64,
    cpu_other: f64,
}

fn run(sim: &mut Simulator, rest: &[f64], rec: Option<&RecordOptions>, path: &str) -> Run {
    run_from(sim, rest, None, rec, path)
}

/// `run`, or with `unloaded` first the rest equilibrium from that state, as `glossa simulate
/// --mode dynamic` does after opening its recorder (timed with the steps).
fn run_from(
    sim: &mut Simulator,
    rest: &[f64],
    unloaded: Option<&[f64]>,
    rec: Option<&RecordOptions>,
    path: &str,
) -> Run {
    let act = parse_activations("GGp=0.2,MH=0.1").unwrap();
    sim.q = unloaded.unwrap_or(rest).to_vec();
    let (c0t, c0p) = cpu_s();
    let t0 = Instant::now();
    let mut r = rec.map(|o| Recorder::create(std::path::Path::new(path), sim, o).unwrap());
    let create = t0.elapsed().as_secs_f64() * 1e3;
    if unloaded.is_some() {
        sim.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    }
    let mut st = sim.start_dynamic(&act, 0.0).unwrap();
    let mut hand = 0.0;
    let mut copy = 0.0;
    let f0 = faults();
    for _ in 0..steps() {
        sim.step(&mut st, &act, 0.005).unwrap();
        if let Some(r) = r.as_mut() {
            let th = Instant::now();
            let f = Frame::from_sim(sim, &act).at_time(st.t);
            copy += th.elapsed().as_secs_f64() * 1e3;
            r.record(f);
            hand += th.elapsed().as_secs_f64() * 1e3;
        }
    }
    let tf = Instant::now();
    if let Some(r) = r {
        r.finish().unwrap();
    }
    let finish = tf.elapsed().as_secs_f64() * 1e3;
    let wall = t0.elapsed().as_secs_f64() * 1e3;
    let (c1t, c1p) = cpu_s();
    Run {
        wall,
        create: if rec.is_some() { create } else { 0.0 },
        hand,
        copy,
        faults: faults() - f0,
        finish,
        cpu_solver: (c1t - c0t) * 1e3,
        cpu_other: ((c1p - c0p) - (c1t - c0t)) * 1e3,
    }
}

/// Frames of the written file that carry the area function (rows of `acoustics/area_function`).
fn acoustic_frames(path: &str) -> usize {
    use rerun::external::re_log_types::LogMsg;
    let Ok(f) = std::fs::File::open(path) else {
        return 0;
    };
    let Ok(msgs) = re_log_encoding::rrd::DecoderApp::decode_eager(std::io::BufReader::new(f))
    else {
        return 0;
    };
    msgs.filter_map(|m| match m {
        Ok(LogMsg::ArrowMsg(_, msg)) => rerun::log::Chunk::from_arrow_msg(&msg).ok(),
        _ => None,
    })
    .filter(|c| !c.is_static() && c.entity_path().to_string() == "/acoustics/area_function")
    .map(|c| c.num_rows())
    .sum()
}

fn options(acoustics: Acoustics) -> RecordOptions {
    RecordOptions {
        field: Field::Displacement,
        acoustics,
        every: 1,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // As the commands do when they are asked to record (unless `cold-layout`): the layout made
    // and encoded beside the model's loading.
    if !args.iter().any(|a| a == "cold-layout") {
        glossa::record::warm_up();
    }
    let mut sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let unloaded = sim.q.clone();
    sim.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let rest = sim.q.clone();
    let path = std::env::temp_dir().join(format!("glossa-record-bench-{}.rrd", std::process::id()));
    let path = path.to_str().unwrap();
    let first = args.first().map(String::as_str) == Some("first");
    if args.first().map(String::as_str) == Some("once") || first {
        let has = |w: &str| args.iter().any(|a| a == w);
        sim.stepping.lagged = has("lagged");
        sim.stepping.max_newton = if has("lagged") { 1 } else { 8 };
        let o = options(if has("no-acoustics") {
            Acoustics::Off
        } else if has("every-frame") {
            Acoustics::Every(1)
        } else {
            Acoustics::Auto
        });
        if first {
            // The process's first recording, as a command's: only `warm_up` (unless
            // `cold-layout`) has encoded the layout before it.
            let from = has("with-equilibrium").then_some(unloaded.as_slice());
            run_from(&mut sim, &rest, from, None, path); // warm-up
            let off = run_from(&mut sim, &rest, from, None, path);
            let on = run_from(&mut sim, &rest, from, Some(&o), path);
            println!(
                "first: {:.2} ms without, {:.2} ms with recording ({:+.1} %), create {:.3} ms, \
                 hand-over {:.3} ms (copy {:.3}), finish {:.2} ms; CPU solver thread {:.2} → \
                 {:.2} ms, other threads {:.1} ms; solver faults {} / {}",
                off.wall,
                on.wall,
                100.0 * (on.wall / off.wall - 1.0),
                on.create,
                on.hand,
                on.copy,
                on.finish,
                off.cpu_solver,
                on.cpu_solver,
                on.cpu_other - off.cpu_other,
                off.faults,
                on.faults
            );
            let _ = std::fs::remove_file(path);
            return;
        }
        let r = run(&mut sim, &rest, has("on").then_some(&o), path);
        println!(
            "once: {:.1} ms, create {:.3} ms, hand-over {:.3} ms, finish {:.1} ms; CPU solver \
             thread {:.1} ms, other threads {:.1} ms; frames with acoustics {}",
            r.wall,
            r.create,
            r.hand,
            r.finish,
            r.cpu_solver,
            r.cpu_other,
            if has("on") { acoustic_frames(path) } else { 0 }
        );
        let _ = std::fs::remove_file(path);
        return;
    }
    let only = args.first().map(String::as_str);
    for (name, lagged, max_newton) in [
        ("lagged semi-implicit", true, 1),
        ("exact Newton", false, 8),
    ] {
        if only.is_some_and(|o| o != if lagged { "lagged" } else { "exact" }) {
            continue;
        }
        sim.stepping.lagged = lagged;
        sim.stepping.max_newton = max_newton;
        let cadences: &[(&str, Acoustics)] = if lagged {
            &[
                ("auto", Acoustics::Auto),
                ("every frame", Acoustics::Every(1)),
                ("off", Acoustics::Off),
            ]
        } else {
            &[("auto", Acoustics::Auto), ("off", Acoustics::Off)]
        };
        for &(label, acoustics) in cadences {
            if std::env::var("CADENCE").is_ok_and(|c| !label.starts_with(c.as_str())) {
                continue;
            }
            let o = options(acoustics);
            let (mut off, mut on) = (vec![], vec![]);
            run(&mut sim, &rest, None, path); // warm-up
            for _ in 0..repeats() {
                off.push(run(&mut sim, &rest, None, path));
                on.push(run(&mut sim, &rest, Some(&o), path));
            }
            let m = |v: &[Run], f: fn(&Run) -> f64| median(v.iter().map(f).collect());
            let (a, b) = (m(&off, |r| r.wall), m(&on, |r| r.wall));
            // Each recorded run against the run just before it: the VM's speed drifts over
            // seconds, and a pair shares its phase.
            let mut pairs: Vec<f64> = off
                .iter()
                .zip(&on)
                .map(|(x, y)| 100.0 * (y.wall / x.wall - 1.0))
                .collect();
            pairs.sort_by(f64::total_cmp);
            let q = |f: f64| pairs[((pairs.len() - 1) as f64 * f).round() as usize];
            println!(
                "{name:20} acoustics {label:11}: {} steps {a:7.1} ms without, {b:7.1} ms \
                 with recording ({:+.1} %; pairs: median {:+.1} %, quartiles {:+.1}…{:+.1} %); create {:.2} ms, finish {:.1} ms; hand-over {:.3} \
                 ms/frame; CPU solver \
                 thread {:.1} → {:.1} ms, other threads {:.1} → {:.1} ms; file {} kB, {} \
                 frames with acoustics (last run)",
                steps(),
                100.0 * (b - a) / a,
                q(0.5),
                q(0.25),
                q(0.75),
                m(&on, |r| r.create),
                m(&on, |r| r.finish),
                m(&on, |r| r.hand) / steps() as f64,
                m(&off, |r| r.cpu_solver),
                m(&on, |r| r.cpu_solver),
                m(&off, |r| r.cpu_other),
                m(&on, |r| r.cpu_other),
                std::fs::metadata(path).map(|m| m.len() / 1024).unwrap_or(0),
                acoustic_frames(path)
            );
        }
    }
    let _ = std::fs::remove_file(path);
}
