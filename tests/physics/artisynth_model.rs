//! The real ArtiSynth tongue (946 nodes, 740 hexes) as a simulated model, read from
//! `../shared/reference/artisynth-tongue/` (never copied). Each test prints a skip notice and
//! returns when the folder is absent.
use glossa::model::Model;
use glossa::muscle::units::{unit_index, N_UNITS};
use glossa::sim::Simulator;
use glossa::solve::dynamic::Integrator;
use glossa::speaker::anatomy::Speaker;
use glossa::speaker::import::model::artisynth_model;
use glossa::system::build::EffectOptions;
use nalgebra::Vector3;

use crate::common;
use common::artisynth_dir as ref_dir;

fn model() -> Option<Model> {
    Some(artisynth_model(&ref_dir()?, &Speaker::default_speaker()).expect("model builds"))
}

fn act(unit: &str, a: f64) -> [f64; N_UNITS] {
    let mut v = [0.0; N_UNITS];
    v[unit_index(unit).unwrap()] = a;
    v
}

/// Smallest det F over all Gauss points of the tongue, at the simulator's configuration.
fn min_det(sim: &Simulator) -> (usize, f64) {
    let x = sim.positions();
    let mut worst = (0, f64::INFINITY);
    for (e, el) in sim.model().elements.iter().enumerate() {
        let xe: [Vector3<f64>; 8] = std::array::from_fn(|a| x[el.nodes[a]]);
        for g in 0..8 {
            let d = el.deformation_gradient(&xe, g).determinant();
            // NaN counts as worst: a NaN det must surface as a failure, not be skipped.
            if d.is_nan() || d < worst.1 {
                worst = (e, d);
            }
        }
    }
    worst
}

fn mean_tongue_x_cm(sim: &Simulator) -> f64 {
    let x = sim.positions();
    sim.model().posture_points[..11]
        .iter()
        .map(|&p| x[p].x * 100.0)
        .sum::<f64>()
        / 11.0
}

#[test]
fn artisynth_model_builds() {
    let Some(m) = model() else { return };
    assert_eq!(m.elements.len(), 740);
    assert_eq!(m.n_nodes, 946);
    let vol = m.tongue_volume * 1e6;
    assert!((vol - 102.0).abs() < 1.02, "volume {vol:.2} cm3");
    assert!(m.lattice.is_none());
    let distinct: std::collections::BTreeSet<_> = m.posture_points.iter().collect();
    assert_eq!(distinct.len(), 12, "posture points distinct");
    let with: Vec<_> = (0..N_UNITS)
        .filter(|&u| !m.units[u].is_empty())
        .map(|u| glossa::muscle::units::UNIT_NAMES[u])
        .collect();
    let x = &m.points.rest;
    eprintln!(
        "volume {vol:.2} cm3, {} points, {} dofs, units with fibres {with:?}",
        m.points.len(),
        m.points.layout.n_dofs
    );
    eprintln!(
        "hinge {:.2?} cm, jaw com {:.2?}, hyoid {:.2?}, incisor {:.2?}",
        m.points.hinge.centre * 100.0,
        x[m.jaw_com] * 100.0,
        x[m.hyoid_com] * 100.0,
        x[m.posture_points[11]] * 100.0
    );
    for &p in &m.posture_points[..11] {
        eprintln!(
            "posture node {p}: ({:.2}, {:.2}) cm",
            x[p].x * 100.0,
            x[p].y * 100.0
        );
    }
    assert_eq!(with.len(), 18, "every unit has fibres: {with:?}");
}

#[test]
fn artisynth_rest_under_gravity() {
    let Some(m) = model() else { return };
    let mut sim = Simulator::new(m, &EffectOptions::default());
    let st = sim
        .equilibrate(&[0.0; N_UNITS], 0.0)
        .expect("rest converges");
    assert!(st.converged && sim.is_finite());
    let (e, d) = min_det(&sim);
    eprintln!(
        "rest: {} iterations, residual {:.2e}, {:.1} ms, sag of posture mean {:.3} cm, min det F {d:.3} (element {e})",
        st.iterations,
        st.residual,
        st.wall_ms,
        {
            let x = sim.positions();
            sim.model().posture_points[..11]
                .iter()
                .map(|&p| (x[p].y - sim.model().points.rest[p].y) * 100.0)
                .sum::<f64>()
                / 11.0
        }
    );
    assert!(d > 0.0, "min det F {d} at element {e}");
}

#[test]
fn artisynth_ggp_advances_tongue() {
    let Some(m) = model() else { return };
    let mut sim = Simulator::new(m, &EffectOptions::default());
    sim.equilibrate(&[0.0; N_UNITS], 0.0).expect("rest");
    let x0 = mean_tongue_x_cm(&sim);
    let st = sim.equilibrate(&act("GGp", 0.2), 0.0).expect("GGp 0.2");
    let x1 = mean_tongue_x_cm(&sim);
    eprintln!(
        "GGp 0.2: {} iterations, {:.1} ms, mean posture x {x0:.3} -> {x1:.3} cm",
        st.iterations, st.wall_ms
    );
    assert!(sim.is_finite());
    assert!(x1 > x0, "GGp moves the tongue anterior: {x0} -> {x1}");
}

/// Issue 3, case 7: gravity and strong GGp on the mesh with near-inverted elements beside the
/// two wedge voids. Either outcome is acceptable; silent garbage (NaN, inverted element) is not.
#[test]
fn artisynth_hard_case_strong_ggp() {
    let Some(m) = model() else { return };
    let mut sim = Simulator::new(m, &EffectOptions::default());
    match sim.equilibrate(&act("GGp", 0.8), 0.0) {
        Ok(st) => {
            let (e, d) = min_det(&sim);
            eprintln!(
                "hard case: CONVERGED in {} iterations ({:.1} ms, {} line-search cuts, {} shifts), min det F {d:.4} at element {e}, mean posture x {:.3} cm",
                st.iterations, st.wall_ms, st.line_search_cuts, st.shifts, mean_tongue_x_cm(&sim)
            );
            assert!(sim.is_finite(), "no NaN");
            assert!(
                d > 0.0 && !d.is_nan(),
                "no inverted element (min det {d} at {e})"
            );
        }
        Err(err) => {
            let msg = err.to_string();
            eprintln!("hard case: FAILED cleanly: {msg}");
            assert!(
                msg.contains("element"),
                "failure must name the element: {msg}"
            );
        }
    }
}

/// Static equilibrium and 200 ms of dynamic settling agree on the imported mesh too.
#[test]
fn artisynth_static_matches_dynamic() {
    let Some(m) = model() else { return };
    let mut sim = Simulator::new(m, &EffectOptions::default());
    sim.step_options_mut().integrator = Integrator::Trapezoidal;
    sim.equilibrate(&[0.0; N_UNITS], 0.0).expect("rest");
    let rest = sim.q().to_vec();
    let a = act("GGp", 0.2);
    sim.equilibrate(&a, 0.0).expect("static GGp 0.2");
    let xs = sim.positions();
    sim.set_q(&rest);
    let mut st = sim.start_dynamic(&a, 0.0).expect("start");
    for _ in 0..40 {
        sim.step(&mut st, &a, 0.005).expect("step");
    }
    let xd = sim.positions();
    let d: Vec<f64> = sim
        .model()
        .posture_points
        .iter()
        .map(|&p| (xs[p] - xd[p]).norm() * 100.0)
        .collect();
    let max = d.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "static vs dynamic (200 ms, dt 5 ms, trapezoidal): per point cm {d:.4?}, max {max:.4}"
    );
    assert!(
        max < 0.02,
        "static and dynamic differ by {max:.4} cm (per point {d:.4?})"
    );
}

/// Prints `bench_artisynth`'s JSON (static solve times, dynamic step times or the step failure).
#[test]
fn artisynth_bench_runs() {
    let Some(d) = ref_dir() else { return };
    let v = glossa::cli::bench::bench_artisynth(&d).expect("bench runs");
    eprintln!("bench_artisynth: {v}");
    assert!(v["static_equilibrium_ms"]["median"].as_f64().unwrap() > 0.0);
}
