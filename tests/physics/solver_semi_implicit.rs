//! The tracking semi-implicit scheme (one Newton iteration per step on a lagged factorisation,
//! renewed by the secant check, `StepOptions::semi_implicit_tracking`) lands on the static equilibrium and follows exact Newton's trajectory:
//! issue #2, "static and dynamic (held 200 ms) land on the same equilibrium within 0.01 cm".
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::posture::Posture;
use glossa::sim::Simulator;
use glossa::solve::dynamic::StepOptions;

use crate::common;
use common::act;

/// 40 steps of 5 ms from the rest equilibrium: the posture after every step.
fn trajectory(s: &mut Simulator, a: &[f64; N_UNITS], opt: StepOptions) -> Vec<Posture> {
    s.reset_to_rest();
    s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    s.set_step_options(opt);
    let mut st = s.start_dynamic(a, 0.0).unwrap();
    (0..40)
        .map(|_| {
            s.step(&mut st, a, 0.005).unwrap();
            s.posture()
        })
        .collect()
}

/// Time (ms) at which the distance to `target` first falls below 20 % of `d0`, interpolated.
fn t80(traj: &[Posture], target: &Posture, d0: f64) -> f64 {
    let mut prev = d0;
    for (k, p) in traj.iter().enumerate() {
        let d = p.max_distance(target);
        if d <= 0.2 * d0 {
            return 5.0 * (k as f64 + (prev - 0.2 * d0) / (prev - d));
        }
        prev = d;
    }
    f64::INFINITY
}

fn check(a: [f64; N_UNITS], contact: bool, label: &str) {
    let opts = common::effects_with_contact(contact);
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &opts);
    s.equilibrate(&a, 0.0).unwrap();
    let stat = s.posture();
    s.reset_to_rest();
    s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let d0 = s.posture().max_distance(&stat);
    let semi = trajectory(&mut s, &a, StepOptions::semi_implicit_tracking());
    let exact = trajectory(&mut s, &a, StepOptions::default());
    let end = semi.last().unwrap().max_distance(&stat);
    let end_exact = exact.last().unwrap().max_distance(&stat);
    let apart = semi
        .iter()
        .zip(&exact)
        .map(|(p, q)| p.max_distance(q))
        .fold(0.0, f64::max);
    let (ts, te) = (t80(&semi, &stat, d0), t80(&exact, &stat, d0));
    println!(
        "{label}: d0 {d0:.4} cm, end to static: semi {end:.5} exact {end_exact:.5} cm; \
         largest semi–exact distance {apart:.4} cm; t80 semi {ts:.1} exact {te:.1} ms"
    );
    assert!(
        end < 0.01,
        "{label}: semi-implicit ends {end} cm from static"
    );
    assert!(
        apart < 0.1 * d0,
        "{label}: semi-implicit strays {apart} cm from exact Newton (d0 {d0})"
    );
    assert!(
        (ts - te).abs() < 0.1 * te,
        "{label}: 80 % response {ts} ms against exact Newton's {te} ms"
    );
}

#[test]
fn semi_implicit_settles_on_the_static_equilibrium_ggp() {
    check(act(&[("GGp", 0.3)]), false, "GGp 0.3");
}

#[test]
fn semi_implicit_settles_on_the_static_equilibrium_mixture() {
    check(
        act(&[("GGp", 0.2), ("MH", 0.1), ("SG", 0.2)]),
        false,
        "GGp 0.2 + MH 0.1 + SG 0.2",
    );
}

/// Contacts closing: the secant check renews nearly every step, and those steps are iterated to
/// convergence (one iteration per step with a fresh matrix ends 0.045 cm from static here).
#[test]
fn semi_implicit_settles_on_the_static_equilibrium_with_contact() {
    check(
        act(&[("GGp", 0.7), ("MH", 0.5), ("JC", 0.5)]),
        true,
        "GGp 0.7 + MH 0.5 + JC 0.5, contact",
    );
}

/// The fast path's cached start factorisation (the passive step matrix at the rest state) is
/// invisible in the results: a run on a warm cache built by another pattern's run is bitwise
/// the run of a fresh simulator, and only the first run of a simulator (or one at another dt)
/// factors at its first step.
#[test]
fn fast_path_start_cache_changes_no_result() {
    let run = |s: &mut Simulator, a: &[f64; N_UNITS], dt: f64| -> (Vec<f64>, usize) {
        s.reset_to_rest();
        s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
        s.set_step_options(StepOptions::semi_implicit());
        let mut st = s.start_dynamic(a, 0.0).unwrap();
        let first = s.step(&mut st, a, dt).unwrap().factorizations;
        for _ in 1..20 {
            s.step(&mut st, a, dt).unwrap();
        }
        (st.q.clone(), first)
    };
    let ggp = act(&[("GGp", 0.3)]);
    let mix = act(&[("GGp", 0.2), ("MH", 0.1), ("SG", 0.2)]);
    let new_sim = || Simulator::new(Model::default_model(1).unwrap(), &Default::default());
    let mut warm = new_sim();
    let (_, f0) = run(&mut warm, &ggp, 0.005);
    assert_eq!(f0, 1, "a fresh simulator factors its start matrix");
    let (q_warm, f1) = run(&mut warm, &mix, 0.005);
    assert_eq!(f1, 0, "a later run from the rest state reuses it");
    let (q_fresh, _) = run(&mut new_sim(), &mix, 0.005);
    assert_eq!(q_warm, q_fresh, "warm and fresh runs differ");
    let (_, f2) = run(&mut warm, &mix, 0.0025);
    assert_eq!(f2, 1, "another dt needs its own start matrix");
}

/// The fast path's carried damping product (K_F Δ from the solved residual instead of a K_F
/// mat-vec per step) gives the mat-vec's trajectory to round-off: 200 steps (1 s, six refreshes)
/// of two patterns, every coordinate within 1e-11 (m or rad). (Not with contact: there the one-
/// iteration path leans on exact-Newton retries whose timing round-off can shift.)
#[test]
fn fast_path_carried_damping_matches_the_mat_vec() {
    let patterns = [
        act(&[("GGp", 0.7), ("MH", 0.5), ("JC", 0.5)]),
        act(&[("GGp", 0.2), ("MH", 0.1), ("SG", 0.2)]),
    ];
    for a in patterns {
        let run = |carry: bool| -> Vec<f64> {
            let mut s = Simulator::new(Model::default_model(1).unwrap(), &Default::default());
            s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
            s.set_step_options(StepOptions {
                carry_damping: carry,
                ..StepOptions::semi_implicit()
            });
            let mut st = s.start_dynamic(&a, 0.0).unwrap();
            for _ in 0..200 {
                s.step(&mut st, &a, 0.005).unwrap();
            }
            st.q
        };
        let (on, off) = (run(true), run(false));
        let d = on
            .iter()
            .zip(&off)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        println!("largest coordinate difference {d:e}");
        assert!(d < 1e-11, "carried damping strays {d:e}");
        assert_ne!(
            on, off,
            "the carried product should not be the mat-vec bit for bit"
        );
    }
}

/// The passive start matrix is checked once, at the second step's secant: kept for GGp 0.3
/// (mismatch 0.21), renewed for GGp 0.7 + MH 0.5 + JC 0.5 (0.81), whose run on the passive
/// matrix alone inverts an element at 26 ms; that run then completes its second of motion.
#[test]
fn passive_start_is_renewed_when_its_secant_fails() {
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &Default::default());
    for (pattern, renewed) in [
        (act(&[("GGp", 0.3)]), false),
        (act(&[("GGp", 0.7), ("MH", 0.5), ("JC", 0.5)]), true),
    ] {
        s.reset_to_rest();
        s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
        s.set_step_options(StepOptions::semi_implicit());
        let mut st = s.start_dynamic(&pattern, 0.0).unwrap();
        s.step(&mut st, &pattern, 0.005).unwrap();
        let second = s.step(&mut st, &pattern, 0.005).unwrap();
        assert_eq!(second.renewals == 1, renewed, "{pattern:?}: {second:?}");
        assert_eq!(second.factorizations, usize::from(renewed));
        for _ in 2..200 {
            s.step(&mut st, &pattern, 0.005).unwrap();
        }
        assert!(st.q.iter().all(|v| v.is_finite()));
    }
}
