//! What an articulatory inversion costs (`glossa reach --area-function`): the MRI /ɑ/ of Story,
//! Titze & Hoffman 1996 (data/area-functions) reached from the named seeds at level 1 with
//! contact, a ≤ 0.7, under the articulating muscle law (peak-normalised Eq. 2.7, extended
//! shortening limb), with all 18 units, the 9 extrinsic and jaw units, and 6 of them. Each
//! row: wall time, Gauss–Newton iterations, static solves and the wall time per solve, and
//! the log-area RMS reached.
//!
//!     cargo bench --bench reach
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::area_csv::read_vowel_tract;
use glossa::control::targets::seed_patterns;
use glossa::control::tract::{reach_tract, TractReachOptions, TractTarget};
use glossa::model::Model;
use glossa::muscle::hill::{ActiveScale, ShorteningLimb};
use glossa::muscle::units::{unit_index, N_UNITS};
use glossa::sim::Simulator;
use glossa::speaker::anatomy::Speaker;
use glossa::system::build::{ContactPair, EffectOptions};
use std::time::Instant;

fn story_tract(vowel: &str) -> Vec<(f64, f64)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/area-functions/story1996.csv"
    );
    read_vowel_tract(std::path::Path::new(path), vowel).expect("data/area-functions/story1996.csv")
}

fn simulator() -> Simulator {
    let mut sp = Speaker::default_speaker();
    sp.muscle_law.active = ActiveScale::Peak;
    sp.muscle_law.shortening = ShorteningLimb::Extended;
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    Simulator::new(Model::build(sp, 1).expect("model"), &opts)
}

fn mask(names: &[&str]) -> [bool; N_UNITS] {
    let mut m = [false; N_UNITS];
    for n in names {
        m[unit_index(n).expect("unit")] = true;
    }
    m
}

fn main() {
    let target = TractTarget::new(story_tract("ɑ")).expect("tract");
    let sets: [(&str, [bool; N_UNITS]); 3] = [
        ("all 18", [true; N_UNITS]),
        (
            "9 extrinsic + jaw",
            mask(&["GGa", "GGm", "GGp", "HG", "SG", "GH", "MH", "JO", "JC"]),
        ),
        ("6", mask(&["GGp", "HG", "SG", "MH", "JO", "JC"])),
    ];
    println!("| units | wall s | iterations | solves | ms per solve | log-area RMS |");
    println!("|---|---|---|---|---|---|");
    for (name, enabled) in sets {
        let mut sim = simulator();
        let ext = Extractor::new(sim.model());
        let seeds = seed_patterns()
            .into_iter()
            .map(|s| std::array::from_fn(|u| if enabled[u] { s[u] } else { 0.0 }))
            .collect();
        let opts = TractReachOptions {
            enabled,
            a_max: 0.7,
            seeds,
            max_iterations: 40,
            ..Default::default()
        };
        let t0 = Instant::now();
        let r = reach_tract(&mut sim, &ext, &target, &opts).expect("reach");
        let wall = t0.elapsed().as_secs_f64();
        println!(
            "| {name} | {wall:.2} | {} | {} | {:.1} | {:.3} |",
            r.iterations,
            r.solves,
            wall * 1e3 / r.solves as f64,
            r.log_area_rms
        );
    }
}
