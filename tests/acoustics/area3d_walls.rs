//! The lateral wall model of the area function (issue 7): half-widths that vary along the wall
//! (the dental arch) and the epiglottis floor, against closed-form cross-sections.
use glossa::acoustics::area3d::geom::P2;
use glossa::acoustics::area3d::walls::{arch_half_width, DENTAL_ARCH_CM};
use glossa::acoustics::area3d::{Extractor, TongueSurface, Walls};
use glossa::speaker::mesh::HexMesh;

use crate::common;
use common::box_mesh_at as box_mesh;

fn extractor(mesh: &HexMesh, planes: usize) -> Extractor {
    Extractor {
        surface: TongueSurface::new(mesh),
        n_planes: planes,
        roof: None,
    }
}

/// A duct 10 cm long, 2 cm high, whose half-width grows linearly from 1.0 to 2.0 cm along the
/// wall, with a parabolic vault depth d·(z/s)² (s = 1.5 cm): at x the exact area is
/// 2·hw·h − d·2·hw³/(3 s²).
#[test]
fn tapered_vaulted_duct_exact_areas() {
    let empty = HexMesh::default();
    for vault in [0.0, 0.004] {
        let mut w = Walls::straight_duct(0.10, 0.02, 0.015, vault);
        w.vault_scale = 0.015;
        // Wall vertices at x = −1 cm and 11 cm: half-width 1.0 cm at x = −1, 2.2 cm at x = 11.
        w.half_width = vec![0.010, 0.022];
        let hw = |x: f64| 0.010 + 0.012 * (x + 0.01) / 0.12;
        let t = extractor(&empty, 40).extract(&w, &[]).unwrap();
        for p in &t.planes {
            let x = p.plane.o.x;
            let h = hw(x);
            let exact = (2.0 * h * 0.02 - vault * 2.0 * h.powi(3) / (3.0 * 0.015f64.powi(2))) * 1e4;
            let a = p.section.area * 1e4;
            assert!((p.section.half_width - h).abs() < 1e-12, "hw at {x}");
            assert!((a - exact).abs() < 1e-6 * exact, "x {x}: {a} vs {exact}");
        }
    }
}

/// The rounded pharyngeal wall: an elliptic arc that comes forward by r at the lateral walls.
/// A 2 cm × 3 cm duct with r = 0.4 cm loses r·2hw·(1 − π/4) exactly: 6 − 0.2575 cm².
#[test]
fn rounded_wall_duct_exact_area() {
    let empty = HexMesh::default();
    let mut w = Walls::straight_duct(0.10, 0.02, 0.015, 0.0);
    w.rounded = vec![true];
    w.round_depth = 0.004;
    let exact = 6.0 - 0.4 * 3.0 * (1.0 - std::f64::consts::FRAC_PI_4);
    let t = extractor(&empty, 20).extract(&w, &[]).unwrap();
    for p in &t.planes {
        let a = p.section.area * 1e4;
        // The arc's slope is infinite at the lateral wall; 2-point Gauss on 2 mm pieces is
        // then accurate to ~1e-4 relative rather than exact.
        assert!((a - exact).abs() < 1e-3 * exact, "{a} vs {exact}");
    }
    eprintln!(
        "rounded duct: {:.5} cm² (exact {exact:.5})",
        t.planes[5].section.area * 1e4
    );
}

/// A rounded wall deeper than the duct (r = 0.8 cm, height 0.6 cm): laterally the wall passes
/// the floor and leaves no air there (not air below the floor). Reference: the integral of
/// max(0, h − r(1 − √(1 − (z/hw)²))) over z by a 200 000-point midpoint rule.
#[test]
fn rounded_wall_through_the_floor_leaves_no_air() {
    let empty = HexMesh::default();
    let (h, hw, r) = (0.006, 0.015, 0.008);
    let mut w = Walls::straight_duct(0.10, h, hw, 0.0);
    w.rounded = vec![true];
    w.round_depth = r;
    let n = 200_000;
    let dz = 2.0 * hw / n as f64;
    let exact: f64 = (0..n)
        .map(|i| {
            let z = -hw + (i as f64 + 0.5) * dz;
            let t = z / hw;
            (h - r * (1.0 - (1.0 - t * t).sqrt())).max(0.0) * dz
        })
        .sum::<f64>()
        * 1e4;
    let t = extractor(&empty, 20).extract(&w, &[]).unwrap();
    for p in &t.planes {
        let a = p.section.area * 1e4;
        // The chord has a kink where the wall meets the floor, inside a 2 mm Gauss piece:
        // measured 0.22 % low; bound 0.5 %.
        assert!((a - exact).abs() < 5e-3 * exact, "{a} vs {exact}");
    }
    eprintln!(
        "rounded wall through the floor: {:.5} cm² (reference {exact:.5})",
        t.planes[5].section.area * 1e4
    );
}

/// A floor that stops at x = 4 cm and a tongue-like box from 6 cm: between them a plane finds
/// no floor and (without the epiglottis) counts air down to `max_depth`; the epiglottis floor
/// from the floor's end to the nearest tongue point closes that gap, giving the duct's own
/// 2 cm × 3 cm = 6 cm² there.
#[test]
fn epiglottis_closes_the_gap_above_the_larynx() {
    let mut w = Walls::straight_duct(0.10, 0.02, 0.015, 0.0);
    w.floors = vec![vec![P2::new(-0.01, -0.01), P2::new(0.04, -0.01)]];
    // The tongue: a box on the duct's floor line from x = 6 to 9 cm, 0.8 cm high.
    let mesh = box_mesh([0.06, -0.01, -0.02], [0.09, -0.002, 0.02]);
    let plane_at = |t: &glossa::acoustics::area3d::TractAreas, x: f64| {
        t.planes
            .iter()
            .min_by(|a, b| (a.plane.o.x - x).abs().total_cmp(&(b.plane.o.x - x).abs()))
            .unwrap()
            .section
            .area
            * 1e4
    };
    let open = extractor(&mesh, 40).extract(&w, &mesh.nodes).unwrap();
    let gap = plane_at(&open, 0.05);
    // Down to max_depth = 4 cm below the wall: 4 cm × 3 cm.
    assert!((gap - 12.0).abs() < 0.2, "no epiglottis: {gap}");
    w.epiglottis_base = Some(P2::new(0.04, -0.01));
    let closed = extractor(&mesh, 40).extract(&w, &mesh.nodes).unwrap();
    // The bridge runs from (4, −1) cm to the box's nearest point, its corner (6, −1) cm: the
    // duct's floor continues, so the area at x = 5 cm is 2 × 3 = 6 cm² (1 %: the midline starts
    // to climb onto the box 1 cm ahead).
    let a = plane_at(&closed, 0.05);
    eprintln!("gap area without epiglottis {gap:.3} cm², with {a:.3} cm²");
    assert!((a - 6.0).abs() < 0.01 * 6.0, "with epiglottis: {a}");
}

/// The dental arch: narrow at the incisors, widest at the molars, never wider than the
/// speaker's oral half-width, continuous (linear between entries).
#[test]
fn dental_arch_is_narrow_in_front_and_continuous() {
    let max = 0.022;
    assert!((arch_half_width(0.0, max) - 0.012).abs() < 1e-12);
    assert!((arch_half_width(-0.043, max) - 0.020).abs() < 1e-12);
    assert!((arch_half_width(-0.0215, max) - 0.01575).abs() < 1e-12);
    assert!(arch_half_width(-0.043, 0.015) <= 0.015);
    let mut prev = arch_half_width(0.01, max);
    for i in 0..=700 {
        let x = -0.0001 * i as f64;
        let h = arch_half_width(x, max);
        assert!((h - prev).abs() < 1e-4, "jump at {x}");
        prev = h;
    }
    assert!(DENTAL_ARCH_CM.windows(2).all(|w| w[1].0 < w[0].0));
}
