//! What a formant reach costs (`glossa reach --formants`): level 1, contact on, one thread,
//! the auditory loop over the feedback loop from rest, with the default posture model
//! (runs/demo/, built on first use) and the shipped vowel-space table
//! (data/vowel-space/table.csv). Targets: the thesis's Japanese means (Table 5.3) as F1, F2 and
//! as F1–F3; tracts of the model itself that the table does not hold (vowel-space sampler,
//! seed 12, reachable by construction); /o/ with the lips held at /u/'s tube. Each row: the
//! generator's guess alone, then for each correction cap — `before`, a correction's feedback
//! reach with the first reach's caps (120 iterations, 8 halvings), and the default — the
//! reach's CPU and wall time, auditory iterations, static solves, the formant errors reached
//! and the stop reason. CPU time is the process's (`/proc/self/stat`; NaN elsewhere): on a
//! shared machine it is what one core spends, where wall time also counts the waiting.
//!
//!     cargo bench --bench formants
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::auditory::FormantTarget;
use glossa::acoustics::{LipTable, JAPANESE_MALE};
use glossa::cli::reach::{load_model, reach_simulator};
use glossa::cli::vowel_space::default_samples;
use glossa::control::auditory::{reach_formants, AuditoryOptions, Plan};
use glossa::control::settle;
use glossa::control::target_generator::TargetGenerator;
use glossa::control::vowel_space::sample_posture;
use glossa::muscle::units::N_UNITS;
use std::time::Instant;

/// The targets: name, formants (Hz), lip tube held (vowel) or fitted (None).
fn targets() -> Vec<(String, Vec<f64>, Option<&'static str>)> {
    let mut t = Vec::new();
    for v in JAPANESE_MALE {
        t.push((format!("/{}/ F1 F2", v.vowel), vec![v.f1, v.f2], None));
    }
    for v in JAPANESE_MALE {
        t.push((format!("/{}/ F1–F3", v.vowel), vec![v.f1, v.f2, v.f3], None));
    }
    let mut sim = reach_simulator([true; N_UNITS], None).expect("simulator");
    let ext = Extractor::new(sim.model());
    for i in [3, 8, 9, 20, 33] {
        if let Some(s) = sample_posture(&mut sim, &ext, 12, i, 1)
            .into_iter()
            .find(|s| s.usable())
        {
            t.push((
                format!("own seed 12 #{i}"),
                s.formants_hz[..3].to_vec(),
                None,
            ));
        }
    }
    let o = JAPANESE_MALE[4];
    t.push(("/o/ F1 F2, lips /u/".into(), vec![o.f1, o.f2], Some("u")));
    t
}

/// CPU seconds of this process so far (user + system, `/proc/self/stat` in 1/100 s ticks).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat
        .rfind(')')
        .map_or("", |i| &stat[i + 1..])
        .split_whitespace()
        .collect();
    let tick = |k: usize| fields.get(k).and_then(|v| v.parse::<f64>().ok());
    match (tick(11), tick(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

fn main() {
    let pm = load_model(None).expect("default posture model");
    let (c, t) = (cpu_s(), Instant::now());
    let samples = default_samples(None).expect("vowel-space table");
    let generator = TargetGenerator::new(&samples, &pm).expect("generator");
    println!(
        "table read and generator built from {} tracts: {:.1} ms wall, {:.2} s CPU",
        generator.len(),
        t.elapsed().as_secs_f64() * 1e3,
        cpu_s() - c
    );
    let mut sim = reach_simulator([true; N_UNITS], None).expect("simulator");
    let zero = [0.0; N_UNITS];
    settle(&mut sim, &zero, &zero).expect("rest");
    let rest = sim.q().to_vec();
    let ext = Extractor::new(sim.model());
    let plan = Plan {
        pm: &pm,
        generator: &generator,
        mapping: None,
    };
    let lips = LipTable::builtin().expect("lip table");
    println!(
        "| target | Hz | guess ms | caps | CPU s | wall s | iterations | solves | error % | stop |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, hz, held) in targets() {
        let target = FormantTarget::new(hz.clone()).expect("target");
        let t = Instant::now();
        let _ = generator.guess(&target);
        let guess_ms = t.elapsed().as_secs_f64() * 1e3;
        let hz: Vec<String> = hz.iter().map(|f| format!("{f:.0}")).collect();
        let default = AuditoryOptions {
            fixed_lips: held.map(|v| lips.get(v).expect("vowel tube")),
            ..Default::default()
        };
        let before = AuditoryOptions {
            correction_iterations: default.feedback.reach.max_iterations,
            correction_halvings: default.feedback.max_halvings,
            ..default.clone()
        };
        for (caps, opts) in [("before", before), ("default", default)] {
            let (c, t) = (cpu_s(), Instant::now());
            let r = reach_formants(&mut sim, &rest, &ext, &plan, &target, &opts).expect("reach");
            let (cpu, wall) = (cpu_s() - c, t.elapsed().as_secs_f64());
            let e: Vec<String> = target
                .error_pct(&r.formants_hz)
                .iter()
                .map(|x| format!("{x:+.1}"))
                .collect();
            println!(
                "| {name} | {} | {guess_ms:.2} | {caps} | {cpu:.2} | {wall:.2} | {} | {} | {} | {} |",
                hz.join(", "),
                r.iterations,
                r.solves,
                e.join(", "),
                r.stop_reason.as_str()
            );
        }
    }
}
