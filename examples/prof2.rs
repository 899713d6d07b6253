use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
fn main() {
    let m = Model::default_model(1).unwrap();
    let mut s = Simulator::new(m, &EffectOptions::default());
    let mut a = [0.0; N_UNITS];
    a[2] = 0.2;
    let q = s.q.clone();
    let mut ev = s.system.new_eval();
    for _ in 0..20 {
        s.system.evaluate(&q, &a, 0.0, false, &mut ev).unwrap();
    }
    s.system.reset_stats();
    let n = 200;
    let t = std::time::Instant::now();
    for _ in 0..n {
        s.system.evaluate(&q, &a, 0.0, false, &mut ev).unwrap();
    }
    println!(
        "force eval {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    let mut tot = 0.0;
    for st in s.effect_stats() {
        tot += st.ms;
        if st.ms / (n as f64) > 0.002 {
            println!("  {} {:.4}", st.name, st.ms / n as f64);
        }
    }
    println!("  effects total {:.4}", tot / n as f64);
    let t = std::time::Instant::now();
    for _ in 0..n {
        s.system.check(&q, &a, 0.0).unwrap();
    }
    println!("check {:.3} ms", t.elapsed().as_secs_f64() * 1e3 / n as f64);
}
