//! Controllers of issue 5 on the default speaker: the feedback loop reaches a held-out pattern's
//! posture, D never increases over accepted iterations, an unreachable target ends cleanly, the
//! target CSV parser, the QP step's bounds, and the jaw perturbation at the teeth stop and with
//! the jaw held by muscle. A small posture model (1200-record corpus) is
//! built once per test binary and cached under CARGO_TARGET_TMPDIR.
// Index loops over the 18 units mirror the thesis's per-unit tables.
#![allow(clippy::needless_range_loop)]
use glossa::cli::reach::{parse_muscles, parse_perturb, reach_simulator};
use glossa::control::feedback::{self, FeedbackOptions};
use glossa::control::jaw::{force_moment, release_stop, stop_moment};
use glossa::control::qp::{self, box_qp, QpOptions};
use glossa::control::targets::parse_target_csv;
use glossa::control::{settle, ReachOptions, StopReason};
use glossa::muscle::units::{parse_activations, unit_index, N_UNITS};
use glossa::posture::Posture;
use glossa::sim::Simulator;

use crate::common::control_model as model;

/// A simulator at its rest equilibrium.
fn at_rest(units: [bool; N_UNITS]) -> Simulator {
    let mut sim = reach_simulator(units, None).unwrap();
    settle(&mut sim, &[0.0; N_UNITS], &[0.0; N_UNITS]).unwrap();
    sim
}

/// Posture of a pattern the corpus (seed 7) does not contain, solved from rest.
fn held_out_posture(spec: &str) -> Posture {
    let mut sim = at_rest([true; N_UNITS]);
    let a = parse_activations(spec).unwrap();
    settle(&mut sim, &[0.0; N_UNITS], &a).unwrap()
}

#[test]
fn feedback_reaches_a_reachable_target_monotonically() {
    let pm = model();
    let target = held_out_posture("GGp=0.3,SG=0.1,JO=0.15,Tm=0.2,MH=0.1,Vp=0.1");
    let mut sim = at_rest([true; N_UNITS]);
    let rest_q = sim.q().to_vec();
    sim.keep_states(true);
    let d0 = sim.posture().distance(&target);
    let r = feedback::reach(
        &mut sim,
        pm,
        &target,
        &[0.0; N_UNITS],
        &FeedbackOptions::default(),
    )
    .unwrap();
    eprintln!(
        "D {d0:.4} -> {:.4} in {} iterations ({:?})",
        r.distance_cm, r.iterations, r.stop_reason
    );
    assert!(r.distance_cm < 0.05, "D = {}", r.distance_cm);
    assert_eq!(r.stop_reason, StopReason::Threshold);
    let acc: Vec<f64> = r
        .history
        .iter()
        .filter(|h| h.accepted)
        .map(|h| h.distance_cm)
        .collect();
    assert!(acc.windows(2).all(|w| w[1] <= w[0]), "{acc:?}");
    assert!(r.activations.iter().all(|a| (0.0..=1.0).contains(a)));
    // The posture reported is the simulator's.
    assert!(sim.posture().distance(&r.posture) < 1e-9);
    // Every accepted candidate kept its configuration (what a recording shows), the last one
    // the simulator's, and settling the accepted path again from rest lands on each of them.
    let kept: Vec<_> = r
        .history
        .iter()
        .filter(|h| h.iteration > 0 && h.accepted)
        .collect();
    assert!(!kept.is_empty() && kept.iter().all(|h| h.state.is_some()));
    assert_eq!(
        kept.last().unwrap().state.as_deref().map(Vec::as_slice),
        Some(sim.q())
    );
    let mut again = at_rest([true; N_UNITS]);
    again.set_q(&rest_q);
    let mut a = [0.0; N_UNITS];
    for h in &kept {
        settle(&mut again, &a, &h.activations).unwrap();
        a = h.activations;
        let q = h.state.as_deref().unwrap();
        let dq = again
            .q()
            .iter()
            .zip(q)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(dq < 1e-9, "iteration {}: {dq:e}", h.iteration);
    }
    assert!(r
        .history
        .iter()
        .all(|h| !h.accepted || h.iteration == 0 || h.state.is_some()));
}

#[test]
fn unreachable_target_ends_cleanly_with_best_distance() {
    let pm = model();
    let mut sim = at_rest([true; N_UNITS]);
    let rest = sim.posture();
    // The tip 3 cm further forward than it is, beyond the incisor.
    let fwd = (rest.0[11][0] - rest.0[10][0]).signum();
    let mut target = rest;
    target.0[0][0] += 3.0 * fwd;
    let d0 = rest.distance(&target);
    let opts = FeedbackOptions {
        reach: ReachOptions {
            max_iterations: 120,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = feedback::reach(&mut sim, pm, &target, &[0.0; N_UNITS], &opts).unwrap();
    eprintln!(
        "unreachable: D {d0:.4} -> {:.4}, {:?}",
        r.distance_cm, r.stop_reason
    );
    assert_ne!(r.stop_reason, StopReason::Threshold);
    assert!(r.iterations <= 120);
    assert!(r.distance_cm.is_finite() && r.distance_cm <= d0);
    let best = r
        .history
        .iter()
        .filter(|h| h.distance_cm >= 0.0)
        .map(|h| h.distance_cm)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best, r.distance_cm, "the result is the best D seen");
    // A simulator that does not keep states keeps none.
    assert!(r.history.iter().all(|h| h.state.is_none()));
}

#[test]
fn qp_reaches_the_same_target_within_bounds() {
    let target = held_out_posture("GGp=0.3,SG=0.1,JO=0.15,Tm=0.2,MH=0.1,Vp=0.1");
    let mut sim = at_rest([true; N_UNITS]);
    let r = qp::reach(&mut sim, &target, &[0.0; N_UNITS], &QpOptions::default()).unwrap();
    eprintln!(
        "qp: D {:.4} in {} iterations ({:?})",
        r.distance_cm, r.iterations, r.stop_reason
    );
    assert!(r.distance_cm < 0.05);
    for h in &r.history {
        assert!(h.activations.iter().all(|a| (0.0..=1.0).contains(a)));
    }
}

#[test]
fn box_qp_respects_bounds_and_is_optimal() {
    let mut s = glossa::posture::corpus::SplitMix64(3);
    let n = 18;
    for _ in 0..20 {
        // H = AᵀA + 1e-4 I (rank-deficient A: 24×18 but with repeated columns).
        let a: Vec<Vec<f64>> = (0..24)
            .map(|_| (0..n).map(|_| s.f64() - 0.5).collect())
            .collect();
        let h: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        (0..24).map(|k| a[k][i] * a[k][j]).sum::<f64>()
                            + 1e-4 * (i == j) as u8 as f64
                    })
                    .collect()
            })
            .collect();
        let g: Vec<f64> = (0..n).map(|_| 4.0 * (s.f64() - 0.5)).collect();
        let lo: Vec<f64> = (0..n).map(|_| -s.f64() * 0.3).collect();
        let hi: Vec<f64> = (0..n).map(|_| s.f64() * 0.3).collect();
        let x = box_qp(&h, &g, &lo, &hi, 5000);
        for i in 0..n {
            assert!(x[i] >= lo[i] && x[i] <= hi[i]);
            // KKT: gradient ≥ 0 at the lower bound, ≤ 0 at the upper, ≈ 0 inside.
            let gr = g[i] + (0..n).map(|j| h[i][j] * x[j]).sum::<f64>();
            if x[i] <= lo[i] + 1e-12 {
                assert!(gr > -1e-6, "{gr}");
            } else if x[i] >= hi[i] - 1e-12 {
                assert!(gr < 1e-6, "{gr}");
            } else {
                assert!(gr.abs() < 1e-6, "{gr}");
            }
        }
    }
}

#[test]
fn target_csv_parser() {
    let rows: String = (0..12).map(|i| format!("{}.5,{}\n", i, -i)).collect();
    let p = parse_target_csv(&format!("x_cm,y_cm\n{rows}"), "t.csv").unwrap();
    assert_eq!(p.0[3], [3.5, -3.0]);
    assert_eq!(parse_target_csv(&rows, "t.csv").unwrap(), p);
    let bad = rows.replacen("2.5,-2", "2.5,abc", 1);
    let e = parse_target_csv(&format!("x_cm,y_cm\n{bad}"), "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv:4:"), "{e}");
    let e = parse_target_csv("1,2,3\n", "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv:1:"), "{e}");
    let rows11: String = rows.lines().take(11).map(|l| format!("{l}\n")).collect();
    let e = parse_target_csv(&rows11, "t.csv").unwrap_err().to_string();
    assert!(e.contains("11 points"), "{e}");
    let e = parse_target_csv(&format!("{rows}1,1\n"), "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv:13:"), "{e}");
    let e = parse_target_csv(&rows.replacen("0.5,0", "NaN,0", 1), "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv:1:"), "{e}");
}

#[test]
fn cli_option_parsers() {
    assert_eq!(parse_muscles("all").unwrap(), [true; N_UNITS]);
    let e = parse_muscles("extrinsic").unwrap();
    assert_eq!(e.iter().filter(|&&x| x).count(), 9);
    let m = parse_muscles("-SG,-HG").unwrap();
    assert!(!m[3] && !m[4] && m[0]);
    assert!(parse_muscles("-SG,HG").is_err());
    assert!(parse_muscles("XX").is_err());
    assert_eq!(parse_perturb("jaw:0,-5,0").unwrap().y, -5.0);
    assert!(parse_perturb("hyoid:0,1,0").is_err());
    assert!(parse_perturb("jaw:0,1").is_err());
}

/// Thesis §5.4 with the jaw pushed into the teeth stop, then held by JC. At the stop the 5 N
/// opening force only unloads it: by the jaw's moment balance the stop's moment drops by the
/// force's moment (everything else barely moves) and D hardly changes. After `release_stop`
/// the stop carries less than the force's moment, so the force opens the jaw, and the loop
/// compensates by raising JC until D is back below the threshold.
#[test]
fn jaw_perturbation_at_the_stop_and_held_by_muscle() {
    let pm = model();
    let jc = unit_index("JC").unwrap();
    // On the thesis's force scale (as `common::act`): the loads the stop accounting was set for.
    let spec = crate::common::act_arg(&[("GGp", 0.3), ("MH", 0.2), ("JC", 0.5)]);
    let a = parse_activations(&spec).unwrap();
    let target = held_out_posture(&spec);
    let f = nalgebra::Vector3::new(0.0, -5.0, 0.0);
    let zero = [0.0; N_UNITS];
    let with_force = |a: &[f64; N_UNITS]| {
        let mut s = reach_simulator([true; N_UNITS], Some(f)).unwrap();
        settle(&mut s, &zero, &zero).unwrap();
        let p = settle(&mut s, &zero, a).unwrap();
        (p.distance(&target), stop_moment(&s), force_moment(&s, &f))
    };
    let mut sim = at_rest([true; N_UNITS]);
    settle(&mut sim, &zero, &a).unwrap();
    let m0 = stop_moment(&sim);
    let (d1, m1, mf) = with_force(&a);
    eprintln!("at the stop: moment {m0:.4} N m, with 5 N {m1:.4} (force {mf:.4}), D {d1:.4}");
    assert!(mf > 0.1, "5 N down opens the jaw: {mf}");
    assert!(
        m0 > 1.5 * mf,
        "the pattern must load the stop beyond the force: {m0}"
    );
    assert!(((m0 - m1) - mf).abs() < 0.05 * mf, "{m0} - {m1} vs {mf}");
    assert!(d1 < 0.02, "the stop takes the force: D {d1}");

    let rel = release_stop(&mut sim, &target, &a, jc, 0.03, 14).unwrap();
    let m_rel = stop_moment(&sim);
    let (d2, _, _) = with_force(&rel.activations);
    eprintln!(
        "released: JC {:.4}, D {:.4}, stop {m_rel:.4} N m; with 5 N D {d2:.4}",
        rel.activations[jc], rel.distance_cm
    );
    assert!(rel.distance_cm <= 0.03);
    assert!(rel.activations[jc] < 0.9 * a[jc]);
    assert!(m_rel < 0.5 * mf, "the muscles hold the jaw: stop {m_rel}");
    assert!(d2 > 0.05, "the force now moves the posture: D {d2}");

    let mut sp = reach_simulator([true; N_UNITS], Some(f)).unwrap();
    settle(&mut sp, &zero, &zero).unwrap();
    settle(&mut sp, &zero, &rel.activations).unwrap();
    let opts = FeedbackOptions {
        reach: ReachOptions {
            threshold: 0.02,
            max_iterations: 150,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = feedback::reach(&mut sp, pm, &target, &rel.activations, &opts).unwrap();
    eprintln!(
        "re-adapted: D {:.4} in {} iterations, JC {:.4} -> {:.4}",
        r.distance_cm, r.iterations, rel.activations[jc], r.activations[jc]
    );
    assert!(
        r.distance_cm < rel.distance_cm + 0.02,
        "D {}",
        r.distance_cm
    );
    assert!(
        r.activations[jc] > rel.activations[jc] + 0.01,
        "JC must rise"
    );
}
