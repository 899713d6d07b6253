//! Timings for `glossa bench`: one transfer function (80 sections × 1024 frequencies) and one
//! formant extraction, median and max over repetitions (the median resists scheduler noise).
use super::area::AreaFunction;
use super::formants::{formants, FORMANT_MAX_HZ};
use super::losses::TractOptions;
use super::tube::{frequency_grid, transfer_function};
use serde_json::json;
use std::time::Instant;

/// An 80-section, 17.5 cm /a/-like tract (narrow pharynx, wide mouth), equal section lengths
/// as the 3D extraction produces with equally spaced planes.
pub fn bench_tract() -> AreaFunction {
    let n = 80;
    let pairs: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let x = (i as f64 + 0.5) / n as f64;
            (
                17.5 / n as f64,
                0.8 + 3.6 * (1.0 - (std::f64::consts::PI * x).cos()),
            )
        })
        .collect();
    AreaFunction::from_cm(&pairs).expect("bench tract is valid")
}

fn time_ms(reps: usize, mut f: impl FnMut()) -> serde_json::Value {
    f(); // warm-up
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    json!({ "median": t[reps / 2], "max": t[reps - 1], "reps": reps })
}

/// One second of time-domain synthesis (`synth_td`) of a tract moving every 5 ms between the
/// bench tract and a uniform one, at one output rate: median wall time of 5 runs.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SynthBench {
    /// Output sample rate, Hz.
    pub sample_rate: u32,
    /// Sections of the waveguide line.
    pub sections: usize,
    /// Median wall time of one synthesised second, ms.
    pub wall_ms_median: f64,
    /// Synthesised seconds per wall second.
    pub realtime_factor: f64,
}

/// [`SynthBench`] at 16 kHz and 44.1 kHz.
pub fn bench_synthesis() -> Vec<SynthBench> {
    use super::synth_td::{synthesize_td, TdOptions, TractFrame};
    let uniform = AreaFunction::uniform(17.5, 3.0, 80).expect("valid");
    let frames: Vec<TractFrame> = (0..200)
        .map(|k| TractFrame {
            t_s: k as f64 * 0.005,
            area: if k % 20 < 10 {
                bench_tract()
            } else {
                uniform.clone()
            },
            voicing: 1.0,
            f0_hz: 120.0,
        })
        .collect();
    [16_000, 44_100]
        .into_iter()
        .map(|rate| {
            let o = TdOptions {
                sample_rate: rate,
                ..Default::default()
            };
            let mut sections = 0;
            let mut t: Vec<f64> = (0..5)
                .map(|_| {
                    let s = Instant::now();
                    let out = synthesize_td(&frames, &[], 1.0, &o).expect("bench synthesis");
                    sections = out.sections;
                    s.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            t.sort_by(f64::total_cmp);
            SynthBench {
                sample_rate: rate,
                sections,
                wall_ms_median: t[2],
                realtime_factor: 1e3 / t[2],
            }
        })
        .collect()
}

/// `{"transfer_function_ms": {median, max, reps}, "transfer_function_varied_lengths_ms": {…},
/// "formants_ms": {…}, "sections": 80, "frequencies": 1024}`; full losses with radiation.
pub fn bench() -> serde_json::Value {
    let af = bench_tract();
    let opts = TractOptions::default();
    let grid = frequency_grid(FORMANT_MAX_HZ, 1024);
    let tf = time_ms(200, || {
        std::hint::black_box(transfer_function(&af, &opts, std::hint::black_box(&grid)));
    });
    // Same tract with every section length different (cosh/sinh cache misses every section).
    let mut varied = af.clone();
    for (i, sec) in varied.sections.iter_mut().enumerate() {
        sec.length_m *= 1.0 + 0.002 * (i as f64 - 40.0) / 40.0;
    }
    let tf_var = time_ms(100, || {
        std::hint::black_box(transfer_function(
            &varied,
            &opts,
            std::hint::black_box(&grid),
        ));
    });
    let fm = time_ms(50, || {
        std::hint::black_box(formants(&af, &opts));
    });
    let td = serde_json::to_value(bench_synthesis()).unwrap_or_default();
    json!({
        "time_domain_synthesis": td,
        "transfer_function_ms": tf,
        "transfer_function_varied_lengths_ms": tf_var,
        "formants_ms": fm,
        "sections": af.sections.len(),
        "frequencies": grid.len(),
    })
}
