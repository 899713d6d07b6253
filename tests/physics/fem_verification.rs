//! FEM verification against closed forms: patch test, uniaxial stretch, cantilever, and the
//! corotated law's rotation invariance and small-strain limit.
use glossa::fem::corotated::CorotatedLinear;
use glossa::fem::material::{IsochoricI1, LinearDeviatoric, Material, Volumetric};
use glossa::muscle::units::N_UNITS;
use glossa::solve::statics::{NewtonOptions, StaticSolver};
use glossa::system::rig::{box_mesh, Rig};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

const ZERO: [f64; N_UNITS] = [0.0; N_UNITS];

fn on_boundary(x: &Vector3<f64>, l: [f64; 3]) -> bool {
    (0..3).any(|c| x[c].abs() < 1e-12 || (x[c] - l[c]).abs() < 1e-12)
}

/// Prescribe x = F X on the boundary of a distorted mesh: every interior node must land on F X
/// and every element must carry the same stress (the patch test).
#[test]
fn patch_test_homogeneous_deformation_is_exact() {
    let l = [1.0, 1.0, 1.0];
    let mesh = box_mesh(l, [3, 3, 3], 0.25);
    let f = Matrix3::new(1.08, 0.03, 0.0, -0.02, 0.95, 0.04, 0.01, 0.0, 1.02);
    for mixed in [true, false] {
        let mut rig = Rig::new(&mesh, |_, x| on_boundary(x, l)).unwrap();
        for (p, x) in mesh.nodes.iter().enumerate() {
            if on_boundary(x, l) {
                rig.points.rest[p] = f * x;
            }
        }
        let mat: Arc<dyn Material> = Arc::new(IsochoricI1::NeoHookean { mu: 1000.0 });
        let vol = Volumetric::from_poisson(1000.0, 0.45);
        let mut sys = rig.system(mat, Some((vol, mixed)), &[]);
        let mut q = sys.points().rest_q();
        let mut solver = StaticSolver::new(&sys);
        let st = solver
            .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
            .unwrap();
        assert!(st.converged);
        let x = sys.positions(&q);
        let mut worst: f64 = 0.0;
        for (p, x0) in mesh.nodes.iter().enumerate() {
            worst = worst.max((x[p] - f * x0).norm());
        }
        assert!(
            worst < 1e-9,
            "patch test (mixed = {mixed}): interior nodes off F·X by {worst:.2e} m"
        );
    }
}

/// Compressible split neo-Hookean, F = diag(λ, μ, μ): P11 in closed form with μ chosen so P22 = 0.
fn uniaxial_closed_form(lambda: f64, mu_shear: f64, kappa: f64) -> (f64, f64) {
    let p = |lat: f64| -> (f64, f64) {
        let j = lambda * lat * lat;
        let i1 = lambda * lambda + 2.0 * lat * lat;
        let a = j.powf(-2.0 / 3.0);
        let p11 = mu_shear * a * (lambda - i1 / (3.0 * lambda)) + kappa * (j - 1.0) * j / lambda;
        let p22 = mu_shear * a * (lat - i1 / (3.0 * lat)) + kappa * (j - 1.0) * j / lat;
        (p11, p22)
    };
    // Bisection on the lateral stretch for P22 = 0.
    let (mut lo, mut hi) = (0.5, 1.2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if p(mid).1 > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let lat = 0.5 * (lo + hi);
    (p(lat).0, lat)
}

/// A cube stretched to λ = 1.3 with the closed-form lateral contraction: the reaction on the
/// loaded face equals P11·A0 and the lateral faces carry no net force.
#[test]
fn uniaxial_stretch_matches_closed_form() {
    let l = [1.0, 1.0, 1.0];
    let (mu, nu) = (2000.0, 0.45);
    let vol = Volumetric::from_poisson(mu, nu);
    let lambda = 1.3;
    let (p11, lat) = uniaxial_closed_form(lambda, mu, vol.kappa);
    let mesh = box_mesh(l, [2, 2, 2], 0.0);
    let fmat = Matrix3::from_diagonal(&Vector3::new(lambda, lat, lat));
    let mut rig = Rig::new(&mesh, |_, x| on_boundary(x, l)).unwrap();
    for (p, x) in mesh.nodes.iter().enumerate() {
        if on_boundary(x, l) {
            rig.points.rest[p] = fmat * x;
        }
    }
    let mat: Arc<dyn Material> = Arc::new(IsochoricI1::NeoHookean { mu });
    let mut sys = rig.system(mat, Some((vol, true)), &[]);
    let mut q = sys.points().rest_q();
    StaticSolver::new(&sys)
        .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
        .unwrap();
    let mut ev = sys.new_eval();
    sys.evaluate(&q, &ZERO, 0.0, false, &mut ev).unwrap();
    let f = sys.point_forces();
    // Internal force on the x = L face nodes is −(reaction); the support pulls with +P11·A0.
    let pull: f64 = mesh
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, x)| (x.x - 1.0).abs() < 1e-12)
        .map(|(p, _)| -f[p].x)
        .sum();
    let side: f64 = mesh
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, x)| (x.y - 1.0).abs() < 1e-12 && x.x > 1e-12 && x.x < 1.0 - 1e-12)
        .map(|(p, _)| f[p].y)
        .sum();
    let rel = (pull - p11).abs() / p11;
    eprintln!("uniaxial λ = {lambda}: lateral stretch {lat:.5}, P11 closed form {p11:.3} Pa, FEM {pull:.3} N on 1 m²");
    assert!(rel < 1e-8, "reaction {pull} vs closed form {p11}");
    assert!(side.abs() < 1e-6 * p11, "lateral face carries {side}");
}

/// Tip-loaded cantilever, small deflection: Timoshenko beam theory δ = PL³/(3EI) + PL/(κGA).
/// Fully integrated hex8 is stiff in bending; the error must shrink with refinement and be small
/// on the finer mesh.
#[test]
fn cantilever_tip_deflection_matches_beam_theory() {
    let (len, h): (f64, f64) = (10.0, 1.0);
    let (e_mod, nu) = (1.0e6, 0.3);
    let mu = e_mod / (2.0 * (1.0 + nu));
    let p_total = 1.0; // N: δ/L ≈ 4e-4, well inside small deflection
    let inertia = h * h.powi(3) / 12.0;
    let area = h * h;
    let beam =
        p_total * len.powi(3) / (3.0 * e_mod * inertia) + p_total * len / (5.0 / 6.0 * mu * area);
    let mut errors = Vec::new();
    for n in [[10, 2, 2], [20, 4, 4], [40, 8, 8]] {
        let l = [len, h, h];
        let mesh = box_mesh(l, n, 0.0);
        let rig = Rig::new(&mesh, |_, x| x.x.abs() < 1e-12).unwrap();
        // Consistent nodal loads on the tip face (bilinear face: weights 1, 1/2, 1/4).
        let tip: Vec<usize> = (0..mesh.nodes.len())
            .filter(|&p| (mesh.nodes[p].x - len).abs() < 1e-12)
            .collect();
        let weight = |x: &Vector3<f64>| {
            let edge = |v: f64| {
                if v.abs() < 1e-12 || (v - h).abs() < 1e-12 {
                    0.5
                } else {
                    1.0
                }
            };
            edge(x.y) * edge(x.z)
        };
        let wsum: f64 = tip.iter().map(|&p| weight(&mesh.nodes[p])).sum();
        let loads: Vec<(usize, Vector3<f64>)> = tip
            .iter()
            .map(|&p| {
                (
                    p,
                    Vector3::new(0.0, -p_total * weight(&mesh.nodes[p]) / wsum, 0.0),
                )
            })
            .collect();
        let mat: Arc<dyn Material> = Arc::new(IsochoricI1::NeoHookean { mu });
        let mut sys = rig.system(mat, Some((Volumetric::from_poisson(mu, nu), true)), &loads);
        let mut q = sys.points().rest_q();
        StaticSolver::new(&sys)
            .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
            .unwrap();
        let x = sys.positions(&q);
        let defl: f64 =
            tip.iter().map(|&p| mesh.nodes[p].y - x[p].y).sum::<f64>() / tip.len() as f64;
        let err = (defl - beam).abs() / beam;
        eprintln!(
            "cantilever {n:?}: FEM {defl:.4e} m, beam theory {beam:.4e} m, error {:.1}%",
            err * 100.0
        );
        errors.push(err);
    }
    assert!(
        errors[1] < errors[0] && errors[2] < errors[1],
        "refinement must reduce the error: {errors:?}"
    );
    // Richardson extrapolation of the two finest meshes with the observed order.
    let order = (errors[1] / errors[2]).log2();
    eprintln!("observed order of convergence {order:.2}");
    assert!(order > 1.0, "bending error converges at order {order:.2}");
    assert!(
        errors[2] < 0.04,
        "finest mesh within 4% of beam theory: {errors:?}"
    );
}

/// A rigid rotation (60° about (1, 1, 1)) plus a translation of a distorted block: the corotated
/// and neo-Hookean laws see no strain, so every node force vanishes; the small-strain linear law
/// does not (it reads the rotation as strain), which is why it is only a comparison law.
#[test]
fn corotated_rigid_rotation_is_stress_free() {
    let l = [1.0, 1.0, 1.0];
    let mesh = box_mesh(l, [2, 2, 2], 0.2);
    let mu = 1000.0;
    let rot = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 1.0)),
        std::f64::consts::FRAC_PI_3,
    );
    let shift = Vector3::new(0.3, -0.2, 0.1);
    let laws: [(&str, Arc<dyn Material>); 3] = [
        ("corotated", Arc::new(CorotatedLinear { mu })),
        ("neo-hookean", Arc::new(IsochoricI1::NeoHookean { mu })),
        ("linear", Arc::new(LinearDeviatoric { mu })),
    ];
    for (name, mat) in laws {
        let rig = Rig::new(&mesh, |_, _| false).unwrap();
        let mut sys = rig.system(mat, None, &[]);
        let mut q = sys.points().rest_q();
        for (p, x) in mesh.nodes.iter().enumerate() {
            let d = rig.dof_of[p].unwrap();
            let y = rot * x + shift;
            q[d..d + 3].copy_from_slice(y.as_slice());
        }
        let mut ev = sys.new_eval();
        sys.evaluate(&q, &ZERO, 0.0, false, &mut ev).unwrap();
        // Forces relative to μ·(element face area): the scale of a unit strain.
        let scale = mu * 0.25;
        let worst = ev.force.iter().fold(0.0f64, |m, f| m.max(f.abs())) / scale;
        eprintln!(
            "rigid rotation, {name}: largest node force {worst:.2e} μA, energy {:.2e} J",
            ev.energy
        );
        if name == "linear" {
            assert!(
                worst > 0.05,
                "linear law should resist a rigid rotation: {worst}"
            );
        } else {
            assert!(worst < 1e-10, "{name}: rigid rotation gives force {worst}");
            assert!(ev.energy.abs() < 1e-10 * mu, "{name}: energy {}", ev.energy);
        }
    }
}

/// Small deflection (δ/L ≈ 4e-4): corotated, linear and neo-Hookean tips agree to O(strain²)
/// (measured 6e-8 and 3e-10 relative; asserted below 1e-5);
/// the Newton solves also exercise the corotated tangent inside the assembled system.
#[test]
fn corotated_small_strain_agrees_with_linear_and_neo_hookean() {
    let (len, h): (f64, f64) = (10.0, 1.0);
    let (e_mod, nu) = (1.0e6, 0.3);
    let mu = e_mod / (2.0 * (1.0 + nu));
    let mesh = box_mesh([len, h, h], [10, 2, 2], 0.0);
    let tip: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&p| (mesh.nodes[p].x - len).abs() < 1e-12)
        .collect();
    let loads: Vec<(usize, Vector3<f64>)> = tip
        .iter()
        .map(|&p| (p, Vector3::new(0.0, -1.0 / tip.len() as f64, 0.0)))
        .collect();
    let laws: [(&str, Arc<dyn Material>); 3] = [
        ("corotated", Arc::new(CorotatedLinear { mu })),
        ("linear", Arc::new(LinearDeviatoric { mu })),
        ("neo-hookean", Arc::new(IsochoricI1::NeoHookean { mu })),
    ];
    let mut tips = Vec::new();
    for (name, mat) in laws {
        let rig = Rig::new(&mesh, |_, x| x.x.abs() < 1e-12).unwrap();
        let mut sys = rig.system(mat, Some((Volumetric::from_poisson(mu, nu), true)), &loads);
        let mut q = sys.points().rest_q();
        let st = StaticSolver::new(&sys)
            .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
            .unwrap();
        let x = sys.positions(&q);
        let defl: f64 =
            tip.iter().map(|&p| mesh.nodes[p].y - x[p].y).sum::<f64>() / tip.len() as f64;
        eprintln!(
            "small deflection, {name}: tip {defl:.6e} m, {} Newton iterations",
            st.iterations
        );
        assert!(
            st.iterations <= 6,
            "{name}: {} Newton iterations",
            st.iterations
        );
        tips.push(defl);
    }
    for (k, other) in ["linear", "neo-hookean"].iter().enumerate() {
        let rel = (tips[0] - tips[k + 1]).abs() / tips[k + 1];
        eprintln!("corotated vs {other}: relative difference {rel:.2e}");
        assert!(rel < 1e-5, "corotated vs {other}: {rel:.2e}");
    }
}
