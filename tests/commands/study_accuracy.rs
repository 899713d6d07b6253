//! The accuracy study's formant errors (issue 10), on the quick configuration: the CSV and
//! markdown carry |ΔF1..3| and their maximum, finite everywhere they apply and exactly 0 for each
//! sweep's reference; they shrink as the mesh level and the time step approach the reference;
//! and the vowel patterns the formant references come from reproduce the shipped targets.
use glossa::model::Model;
use glossa::study::accuracy::{contact_options, patterns, statics, tight, vowels, Row};
use glossa::study::formants::FormantError;
use glossa::study::{sweeps, table};

/// The formant finder refines peaks to 1e-3 Hz (golden section), so "does not grow" is within
/// a few of its steps.
const HZ_TOL: f64 = 0.01;

/// Split one CSV line, honouring RFC 4180 quotes.
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn formants(r: &Row) -> FormantError {
    r.formants
        .unwrap_or_else(|| panic!("{}: no formants", r.setting))
}

#[test]
fn formant_errors_exist_are_finite_zero_at_the_reference_and_shrink_toward_it() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-formants");
    let pats = patterns(vowels(true)).unwrap();
    assert_eq!(pats.vowels, ["e", "o"]);
    let mesh = sweeps::mesh(true, &dir, &pats).unwrap();
    let exact = statics(
        Model::default_model(1).unwrap(),
        &contact_options(),
        tight(),
        &pats,
    )
    .unwrap();
    let dynamics = sweeps::dynamics(true, &pats, &exact).unwrap();
    let rows: Vec<Row> = mesh.iter().chain(&dynamics).cloned().collect();
    for r in &rows {
        let f = formants(r);
        eprintln!(
            "{} | {}: D {:.2e} cm, |dF| {:.3} {:.3} {:.3}, max {:.3} Hz",
            r.sweep, r.setting, r.error_cm, f.df_hz[0], f.df_hz[1], f.df_hz[2], f.max_hz
        );
        assert!(f
            .df_hz
            .iter()
            .chain([&f.max_hz])
            .all(|v| v.is_finite() && *v >= 0.0));
        assert!(f.df_hz.iter().all(|&v| v <= f.max_hz));
        if r.reference {
            assert_eq!((r.error_cm, f.max_hz), (0.0, 0.0), "{}", r.setting);
        }
    }
    // Mesh: level 1 is off in both measures, the level-2 reference is not.
    assert_eq!(mesh.len(), 2);
    assert!(!mesh[0].reference && mesh[1].reference);
    assert!(formants(&mesh[0]).max_hz > formants(&mesh[1]).max_hz);
    assert!(mesh[0].error_cm > 0.0);
    // Time step (exact Newton per step, 200 ms): dt 10 → 5 → 2 ms never moves away from the
    // static reference, and ends within 2 Hz of it.
    let steps: Vec<&Row> = dynamics
        .iter()
        .filter(|r| r.sweep == "time step" && !r.reference && !r.setting.contains("lagged"))
        .collect();
    assert_eq!(steps.len(), 3);
    for w in steps.windows(2) {
        assert!(
            formants(w[1]).max_hz <= formants(w[0]).max_hz + HZ_TOL,
            "{} → {}",
            w[0].setting,
            w[1].setting
        );
        assert!(w[1].error_cm <= w[0].error_cm * 1.05);
    }
    // Within 2 Hz, a tenth of the F1 difference limen.
    assert!(formants(steps[2]).max_hz < 2.0);
    // Settling: 50 ms is further from the static reference than 200 ms.
    let settle: Vec<&Row> = dynamics
        .iter()
        .filter(|r| r.sweep == "dynamic settling" && !r.reference)
        .collect();
    assert!(formants(settle[0]).max_hz > formants(settle[1]).max_hz);

    // The table: the new columns, filled where formants apply, empty where not (PCA rows).
    let mut all = rows.clone();
    all.push(Row {
        sweep: "PCA components",
        setting: "6 components".into(),
        error_cm: 0.01,
        formants: None,
        ms: 0.001,
        reference: false,
    });
    let csv = table::csv(&all);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "error_cm",
        "df1_hz",
        "df2_hz",
        "df3_hz",
        "df_max_hz",
        "pareto_formants",
    ] {
        assert!(header.contains(&col), "{col} missing: {header:?}");
    }
    let df1 = header.iter().position(|c| *c == "df1_hz").unwrap();
    for (line, r) in csv.lines().skip(1).zip(&all) {
        let fields = split_csv(line);
        assert_eq!(fields.len(), header.len(), "{line}");
        assert_eq!(fields[1], r.setting);
        for f in &fields[df1..df1 + 4] {
            match r.formants {
                Some(_) => assert!(f.parse::<f64>().unwrap().is_finite(), "{line}"),
                None => assert!(f.is_empty(), "{line}"),
            }
        }
    }
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    let md = table::markdown(&all);
    assert!(md.lines().next().unwrap().contains("max \\|ΔF\\| (Hz)"));
    assert!(md.contains("| – | – | – | – |") && !md.contains("NaN"));
}

#[test]
fn vowel_patterns_reproduce_the_shipped_targets() {
    for v in glossa::control::targets::VOWELS {
        let mut sim = glossa::cli::reach::reach_simulator([true; 18], None).unwrap();
        let zero = [0.0; 18];
        glossa::control::settle(&mut sim, &zero, &zero).unwrap();
        let a = glossa::study::formants::vowel_pattern(v).unwrap();
        let p = glossa::control::settle(&mut sim, &zero, &a).unwrap();
        let target = glossa::control::targets::load_target(v).unwrap();
        let d = p.distance(&target);
        eprintln!("/{v}/: D to the shipped target {d:.2e} cm");
        assert!(d < 1e-3, "/{v}/: {d} cm");
    }
}
