#![warn(missing_docs)]
//! Score files (TOML, `data/scores/`): explicit commands and timing for the same engine as a
//! typed utterance. Format (every key but `phoneme`, `start_s`, `end_s` optional):
//!
//! ```toml
//! f0_hz = 120.0                # mean F0 (default: --f0)
//! [[segment]]
//! phoneme = "a"                # the sound (a i u e o k g t d n s): its target, kind and lip tube
//! start_s = 0.05               # command onset and offset, s (increasing, not overlapping)
//! end_s = 0.30
//! [[segment]]
//! phoneme = "k"
//! start_s = 0.30
//! end_s = 0.40
//! act = "SG=0.7,Tm=0.7"        # an explicit activation pattern instead of the phoneme's
//! lips = { area_cm2 = 1.0, length_cm = 1.2 }   # an explicit lip tube
//! velum_cm2 = 0.0              # velopharyngeal port area, cm² (default 0.25 for n, else 0)
//! ```
use super::plan::{check_rate_f0, default_velum_cm2, phoneme, Command, Plan, EDGE_S};
use crate::acoustics::LipTube;
use crate::error::{GlossaError, Result};
use crate::muscle::units::parse_activations;
use std::path::Path;

/// Largest velopharyngeal port area a score may ask for, cm² (the top of VocalTractLab's
/// velic-opening range).
const MAX_VELUM_CM2: f64 = 1.5;

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ScoreFile {
    f0_hz: Option<f64>,
    segment: Vec<ScoreSegment>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ScoreSegment {
    phoneme: String,
    start_s: f64,
    end_s: f64,
    act: Option<String>,
    lips: Option<LipTube>,
    velum_cm2: Option<f64>,
}

/// Reads and checks a score file; `f0_hz` is used when the file gives none.
pub fn read_score(path: &Path, f0_hz: f64) -> Result<Plan> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
    parse_score(&text, &name, f0_hz)
}

/// Parses a score (see the module docs); errors name the file and the line or segment.
pub fn parse_score(text: &str, file: &str, f0_hz: f64) -> Result<Plan> {
    let f: ScoreFile = GlossaError::parse_toml(text, file)?;
    let f0 = f.f0_hz.unwrap_or(f0_hz);
    check_rate_f0(1.0, f0).map_err(|e| GlossaError::Invalid(format!("{file}: {e}")))?;
    if f.segment.is_empty() {
        return Err(GlossaError::Invalid(format!("{file}: no [[segment]]")));
    }
    let mut commands: Vec<Command> = Vec::with_capacity(f.segment.len());
    for (i, s) in f.segment.iter().enumerate() {
        let bad = |m: String| GlossaError::Invalid(format!("{file}: segment {}: {m}", i + 1));
        let c = command(s, commands.last()).map_err(|e| bad(e.to_string()))?;
        commands.push(c);
    }
    let end = commands.last().map_or(0.0, |c| c.offset_s);
    Ok(Plan {
        commands,
        f0_hz: f0,
        duration_s: end + EDGE_S,
    })
}

/// One segment as a command, checked against the one before it.
fn command(s: &ScoreSegment, prev: Option<&Command>) -> Result<Command> {
    let bad = |m: String| Err(GlossaError::Invalid(m));
    let (mut act, kind) = phoneme(&s.phoneme)?;
    if !(s.start_s.is_finite() && s.end_s.is_finite() && s.start_s >= 0.0 && s.end_s > s.start_s) {
        return bad(format!(
            "times {}–{} s: need 0 ≤ start_s < end_s",
            s.start_s, s.end_s
        ));
    }
    if s.end_s > 60.0 {
        return bad(format!("end_s {} s: longer than 60 s", s.end_s));
    }
    if let Some(p) = prev.filter(|p| s.start_s < p.offset_s - 1e-12) {
        return bad(format!(
            "starts at {} s, before the previous ends ({} s)",
            s.start_s, p.offset_s
        ));
    }
    if let Some(spec) = &s.act {
        act = parse_activations(spec).map_err(|m| GlossaError::Invalid(format!("act: {m}")))?;
    }
    let lips = match s.lips {
        Some(l)
            if l.area_cm2.is_finite()
                && l.area_cm2 > 0.0
                && l.length_cm.is_finite()
                && l.length_cm > 0.0 =>
        {
            l
        }
        Some(l) => return bad(format!("lips {l:?}: need area_cm2 > 0 and length_cm > 0")),
        None => default_lips(&s.phoneme)?,
    };
    let velum_cm2 = match s.velum_cm2 {
        Some(a) if a.is_finite() && (0.0..=MAX_VELUM_CM2).contains(&a) => a,
        Some(a) => {
            return bad(format!(
                "velum_cm2 {a}: need 0 ≤ velum_cm2 ≤ {MAX_VELUM_CM2}"
            ))
        }
        None => default_velum_cm2(kind),
    };
    Ok(Command {
        phoneme: s.phoneme.clone(),
        kind,
        activations: act,
        lips,
        velum_cm2,
        onset_s: s.start_s,
        offset_s: s.end_s,
    })
}

/// A vowel's own lip tube; a stop's the neutral one (a score gives `lips` to round it).
fn default_lips(p: &str) -> Result<LipTube> {
    let table = crate::acoustics::LipTable::builtin()?;
    match table.get(p) {
        Ok(l) => Ok(l),
        Err(_) => crate::acoustics::area3d::neutral_lips(&table),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speech::plan::Kind;

    #[test]
    fn parses_the_example_and_rejects_bad_scores() {
        let text = include_str!("../../data/scores/aka.toml");
        let p = parse_score(text, "aka.toml", 120.0).unwrap();
        assert_eq!(p.commands.len(), 3);
        assert_eq!(p.commands[1].phoneme, "k");
        let cases = [
            ("segment = []\n", "no [[segment]]"),
            ("[[segment]]\nphoneme = \"x\"\nstart_s = 0\nend_s = 1\n", "`x`"),
            ("[[segment]]\nphoneme = \"a\"\nstart_s = 1\nend_s = 0.5\n", "segment 1"),
            ("[[segment]]\nphoneme = \"a\"\nstart_s = 0\nend_s = 1\nfoo = 2\n", "aka.toml:5"),
            ("[[segment]]\nphoneme = \"a\"\nstart_s = 0\nend_s = 1\n[[segment]]\nphoneme = \"i\"\nstart_s = 0.5\nend_s = 1.5\n", "segment 2"),
            ("f0_hz = -3\n[[segment]]\nphoneme = \"a\"\nstart_s = 0\nend_s = 1\n", "F0"),
            ("[[segment]]\nphoneme = \"n\"\nstart_s = 0\nend_s = 1\nvelum_cm2 = -0.1\n", "velum_cm2"),
            ("[[segment]]\nphoneme = \"n\"\nstart_s = 0\nend_s = 1\nvelum_cm2 = 3\n", "velum_cm2"),
        ];
        for (t, want) in cases {
            let e = parse_score(t, "aka.toml", 120.0).unwrap_err().to_string();
            assert!(e.contains(want) && !e.contains('\n'), "{t}: {e}");
        }
    }

    /// The nasal and fricative example: kinds, the port's default and explicit areas.
    #[test]
    fn parses_the_nasal_and_fricative_example() {
        let text = include_str!("../../data/scores/anasa.toml");
        let p = parse_score(text, "anasa.toml", 120.0).unwrap();
        let kinds: Vec<Kind> = p.commands.iter().map(|c| c.kind).collect();
        assert_eq!(kinds[1], Kind::Nasal);
        assert_eq!(kinds[3], Kind::Fricative);
        let velum: Vec<f64> = p.commands.iter().map(|c| c.velum_cm2).collect();
        assert_eq!(velum, [0.0, 0.25, 0.0, 0.0, 0.0]);
        let t = "[[segment]]\nphoneme = \"a\"\nstart_s = 0\nend_s = 1\nvelum_cm2 = 0.1\n";
        assert_eq!(
            parse_score(t, "x", 120.0).unwrap().commands[0].velum_cm2,
            0.1
        );
    }
}
