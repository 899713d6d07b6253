//! Physics of the default tongue model (thesis ch. 2): muscle functions, monotonic response,
//! unique equilibria, incompressibility, static = dynamic settling, response times.
use glossa::model::Model;
use glossa::muscle::units::{N_UNITS, UNIT_NAMES};
use glossa::posture::Posture;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;

use crate::common;
use common::act;

const ZERO: [f64; N_UNITS] = [0.0; N_UNITS];

fn sim(opts: &EffectOptions) -> Simulator {
    Simulator::new(Model::default_model(1).unwrap(), opts)
}

/// Rest under gravity, then the pattern, from the rest configuration.
fn equilibrium(s: &mut Simulator, a: &[f64; N_UNITS]) -> Posture {
    s.reset_to_rest();
    s.equilibrate(a, 0.0).unwrap_or_else(|e| panic!("{e}"));
    let p = s.posture();
    assert!(p.to_vec().iter().all(|v| v.is_finite()));
    p
}

fn mean_d(p: &Posture, r: &Posture, pts: std::ops::RangeInclusive<usize>, c: usize) -> f64 {
    let n = pts.clone().count() as f64;
    pts.map(|i| p.0[i][c] - r.0[i][c]).sum::<f64>() / n
}

/// Each unit alone at a = 0.2 moves the model as anatomy says (thesis Fig. 2.11, Table 2.1).
/// Points: 0 = tip … 10 = root, 11 = lower incisor; x anterior, y superior (cm).
#[test]
fn single_units_move_as_anatomy_says() {
    let mut s = sim(&EffectOptions::default());
    let rest = equilibrium(&mut s, &ZERO);
    let rest_jaw = s.jaw_angle_deg();
    let rest_hyoid = s.snapshot(0.0, &ZERO).hyoid_cm;
    let mut table = Vec::new();
    for (u, name) in UNIT_NAMES.iter().enumerate() {
        let mut a = ZERO;
        a[u] = 0.2;
        let p = equilibrium(&mut s, &a);
        let jaw = s.jaw_angle_deg() - rest_jaw;
        let hy = s.snapshot(0.0, &a).hyoid_cm;
        let d = p.distance(&rest);
        table.push(format!("{name:4} D = {d:.3} cm, tip ({:+.3}, {:+.3}), dorsum ({:+.3}, {:+.3}), root ({:+.3}, {:+.3}), jaw {jaw:+.2}°, hyoid dx {:+.3}",
            p.0[0][0] - rest.0[0][0], p.0[0][1] - rest.0[0][1],
            mean_d(&p, &rest, 3..=5, 0), mean_d(&p, &rest, 3..=5, 1),
            mean_d(&p, &rest, 7..=9, 0), mean_d(&p, &rest, 7..=9, 1), hy[0] - rest_hyoid[0]));
        let ok = match *name {
            "GGa" => mean_d(&p, &rest, 1..=3, 1) < -0.03, // lowers the front dorsum
            "GGm" => mean_d(&p, &rest, 2..=6, 0) > 0.05,  // advances the body, grooves the middle
            "GGp" => mean_d(&p, &rest, 4..=9, 0) > 0.1,   // advances the tongue body
            "HG" => mean_d(&p, &rest, 3..=7, 0) < -0.03 && mean_d(&p, &rest, 2..=5, 1) < -0.03, // retracts and lowers
            "SG" => mean_d(&p, &rest, 0..=6, 0) < -0.05 && mean_d(&p, &rest, 3..=5, 1) > 0.0, // retracts, raises the back
            "SLa" => p.0[0][1] - rest.0[0][1] > 0.03, // raises the tip
            "IL" => p.0[0][1] - rest.0[0][1] < -0.02, // lowers the tip
            "MH" => mean_d(&p, &rest, 3..=8, 1) > 0.0, // raises the tongue body
            "JO" => jaw > 1.0,                        // opens the jaw
            "JC" => jaw < -1.0,                       // closes the jaw
            "GH" => hy[0] - rest_hyoid[0] > 0.01 && mean_d(&p, &rest, 3..=5, 0) > 0.0, // pulls hyoid and tongue forward
            _ => d > 0.002, // intrinsic units: a local change
        };
        assert!(
            ok,
            "{name} does not act as expected: {}",
            table.last().unwrap()
        );
    }
    eprintln!("{}", table.join("\n"));
}

/// Larger activations move the posture further from rest (thesis Fig. 2.12).
#[test]
fn response_is_monotonic_in_activation() {
    let mut s = sim(&EffectOptions::default());
    let rest = equilibrium(&mut s, &ZERO);
    for name in ["GGa", "GGm", "SG", "SLa"] {
        let mut last = 0.0;
        for a in [0.002, 0.01, 0.03, 0.1, 0.4] {
            let d = equilibrium(&mut s, &act(&[(name, a)])).distance(&rest);
            assert!(d > last, "{name}: D({a}) = {d} not above {last}");
            last = d;
        }
    }
}

/// One pattern from five different initial states converges to one equilibrium (Fig. 2.16).
#[test]
fn equilibrium_is_unique_from_different_starts() {
    let mut s = sim(&EffectOptions::default());
    let target = act(&[("GGp", 0.2)]);
    let starts = [
        act(&[]),
        act(&[("HG", 0.3)]),
        act(&[("SG", 0.3), ("JO", 0.3)]),
        act(&[("GGa", 0.4), ("MH", 0.3)]),
        act(&[("SLa", 0.5), ("JC", 0.2)]),
    ];
    let mut finals = Vec::new();
    for a0 in starts {
        s.reset_to_rest();
        s.equilibrate(&a0, 0.0).unwrap();
        s.equilibrate(&target, 0.0).unwrap();
        finals.push(s.posture());
    }
    for p in &finals[1..] {
        let d = p.max_distance(&finals[0]);
        assert!(d < 0.01, "equilibria differ by {d} cm");
    }
}

/// Every unit alone at a = 0.8 converges from rest.
#[test]
fn every_unit_converges_at_strong_activation() {
    let mut s = sim(&EffectOptions::default());
    for (u, name) in UNIT_NAMES.iter().enumerate() {
        let mut a = ZERO;
        a[u] = 0.8;
        s.reset_to_rest();
        let st = s
            .equilibrate(&a, 0.0)
            .unwrap_or_else(|e| panic!("{name} at 0.8: {e}"));
        assert!(st.converged && st.residual < 1e-6, "{name}: {st:?}");
    }
}

/// Mixed u–P keeps the tongue volume within 1% under strong activation, at ν = 0.49 and 0.4999.
#[test]
fn volume_is_preserved_under_strong_activation() {
    for nu in [0.49, 0.4999] {
        let mut s = sim(&EffectOptions {
            poisson: Some(nu),
            ..Default::default()
        });
        let v0 = s.tongue_volume();
        let a = act(&[("GGp", 0.6), ("SG", 0.3), ("HG", 0.3), ("Tm", 0.5)]);
        equilibrium(&mut s, &a);
        let dv = s.tongue_volume() / v0 - 1.0;
        eprintln!("ν = {nu}: volume change {:.4}%", dv * 100.0);
        assert!(
            dv.abs() < 0.01,
            "ν = {nu}: volume changed by {:.3}%",
            dv * 100.0
        );
    }
}

/// Static equilibrium and dynamic settling held for 200 ms agree within 0.01 cm.
#[test]
fn static_and_dynamic_equilibria_agree() {
    let mut s = sim(&EffectOptions::default());
    let a = act(&[("GGp", 0.2), ("MH", 0.1)]);
    let stat = equilibrium(&mut s, &a);
    s.reset_to_rest();
    s.equilibrate(&ZERO, 0.0).unwrap();
    let mut st = s.start_dynamic(&a, 0.0).unwrap();
    for _ in 0..40 {
        s.step(&mut st, &a, 0.005).unwrap();
    }
    let d = s.posture().max_distance(&stat);
    eprintln!("static vs dynamic (200 ms): largest point difference {d:.5} cm");
    assert!(d < 0.01, "static and dynamic differ by {d} cm");
}

/// Time to 80% of the equilibrium displacement for each unit alone at a = 0.2 (thesis Fig. 2.17:
/// the continuum model averages 75 ms). Dynamic runs, trapezoidal, dt = 5 ms.
#[test]
fn response_times_to_80_percent() {
    let mut s = sim(&EffectOptions::default());
    let rest = equilibrium(&mut s, &ZERO);
    let q_rest = s.q().to_vec();
    let mut times = Vec::new();
    for (u, name) in UNIT_NAMES.iter().enumerate() {
        let mut a = ZERO;
        a[u] = 0.2;
        let target = equilibrium(&mut s, &a);
        let d_eq = target.distance(&rest);
        s.set_q(&q_rest);
        let mut st = s.start_dynamic(&a, 0.0).unwrap();
        let mut t80 = None;
        for k in 1..=60 {
            s.step(&mut st, &a, 0.005).unwrap();
            if s.posture().distance(&rest) >= 0.8 * d_eq {
                t80 = Some(k as f64 * 5.0);
                break;
            }
        }
        let t = t80
            .unwrap_or_else(|| panic!("{name} did not reach 80% of its equilibrium within 300 ms"));
        times.push((name, t));
    }
    let mean = times.iter().map(|t| t.1).sum::<f64>() / times.len() as f64;
    eprintln!(
        "response time to 80% (ms): {}",
        times
            .iter()
            .map(|(n, t)| format!("{n} {t:.0}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    eprintln!("mean response time {mean:.1} ms (thesis continuum model: 75 ms)");
    assert!(mean > 5.0 && mean < 200.0);
}
