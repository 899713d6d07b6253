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
    json!({
        "transfer_function_ms": tf,
        "transfer_function_varied_lengths_ms": tf_var,
        "formants_ms": fm,
        "sections": af.sections.len(),
        "frequencies": grid.len(),
    })
}
