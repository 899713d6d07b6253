//! The assembled tangent is the exact derivative of the generalized forces, K = −∂Q/∂q, for the
//! full tongue system (tissue, u–P, muscles, gravity, hinge, hyoid, contact with fixed and
//! jaw-carried walls), checked by central finite differences along random directions.
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::assembly::sym_upper_matvec;
use glossa::system::build::{ContactPair, EffectOptions};

use crate::common;
use common::act;

#[test]
fn tangent_matches_finite_differences_with_contact() {
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &opts);
    // A pressed state: tongue forward against the jaw and up against the palate.
    let a = act(&[("GGp", 0.9), ("MH", 0.5), ("JC", 0.6)]);
    s.equilibrate(&a, 0.0).unwrap();
    let in_contact: usize = s
        .effect_stats()
        .iter()
        .filter_map(|e| e.contact())
        .map(|c| c.nodes_in_contact)
        .sum();
    assert!(
        in_contact > 5,
        "the test state must have contacts ({in_contact})"
    );
    check_tangent(&mut s, &a);
}

/// The same on the soft velum (its stiffness blends along x behind the posterior nasal spine):
/// at a velar closure, tangent and forces are the exact derivatives of the energy.
#[test]
fn tangent_and_forces_match_finite_differences_on_the_soft_velum() {
    let mut sp = glossa::speaker::anatomy::Speaker::default_speaker();
    sp.contact.velum.as_mut().unwrap().layer = glossa::speaker::anatomy::VelumLayer::Soft;
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    let mut s = Simulator::new(Model::build(sp, 1).unwrap(), &opts);
    let a = glossa::muscle::units::parse_activations("SG=0.7,Tm=0.7,Tp=0.7,MH=0.7,HG=0.5").unwrap();
    s.equilibrate(&a, 0.0).unwrap();
    let palate = s
        .effect_stats()
        .iter()
        .find(|e| e.name.contains("palate"))
        .and_then(|e| e.contact().copied())
        .unwrap();
    let pressed = palate.max_penetration_mm;
    assert!(
        pressed > 0.5,
        "the dorsum must press into the velum ({pressed} mm)"
    );
    // Forces are −∂E/∂q: central differences of the energy along random directions.
    let q0 = s.q().to_vec();
    let sys = &mut s;
    let mut ev = sys.new_eval();
    sys.evaluate(&q0, &a, 0.0, false, &mut ev).unwrap();
    let h = 1e-7;
    for trial in 0..3 {
        let v: Vec<f64> = (0..q0.len())
            .map(|i| (((i * 7919 + trial * 104729) % 1000) as f64 / 1000.0) - 0.5)
            .collect();
        let energy = |sys: &mut Simulator, sign: f64| {
            let q: Vec<f64> = q0.iter().zip(&v).map(|(q, d)| q + sign * h * d).collect();
            let mut e = sys.new_eval();
            sys.evaluate(&q, &a, 0.0, false, &mut e).unwrap();
            e.energy
        };
        let fd = (energy(sys, 1.0) - energy(sys, -1.0)) / (2.0 * h);
        let fv: f64 = ev.force.iter().zip(&v).map(|(f, d)| f * d).sum();
        assert!(
            (fd + fv).abs() < 1e-5 * fv.abs().max(1e-3),
            "trial {trial}: dE {fd} vs −F·v {}",
            -fv
        );
    }
    check_tangent(&mut s, &a);
}

/// K v against central differences of the forces along random directions.
fn check_tangent(s: &mut Simulator, a: &[f64; 18]) {
    let a = *a;
    let q0 = s.q().to_vec();
    let n = q0.len();
    let sys = s;
    let mut ev = sys.new_eval();
    sys.evaluate(&q0, &a, 0.0, true, &mut ev).unwrap();
    let k: Vec<f64> = ev.kf.iter().zip(&ev.ko).map(|(x, y)| x + y).collect();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for trial in 0..4 {
        let mut v: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        let mut kv = vec![0.0; n];
        let p = sys.system().pattern();
        sym_upper_matvec(n, p.col_ptr(), p.row_idx(), &k, &v, &mut kv);
        let h = 1e-8;
        let qp: Vec<f64> = q0.iter().zip(&v).map(|(q, d)| q + h * d).collect();
        let qm: Vec<f64> = q0.iter().zip(&v).map(|(q, d)| q - h * d).collect();
        let mut ep = sys.new_eval();
        let mut em = sys.new_eval();
        sys.evaluate(&qp, &a, 0.0, false, &mut ep).unwrap();
        sys.evaluate(&qm, &a, 0.0, false, &mut em).unwrap();
        let fd: Vec<f64> = (0..n)
            .map(|i| -(ep.force[i] - em.force[i]) / (2.0 * h))
            .collect();
        let err = fd
            .iter()
            .zip(&kv)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let scale = kv.iter().map(|x| x * x).sum::<f64>().sqrt();
        eprintln!("trial {trial}: |K v − FD| / |K v| = {:.2e}", err / scale);
        assert!(
            err < 1e-4 * scale,
            "trial {trial}: tangent error {:.3e} relative",
            err / scale
        );
    }
}

/// The default static solver reuses a factorised tangent while Newton contracts (modified
/// Newton); it must land on the equilibrium of exact Newton (a fresh tangent every iteration,
/// tight tolerance) to 1e-6 cm at every node, for single units, mixtures and a strong pattern,
/// each from the previous pattern's equilibrium and from rest.
#[test]
fn reused_factorisation_reaches_the_exact_newton_equilibrium() {
    let patterns = [
        act(&[("GGp", 0.2)]),
        act(&[("JO", 0.2)]),
        act(&[("SG", 0.2), ("SLa", 0.1)]),
        act(&[("GGp", 0.6), ("HG", 0.3), ("Tm", 0.5), ("MH", 0.4)]),
    ];
    let mut fast = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    let mut exact = common::exact_newton_sim(&EffectOptions::default());
    for (k, a) in patterns.iter().enumerate() {
        for from_rest in [false, true] {
            if from_rest {
                fast.reset_to_rest();
            }
            exact.reset_to_rest();
            let st = fast.equilibrate(a, 0.0).unwrap();
            exact.equilibrate(a, 0.0).unwrap();
            let worst_cm = fast
                .positions()
                .iter()
                .zip(exact.positions())
                .map(|(x, y)| (x - y).norm() * 100.0)
                .fold(0.0f64, f64::max);
            eprintln!(
                "pattern {k} (from rest: {from_rest}): {} iterations, {} factorisations, largest node distance {worst_cm:.2e} cm",
                st.iterations, st.factorizations
            );
            assert!(st.converged && st.residual < 1e-7);
            assert!(
                worst_cm < 1e-6,
                "pattern {k}: {worst_cm:.3e} cm from exact Newton"
            );
        }
    }
}
