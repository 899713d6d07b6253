//! Area function of the 3D model (issue 7, thesis §2.5.2): exact areas of synthetic ducts and
//! box obstacles, and the default model at rest and with GGp.
use glossa::acoustics::area3d::geom::P2;
use glossa::acoustics::area3d::neutral_lips;
use glossa::acoustics::area3d::{
    cross_section, Extractor, Plane, Scratch, TongueSurface, Walls, N_PLANES,
};
use glossa::acoustics::{formants, LipTable, TractOptions};
use glossa::contact::surface::ContactSurface;
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::sim::Simulator;
use glossa::speaker::mesh::HexMesh;
use glossa::system::build::ContactPair;
use glossa::system::build::EffectOptions;
use nalgebra::{Vector2, Vector3};

use crate::common;
use common::act;
use common::box_mesh_at as box_mesh;

fn extractor(mesh: &HexMesh, planes: usize) -> Extractor {
    Extractor {
        surface: TongueSurface::new(mesh),
        n_planes: planes,
        roof: None,
    }
}

/// Straight duct 10 cm × 2 cm high × 3 cm wide, walls only: every section 6 cm²; with a
/// parabolic palatal vault of depth d the exact area is 6 − d·(2·1.5)/3.
#[test]
fn straight_duct_exact_areas() {
    let empty = HexMesh::default();
    for (vault, exact) in [(0.0, 6.0), (0.005, 5.5)] {
        let w = Walls::straight_duct(0.10, 0.02, 0.015, vault);
        let t = extractor(&empty, 40).extract(&w, &[]).unwrap();
        assert!((t.length_cm() - 10.0).abs() < 1e-9, "{}", t.length_cm());
        for (l, a) in t.sections_cm() {
            assert!((l - 0.25).abs() < 1e-9);
            assert!((a - exact).abs() < 0.01 * exact, "area {a} vs {exact}");
        }
    }
}

/// A flat tongue face whose corners touch a vaulted roof stands off it by the sagitta; when
/// the roof solid is known, the face counts as contact and the section loses exactly the lens
/// between face and vault, (4/3)·d·z_b³/hw². A face 1 mm below the roof keeps its air.
#[test]
fn a_face_whose_corners_touch_the_roof_closes_its_sagitta() {
    let (h, hw, d, zb): (f64, f64, f64, f64) = (0.02, 0.015, 0.005, 0.006);
    let w = Walls::straight_duct(0.10, h, hw, d);
    let roof = ContactSurface::new(
        vec![
            Vector2::new(-0.01, h / 2.0),
            Vector2::new(0.11, h / 2.0),
            Vector2::new(0.11, 0.05),
            Vector2::new(-0.01, 0.05),
        ],
        hw,
        d,
    );
    let plane = Plane {
        o: P2::new(0.04, 0.0),
        t: P2::new(1.0, 0.0),
        n: P2::new(0.0, 1.0),
    };
    let lens = 4.0 / 3.0 * d * zb.powi(3) / (hw * hw);
    for (drop, closes) in [(0.0, true), (0.001, false)] {
        let top = h / 2.0 - d * (zb / hw).powi(2) - drop;
        let mut mesh =
            glossa::system::rig::box_mesh([0.02, top + h / 2.0, 2.0 * zb], [2, 1, 1], 0.0);
        for p in &mut mesh.nodes {
            *p += Vector3::new(0.03, -h / 2.0, -zb);
        }
        let surf = TongueSurface::new(&mesh);
        let on_roof = surf.on_roof(&mesh.nodes, &roof);
        let area = |flags: &[bool]| {
            let mut segs = Vec::new();
            surf.cut_plane_marked(&mesh.nodes, &plane.o, &plane.t, &plane.n, flags, &mut segs);
            cross_section(&w, &plane, &segs, &mut Scratch::default()).area
        };
        let (plain, marked) = (area(&[]), area(&on_roof));
        if closes {
            // Air only beside the box, from the vaulted roof to the floor.
            let beside = 2.0 * (h * (hw - zb) - d / (3.0 * hw * hw) * (hw.powi(3) - zb.powi(3)));
            assert!((marked - beside).abs() < 1e-12, "{marked} vs {beside}");
            assert!(
                plain - marked > 0.8 * lens,
                "{plain} − {marked} vs lens {lens}"
            );
        } else {
            assert_eq!(plain, marked, "drop {drop}");
        }
    }
}

/// Boxes of hex8 elements on the floor of the duct, cut by a plane: the area falls by exactly
/// the box's cross-section (inside the walls, clipped by the lateral wall, and through the
/// upper wall where a box penetrates it).
#[test]
fn box_obstacles_exact_reduction() {
    let w = Walls::straight_duct(0.10, 0.02, 0.015, 0.0);
    let plane = Plane {
        o: P2::new(0.04, 0.0),
        t: P2::new(1.0, 0.0),
        n: P2::new(0.0, 1.0),
    };
    let cases = [
        (
            [0.03, -0.01, -0.005],
            [0.05, -0.002, 0.005],
            6.0 - 1.0 * 0.8,
        ),
        ([0.03, -0.01, 0.010], [0.05, -0.002, 0.020], 6.0 - 0.5 * 0.8),
        ([0.03, -0.01, -0.005], [0.05, 0.012, 0.005], 6.0 - 1.0 * 2.0),
        ([0.06, -0.01, -0.005], [0.08, 0.012, 0.005], 6.0), // missed by the plane
    ];
    for (lo, hi, exact) in cases {
        let mesh = box_mesh(lo, hi);
        let surf = TongueSurface::new(&mesh);
        let mut segs = Vec::new();
        surf.cut_plane(&mesh.nodes, &plane.o, &plane.t, &plane.n, &mut segs);
        let cs = cross_section(&w, &plane, &segs, &mut Scratch::default());
        assert!(
            (cs.area * 1e4 - exact).abs() < 1e-9,
            "{} vs {exact}",
            cs.area * 1e4
        );
        // Full pipeline: the midline rides over the box; the mid-box section is still exact
        // to 1 % (the plane there is perpendicular to a flat midline).
        let t = extractor(&mesh, 40).extract(&w, &mesh.nodes).unwrap();
        let mid = t
            .planes
            .iter()
            .min_by(|a, b| {
                (a.plane.o.x - 0.04)
                    .abs()
                    .total_cmp(&(b.plane.o.x - 0.04).abs())
            })
            .unwrap();
        let a = mid.section.area * 1e4;
        // Where the box closes the midsagittal passage the midline climbs onto the wall and
        // the planes tilt: 2 % there, 1 % elsewhere.
        let tol = if hi[1] > 0.01 && lo[2] < 0.0 {
            0.02
        } else {
            0.01
        };
        assert!((a - exact).abs() < tol * exact, "pipeline {a} vs {exact}");
    }
}

fn sim() -> Simulator {
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    Simulator::new(Model::default_model(1).unwrap(), &opts)
}

/// The default model at rest: length, section count, plausible areas, and formants of a
/// neutral tract with the neutral lip tube.
#[test]
fn default_model_at_rest() {
    let mut s = sim();
    s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let ex = Extractor::new(s.model());
    let t = ex.extract_sim(&s).unwrap();
    let lips = neutral_lips(&LipTable::builtin().unwrap()).unwrap();
    let len = t.length_cm() + lips.length_cm;
    eprintln!(
        "rest: glottis→incisors {:.2} cm + lips {:.2} cm = {len:.2} cm",
        t.length_cm(),
        lips.length_cm
    );
    for (i, p) in t.planes.iter().enumerate() {
        let a = p.section.area * 1e4;
        eprintln!(
            "{i:2} s {:5.2} cm  at ({:6.2},{:6.2})  hw {:.1}  area {a:6.3} cm²",
            p.s * 100.0,
            p.plane.o.x * 100.0,
            p.plane.o.y * 100.0,
            p.section.half_width * 100.0
        );
        assert!(
            a.is_finite() && a > 0.0 && !p.section.missed,
            "section {i}: {a}"
        );
        if !p.section.oral {
            assert!((1.0..=6.0).contains(&a), "pharynx section {i}: {a} cm²");
        } else {
            assert!((1.0..=8.0).contains(&a), "oral section {i}: {a} cm²");
        }
    }
    assert!((16.0..=18.5).contains(&len), "length {len}");
    assert_eq!(t.planes.len(), N_PLANES);
    let af = t.area_function().unwrap().with_lips(&lips, 0.5).unwrap();
    let f = formants(&af, &TractOptions::default());
    let fs: Vec<f64> = f.iter().map(|f| f.freq_hz).collect();
    eprintln!("rest formants: {fs:.0?}");
    assert!((400.0..=650.0).contains(&fs[0]), "F1 {}", fs[0]);
    assert!((1300.0..=2000.0).contains(&fs[1]), "F2 {}", fs[1]);
}

/// GGp pulls the tongue root forward and pushes the dorsum up (an /i/-like pattern): the
/// narrowest palatal section narrows monotonically with GGp, the pharynx widens.
#[test]
fn ggp_narrows_the_palatal_passage() {
    let mut s = sim();
    let ex = Extractor::new(s.model());
    let mut res = Vec::new();
    for g in [0.0, 0.2, 0.4, 0.7, 1.0] {
        s.reset_to_rest();
        s.equilibrate(&act(&[("GGp", g)]), 0.0).unwrap();
        let t = ex.extract_sim(&s).unwrap();
        if std::env::var("AREA3D_DUMP").is_ok() {
            for (i, p) in t.planes.iter().enumerate() {
                eprintln!(
                    "  {i:2} ({:6.2},{:6.2}) hw {:.1} wall {:5.2} floor {:5.2} area {:6.3}",
                    p.plane.o.x * 100.0,
                    p.plane.o.y * 100.0,
                    p.section.half_width * 100.0,
                    p.section.wall_v * 100.0,
                    p.section.floor_v * 100.0,
                    p.section.area * 1e4
                );
            }
        }
        let oral_min = t
            .planes
            .iter()
            // Under the hard palate (not the incisor gap at the mouth end).
            .filter(|p| (-0.05..=-0.01).contains(&p.plane.o.x) && p.section.oral)
            .map(|p| p.section.area * 1e4)
            .fold(f64::INFINITY, f64::min);
        let phar: f64 = t
            .planes
            .iter()
            .filter(|p| !p.section.oral)
            .map(|p| p.section.area * 1e4)
            .sum::<f64>();
        let af = t
            .area_function()
            .unwrap()
            .with_lips(&LipTable::builtin().unwrap().get("i").unwrap(), 0.5)
            .unwrap();
        let fs: Vec<f64> = formants(&af, &TractOptions::default())
            .iter()
            .map(|f| f.freq_hz)
            .collect();
        eprintln!(
            "GGp {g}: min oral area {oral_min:.3} cm², pharynx sum {phar:.2}, formants {fs:.0?}"
        );
        res.push((g, oral_min, phar));
    }
    // Monotone to 0.5 %: the oral half-width now follows the dental arch, so the narrowest
    // plane can move to a wider part of the palate between two GGp levels (measured: 2.611 →
    // 2.613 cm² at GGp 0.2 → 0.4, +0.07 %); over the whole range it falls 17 %.
    for w in res.windows(2) {
        assert!(w[1].1 > 0.0 && w[1].1 <= w[0].1 * 1.005, "{:?}", res);
    }
    assert!(res[4].1 < 0.9 * res[0].1, "{:?}", res);
}

#[test]
fn extraction_is_fast() {
    let b = glossa::acoustics::area3d::bench::bench();
    let ms = b["extraction_ms"]["median"].as_f64().unwrap();
    eprintln!("area-function extraction: {b}");
    if !cfg!(debug_assertions) {
        assert!(ms < 5.0, "{ms} ms");
    }
}
