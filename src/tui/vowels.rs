//! The formant-target mode's data: the published vowel means a target can be picked from, the
//! parser of a typed target, and the reachable vowel space behind the F1–F2 panel — read from a
//! file given at start, or sampled on a thread of its own so the dashboard starts at once.
use super::messages::{Reply, VowelSpace};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::auditory::FormantTarget;
use crate::acoustics::vowel_plane::{convex_hull, MeanSet, Pt};
use crate::control::vowel_space::{sample_posture, Sample, LIPS_PER_POSTURE};
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use std::path::Path;
use std::sync::mpsc::{channel, Receiver, Sender};

/// Postures of the background sample by default (each heard through [`LIPS_PER_POSTURE`] lip
/// tubes): enough for the target generator's table (`target_generator::MIN_ENTRIES`) with
/// room to spare, small enough to finish in seconds.
pub const SAMPLE_POSTURES: u64 = 100;
/// Seed of the background sample: `glossa vowel-space`'s default, so its postures are the
/// first ones of that command's default run.
pub const SAMPLE_SEED: u64 = 1;
/// The background sample reports its hull after this many postures.
const REPORT_EVERY: u64 = 5;
/// Where `glossa reach --formants` built its table before one was shipped; used when no
/// `--vowel-space` is given and the shipped table is absent.
pub const DEFAULT_TABLE: &str = "runs/demo/vowel-space/samples.csv";

/// A formant target picked in the dashboard: a published mean (its F1, F2) or typed numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct FormantChoice {
    /// How the panels name it: `japanese /a/` or `700,1200 Hz`.
    pub label: String,
    /// The formants to reach.
    pub target: FormantTarget,
    /// Index into the flat list of means ([`mean_list`]) when it is one.
    pub mean: Option<usize>,
}

/// Every mean of every set, in file order, as (set index, vowel index).
pub fn mean_list(sets: &[MeanSet]) -> Vec<(usize, usize)> {
    sets.iter()
        .enumerate()
        .flat_map(|(s, set)| (0..set.vowels.len()).map(move |v| (s, v)))
        .collect()
}

/// The target of mean `k` of [`mean_list`]: its F1 and F2 (the plane the panel draws).
pub fn mean_choice(sets: &[MeanSet], k: usize) -> Option<FormantChoice> {
    let (s, v) = *mean_list(sets).get(k)?;
    let (set, m) = (&sets[s], &sets[s].vowels[v]);
    Some(FormantChoice {
        label: format!("{} /{}/", set.name, m.label),
        target: FormantTarget::new(vec![m.f1, m.f2]).ok()?,
        mean: Some(k),
    })
}

/// A typed target: `F1,F2[,F3]` in Hz, or a mean as `LABEL` (Japanese) or `SET/LABEL`
/// (`hillenbrand/ɑ`). The error is one line saying what is wrong.
pub fn parse_choice(s: &str, sets: &[MeanSet]) -> std::result::Result<FormantChoice, String> {
    let s = s.trim();
    if s.is_empty() {
        return Err("formants: type F1,F2 (Hz), e.g. 700,1200, or a vowel such as a".into());
    }
    if s.contains(',') || s.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.') {
        let target = FormantTarget::parse(s)
            .map_err(|e| e.to_string().replacen("--formants", "formants", 1))?;
        let label = format!(
            "{} Hz",
            target
                .hz
                .iter()
                .map(|f| format!("{f:.0}"))
                .collect::<Vec<_>>()
                .join(",")
        );
        return Ok(FormantChoice {
            label,
            target,
            mean: None,
        });
    }
    let (set, label) = s.split_once('/').unwrap_or(("japanese", s));
    let list = mean_list(sets);
    let k = list
        .iter()
        .position(|&(si, vi)| sets[si].name == set && sets[si].vowels[vi].label == label)
        .ok_or_else(|| {
            let names: Vec<&str> = sets.iter().map(|x| x.name.as_str()).collect();
            format!(
                "formants '{s}': expected F1,F2[,F3] in Hz or a vowel mean LABEL / SET/LABEL \
                 (sets: {})",
                names.join(", ")
            )
        })?;
    mean_choice(sets, k).ok_or_else(|| format!("formants '{s}': the mean is not a valid target"))
}

/// Where the F1–F2 panel's hull and the auditory loop's table come from (`--vowel-space`).
#[derive(Debug, Clone)]
pub enum VowelSpaceInput {
    /// Vowel-space samples (`samples.csv` of `glossa vowel-space --out DIR`, or `glossa reach
    /// --formants`' table): the hull, and the target generator's table.
    Samples {
        /// The file read.
        source: String,
        /// Its samples.
        samples: Vec<Sample>,
    },
    /// A `glossa vowel-space --json` report: its hull; the generator's table is still sampled
    /// in the background (a report holds formants, not postures).
    Report {
        /// The file read.
        source: String,
        /// The report's hull, Hz.
        hull: Vec<Pt>,
        /// The report's tract count.
        tracts: usize,
    },
}

/// Read `--vowel-space PATH`: a directory holding `samples.csv`, a samples CSV, or a report
/// JSON. Any error is one line naming the file.
pub fn load_input(path: &Path) -> Result<VowelSpaceInput> {
    let file = if path.is_dir() {
        path.join("samples.csv")
    } else {
        path.to_path_buf()
    };
    let name = file.display().to_string();
    let text = std::fs::read_to_string(&file).map_err(|e| GlossaError::io(&name, e))?;
    if name.ends_with(".json") {
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
        let hull: Vec<Pt> = serde_json::from_value(v["hull"].clone()).map_err(|_| {
            GlossaError::Invalid(format!(
                "{name}: no `hull` [[F1, F2], …] (expected `glossa vowel-space --json` output)"
            ))
        })?;
        let tracts = v["tracts"].as_u64().unwrap_or(0) as usize;
        return Ok(VowelSpaceInput::Report {
            source: name,
            hull,
            tracts,
        });
    }
    let samples = crate::table::rows(&text, &name)
        .map(|row| Sample::parse(&row))
        .collect::<Result<Vec<_>>>()?;
    Ok(VowelSpaceInput::Samples {
        source: name,
        samples,
    })
}

/// The default input: the table `glossa reach --formants` reads (the shipped one,
/// `data/vowel-space/table.csv`), so the dashboard's first guesses are the command's; else
/// [`DEFAULT_TABLE`] when it exists and reads; else none (sample).
pub fn default_input() -> Option<VowelSpaceInput> {
    if let Some(path) = crate::control::vowel_table::shipped_table_path() {
        let text = std::fs::read_to_string(&path).ok()?;
        let source = path.display().to_string();
        let (_, samples) = crate::control::vowel_table::parse_table(&text, &source).ok()?;
        return Some(VowelSpaceInput::Samples { source, samples });
    }
    let p = Path::new(DEFAULT_TABLE);
    p.exists().then(|| load_input(p).ok()).flatten()
}

/// (F1, F2) of the usable samples.
pub fn points(samples: &[Sample]) -> Vec<Pt> {
    samples
        .iter()
        .filter(|s| s.usable())
        .map(|s| [s.formants_hz[0], s.formants_hz[1]])
        .collect()
}

/// The panel's view of a sample set.
pub fn space_of(samples: &[Sample], source: &str) -> VowelSpace {
    let p = points(samples);
    VowelSpace {
        hull: convex_hull(&p),
        tracts: p.len(),
        source: source.to_string(),
        progress: None,
        table_ready: true,
    }
}

/// Sample `n` postures (seed [`SAMPLE_SEED`]) on a thread of its own, with a simulator of its
/// own (contact on, as `glossa vowel-space`). Every [`REPORT_EVERY`] postures it sends the
/// growing hull to `reply` (or, with `fixed`, that hull with the progress); at the end the
/// samples go to the returned receiver, which the worker reads when the auditory loop first
/// needs its table. It ends early when the dashboard has gone.
pub fn spawn_sampler(
    n: u64,
    fixed: Option<VowelSpace>,
    reply: Sender<Reply>,
) -> Receiver<Vec<Sample>> {
    let (ttx, trx) = channel();
    let spawned = std::thread::Builder::new()
        .name("glossa-vowel-space".into())
        .spawn(move || {
            let report = |samples: &[Sample], done: u64, ready: bool| {
                let mut vs = match &fixed {
                    Some(f) => f.clone(),
                    None => space_of(samples, "background sample"),
                };
                vs.progress = Some((done, n));
                vs.table_ready = ready;
                reply.send(Reply::VowelSpace(vs)).is_ok()
            };
            let r = (|| -> Result<()> {
                let mut sim = crate::cli::reach::reach_simulator([true; N_UNITS], None)?;
                let ext = Extractor::new(sim.model());
                let mut samples = Vec::new();
                for i in 0..n {
                    samples.extend(sample_posture(
                        &mut sim,
                        &ext,
                        SAMPLE_SEED,
                        i,
                        LIPS_PER_POSTURE,
                    ));
                    if (i + 1) % REPORT_EVERY == 0 && i + 1 < n && !report(&samples, i + 1, false) {
                        return Ok(());
                    }
                }
                let _ = ttx.send(samples.clone());
                report(&samples, n, true);
                Ok(())
            })();
            if let Err(e) = r {
                let mut vs = fixed.clone().unwrap_or_default();
                vs.source = format!("background sample failed: {e}");
                let _ = reply.send(Reply::VowelSpace(vs));
            }
        });
    if let Err(e) = spawned {
        // Without the thread the table never comes; the receiver then reports a closed channel.
        eprintln!("glossa tui: cannot start the vowel-space sample: {e}");
    }
    trx
}
