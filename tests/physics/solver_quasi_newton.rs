//! The lagged static solver: L-BFGS on a kept factorisation, solves from rest on the cached rest
//! factorisation (docs/design/solver.md, "Statics"). It must land on exact Newton's
//! equilibrium, give the same answer whatever was solved before, and use fewer factorisations
//! than the renew-when-slow rule it replaced (3.7 per bench solve; counts, not timings).
use glossa::cli::bench::bench_patterns;
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;

use crate::common;
use common::act;

fn worst_cm(a: &Simulator, b: &Simulator) -> f64 {
    a.positions()
        .iter()
        .zip(b.positions())
        .map(|(x, y)| (x - y).norm() * 100.0)
        .fold(0.0f64, f64::max)
}

/// Every bench pattern from rest, with and without the rest cache, against exact Newton at
/// 1e-11 N: within 1e-6 cm at every node (the default tolerance is 1e-7 N).
#[test]
fn quasi_newton_lands_on_exact_newton_for_every_bench_pattern() {
    let mut exact = common::exact_newton_sim(&EffectOptions::default());
    let mut warm = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let mut cold = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    cold.quasi_newton_mut().rest_cache = false;
    let (mut f_warm, mut f_cold) = (0, 0);
    // On the thesis's force scale (as `common::act`).
    let pats: Vec<_> = bench_patterns()
        .into_iter()
        .map(|a| a.map(|v| v / common::law_gain()))
        .collect();
    for (k, a) in pats.iter().enumerate() {
        exact.reset_to_rest();
        exact.equilibrate(a, 0.0).unwrap();
        for (s, f) in [(&mut warm, &mut f_warm), (&mut cold, &mut f_cold)] {
            s.reset_to_rest();
            let st = s.equilibrate(a, 0.0).unwrap();
            assert!(st.converged && st.residual < 1e-7);
            *f += st.factorizations;
            let d = worst_cm(s, &exact);
            assert!(d < 1e-6, "pattern {k}: {d:.3e} cm from exact Newton");
        }
    }
    let n = pats.len() as f64;
    let (fw, fc) = (f_warm as f64 / n, f_cold as f64 / n);
    eprintln!("factorisations per solve: warm {fw:.2}, cold {fc:.2}");
    // Deterministic counts (statbench: 0.71 and 1.52; the rule replaced needed 3.7).
    assert!(fw < 1.0 && fc < 2.0, "warm {fw}, cold {fc}");
}

/// The rest cache holds the rest tangent at zero activation, whichever pattern filled it, so a
/// solve from rest is bit-identical after any history (the corpus relies on this for identical
/// output at any thread count).
#[test]
fn a_solve_from_rest_does_not_depend_on_earlier_solves() {
    let a = act(&[("GGp", 0.4), ("SG", 0.2)]);
    let mut fresh = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let st0 = fresh.equilibrate(&a, 0.0).unwrap();
    assert!(!st0.rest_cache_hit);
    let mut used = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    for b in [act(&[("JO", 0.5)]), act(&[("HG", 0.3), ("MH", 0.6)])] {
        used.reset_to_rest();
        used.equilibrate(&b, 0.0).unwrap();
    }
    used.reset_to_rest();
    let st1 = used.equilibrate(&a, 0.0).unwrap();
    assert!(st1.rest_cache_hit);
    assert_eq!(st1.factorizations, st0.factorizations - 1);
    assert_eq!(fresh.q(), used.q(), "same equilibrium bit for bit");
}

/// The case that broke the first L-BFGS attempt: the /i/-like closure pressed into the palate
/// (GGp 0.7 and 1.0 with T, MH, JC, all contacts), warm and cold, against exact Newton.
#[test]
fn contact_closure_converges_to_exact_newton() {
    let opts = common::effects_with_contact(true);
    let mut exact = Simulator::new(Model::default_model(1).unwrap(), &opts);
    exact.newton_options_mut().lagged = false;
    let mut warm = Simulator::new(Model::default_model(1).unwrap(), &opts);
    let mut cold = Simulator::new(Model::default_model(1).unwrap(), &opts);
    cold.quasi_newton_mut().rest_cache = false;
    for g in [0.7, 1.0] {
        let a = common::closure_pattern(g);
        exact.reset_to_rest();
        exact.equilibrate(&a, 0.0).unwrap();
        for s in [&mut warm, &mut cold] {
            s.reset_to_rest();
            let st = s.equilibrate(&a, 0.0).unwrap();
            let d = worst_cm(s, &exact);
            eprintln!(
                "GGp {g}: {} iterations, {} factorisations, {d:.2e} cm from exact Newton",
                st.iterations, st.factorizations
            );
            assert!(st.converged);
            assert!(d < 1e-6, "GGp {g}: {d:.3e} cm from exact Newton");
        }
    }
}
