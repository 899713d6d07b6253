#![warn(missing_docs)]
//! The motor plan of an utterance: each phoneme's command (an activation pattern that holds the
//! model at the phoneme's target, and a lip tube) with onset and offset, and the activation time
//! course the muscles make of it (first-order activation dynamics).
use crate::acoustics::area3d::neutral_lips;
use crate::acoustics::{LipTable, LipTube};
use crate::control::targets::consonant_pattern;
use crate::error::{GlossaError, Result};
use crate::muscle::units::{parse_activations, N_UNITS};
use crate::study::formants::VOWEL_PATTERNS;

/// Activation time constant, s: the rise of a muscle's activation toward its command
/// (Thelen 2003, the OpenSim default τ_act = 15 ms).
pub const TAU_RISE_S: f64 = 0.015;
/// Deactivation time constant, s: the fall toward a lower command (Thelen 2003, τ_deact = 50 ms).
pub const TAU_FALL_S: f64 = 0.050;
/// Time constant 1/ω of the lip tube's critically damped approach to the next phoneme's, s
/// (the lips are not modelled; their tube moves like a task-dynamic gesture, Saltzman &
/// Munhall 1989: it starts at zero velocity, is half-way after 34 ms and 90 % after 78 ms).
pub const TAU_LIPS_S: f64 = 0.020;
/// Share of a syllable's duration a closure's command holds (the rest is the vowel's).
pub const CLOSURE_SHARE: f64 = 0.35;
/// Silence (rest commands, no voicing) before the first and after the last phoneme, s.
pub const EDGE_S: f64 = 0.05;
/// The vowels and consonants `glossa speak` says, as typed.
pub const PHONEMES: [&str; 11] = ["a", "i", "u", "e", "o", "k", "g", "t", "d", "n", "s"];
/// Velopharyngeal port area of a nasal consonant, cm² (the velum lowered): an assumed value in
/// the middle of the 0.2–0.3 cm² usually taken for nasal consonants, not measured on this
/// speaker (docs/design/acoustics.md).
pub const NASAL_PORT_CM2: f64 = 0.25;
/// The /s/ command: the blade narrowed to about 0.1 cm² under the alveolar ridge, not sealed:
/// statically (level 1, contact on, from rest) the alveolar section is 0.134 cm²; said in
/// "a s a" at 3 syllables/s it is 0.075 cm² at the fricative's middle. Found by random
/// searches from /t/'s pattern (every unit ≤ 0.7), scored by the worse of the two areas'
/// log-distance from 0.1 cm², no section sealed: a pattern tuned on the static equilibrium
/// alone (0.099 cm²) sealed in the utterance (the blade overshoots coming from /a/), one tuned
/// on the utterance alone held 0.51 cm² statically (docs/design/acoustics.md). Its static
/// posture is `data/targets/s.csv`.
pub const S_PATTERN: &str = "GGa=0.0614,GGm=0.0303,GGp=0.2193,HG=0.6870,SLa=0.2252,IL=0.0576,Va=0.0312,Vp=0.1016,Ta=0.2959,Tm=0.6188,Tp=0.2583,GH=0.2387,MH=0.7000,JO=0.0201,JC=0.6300";

/// What kind of sound a phoneme is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A vowel: the glottal source on, the tract open.
    Vowel,
    /// A stop: the tract closes; voiced stops keep the glottal source on through the closure.
    Stop {
        /// Whether the glottal source stays on through the closure.
        voiced: bool,
    },
    /// A nasal: the tract closes as for a stop, voiced through the closure, with the
    /// velopharyngeal port open (the sound leaves through the nose).
    Nasal,
    /// A fricative: a narrow constriction, voiceless, with turbulence noise just downstream.
    Fricative,
}

impl Kind {
    /// Whether the tract is sealed at the consonant's place (stops and nasals).
    pub fn closes(self) -> bool {
        matches!(self, Kind::Stop { .. } | Kind::Nasal)
    }
}

/// One phoneme's command: its activation pattern, lip tube, kind and command interval.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Command {
    /// The phoneme, as typed.
    pub phoneme: String,
    /// What kind of sound it is.
    pub kind: Kind,
    /// Muscle activation command of each unit (0–1).
    #[serde(skip)]
    pub activations: [f64; N_UNITS],
    /// The lip tube the phoneme asks for.
    pub lips: LipTube,
    /// Velopharyngeal port area the phoneme asks for, cm² (0: the velum raised).
    pub velum_cm2: f64,
    /// When the command starts (s).
    pub onset_s: f64,
    /// When the command ends (s).
    pub offset_s: f64,
}

/// A motor plan: commands in time order, the utterance's F0 and total length.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Plan {
    /// The commands, in time order.
    pub commands: Vec<Command>,
    /// Mean fundamental frequency F0 of the utterance (Hz).
    pub f0_hz: f64,
    /// Total length of the utterance (s).
    pub duration_s: f64,
}

fn consonant(name: &str) -> Result<&'static str> {
    consonant_pattern(name)
        .ok_or_else(|| GlossaError::Invalid(format!("no consonant pattern for `{name}`")))
}

/// The command pattern and kind of `phoneme`, or an error naming the known ones.
pub fn phoneme(p: &str) -> Result<([f64; N_UNITS], Kind)> {
    let stop = |voiced| Kind::Stop { voiced };
    let (spec, kind) = match p {
        "k" | "g" => (consonant("k")?, stop(p == "g")),
        "t" | "d" => (consonant("t")?, stop(p == "d")),
        "n" => (consonant("t")?, Kind::Nasal),
        "s" => (S_PATTERN, Kind::Fricative),
        v => match VOWEL_PATTERNS.iter().find(|(n, _)| *n == v) {
            Some((_, spec)) => (*spec, Kind::Vowel),
            None => {
                return Err(GlossaError::Invalid(format!(
                    "unknown phoneme `{p}` (known: {})",
                    PHONEMES.join(" ")
                )))
            }
        },
    };
    let act = parse_activations(spec).map_err(|m| GlossaError::Invalid(format!("/{p}/: {m}")))?;
    Ok((act, kind))
}

/// Splits an utterance ("a k a") into known phonemes; empty or unknown → an error.
pub fn parse_utterance(text: &str) -> Result<Vec<String>> {
    let ps: Vec<String> = text.split_whitespace().map(str::to_string).collect();
    if ps.is_empty() {
        return Err(GlossaError::Invalid(
            "empty utterance (give phonemes separated by spaces, e.g. \"a k a\")".into(),
        ));
    }
    for p in &ps {
        phoneme(p)?;
    }
    Ok(ps)
}

/// The lip tube for each phoneme: a vowel's own; a consonant takes the next vowel's (anticipatory
/// rounding), else the previous one's, else the neutral tube.
fn lip_tubes(ps: &[String], table: &LipTable) -> Result<Vec<LipTube>> {
    let vowel_at = |i: usize| phoneme(&ps[i]).map(|(_, k)| k == Kind::Vowel);
    let mut out = Vec::with_capacity(ps.len());
    for i in 0..ps.len() {
        let pick = if vowel_at(i)? {
            Some(i)
        } else {
            let next = (i + 1..ps.len()).find(|&j| vowel_at(j).unwrap_or(false));
            next.or_else(|| (0..i).rev().find(|&j| vowel_at(j).unwrap_or(false)))
        };
        out.push(match pick {
            Some(j) => table.get(&ps[j])?,
            None => neutral_lips(table)?,
        });
    }
    Ok(out)
}

/// The plan of `phonemes` at `rate` syllables/s: each vowel (with any consonant before it) is
/// one syllable; a consonant's command holds [`CLOSURE_SHARE`] of a syllable, a vowel the rest
/// (a vowel after a vowel, the whole syllable). [`EDGE_S`] of rest before and after.
pub fn plan_utterance(phonemes: &[String], rate: f64, f0_hz: f64) -> Result<Plan> {
    check_rate_f0(rate, f0_hz)?;
    let syllable = 1.0 / rate;
    let lips = lip_tubes(phonemes, &LipTable::builtin()?)?;
    let mut t = EDGE_S;
    let mut commands: Vec<Command> = Vec::with_capacity(phonemes.len());
    for (i, p) in phonemes.iter().enumerate() {
        let (activations, kind) = phoneme(p)?;
        let after_consonant = matches!(commands.last(), Some(c) if c.kind != Kind::Vowel);
        let len = match kind {
            Kind::Vowel if after_consonant => (1.0 - CLOSURE_SHARE) * syllable,
            Kind::Vowel => syllable,
            _ => CLOSURE_SHARE * syllable,
        };
        commands.push(Command {
            phoneme: p.clone(),
            kind,
            activations,
            lips: lips[i],
            velum_cm2: default_velum_cm2(kind),
            onset_s: t,
            offset_s: t + len,
        });
        t += len;
    }
    Ok(Plan {
        commands,
        f0_hz,
        duration_s: t + EDGE_S,
    })
}

/// The port area a phoneme of `kind` asks for, cm²: [`NASAL_PORT_CM2`] for a nasal, else 0.
pub fn default_velum_cm2(kind: Kind) -> f64 {
    if kind == Kind::Nasal {
        NASAL_PORT_CM2
    } else {
        0.0
    }
}

/// Rate and F0 as the command line takes them: rate in (0, 20] syllables/s, F0 in 50–400 Hz.
pub fn check_rate_f0(rate: f64, f0_hz: f64) -> Result<()> {
    if !(rate.is_finite() && rate > 0.0 && rate <= 20.0) {
        return Err(GlossaError::Invalid(format!(
            "rate {rate} syllables/s: must lie in (0, 20]"
        )));
    }
    if !(f0_hz.is_finite() && (50.0..=400.0).contains(&f0_hz)) {
        return Err(GlossaError::Invalid(format!(
            "F0 {f0_hz} Hz: must lie in 50..400"
        )));
    }
    Ok(())
}

impl Plan {
    /// The command in force at t (None: rest, before the first onset or after the last offset).
    pub fn command_at(&self, t: f64) -> Option<&Command> {
        self.commands
            .iter()
            .find(|c| t >= c.onset_s && t < c.offset_s)
    }

    /// The commanded activations at t (zeros at rest).
    pub fn excitation(&self, t: f64) -> [f64; N_UNITS] {
        self.command_at(t).map_or([0.0; N_UNITS], |c| c.activations)
    }
}

/// First-order activation dynamics (Zajac 1989 form, Thelen 2003 constants): each unit's
/// activation a moves toward its command u with τ = [`TAU_RISE_S`] when u > a, else
/// [`TAU_FALL_S`], integrated exactly over a step of dt with u held.
pub fn activation_step(a: &mut [f64; N_UNITS], u: &[f64; N_UNITS], dt: f64) {
    for (ai, &ui) in a.iter_mut().zip(u) {
        let tau = if ui > *ai { TAU_RISE_S } else { TAU_FALL_S };
        *ai = ui + (*ai - ui) * (-dt / tau).exp();
    }
}

/// The lip tube in motion: its area and length and their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LipMotion {
    /// The lip tube now (area and length).
    pub tube: LipTube,
    /// d(area)/dt (cm²/s) and d(length)/dt (cm/s).
    pub rate: [f64; 2],
}

impl LipMotion {
    /// At rest with this tube.
    pub fn at(tube: LipTube) -> LipMotion {
        LipMotion {
            tube,
            rate: [0.0; 2],
        }
    }

    /// Move toward `target` over dt as a critically damped second-order system,
    /// x″ = ω²(g − x) − 2ω x′ with ω = 1/[`TAU_LIPS_S`], integrated exactly with g held: a
    /// first-order lag would start at its fastest, opening a rounded tube by tens of cm/s in
    /// the first step and making F2 jump.
    pub fn step(&mut self, target: &LipTube, dt: f64) {
        let w = 1.0 / TAU_LIPS_S;
        let decay = (-w * dt).exp();
        let move_one = |x: &mut f64, v: &mut f64, goal: f64| {
            let e0 = *x - goal;
            let c = *v + w * e0;
            *x = goal + (e0 + c * dt) * decay;
            *v = (*v - w * c * dt) * decay;
        };
        let [ra, rl] = &mut self.rate;
        move_one(&mut self.tube.area_cm2, ra, target.area_cm2);
        move_one(&mut self.tube.length_cm, rl, target.length_cm);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_syllables_and_rejects_bad_input() {
        let ps = parse_utterance("a k a").unwrap();
        let p = plan_utterance(&ps, 4.0, 120.0).unwrap();
        let c = &p.commands;
        assert_eq!(c.len(), 3);
        assert!((c[0].offset_s - c[0].onset_s - 0.25).abs() < 1e-12);
        assert!((c[1].offset_s - c[1].onset_s - 0.0875).abs() < 1e-12);
        assert!((c[2].offset_s - c[2].onset_s - 0.1625).abs() < 1e-12);
        assert_eq!(c[1].kind, Kind::Stop { voiced: false });
        assert_eq!(c[1].lips, c[2].lips);
        assert!((p.duration_s - (0.5 + 2.0 * EDGE_S)).abs() < 1e-12);
        assert!(parse_utterance("  ").is_err());
        let e = parse_utterance("a x").unwrap_err().to_string();
        assert!(e.contains("`x`"), "{e}");
        assert!(plan_utterance(&ps, 0.0, 120.0).is_err());
        assert!(plan_utterance(&ps, f64::NAN, 120.0).is_err());
        assert!(plan_utterance(&ps, 4.0, 10.0).is_err());
    }

    /// The lip tube starts at zero velocity, reaches the target as the closed form
    /// 1 − (1 + ωt) e^(−ωt) says whatever the step, and never overshoots.
    #[test]
    fn lips_move_as_a_critically_damped_gesture() {
        let (from, to) = (
            LipTube {
                area_cm2: 0.3,
                length_cm: 2.0,
            },
            LipTube {
                area_cm2: 3.0,
                length_cm: 1.0,
            },
        );
        let w = 1.0 / TAU_LIPS_S;
        for dt in [0.001, 0.005] {
            let mut m = LipMotion::at(from);
            let mut prev = from.area_cm2;
            for k in 1..=40 {
                m.step(&to, dt);
                let t = k as f64 * dt;
                let share = 1.0 - (1.0 + w * t) * (-w * t).exp();
                let want = from.area_cm2 + share * (to.area_cm2 - from.area_cm2);
                assert!((m.tube.area_cm2 - want).abs() < 1e-12, "dt {dt} t {t}");
                assert!(m.tube.area_cm2 >= prev && m.tube.area_cm2 <= to.area_cm2);
                prev = m.tube.area_cm2;
            }
        }
        let mut m = LipMotion::at(from);
        m.step(&to, 0.005);
        assert!(m.tube.area_cm2 - from.area_cm2 < 0.03 * (to.area_cm2 - from.area_cm2));
    }

    /// n and s are consonants: their commands hold a consonant's share of the syllable, n asks
    /// for the open port, s for none; their lips are the next vowel's.
    #[test]
    fn plans_nasals_and_fricatives_as_consonants() {
        let ps = parse_utterance("a n i s u").unwrap();
        let p = plan_utterance(&ps, 4.0, 120.0).unwrap();
        let c = &p.commands;
        assert_eq!((c[1].kind, c[3].kind), (Kind::Nasal, Kind::Fricative));
        assert!((c[1].offset_s - c[1].onset_s - 0.0875).abs() < 1e-12);
        assert!((c[2].offset_s - c[2].onset_s - 0.1625).abs() < 1e-12);
        assert_eq!((c[1].velum_cm2, c[3].velum_cm2), (NASAL_PORT_CM2, 0.0));
        assert_eq!((c[1].lips, c[3].lips), (c[2].lips, c[4].lips));
        assert!(Kind::Nasal.closes() && !Kind::Fricative.closes());
        let e = parse_utterance("a z a").unwrap_err().to_string();
        assert!(e.contains("n s"), "{e}");
        let s_target = include_str!("../../data/targets/s.csv");
        assert!(crate::control::targets::parse_target_csv(s_target, "s.csv").is_ok());
    }

    #[test]
    fn activation_rises_faster_than_it_falls() {
        let mut a = [0.0; N_UNITS];
        let mut u = [0.0; N_UNITS];
        u[0] = 1.0;
        activation_step(&mut a, &u, TAU_RISE_S);
        assert!((a[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        let mut b = [1.0; N_UNITS];
        activation_step(&mut b, &[0.0; N_UNITS], TAU_RISE_S);
        assert!(b[0] > 1.0 - a[0], "falls slower: {}", b[0]);
    }
}
