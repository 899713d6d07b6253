//! Temporary: does a busy second thread slow the solver? (alternating, medians)
use glossa::model::Model;
use glossa::muscle::units::{parse_activations, N_UNITS};
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

fn run(sim: &mut Simulator, rest: &[f64], busy: u8) -> f64 {
    let act = parse_activations("GGp=0.2,MH=0.1").unwrap();
    sim.q = rest.to_vec();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let h = (busy > 0).then(|| {
        std::thread::spawn(move || {
            let mut x = 1u64;
            let mut v = vec![0u8; 8 << 20];
            let mut i = 0usize;
            while !s2.load(Ordering::Relaxed) {
                if busy == 1 {
                    for _ in 0..1000 {
                        x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                    }
                } else {
                    for _ in 0..1000 {
                        i = (i + 4096 * 7 + 64) % v.len();
                        v[i] = v[i].wrapping_add(x as u8);
                    }
                }
            }
            std::hint::black_box((x, v[0]));
        })
    });
    let t0 = Instant::now();
    let mut st = sim.start_dynamic(&act, 0.0).unwrap();
    for _ in 0..200 {
        sim.step(&mut st, &act, 0.005).unwrap();
    }
    let w = t0.elapsed().as_secs_f64() * 1e3;
    stop.store(true, Ordering::Relaxed);
    if let Some(h) = h {
        h.join().unwrap();
    }
    w
}

fn main() {
    let mut sim = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    sim.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    sim.stepping.lagged = true;
    sim.stepping.max_newton = 1;
    let rest = sim.q.clone();
    let mut r: [Vec<f64>; 3] = Default::default();
    run(&mut sim, &rest, 0);
    for _ in 0..15 {
        for b in 0..3u8 {
            r[b as usize].push(run(&mut sim, &rest, b));
        }
    }
    for (b, v) in r.iter_mut().enumerate() {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "busy {b}: median {:.1} ms (q1 {:.1}, q3 {:.1})",
            v[7], v[3], v[11]
        );
    }
}
