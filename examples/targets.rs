//! Derive posture targets from measured tracts by articulatory inversion (a ≤ 0.7):
//! `cargo run --release --example targets -- derive` reaches each target's tract, prints the
//! report and the patterns and writes `NAME.csv` into `$OUT` (default `target/derived-targets`);
//! `SPEAKER=FILE` takes that speaker instead of the built-in one;
//! `-- check` reaches the held-out MRI tracts (Story 2008 and Story 1996 /i ɑ/), which no
//! target was derived from, and reports how far the model gets.
use glossa::acoustics::area3d::epg::{Palate, Zone};
use glossa::acoustics::area3d::places::{constrictions, Landmarks, Place};
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::area_csv::{read_vowel_tract, with_closure};
use glossa::acoustics::LIP_SECTION_CM;
use glossa::acoustics::{formants, nearest_vowel, LipTable, TractOptions};
use glossa::cli::reach::reach_simulator;
use glossa::control::targets::seed_patterns;
use glossa::control::tract::{reach_tract, TractReachOptions, TractTarget};
use glossa::muscle::units::{parse_activations, N_UNITS, UNIT_NAMES};
use std::path::{Path, PathBuf};

const A_MAX: f64 = 0.7;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Rows of one vowel from a `vowel,section,length_cm,area_cm2` file.
fn tract_of(file: &Path, vowel: &str) -> Vec<(f64, f64)> {
    read_vowel_tract(file, vowel).unwrap_or_else(|e| panic!("{e}"))
}

struct Source {
    name: &'static str,
    from: String,
    tract: Vec<(f64, f64)>,
}

fn derivation_set() -> Vec<Source> {
    let fant = root().join("../shared/reference/area-functions/fant1960_russian_vowels.csv");
    let story = root().join("data/area-functions/story1996.csv");
    let neutral = tract_of(&story, "ʌ");
    let v = |name, file: &Path, vowel: &str, label: &str| Source {
        name,
        from: label.to_string(),
        tract: tract_of(file, vowel),
    };
    let mut s = vec![
        v("a", &fant, "a", "Fant 1960 /a/"),
        v("e", &fant, "e", "Fant 1960 /e/"),
        v("i", &fant, "i", "Fant 1960 /i/"),
        v("o", &story, "o", "Story et al. 1996 /o/"),
        v("u", &story, "ʊ", "Story et al. 1996 /ʊ/"),
    ];
    // Closures in the neutral MRI tract at the places of articulation along a male tract.
    for (name, f, label) in [
        ("k", 0.62, "velar closure (62 %)"),
        ("c", 0.75, "palatal closure (75 %)"),
        ("t", 0.88, "alveolar closure (88 %)"),
    ] {
        s.push(Source {
            name,
            from: format!("Story et al. 1996 /ʌ/ with a 1 cm {label}"),
            tract: with_closure(neutral.clone(), f),
        });
    }
    s
}

fn check_set() -> Vec<Source> {
    let s96 = root().join("data/area-functions/story1996.csv");
    let s08 = root().join("data/area-functions/story2008.csv");
    let mut out = Vec::new();
    for v in ["i", "ɑ", "u", "o"] {
        out.push(Source {
            name: "",
            from: format!("Story 2008 /{v}/"),
            tract: tract_of(&s08, v),
        });
    }
    for v in ["i", "ɑ"] {
        out.push(Source {
            name: "",
            from: format!("Story et al. 1996 /{v}/"),
            tract: tract_of(&s96, v),
        });
    }
    out
}

/// The built-in speaker (as `glossa reach`) or `$SPEAKER`, level 1, contact on.
fn simulator() -> glossa::sim::Simulator {
    let Ok(file) = std::env::var("SPEAKER") else {
        return reach_simulator([true; N_UNITS], None).unwrap();
    };
    let sp = glossa::speaker::anatomy::Speaker::load(Path::new(&file)).unwrap();
    let model = glossa::model::Model::build(sp, 1).unwrap();
    let opts = glossa::system::build::EffectOptions {
        contact: glossa::system::build::ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    glossa::sim::Simulator::new(model, &opts)
}

fn pattern(a: &[f64; N_UNITS]) -> String {
    (0..N_UNITS)
        .filter(|&u| a[u] >= 0.00005)
        .map(|u| format!("{}={:.4}", UNIT_NAMES[u], a[u]))
        .collect::<Vec<_>>()
        .join(",")
}

/// `-- settle`: the settled equilibrium of every shipped pattern, written as its target.
fn settle_shipped() {
    let dir = std::env::var("OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root().join("target/derived-targets"));
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = glossa::study::formants::VOWEL_PATTERNS
        .iter()
        .chain(glossa::control::targets::CONSONANT_PATTERNS.iter());
    for (name, p) in shipped {
        let mut sim = simulator();
        let zero = [0.0; N_UNITS];
        glossa::control::settle(&mut sim, &zero, &zero).unwrap();
        let posture =
            glossa::control::settle(&mut sim, &zero, &parse_activations(p).unwrap()).unwrap();
        let mut csv = String::from("x_cm,y_cm\n");
        for q in &posture.0 {
            csv.push_str(&format!("{:.5},{:.5}\n", q[0], q[1]));
        }
        std::fs::write(dir.join(format!("{name}.csv")), csv).unwrap();
    }
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "derive".into());
    if mode == "settle" {
        return settle_shipped();
    }
    let set = if mode == "check" {
        check_set()
    } else {
        derivation_set()
    };
    let lips = LipTable::builtin().unwrap();
    let mut patterns = Vec::new();
    println!("| target | from | max a | F1/F2/F3 reached (target) Hz | log-area RMS | narrowest (place, cm², closed cm) | EPG | with lips.toml: F1/F2, nearest |");
    println!("|---|---|---|---|---|---|---|---|");
    let only = std::env::var("ONLY").ok();
    for src in set.iter().filter(|s| {
        only.as_deref()
            .is_none_or(|o| o.split(',').any(|n| n == s.name))
    }) {
        let mut sim = simulator();
        let ext = Extractor::new(sim.model());
        let target = TractTarget::new(src.tract.clone()).unwrap();
        let opts = TractReachOptions {
            a_max: A_MAX,
            seeds: seed_patterns(),
            max_iterations: 40,
            ..Default::default()
        };
        let r = reach_tract(&mut sim, &ext, &target, &opts).unwrap();
        let tract = ext.extract_sim(&sim).unwrap();
        let lm = Landmarks::new(&sim.model().speaker);
        let cs = constrictions(&tract, &lm);
        let narrow = cs
            .iter()
            .filter(|c| c.place != Place::Larynx)
            .min_by(|a, b| a.min_area_cm2.total_cmp(&b.min_area_cm2))
            .unwrap();
        let epg = Palate::new(&sim.model().speaker).frame(&ext.surface, &sim.positions());
        let zones: Vec<String> = [Zone::Alveolar, Zone::Palatal, Zone::Velar]
            .iter()
            .map(|&z| {
                let (on, all) = epg.zone_count(z);
                format!("{on}/{all}")
            })
            .collect();
        let fmt = |f: &[f64]| {
            f.iter()
                .take(3)
                .map(|x| format!("{x:.0}"))
                .collect::<Vec<_>>()
                .join("/")
        };
        let heard = if ["a", "e", "i", "o", "u"].contains(&src.name) {
            let lip = lips.get(src.name).unwrap();
            let af = tract
                .area_function()
                .unwrap()
                .with_lips(&lip, LIP_SECTION_CM)
                .unwrap();
            let f: Vec<f64> = formants(&af, &TractOptions::default())
                .iter()
                .map(|f| f.freq_hz)
                .collect();
            format!("{:.0}/{:.0}, /{}/", f[0], f[1], nearest_vowel(f[0], f[1]))
        } else {
            "—".into()
        };
        let amax = r.activations.iter().cloned().fold(0.0, f64::max);
        println!(
            "| {} | {} | {:.2} | {} ({}) | {:.3} | {} {:.3}, {:.2} | {} lateral {} | {} |",
            src.name,
            src.from,
            amax,
            fmt(&r.formants_hz),
            fmt(&r.target_formants_hz),
            r.log_area_rms,
            narrow.place.name(),
            narrow.min_area_cm2,
            cs.iter().map(|c| c.closed_cm).sum::<f64>(),
            zones.join(" "),
            epg.lateral_contact(),
            heard
        );
        eprintln!(
            "{}: {} — lips {:.2} cm² × {:.2} cm, {} iterations, {} solves, stop {}",
            src.from,
            pattern(&r.activations),
            r.lips.area_cm2,
            r.lips.length_cm,
            r.iterations,
            r.solves,
            r.stop_reason.as_str()
        );
        if mode == "derive" {
            let dir = std::env::var("OUT")
                .map(PathBuf::from)
                .unwrap_or_else(|_| root().join("target/derived-targets"));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join(format!("{}.csv", src.name));
            // The target is the equilibrium of the pattern as written (4 decimals), settled
            // from rest as the study and `glossa reach` settle it.
            let written = parse_activations(&pattern(&r.activations)).unwrap();
            let zero = [0.0; N_UNITS];
            sim.reset_to_rest();
            glossa::control::settle(&mut sim, &zero, &zero).unwrap();
            let posture = glossa::control::settle(&mut sim, &zero, &written).unwrap();
            let mut csv = String::from("x_cm,y_cm\n");
            for q in &posture.0 {
                csv.push_str(&format!("{:.5},{:.5}\n", q[0], q[1]));
            }
            std::fs::write(&path, csv).unwrap();
            patterns.push(format!("{} = \"{}\"", src.name, pattern(&r.activations)));
        }
    }
    if mode == "derive" {
        println!("\n[patterns] of the targets:\n{}", patterns.join("\n"));
    }
}
