use glossa::cli::bench::bench_patterns;
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
fn main() {
    let level: u32 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let m = Model::default_model(level).unwrap();
    let mut s = Simulator::new(m, &EffectOptions::default());
    for lagged in [false, true] {
        s.newton.lagged = lagged;
        let (mut it, mut fa, mut ev, mut ms) = (0, 0, 0u64, 0.0);
        for a in bench_patterns() {
            s.q = s.rest_q();
            s.system.reset_stats();
            let st = s.equilibrate(&a, 0.0).unwrap();
            it += st.iterations;
            fa += st.factorizations;
            ms += st.wall_ms;
            ev += s.effect_stats()[0].calls;
        }
        let n = bench_patterns().len();
        println!("lagged {lagged}: per solve {:.1} iterations, {:.1} factorizations, {:.1} evaluations, {:.1} ms", it as f64 / n as f64, fa as f64 / n as f64, ev as f64 / n as f64, ms / n as f64);
    }
}
