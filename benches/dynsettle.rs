//! Settling of the dynamic schemes (GGp 0.3 from rest, dt 5 ms): distance to the static
//! equilibrium every 50 ms, the 80 %-response time (the posture's largest distance to the static
//! equilibrium falls below 20 % of its value at rest) and the cost. The lagged (semi-implicit)
//! scheme is run with several secant tolerances (∞ = one factorisation for the whole run).
//! CONTACT=1 adds every contact pair, NOGRAV=1 switches gravity off; ACT=GGp=0.3,MH=0.1 sets the pattern.
use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::solve::dynamic::Integrator;
use glossa::system::build::{ContactPair, EffectOptions};
use std::time::Instant;
fn main() {
    let m = Model::default_model(1).unwrap();
    let mut eo = EffectOptions::default();
    if std::env::var("CONTACT").is_ok() {
        eo.contact = ContactPair::ALL.to_vec();
    }
    if std::env::var("NOGRAV").is_ok() {
        eo.gravity = false;
    }
    let mut s = Simulator::new(m, &eo);
    let mut a = [0.0; N_UNITS];
    let spec = std::env::var("ACT").unwrap_or_else(|_| "GGp=0.3".into());
    for kv in spec.split(',') {
        let (name, v) = kv.split_once('=').expect("ACT=UNIT=V,…");
        let u = UNIT_NAMES.iter().position(|n| *n == name).expect("unit");
        a[u] = v.parse().unwrap();
    }
    s.equilibrate(&a, 0.0).unwrap();
    let stat = s.posture();
    let inf = f64::INFINITY;
    // ROWS=0,3 runs only those rows (for instruction counts).
    let rows: Option<Vec<usize>> = std::env::var("ROWS")
        .ok()
        .map(|r| r.split(',').map(|i| i.parse().unwrap()).collect());
    for (row, (integ, lagged, maxn, tol)) in [
        (Integrator::Trapezoidal, true, 1, inf),
        (Integrator::Trapezoidal, true, 1, 0.5),
        (Integrator::Trapezoidal, true, 1, 0.3),
        (Integrator::Trapezoidal, true, 1, 0.2),
        (Integrator::Trapezoidal, true, 1, 0.1),
        (Integrator::BackwardEuler, true, 1, 0.2),
        (Integrator::Trapezoidal, false, 1, inf),
        (Integrator::Trapezoidal, false, 8, inf),
    ]
    .into_iter()
    .enumerate()
    {
        if rows.as_ref().is_some_and(|r| !r.contains(&row)) {
            continue;
        }
        s.reset_to_rest();
        s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
        let d0 = s.posture().max_distance(&stat);
        s.step_options_mut().lagged = lagged;
        s.step_options_mut().max_newton = maxn;
        s.step_options_mut().integrator = integ;
        s.step_options_mut().secant_tol = tol;
        if let Ok(v) = std::env::var("RENEWED_ITERATIONS") {
            s.step_options_mut().renewed_iterations = v.parse().unwrap();
        }
        let mut st = s.start_dynamic(&a, 0.0).unwrap();
        let t = Instant::now();
        let (mut it, mut fa, mut rn) = (0, 0, 0);
        let mut d = vec![];
        let (mut t80, mut dprev) = (f64::NAN, d0);
        for k in 0..40 {
            let r = match s.step(&mut st, &a, 0.005) {
                Ok(r) => r,
                Err(e) => {
                    d.push(format!("failed: {e}"));
                    break;
                }
            };
            it += r.newton_iterations;
            fa += r.factorizations;
            rn += r.renewals;
            let dk = s.posture().max_distance(&stat);
            if t80.is_nan() && dk <= 0.2 * d0 {
                // Linear interpolation within the step.
                t80 = 5.0 * (k as f64 + (dprev - 0.2 * d0) / (dprev - dk));
            }
            dprev = dk;
            if k % 10 == 9 {
                d.push(format!("{dk:.4}"));
            }
        }
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "{integ:?} lagged {lagged} n{maxn} tol {tol}: {:.3} ms/step, iters {it}, fact {fa} (renewed {rn}), t80 {t80:.1} ms, D every 50ms {}",
            ms / 40.0,
            d.join(" ")
        );
    }
}
