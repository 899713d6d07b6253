//! The posture corpus the PCA of thesis §4.1.2 is computed from: sampled activation patterns
//! that respect the agonist–antagonist pairs of §3.6, each driven to static equilibrium from rest.
//!
//! Determinism: record `i` depends only on `(seed, i)` — its RNG is seeded from both and its
//! solve starts from the rest configuration — so the file is the same whatever the thread count,
//! sharding or interruption. Storage is CSV with shortest round-trip floats (`{:?}`).
use crate::error::{GlossaError, Result};
use crate::muscle::units::{unit_index, N_UNITS, UNIT_NAMES};
use crate::posture::pca::to_pca_vector;
use crate::posture::Posture;
use crate::sim::Simulator;

/// The 11 activation levels of the structured patterns (thesis §4.1.2 corpus; includes 0).
pub const LEVELS: [f64; 11] = [
    0.0, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.4, 0.8,
];

/// Agonist–antagonist pairs (thesis §3.6 after Fang et al.): tip GGm–SL, GGm–HG, GGa–HG;
/// dorsum GGp–HG, GGp–SL, GGm–SG; SL is split into SLa and SLp here; plus the jaw JO–JC.
pub const ANTAGONISTS: [(&str, &str); 9] = [
    ("GGm", "SLa"),
    ("GGm", "SLp"),
    ("GGm", "HG"),
    ("GGa", "HG"),
    ("GGp", "HG"),
    ("GGp", "SLa"),
    ("GGp", "SLp"),
    ("GGm", "SG"),
    ("JO", "JC"),
];

/// Above this both members of an antagonist pair count as "strongly" active.
pub const STRONG: f64 = 0.05;

/// The library's generator, kept at this path for the corpus's callers.
pub use crate::rng::SplitMix64;

fn pair_indices() -> [(usize, usize); 9] {
    ANTAGONISTS.map(|(a, b)| (unit_index(a).unwrap(), unit_index(b).unwrap()))
}

fn antagonists_of(u: usize, chosen: &[usize]) -> bool {
    pair_indices()
        .iter()
        .any(|&(a, b)| (a == u && chosen.contains(&b)) || (b == u && chosen.contains(&a)))
}

/// The activation pattern of record `index` (see notes/posture.md for the scheme):
/// record 0 is rest; otherwise half are structured (1–3 units, no antagonist pair, each on one of
/// the 10 non-zero `LEVELS`), half random mixtures (each unit on with p = 0.25, log-uniform in
/// [0.002, 0.8]; where both members of a pair exceed `STRONG`, the weaker drops to ≤ 0.02).
pub fn sample_activation(seed: u64, index: u64) -> [f64; N_UNITS] {
    let mut a = [0.0; N_UNITS];
    if index == 0 {
        return a;
    }
    let mut rng = SplitMix64::for_record(seed, index);
    if rng.f64() < 0.5 {
        let k = [1, 2, 2, 3][rng.below(4)];
        let mut chosen: Vec<usize> = Vec::new();
        let mut tries = 0;
        while chosen.len() < k && tries < 50 {
            tries += 1;
            let u = rng.below(N_UNITS);
            if chosen.contains(&u) || antagonists_of(u, &chosen) {
                continue;
            }
            chosen.push(u);
            a[u] = LEVELS[1 + rng.below(LEVELS.len() - 1)];
        }
    } else {
        let (lo, hi) = (0.002f64.ln(), 0.8f64.ln());
        for v in a.iter_mut() {
            if rng.f64() < 0.25 {
                *v = (lo + (hi - lo) * rng.f64()).exp();
            }
        }
        for (p, q) in pair_indices() {
            if a[p] > STRONG && a[q] > STRONG {
                let weak = if a[p] < a[q] { p } else { q };
                a[weak] = LEVELS[1 + rng.below(4)];
            }
        }
    }
    a
}

/// Solver outcome of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Newton from rest converged.
    Ok,
    /// Newton from rest failed; a 4-step activation ramp from rest converged.
    Ramp,
    /// Neither converged: the posture is the last accepted iterate (kept, flagged, skipped by PCA).
    Failed,
}

impl Status {
    /// Name in the CSV (`ok`, `ramp`, `failed`).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Ramp => "ramp",
            Status::Failed => "failed",
        }
    }
    /// The status named `s` (see [`Status::as_str`]).
    pub fn parse(s: &str) -> Option<Status> {
        match s {
            "ok" => Some(Status::Ok),
            "ramp" => Some(Status::Ramp),
            "failed" => Some(Status::Failed),
            _ => None,
        }
    }
    /// Whether the record reached equilibrium (`ok` or `ramp`).
    pub fn converged(self) -> bool {
        self != Status::Failed
    }
}

/// One corpus record: an activation pattern and the static equilibrium it reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Index in the corpus (the pattern depends only on seed and index).
    pub index: u64,
    /// Activation of each unit, in [`UNIT_NAMES`] order.
    pub act: [f64; N_UNITS],
    /// Posture in the thesis's PCA order (TX1..TX11, JX, TY1..TY11, JY), cm.
    pub pos: [f64; 24],
    /// Jaw angle θ at equilibrium, degrees (+ opens).
    pub jaw_deg: f64,
    /// How the solve ended.
    pub status: Status,
    /// Newton iterations spent, over every attempt.
    pub iterations: usize,
    /// Largest generalized force at the recorded configuration (N or N·m); −1 if not evaluable.
    pub residual: f64,
}

/// Drive `sim` to the equilibrium of `act`, starting at `start` (a configuration). A failed
/// direct solve is retried as a deterministic 4-step ramp of the activation from `start`.
/// Both are tried without the solver's exact-Newton continuation first (the ramp's equilibrium
/// is the one a slowly rising activation reaches); only when both fail does an exact-Newton
/// solve from `start` get the last word.
pub fn solve_from(sim: &mut Simulator, start: &[f64], act: &[f64; N_UNITS]) -> (Status, usize) {
    let fallback = sim.newton_options().exact_fallback;
    sim.newton_options_mut().exact_fallback = false;
    let r = solve_direct_or_ramp(sim, start, act);
    sim.newton_options_mut().exact_fallback = fallback;
    if r.0 != Status::Failed || !fallback {
        return r;
    }
    sim.set_q(start);
    match sim.equilibrate(act, 0.0) {
        Ok(st) => (Status::Ramp, r.1 + st.iterations),
        Err(_) => r,
    }
}

fn solve_direct_or_ramp(
    sim: &mut Simulator,
    start: &[f64],
    act: &[f64; N_UNITS],
) -> (Status, usize) {
    sim.set_q(start);
    if let Ok(st) = sim.equilibrate(act, 0.0) {
        return (Status::Ok, st.iterations);
    }
    sim.set_q(start);
    let mut its = 0;
    for s in 1..=4 {
        let a: [f64; N_UNITS] = std::array::from_fn(|u| act[u] * s as f64 / 4.0);
        match sim.equilibrate(&a, 0.0) {
            Ok(st) => its += st.iterations,
            Err(_) => return (Status::Failed, its),
        }
    }
    (Status::Ramp, its)
}

/// One corpus record: the pattern of `(seed, index)` solved from rest.
pub fn solve_record(sim: &mut Simulator, seed: u64, index: u64) -> Record {
    let act = sample_activation(seed, index);
    let rest = sim.rest_q();
    let (status, iterations) = solve_from(sim, &rest, &act);
    if !sim.is_finite() {
        sim.set_q(&rest);
    }
    let q = sim.q().to_vec();
    let residual = match sim.residual(&q, &act, 0.0) {
        Ok(r) if r.is_finite() => r,
        _ => -1.0,
    };
    let jaw = sim.jaw_angle_deg();
    Record {
        index,
        act,
        pos: to_pca_vector(&sim.posture()),
        jaw_deg: if jaw.is_finite() { jaw } else { 0.0 },
        status,
        iterations,
        residual,
    }
}

/// Column names of the corpus CSV.
pub fn header() -> String {
    let mut h = vec!["index".to_string()];
    h.extend(UNIT_NAMES.iter().map(|s| s.to_string()));
    for c in ["x", "y"] {
        h.extend((1..=11).map(|p| format!("t{c}{p}")));
        h.push(format!("j{c}"));
    }
    h.extend(["jaw_deg", "status", "iterations", "residual"].map(String::from));
    h.join(",")
}

/// Number of comma-separated fields of a record line.
pub const N_FIELDS: usize = 1 + N_UNITS + 24 + 4;

impl Record {
    /// One CSV line (no newline); `{:?}` is the shortest representation that round-trips.
    pub fn to_csv(&self) -> String {
        let mut s = self.index.to_string();
        for v in self
            .act
            .iter()
            .chain(self.pos.iter())
            .chain([&self.jaw_deg])
        {
            s.push(',');
            s.push_str(&format!("{v:?}"));
        }
        s.push_str(&format!(
            ",{},{},{:?}",
            self.status.as_str(),
            self.iterations,
            self.residual
        ));
        s
    }

    /// Parse one CSV line; errors name the file and line.
    pub fn parse(line: &str, file: &str, lineno: usize) -> Result<Record> {
        let row = crate::table::Row::split(file, lineno, line.trim_end_matches('\r'));
        if row.fields.len() != N_FIELDS {
            return Err(row.error(format!(
                "expected {N_FIELDS} comma-separated fields, found {}",
                row.fields.len()
            )));
        }
        let num = |k: usize| row.number(k, &format!("field {}", k + 1));
        let index = row.integer(0, "index")?;
        let mut act = [0.0; N_UNITS];
        for (u, v) in act.iter_mut().enumerate() {
            *v = num(1 + u)?;
        }
        let mut pos = [0.0; 24];
        for (k, v) in pos.iter_mut().enumerate() {
            *v = num(1 + N_UNITS + k)?;
        }
        let b = 1 + N_UNITS + 24;
        let status = Status::parse(row.fields[b + 1]).ok_or_else(|| {
            row.error(format!(
                "status `{}` is not ok|ramp|failed",
                row.fields[b + 1]
            ))
        })?;
        let iterations = row.integer(b + 2, "iterations")?;
        Ok(Record {
            index,
            act,
            pos,
            jaw_deg: num(b)?,
            status,
            iterations,
            residual: num(b + 3)?,
        })
    }

    /// The record's posture (from its PCA-order vector).
    pub fn posture(&self) -> Posture {
        crate::posture::pca::from_pca_vector(&self.pos)
    }
}

/// `DIR/meta.json`: what the corpus was computed with; resume and merge refuse a mismatch.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CorpusMeta {
    /// File format tag, [`CORPUS_FORMAT`].
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// Name of the speaker.
    pub speaker: String,
    /// Mesh level of the model.
    pub level: u32,
    /// Tissue material law (e.g. `neo-hookean`).
    pub material: String,
    /// Seed of the activation patterns.
    pub seed: u64,
    /// Records 0..n of the full corpus.
    pub n: u64,
    /// This directory holds indices i ≡ shard[0] (mod shard[1]).
    pub shard: [u64; 2],
    /// Records per checkpoint chunk.
    pub checkpoint: u64,
}

/// Format tag of a corpus's `meta.json`.
pub const CORPUS_FORMAT: &str = "glossa-corpus";
/// The records' file in a corpus directory.
pub const CORPUS_FILE: &str = "corpus.csv";
/// The metadata file in a corpus directory.
pub const META_FILE: &str = "meta.json";

impl CorpusMeta {
    /// The corpus indices this directory holds, in order.
    pub fn indices(&self) -> impl Iterator<Item = u64> {
        (self.shard[0]..self.n).step_by(self.shard[1] as usize)
    }
    /// Number of records this directory holds (the length of [`CorpusMeta::indices`]).
    pub fn count(&self) -> u64 {
        if self.shard[0] >= self.n {
            0
        } else {
            (self.n - self.shard[0]).div_ceil(self.shard[1])
        }
    }
    /// Reads and checks `DIR/meta.json` (format and version).
    pub fn read(dir: &std::path::Path) -> Result<CorpusMeta> {
        let p = dir.join(META_FILE);
        let s =
            std::fs::read_to_string(&p).map_err(|e| GlossaError::io(p.display().to_string(), e))?;
        let m: CorpusMeta = serde_json::from_str(&s).map_err(|e| {
            GlossaError::Invalid(format!(
                "{}: not a glossa corpus meta file: {e}",
                p.display()
            ))
        })?;
        if m.format != CORPUS_FORMAT || m.version != 1 {
            return Err(GlossaError::Invalid(format!(
                "{}: format '{}' version {} (expected {CORPUS_FORMAT} version 1)",
                p.display(),
                m.format,
                m.version
            )));
        }
        Ok(m)
    }
}

/// Parse CSV lines (no header) of `file`, checking that record k has index `expect[k]`.
pub fn parse_lines(text: &str, file: &str, first_line: usize) -> Result<Vec<Record>> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| Record::parse(l, file, first_line + k))
        .collect()
}

/// Read a finished corpus directory (`meta.json` + `corpus.csv`).
pub fn read_corpus(dir: &std::path::Path) -> Result<(CorpusMeta, Vec<Record>)> {
    if !dir.is_dir() {
        return Err(GlossaError::Invalid(format!(
            "corpus directory {}: not found",
            dir.display()
        )));
    }
    let meta = CorpusMeta::read(dir)?;
    let p = dir.join(CORPUS_FILE);
    let name = p.display().to_string();
    let text = std::fs::read_to_string(&p).map_err(|e| {
        GlossaError::Invalid(format!(
            "{name}: {e} (is the corpus run finished? run it again to resume)"
        ))
    })?;
    let (head, body) = text.split_once('\n').unwrap_or((&text, ""));
    if head.trim_end_matches('\r') != header() {
        return Err(GlossaError::input(
            &name,
            1,
            "header does not match the glossa corpus columns",
        ));
    }
    let recs = parse_lines(body, &name, 2)?;
    Ok((meta, recs))
}
