//! The five vowel targets heard by measurement (issue 7's last check, thesis Table 5.3): each
//! target reached from rest (QP inverse, as `glossa acoustics --target` does), the model's own
//! 3D area function of the reached posture plus the vowel's lip tube (data/lips.toml), formants
//! with all losses and radiation, and the nearest Japanese male vowel mean by the (ln F1, ln F2)
//! distance of `acoustics::vowels`.
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::{formants, nearest_vowel, vowel_distances, LipTable, TractOptions};
use glossa::cli::reach::reach_simulator;
use glossa::control::qp::{self, QpOptions};
use glossa::control::targets::{load_target, VOWELS};
use glossa::muscle::units::N_UNITS;

#[test]
fn each_vowel_target_sounds_nearest_its_own_vowel() {
    let lips = LipTable::builtin().unwrap();
    let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
    let zero = [0.0; N_UNITS];
    let mut hits = Vec::new();
    for v in VOWELS {
        sim.reset_to_rest();
        sim.equilibrate(&zero, 0.0).unwrap();
        let target = load_target(v).unwrap();
        let r = qp::reach(&mut sim, &target, &zero, &QpOptions::default()).unwrap();
        assert!(r.distance_cm < 0.05, "/{v}/ reached at D {}", r.distance_cm);
        let tract = Extractor::new(sim.model()).extract_sim(&sim).unwrap();
        let areas: Vec<f64> = tract.sections_cm().iter().map(|s| s.1).collect();
        // Published area functions stay within 0.3–15 cm² (Fant 1960: 0.32–14.6 cm²) outside
        // closures; the floor 0.01 cm² marks a closure.
        let max = areas.iter().cloned().fold(0.0, f64::max);
        assert!(max <= 15.0, "/{v}/: largest section {max:.2} cm²");
        let af = tract
            .area_function()
            .unwrap()
            .with_lips(&lips.get(v).unwrap(), 0.5)
            .unwrap();
        let f: Vec<f64> = formants(&af, &TractOptions::default())
            .iter()
            .map(|x| x.freq_hz)
            .collect();
        assert!(f.len() >= 4, "/{v}/: {f:?}");
        let d = vowel_distances(f[0], f[1]);
        let near = nearest_vowel(f[0], f[1]);
        eprintln!(
            "/{v}/ D {:.4} cm ({} its): F1–F4 {:.0?} Hz; distance a {:.3} i {:.3} u {:.3} e {:.3} o {:.3} → /{near}/",
            r.distance_cm, r.iterations, f, d[0], d[1], d[2], d[3], d[4]
        );
        hits.push((v, near));
    }
    // Every target must be heard as itself: 5 of 5 (the /o/ lip tube is a close-mid /o/'s,
    // data/lips.toml).
    let wrong: Vec<_> = hits.iter().filter(|(v, n)| v != n).collect();
    assert!(wrong.is_empty(), "heard as another vowel: {wrong:?}");
}
