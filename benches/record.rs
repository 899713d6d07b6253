//! What a recording costs a run: the same dynamic run (level 1, GGp 0.2 + MH 0.1 from rest,
//! `STEPS` steps of 5 ms; 200 = 1 s of speech) without and with a recording of every step,
//! alternating in one process `REPEATS` times after a warm-up. Each row gives the medians of
//! the wall times (the recorded one includes creating the recorder and finishing the file: the
//! file is complete when the run returns), the median and quartiles of each recorded run
//! against the run just before it (a pair shares the machine's phase), the median time the run
//! waits in `finish` after its last step, and the process CPU the recording added (medians).
//!
//!     cargo bench --bench record                      # fast path, 200 steps, every cadence
//!     STEPS=1000 REPEATS=41 cargo bench --bench record -- lagged
//!
//! Arguments: `lagged` (the semi-implicit fast path, one factorisation per run) or `exact`
//! (Newton per step) alone; `CADENCE=auto|off|every` picks one acoustics cadence.
use glossa::model::Model;
use glossa::muscle::units::{parse_activations, N_UNITS};
use glossa::record::{Acoustics, Field, Frame, RecordOptions, Recorder};
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use std::time::Instant;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// CPU seconds of the whole process (`getrusage`, Linux; NaN elsewhere).
fn process_cpu_s() -> f64 {
    #[cfg(target_os = "linux")]
    {
        // `struct rusage` on 64-bit Linux: user and system time (s, µs), then 14 counters.
        #[repr(C)]
        struct Rusage {
            times: [i64; 4],
            counters: [i64; 14],
        }
        extern "C" {
            fn getrusage(who: i32, usage: *mut Rusage) -> i32;
        }
        let mut r = Rusage {
            times: [0; 4],
            counters: [0; 14],
        };
        // SAFETY: getrusage writes one `struct rusage` (the layout above on 64-bit Linux).
        if unsafe { getrusage(0, &mut r) } == 0 {
            let t = r.times.map(|v| v as f64);
            return t[0] + t[1] * 1e-6 + t[2] + t[3] * 1e-6;
        }
    }
    f64::NAN
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// What one run measured (ms).
struct Run {
    wall: f64,
    /// In `finish`, after the last step: what the run waits for.
    finish: f64,
    /// CPU of the whole process.
    cpu: f64,
}

fn run(sim: &mut Simulator, rest: &[f64], steps: usize, rec: Option<&RecordOptions>) -> Run {
    let path = std::env::temp_dir().join(format!("glossa-bench-{}.rrd", std::process::id()));
    let act = parse_activations("GGp=0.2,MH=0.1").unwrap();
    sim.set_q(rest);
    let c0 = process_cpu_s();
    let t0 = Instant::now();
    let mut r = rec.map(|o| Recorder::create(&path, sim, o).unwrap());
    let mut st = sim.start_dynamic(&act, 0.0).unwrap();
    for _ in 0..steps {
        sim.step(&mut st, &act, 0.005).unwrap();
        if let Some(r) = r.as_mut() {
            r.record(Frame::from_sim(sim, &act).at_time(st.t));
        }
    }
    let tf = Instant::now();
    if let Some(r) = r {
        r.finish().unwrap();
    }
    let finish = tf.elapsed().as_secs_f64() * 1e3;
    Run {
        wall: t0.elapsed().as_secs_f64() * 1e3,
        finish,
        cpu: (process_cpu_s() - c0) * 1e3,
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let (steps, repeats) = (env("STEPS", 200), env("REPEATS", 21));
    // As the commands do when asked to record: the layout made beside the model's loading.
    glossa::record::warm_up();
    let mut sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    sim.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let rest = sim.q().to_vec();
    let only = args.first().map(String::as_str);
    for (name, lagged, max_newton) in [("lagged", true, 1), ("exact", false, 8)] {
        if only.is_some_and(|o| o != name) {
            continue;
        }
        sim.step_options_mut().lagged = lagged;
        sim.step_options_mut().max_newton = max_newton;
        for (label, acoustics) in [
            ("auto", Acoustics::Auto),
            ("off", Acoustics::Off),
            ("every", Acoustics::Every(1)),
        ] {
            if std::env::var("CADENCE").is_ok_and(|c| c != label) {
                continue;
            }
            let o = RecordOptions {
                field: Field::Displacement,
                acoustics,
                every: 1,
            };
            run(&mut sim, &rest, steps, None);
            run(&mut sim, &rest, steps, Some(&o));
            let (mut off, mut on) = (vec![], vec![]);
            for _ in 0..repeats {
                off.push(run(&mut sim, &rest, steps, None));
                on.push(run(&mut sim, &rest, steps, Some(&o)));
            }
            let m = |v: &[Run], f: fn(&Run) -> f64| median(v.iter().map(f).collect());
            let mut pairs: Vec<f64> = off
                .iter()
                .zip(&on)
                .map(|(x, y)| 100.0 * (y.wall / x.wall - 1.0))
                .collect();
            pairs.sort_by(f64::total_cmp);
            let q = |f: f64| pairs[((pairs.len() - 1) as f64 * f).round() as usize];
            println!(
                "{name} {steps} steps, acoustics {label}: {:.1} ms without, {:.1} ms with \
                 (pairs: median {:+.1} %, quartiles {:+.1} … {:+.1} %, {repeats} pairs); \
                 finish {:.2} ms; the recording's CPU {:.1} ms",
                m(&off, |r| r.wall),
                m(&on, |r| r.wall),
                q(0.5),
                q(0.25),
                q(0.75),
                m(&on, |r| r.finish),
                m(&on, |r| r.cpu) - m(&off, |r| r.cpu),
            );
        }
    }
    let _ = std::fs::remove_file(
        std::env::temp_dir().join(format!("glossa-bench-{}.rrd", std::process::id())),
    );
}
