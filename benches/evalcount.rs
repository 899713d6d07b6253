//! Fixed workload for instruction counts (valgrind --tool=callgrind): `glossa` level-1 system at
//! the GGp 0.2 equilibrium, N force-only evaluations (`forces`), N evaluations with the tangent
//! (`tangent`), N admissibility checks (`check`), or N semi-implicit steps of `glossa bench`'s
//! run (`step`: rest, then GGp 0.3 at dt = 5 ms, one factorisation at the first step). The
//! per-call count is (count(N) − count(0)) / N; for `step`, take N ≥ 1 against N = 1 to leave
//! out the first step's factorisation.
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::sim::Simulator;
use glossa::solve::dynamic::StepOptions;
use glossa::system::build::EffectOptions;
fn main() {
    let mode = std::env::args()
        .filter(|a| a != "--bench")
        .nth(1)
        .unwrap_or_else(|| "forces".into());
    let n: usize = std::env::args()
        .filter(|a| a != "--bench")
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(100);
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    if mode == "step" {
        let mut a = [0.0; N_UNITS];
        s.equilibrate(&a, 0.0).unwrap();
        a[2] = 0.3;
        s.set_step_options(StepOptions::semi_implicit());
        let mut st = s.start_dynamic(&a, 0.0).unwrap();
        for _ in 0..n {
            s.step(&mut st, &a, 0.005).unwrap();
        }
        println!("step x{n}: t {:.3} s, q[0] {:.9e}", st.t, st.q[0]);
        return;
    }
    let mut a = [0.0; N_UNITS];
    a[2] = 0.2;
    s.equilibrate(&a, 0.0).unwrap();
    let q = s.q().to_vec();
    let mut ev = s.new_eval();
    if mode == "check" {
        for _ in 0..n {
            s.check(&q, &a, 0.0).unwrap();
        }
        println!("check x{n}");
        return;
    }
    let want_k = mode == "tangent";
    for _ in 0..n {
        s.evaluate(&q, &a, 0.0, want_k, &mut ev).unwrap();
    }
    println!("{mode} x{n}: energy {:.6e}", ev.energy);
}
