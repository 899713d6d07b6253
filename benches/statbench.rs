//! Static solves of the 21 `glossa bench` patterns from rest: per solve iterations,
//! factorisations, evaluations and wall time, for exact Newton, the lagged solver without the
//! rest cache (cold) and with it (warm), and the quasi-Newton settings given by env:
//! MEMORY (secant pairs), MIN_STEP, STALL_WINDOW, STALL_RATIO. MODES=exact,cold,warm picks rows;
//! LEVEL=n the mesh level.
use glossa::cli::bench::bench_patterns;
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
fn env<T: std::str::FromStr>(k: &str) -> Option<T> {
    std::env::var(k).ok().and_then(|v| v.parse().ok())
}
fn main() {
    let level: u32 = env("LEVEL").unwrap_or(1);
    let m = Model::default_model(level).unwrap();
    let mut s = Simulator::new(m, &EffectOptions::default());
    let qn = s.quasi_newton_mut();
    if let Some(v) = env("MEMORY") {
        qn.memory = v;
    }
    if let Some(v) = env("MIN_STEP") {
        qn.min_step = v;
    }
    if let Some(v) = env("STALL_WINDOW") {
        qn.stall_window = v;
    }
    if let Some(v) = env("STALL_RATIO") {
        qn.stall_ratio = v;
    }
    let modes = std::env::var("MODES").unwrap_or_else(|_| "exact,cold,warm".into());
    for mode in modes.split(',') {
        s.newton_options_mut().lagged = mode != "exact";
        s.quasi_newton_mut().rest_cache = mode == "warm";
        s.clear_rest_cache();
        let (mut it, mut fa, mut ev, mut ms, mut worst) = (0, 0, 0u64, 0.0, 0usize);
        for a in bench_patterns() {
            s.reset_to_rest();
            s.reset_stats();
            let st = s
                .equilibrate(&a, 0.0)
                .unwrap_or_else(|e| panic!("{a:?}: {e}"));
            it += st.iterations;
            worst = worst.max(st.iterations);
            fa += st.factorizations;
            ms += st.wall_ms;
            ev += s.effect_stats()[0].calls;
        }
        let n = bench_patterns().len() as f64;
        println!(
            "{mode}: per solve {:.1} iterations (max {worst}), {:.2} factorizations, {:.1} evaluations, {:.2} ms",
            it as f64 / n,
            fa as f64 / n,
            ev as f64 / n,
            ms / n
        );
    }
}
