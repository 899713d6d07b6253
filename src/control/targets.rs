//! Posture targets for the controllers: 12-point CSV files (`x_cm,y_cm`, 11 tongue points tip →
//! root, then the lower incisor — the posture of thesis §3.5 that Eq. 4.5 compares) and the five
//! Japanese vowel targets of `data/targets/` (derived, see `data/targets/README.md`).
use crate::error::{GlossaError, Result};
use crate::posture::{Posture, N_POINTS};
use std::path::{Path, PathBuf};

/// The vowels shipped in `data/targets/`.
pub const VOWELS: [&str; 5] = ["a", "i", "u", "e", "o"];

/// The shipped consonant targets (closures): /t/, the blade sealed on the alveolar ridge; /k/,
/// the dorsum sealed on the soft velum.
pub const CONSONANTS: [&str; 2] = ["t", "k"];

/// The activation patterns of the consonant targets (data/targets/README.md). /k/ was found by
/// a random search over all units (a ≤ 0.7) on the soft velum; it seals the velar section
/// statically and dynamically at dt 5 ms (tests/physics/articulation.rs).
pub const CONSONANT_PATTERNS: [(&str, &str); 2] = [
    (
        "t",
        "GGa=0.0825,GGp=0.3704,HG=0.7000,SLa=0.2625,IL=0.0334,Ta=0.2624,Tm=0.7000,Tp=0.3375,GH=0.3125,MH=0.7000,JC=0.6721",
    ),
    (
        "k",
        "HG=0.2246,SG=0.7000,SLa=0.6428,SLp=0.3020,IL=0.0760,Vm=0.6243,Vp=0.2762,Ta=0.6177,Tm=0.7000,Tp=0.7000,MH=0.7000,JC=0.5633",
    ),
];

/// The activation pattern of consonant target `name` (`t` or `k`), as written.
pub fn consonant_pattern(name: &str) -> Option<&'static str> {
    CONSONANT_PATTERNS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, p)| *p)
}

/// Parse a target CSV ([`crate::table::rows`]: one optional header line, blank lines and `#`
/// comments skipped); every other line must be exactly two finite numbers, 12 of them. Errors
/// name `file:line`, so a bad row is found at once.
pub fn parse_target_csv(text: &str, file: &str) -> Result<Posture> {
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(N_POINTS);
    for row in crate::table::rows(text, file) {
        row.expect_fields(2, "x_cm,y_cm")?;
        let p = [row.number(0, "x_cm")?, row.number(1, "y_cm")?];
        if pts.len() == N_POINTS {
            return Err(row.error(format!(
                "more than {N_POINTS} points (11 tongue points + incisor)"
            )));
        }
        pts.push(p);
    }
    if pts.len() != N_POINTS {
        return Err(GlossaError::input(
            file,
            crate::table::last_line(text),
            format!(
                "{} points, expected {N_POINTS} (11 tongue points tip to root, then the incisor)",
                pts.len()
            ),
        ));
    }
    Ok(Posture(std::array::from_fn(|i| pts[i])))
}

/// Write a posture as a target CSV (header + 12 rows, shortest round-trip floats).
pub fn target_csv(p: &Posture) -> String {
    let mut s = String::from("x_cm,y_cm\n");
    for q in &p.0 {
        s.push_str(&format!("{:?},{:?}\n", q[0], q[1]));
    }
    s
}

/// Directory of the shipped vowel targets: `data/targets` under the working directory if it
/// exists, else the one of the source tree this binary was built from.
pub fn targets_dir() -> PathBuf {
    let local = PathBuf::from("data/targets");
    if local.is_dir() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/targets")
    }
}

/// `a|i|u|e|o` → the shipped vowel target; anything else is a CSV path.
pub fn load_target(spec: &str) -> Result<Posture> {
    let path = if VOWELS.contains(&spec) || CONSONANTS.contains(&spec) {
        targets_dir().join(format!("{spec}.csv"))
    } else {
        PathBuf::from(spec)
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        GlossaError::Invalid(format!(
            "target {}: {e} (give a 12-row x_cm,y_cm CSV or one of a i u e o t)",
            path.display()
        ))
    })?;
    parse_target_csv(&text, &path.display().to_string())
}

/// The named activation patterns of `data/targets/patterns.toml` (embedded).
pub const PATTERNS_TOML: &str = include_str!("../../data/targets/patterns.toml");

/// The named patterns, in file order of their names (sorted), parsed.
pub fn named_patterns() -> Result<Vec<(String, [f64; crate::muscle::units::N_UNITS])>> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        patterns: std::collections::BTreeMap<String, String>,
    }
    let file = "data/targets/patterns.toml";
    let f: File = GlossaError::parse_toml(PATTERNS_TOML, file)?;
    f.patterns
        .into_iter()
        .map(|(name, spec)| {
            crate::muscle::units::parse_activations(&spec)
                .map(|a| (name.clone(), a))
                .map_err(|m| GlossaError::input(file, 0, format!("pattern {name}: {m}")))
        })
        .collect()
}

/// The patterns alone (the seeds of a tract reach).
pub fn seed_patterns() -> Vec<[f64; crate::muscle::units::N_UNITS]> {
    named_patterns()
        .expect("embedded patterns are valid")
        .into_iter()
        .map(|(_, a)| a)
        .collect()
}
