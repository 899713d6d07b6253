//! Hard cases stay numerically stable (issue 3): each case asserts no NaN/Inf, bounded energy,
//! contact penetration under tolerance, no inverted element, and a converged end state — or a
//! clean error naming the element and time.
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::posture::Posture;
use glossa::sim::Simulator;
use glossa::solve::dynamic::DynState;
use glossa::system::build::{ContactPair, EffectOptions, Incompressibility};
use nalgebra::Vector3;

use crate::common;
use common::act;

const ZERO: [f64; N_UNITS] = [0.0; N_UNITS];

fn sim(opts: EffectOptions) -> Simulator {
    Simulator::new(Model::default_model(1).unwrap(), &opts)
}

fn finite(p: &Posture) -> bool {
    p.to_vec().iter().all(|v| v.is_finite())
}

/// Kinetic energy ½ vᵀ M v (J).
fn kinetic(s: &Simulator, st: &DynState) -> f64 {
    0.5 * st
        .v
        .iter()
        .zip(s.system().mass())
        .map(|(v, m)| m * v * v)
        .sum::<f64>()
}

/// Settle at rest, then run `pattern(t)` dynamically; checks every step and returns the end.
fn run_dynamic(
    s: &mut Simulator,
    dt: f64,
    duration: f64,
    pattern: &dyn Fn(f64) -> [f64; N_UNITS],
) -> DynState {
    s.reset_to_rest();
    s.equilibrate(&ZERO, -1.0).unwrap();
    let mut st = s.start_dynamic(&pattern(0.0), 0.0).unwrap();
    let steps = (duration / dt).round() as usize;
    let mut e_max: f64 = 0.0;
    for k in 0..steps {
        let a = pattern((k + 1) as f64 * dt);
        s.step(&mut st, &a, dt)
            .unwrap_or_else(|e| panic!("step {k} (t = {:.4} s): {e}", st.t));
        assert!(
            st.q.iter().chain(&st.v).all(|v| v.is_finite()),
            "non-finite state at t = {}",
            st.t
        );
        let e = kinetic(s, &st);
        e_max = e_max.max(e);
        assert!(e < 1.0, "kinetic energy {e} J at t = {}", st.t);
        for c in s.effect_stats().iter().filter_map(|e| e.contact()) {
            let p = c.max_penetration_mm;
            assert!(p < 0.1, "penetration {p} mm at t = {}", st.t);
        }
    }
    s.check(&st.q, &pattern(st.t), st.t)
        .expect("no inverted element at the end");
    eprintln!("  peak kinetic energy {e_max:.3e} J");
    st
}

/// Case 1: ν = 0.4999 with mixed u–P does not lock (displacement within 5% of ν = 0.49); the
/// plain Gauss-point penalty does.
#[test]
fn case1_nearly_incompressible_does_not_lock() {
    let a = act(&[("GGp", 0.3), ("SG", 0.1)]);
    let mut d = Vec::new();
    for (nu, inc) in [
        (0.49, Incompressibility::MixedUp),
        (0.4999, Incompressibility::MixedUp),
        (0.4999, Incompressibility::Penalty),
    ] {
        let mut s = sim(EffectOptions {
            poisson: Some(nu),
            incompressibility: inc,
            ..Default::default()
        });
        s.equilibrate(&ZERO, 0.0).unwrap();
        let rest = s.posture();
        s.equilibrate(&a, 0.0).unwrap();
        assert!(finite(&s.posture()));
        d.push(s.posture().distance(&rest));
    }
    eprintln!(
        "D from rest: ν 0.49 u–P {:.4} cm, ν 0.4999 u–P {:.4} cm, ν 0.4999 penalty {:.4} cm",
        d[0], d[1], d[2]
    );
    assert!(
        (d[1] - d[0]).abs() < 0.05 * d[0],
        "u–P at 0.4999 locks: {d:?}"
    );
    assert!(
        d[2] < 0.7 * d[0],
        "the penalty formulation should lock visibly: {d:?}"
    );
}

/// Case 1b: the strongest pattern the tests ship (the /k/ seal, contact on) at ν = 0.495,
/// 0.499 and 0.4999 converges statically (the bulk law solved by the method of multipliers),
/// keeps the tongue volume within 0.1 % at 0.4999, is an equilibrium of the target law itself
/// (its residual evaluated with that law directly), and converges as ν → ½: each equilibrium
/// lies within 0.06 cm of the ν = 0.49 one and the last step in ν moves it less than the first.
#[test]
fn case1b_strongest_pattern_nearly_incompressible_converges() {
    let a = glossa::muscle::units::parse_activations(common::VELAR_SEAL).unwrap();
    let mut postures = Vec::new();
    for nu in [0.49, 0.495, 0.499, 0.4999] {
        let mut s = sim(EffectOptions {
            poisson: Some(nu),
            contact: ContactPair::ALL.to_vec(),
            ..Default::default()
        });
        let v0 = s.tongue_volume();
        let st = s.equilibrate(&a, 0.0).unwrap();
        let dv = s.tongue_volume() / v0 - 1.0;
        let mut ev = s.new_eval();
        let q = s.q().to_vec();
        s.evaluate(&q, &a, 0.0, false, &mut ev).unwrap();
        let residual = ev.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        eprintln!(
            "ν {nu}: {} iterations, {} factorisations, {} multiplier updates, volume change \
             {:.3} %, residual under the target law {residual:.2e} N",
            st.iterations,
            st.factorizations,
            st.multiplier_updates,
            dv * 100.0
        );
        assert!(st.converged && finite(&s.posture()), "ν {nu}: {st:?}");
        assert_eq!(st.multiplier_updates > 0, nu > 0.49, "ν {nu}: {st:?}");
        assert!(
            residual < 1e-5,
            "ν {nu}: residual {residual:e} N under the target law"
        );
        if nu > 0.499 {
            assert!(
                dv.abs() < 1e-3,
                "ν {nu}: volume changed by {:.3} %",
                dv * 100.0
            );
        }
        postures.push(s.posture());
    }
    let from_049: Vec<f64> = postures
        .iter()
        .map(|p| postures[0].max_distance(p))
        .collect();
    let last_step = postures[2].max_distance(&postures[3]);
    eprintln!(
        "largest point difference from ν 0.49: {from_049:.4?} cm; 0.499 → 0.4999 {last_step:.4} cm"
    );
    assert!(from_049.iter().all(|d| *d < 0.06), "{from_049:?}");
    assert!(last_step < from_049[1], "{last_step} vs {from_049:?}");
}

/// Case 2: all 18 units at a = 1 (on the thesis's force scale, as `common::act`) at once,
/// static and dynamic.
#[test]
fn case2_all_units_fully_active() {
    let all = [1.0 / common::law_gain(); N_UNITS];
    let mut s = sim(EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    });
    let st = s.equilibrate(&all, 0.0).unwrap();
    assert!(st.converged && finite(&s.posture()));
    let stat = s.posture();
    let end = run_dynamic(&mut s, 0.005, 0.3, &|_| all);
    let d = s.posture().max_distance(&stat);
    eprintln!(
        "all units: static vs 300 ms dynamic {d:.4} cm, end speed {:.2e}",
        end.v.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    );
    assert!(d < 0.02, "dynamic end {d} cm from the static equilibrium");
}

/// Case 3: dt = 10 ms is stable, and dt = 0.1 ms lands on the same equilibrium.
#[test]
fn case3_large_and_small_time_steps_agree() {
    let a = act(&[("GGp", 0.2), ("HG", 0.1)]);
    let mut s = sim(EffectOptions::default());
    s.equilibrate(&a, 0.0).unwrap();
    let stat = s.posture();
    run_dynamic(&mut s, 0.010, 0.3, &|_| a);
    let big = s.posture();
    s.step_options_mut().lagged = true;
    run_dynamic(&mut s, 0.0001, 0.3, &|_| a);
    let small = s.posture();
    s.step_options_mut().lagged = false;
    eprintln!(
        "dt 10 ms vs static {:.5} cm; dt 0.1 ms vs static {:.5} cm",
        big.max_distance(&stat),
        small.max_distance(&stat)
    );
    assert!(
        big.max_distance(&stat) < 0.01
            && small.max_distance(&stat) < 0.01
            && big.max_distance(&small) < 0.01
    );
}

/// Case 4: a fast closure into the palate (contact hit at speed).
#[test]
fn case4_fast_closure_into_palate() {
    let mut s = sim(EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    });
    let target = act(&[
        ("GGp", 1.0),
        ("Ta", 1.0),
        ("Tm", 1.0),
        ("Tp", 1.0),
        ("MH", 1.0),
        ("JC", 0.5),
    ]);
    // Full activation within 10 ms.
    run_dynamic(&mut s, 0.002, 0.15, &|t| {
        target.map(|v| v * (t / 0.01).min(1.0))
    });
    let palate = s
        .effect_stats()
        .iter()
        .find(|e| e.name == "contact tongue-palate")
        .unwrap()
        .contact()
        .copied()
        .unwrap();
    eprintln!("fast closure: palate {palate:?}");
    assert!(palate.nodes_in_contact > 0, "the tongue reached the palate");
}

/// Case 5: a 20 N step force on the jaw.
#[test]
fn case5_jaw_step_force() {
    let mut model = Model::default_model(1).unwrap();
    let jaw = model.jaw_com;
    let opts = EffectOptions {
        forces: vec![("jaw".into(), jaw, Vector3::new(0.0, -20.0, 0.0), 0.0)],
        ..Default::default()
    };
    let _ = &mut model;
    let mut s = Simulator::new(model, &opts);
    s.equilibrate(&ZERO, 0.0).unwrap();
    let stat = s.posture();
    let jaw_static = s.jaw_angle_deg();
    // Settle without the force first (the force is on from t = 0; rest is solved at t = −1).
    run_dynamic(&mut s, 0.005, 0.3, &|_| ZERO);
    eprintln!(
        "20 N on the jaw: static opening {jaw_static:.2}°, dynamic end {:.2}°",
        s.jaw_angle_deg()
    );
    assert!(jaw_static > 5.0, "20 N opens the jaw markedly");
    assert!(s.posture().max_distance(&stat) < 0.02);
}

/// Case 8: activation switched 0 → 1 → 0 within 5 ms; the model returns toward rest.
#[test]
fn case8_activation_pulse_within_5ms() {
    let mut s = sim(EffectOptions::default());
    s.equilibrate(&ZERO, 0.0).unwrap();
    let rest = s.posture();
    let pulse = |t: f64| {
        if t <= 0.0025 {
            act(&[("GGp", 1.0), ("JO", 1.0), ("SG", 1.0)]).map(|v| v * t / 0.0025)
        } else if t <= 0.005 {
            act(&[("GGp", 1.0), ("JO", 1.0), ("SG", 1.0)]).map(|v| v * (0.005 - t) / 0.0025)
        } else {
            ZERO
        }
    };
    let end = run_dynamic(&mut s, 0.0005, 0.3, &pulse);
    let d = s.posture().max_distance(&rest);
    eprintln!(
        "pulse: back within {d:.4} cm of rest after 300 ms, kinetic {:.2e} J",
        kinetic(&s, &end)
    );
    assert!(d < 0.01);
}

/// Case 6: the level-3 mesh (15 360 elements) reaches equilibrium under gravity and a pattern,
/// by continuation from levels 1 and 2 (each start prolonged from the coarser equilibrium).
#[test]
fn case6_level3_mesh() {
    let a = act(&[("GGp", 0.2)]);
    let mut s1 = sim(EffectOptions::default());
    s1.equilibrate(&a, 0.0).unwrap();
    let mut s2 = Simulator::new(Model::default_model(2).unwrap(), &EffectOptions::default());
    s2.prolong_from(&s1).unwrap();
    s2.equilibrate(&a, 0.0).unwrap();
    let mut s = Simulator::new(Model::default_model(3).unwrap(), &EffectOptions::default());
    s.prolong_from(&s2).unwrap();
    let st = s.equilibrate(&a, 0.0).unwrap();
    eprintln!(
        "level 3 vs level 2 posture: {:.4} cm",
        s.posture().max_distance(&s2.posture())
    );
    eprintln!(
        "level 3: {} dofs, {} iterations, {:.0} ms",
        s.n_dofs(),
        st.iterations,
        st.wall_ms
    );
    assert!(st.converged && finite(&s.posture()));
    let q = s.q().to_vec();
    s.check(&q, &ZERO, 0.0).unwrap();
}
