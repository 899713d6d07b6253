//! A fresh simulator's first dynamic step (level 1, GGp 0.3, fast path): wall time and the minor
//! page faults it takes, three simulators in a row (`cargo run --release --example coldstep`).
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::sim::Simulator;
use glossa::solve::dynamic::StepOptions;
use glossa::system::build::EffectOptions;
use std::time::Instant;
fn minflt() -> i64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    f[7].parse().unwrap()
}
fn main() {
    for _ in 0..3 {
        let mut s = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
        s.reset_to_rest();
        s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
        s.set_step_options(StepOptions::semi_implicit());
        let mut a = [0.0; N_UNITS];
        a[2] = 0.3;
        let mut st = s.start_dynamic(&a, 0.0).unwrap();
        let (f0, t0) = (minflt(), Instant::now());
        s.step(&mut st, &a, 0.005).unwrap();
        let (f1, t1) = (minflt(), t0.elapsed().as_secs_f64() * 1e3);
        let t2 = Instant::now();
        s.step(&mut st, &a, 0.005).unwrap();
        println!(
            "first step {t1:.2} ms, {} minor faults; second {:.3} ms, {} faults",
            f1 - f0,
            t2.elapsed().as_secs_f64() * 1e3,
            minflt() - f1
        );
    }
}
