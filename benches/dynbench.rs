//! The dynamic schemes side by side (level 1, GGp 0.2 + MH 0.1 from rest, 40 steps of 5 ms):
//! exact Newton, lagged with up to 8 iterations, the one-iteration semi-implicit fast path, and
//! one exact iteration per step — time per step, real-time factor, iterations, factorisations
//! and the end state's distance to the static equilibrium (`cargo bench --bench dynbench`).
use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use std::time::Instant;
fn main() {
    let m = Model::default_model(1).unwrap();
    let mut s = Simulator::new(m, &EffectOptions::default());
    let mut a = [0.0; N_UNITS];
    a[2] = 0.2;
    a[15] = 0.1;
    s.equilibrate(&a, 0.0).unwrap();
    let stat = s.posture();
    for (lagged, maxn) in [(false, 8), (true, 8), (true, 1), (false, 1)] {
        s.reset_to_rest();
        s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
        s.step_options_mut().lagged = lagged;
        s.step_options_mut().max_newton = maxn;
        let mut st = s.start_dynamic(&a, 0.0).unwrap();
        let t = Instant::now();
        let (mut it, mut fa) = (0, 0);
        let mut ok = true;
        for _ in 0..40 {
            match s.step(&mut st, &a, 0.005) {
                Ok(r) => {
                    it += r.newton_iterations;
                    fa += r.factorizations;
                }
                Err(e) => {
                    println!("err {e}");
                    ok = false;
                    break;
                }
            }
        }
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!("lagged {lagged} max_newton {maxn}: {ok} {:.2} ms/step, realtime x{:.2}, iters {it}, factorizations {fa}, D to static {:.5} cm", ms/40.0, 200.0/ms, s.posture().max_distance(&stat));
    }
}
