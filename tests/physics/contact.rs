//! Unilateral contact: a block pressed on a plane, release without adhesion, separation, and the
//! tongue pressed into the palate (saturation, thesis §1.3).
use glossa::contact::effect::{Carrier, ContactEffect};
use glossa::contact::surface::ContactSurface;
use glossa::effect::Effect;
use glossa::fem::incompressibility::MeanDilatationEffect;
use glossa::fem::material::{IsochoricI1, Volumetric};
use glossa::fem::tissue::TissueEffect;
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::sim::Simulator;
use glossa::solve::statics::{NewtonOptions, StaticSolver};
use glossa::system::build::{ContactPair, EffectOptions};
use glossa::system::rig::{box_mesh, Rig};
use glossa::system::System;
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

use crate::common;
use common::act;

const ZERO: [f64; N_UNITS] = [0.0; N_UNITS];

/// A 2 × 1 × 2 cm block on the floor y = 0; its top face is held at `top_dy` (m) from rest.
fn block(top_dy: f64) -> (System, Vec<usize>, Vec<usize>, Vec<f64>) {
    let l = [0.02, 0.01, 0.02];
    let mesh = box_mesh(l, [4, 2, 4], 0.0);
    let top = |x: &Vector3<f64>| (x.y - l[1]).abs() < 1e-12;
    let mut rig = Rig::new(&mesh, |_, x| top(x)).unwrap();
    let top_nodes: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&p| top(&mesh.nodes[p]))
        .collect();
    for &p in &top_nodes {
        rig.points.rest[p].y += top_dy;
    }
    let bottom: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&p| mesh.nodes[p].y.abs() < 1e-12)
        .collect();
    let mu = 3000.0;
    let floor = ContactSurface::new(
        vec![
            Vector2::new(-1.0, 0.0),
            Vector2::new(-1.0, -1.0),
            Vector2::new(1.0, -1.0),
            Vector2::new(1.0, 0.0),
        ],
        1.0,
        0.0,
    );
    let effects: Vec<Box<dyn Effect>> = vec![
        Box::new(TissueEffect::new(
            rig.elements.clone(),
            Arc::new(IsochoricI1::NeoHookean { mu }),
            None,
        )),
        Box::new(MeanDilatationEffect::new(
            rig.elements.clone(),
            Volumetric::from_poisson(mu, 0.45),
        )),
        Box::new(ContactEffect::new(
            "floor",
            bottom.clone(),
            floor,
            Carrier::Fixed,
            2e4,
        )),
    ];
    let sys = System::new(rig.points.clone(), effects, &[], 0.0, 0.0);
    let mut q = sys.points().rest_q();
    // Start the free nodes where the held face puts them (a uniform guess), inside the half-space.
    for (p, x) in mesh.nodes.iter().enumerate() {
        if let Some(d) = rig.dof_of[p] {
            q[d + 1] = x.y * (l[1] + top_dy) / l[1];
        }
    }
    (sys, top_nodes, bottom, q)
}

fn contact_readout(sys: &System) -> (f64, f64, usize) {
    let r = sys
        .effect_stats()
        .iter()
        .find(|s| s.name == "contact floor")
        .unwrap()
        .contact()
        .copied()
        .unwrap();
    (r.force_n[1], r.max_penetration_mm, r.nodes_in_contact)
}

#[test]
fn block_pressed_on_plane_reaction_equals_load() {
    let (mut sys, top, _, mut q) = block(-0.002);
    let st = StaticSolver::new(&sys)
        .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
        .unwrap();
    assert!(st.converged);
    let mut ev = sys.new_eval();
    sys.evaluate(&q, &ZERO, 0.0, false, &mut ev).unwrap();
    let load: f64 = top.iter().map(|&p| sys.point_forces()[p].y).sum();
    let (reaction, pen_mm, n) = contact_readout(&sys);
    eprintln!("block: load {load:.5} N, contact reaction {reaction:.5} N on {n} nodes, penetration {pen_mm:.4} mm");
    assert!(load > 0.1, "the block is compressed");
    assert!(
        (reaction - load).abs() < 1e-6 * load,
        "reaction {reaction} vs load {load}"
    );
    assert!(pen_mm < 0.1, "penetration {pen_mm} mm");
    assert!(n > 0);
}

#[test]
fn release_and_separation_leave_no_force() {
    // Lifted 1 mm: the block hangs from its top; the floor must not hold it (no adhesion).
    for dy in [0.001, 0.0] {
        let (mut sys, _, bottom, mut q) = block(dy);
        StaticSolver::new(&sys)
            .solve(&mut sys, &mut q, &ZERO, 0.0, &NewtonOptions::default())
            .unwrap();
        let mut ev = sys.new_eval();
        sys.evaluate(&q, &ZERO, 0.0, false, &mut ev).unwrap();
        let (force, pen, n) = contact_readout(&sys);
        assert_eq!(force, 0.0, "dy = {dy}: no contact force when not pressed");
        assert_eq!((pen, n), (0.0, 0));
        let x = sys.positions(&q);
        assert!(bottom.iter().all(|&p| x[p].y >= -1e-12));
    }
}

/// An /i/-like closure (strong GGp with the transverse units, MH and JC) pressed into the palate:
/// converges, penetration stays under 0.1 mm, and more GGp barely moves the contact region
/// (the saturation effect, thesis §1.3), unlike the same change without contact.
#[test]
fn tongue_closure_against_palate_saturates() {
    let pattern = common::closure_pattern;
    let mut moved = Vec::new();
    for contact in [true, false] {
        let opts = common::effects_with_contact(contact);
        let mut s = Simulator::new(Model::default_model(1).unwrap(), &opts);
        let mut postures = Vec::new();
        for g in [0.7, 1.0] {
            s.reset_to_rest();
            let st = s
                .equilibrate(&pattern(g), 0.0)
                .unwrap_or_else(|e| panic!("contact {contact}, GGp {g}: {e}"));
            assert!(st.converged);
            postures.push(s.posture());
            if contact {
                let palate = s
                    .effect_stats()
                    .iter()
                    .find(|e| e.name == "contact tongue-palate")
                    .unwrap()
                    .contact()
                    .copied()
                    .unwrap();
                assert!(palate.nodes_in_contact > 0, "the dorsum reaches the palate");
                for c in s.effect_stats().iter().filter_map(|e| e.contact()) {
                    assert!(c.max_penetration_mm < 0.1);
                }
            }
        }
        // Movement of the blade/dorsum points T3–T5 from GGp 0.7 to 1.0.
        let d: f64 = (2..=4)
            .map(|i| {
                ((postures[1].0[i][0] - postures[0].0[i][0]).powi(2)
                    + (postures[1].0[i][1] - postures[0].0[i][1]).powi(2))
                .sqrt()
            })
            .sum::<f64>()
            / 3.0;
        moved.push(d);
    }
    eprintln!(
        "T3–T5 move {:.4} cm with contact, {:.4} cm without",
        moved[0], moved[1]
    );
    assert!(moved[0] < 0.5 * moved[1], "saturation: {moved:?}");
}

#[test]
fn no_contact_effect_means_no_queries_and_none_built() {
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    s.equilibrate(&act(&[("GGp", 0.3)]), 0.0).unwrap();
    assert!(s
        .effect_stats()
        .iter()
        .all(|e| !e.name.starts_with("contact") && e.queries == 0));
    let opts = EffectOptions {
        contact: vec![ContactPair::TonguePalate],
        ..Default::default()
    };
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &opts);
    s.equilibrate(&act(&[("GGp", 0.3)]), 0.0).unwrap();
    let c: Vec<_> = s
        .effect_stats()
        .iter()
        .filter(|e| e.name.starts_with("contact"))
        .collect();
    assert_eq!(c.len(), 1);
    assert!(c[0].queries > 0);
}
