//! The shipped vowel-space table (`data/vowel-space/table.csv`): the formant-target generator's
//! training set in a compact text form, so a first `glossa reach --formants` reads it instead
//! of solving the sampled postures again.
//!
//! One row per solved posture: its corpus index, the 12 posture points (cm, rounded to
//! [`POSTURE_DECIMALS`] decimals, the corpus's PCA order) and F1–F4 of each lip variant (Hz,
//! rounded to whole Hz; 0 where the tract has no such resonance, four empty fields where the
//! variant could not be heard). The lip tubes are not stored: variant k of posture i is
//! `vowel_space::sample_lips(seed, i, k)`, which depends only on the seed, so the seed, n and
//! lips per posture written in the `# settings:` line restore them exactly.
use super::vowel_space::{sample_lips, Sample};
use crate::error::{GlossaError, Result};
use crate::table::Row;
use std::path::{Path, PathBuf};

/// Decimals of the posture coordinates (cm): 10 µm, a fifth of the smallest reach threshold.
pub const POSTURE_DECIMALS: usize = 3;
/// Where the table lives, relative to a source tree or the working directory.
pub const TABLE_PATH: &str = "data/vowel-space/table.csv";

/// The settings a table was sampled with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableSettings {
    /// Seed of the lip-tube sampler ([`sample_lips`]).
    pub seed: u64,
    /// Number of postures sampled (corpus indices 0 .. n).
    pub n: u64,
    /// Lip variants solved per posture.
    pub lips_per_posture: usize,
}

/// The shipped table: `data/vowel-space/table.csv` under the working directory if it exists,
/// else the one of the source tree this binary was built from; `None` when neither exists.
pub fn shipped_table_path() -> Option<PathBuf> {
    let local = PathBuf::from(TABLE_PATH);
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join(TABLE_PATH);
    [local, built].into_iter().find(|p| p.is_file())
}

/// The column names: index, the 24 posture coordinates, then f1_k..f4_k per lip variant k.
pub fn header(lips_per_posture: usize) -> String {
    let mut h = String::from("index");
    for axis in ["x", "y"] {
        for i in 1..=11 {
            h.push_str(&format!(",t{axis}{i}"));
        }
        h.push_str(&format!(",j{axis}"));
    }
    for k in 0..lips_per_posture {
        for f in 1..=4 {
            h.push_str(&format!(",f{f}_{k}"));
        }
    }
    h
}

/// The table text of `samples` (in index order, as `cli::vowel_space::build` returns them),
/// with a header naming the command that regenerates it.
pub fn to_table(samples: &[Sample], s: &TableSettings) -> String {
    let mut out = format!(
        "# glossa vowel-space table: the formant-target generator's training set (docs: data/vowel-space/README.md)\n\
         # made by: glossa vowel-space --n {} --seed {} --lips-per-posture {} --table {TABLE_PATH}\n\
         # settings: seed={} n={} lips_per_posture={}\n\
         # posture cm to {POSTURE_DECIMALS} decimals, formants Hz to 1 Hz; lip tube k of row i = sample_lips(seed, i, k)\n{}\n",
        s.n,
        s.seed,
        s.lips_per_posture,
        s.seed,
        s.n,
        s.lips_per_posture,
        header(s.lips_per_posture)
    );
    let mut i = 0;
    while i < samples.len() {
        let index = samples[i].index;
        let end = i + samples[i..].iter().take_while(|x| x.index == index).count();
        out.push_str(&row(&samples[i..end], s.lips_per_posture));
        out.push('\n');
        i = end;
    }
    out
}

/// One row: the samples of one posture (its lip variants, some possibly missing).
fn row(group: &[Sample], lips_per_posture: usize) -> String {
    let mut r = group[0].index.to_string();
    for v in &group[0].posture {
        r.push_str(&format!(",{v:.POSTURE_DECIMALS$}"));
    }
    for k in 0..lips_per_posture {
        match group.iter().find(|x| x.variant == k) {
            Some(x) => x
                .formants_hz
                .iter()
                .for_each(|f| r.push_str(&format!(",{f:.0}"))),
            None => r.push_str(",,,,"),
        }
    }
    r
}

fn bad(file: &str, line: usize, msg: impl Into<String>) -> GlossaError {
    GlossaError::Input {
        file: file.into(),
        line,
        msg: msg.into(),
    }
}

/// Parse the `# settings: seed=S n=N lips_per_posture=L` line.
fn parse_settings(line: &str, file: &str, lineno: usize) -> Result<TableSettings> {
    let mut seed = None;
    let mut n = None;
    let mut lips = None;
    for kv in line.split_whitespace() {
        let Some((k, v)) = kv.split_once('=') else {
            continue;
        };
        match k {
            "seed" => seed = v.parse().ok(),
            "n" => n = v.parse().ok(),
            "lips_per_posture" => lips = v.parse().ok().filter(|&l| (1..=16).contains(&l)),
            _ => {}
        }
    }
    match (seed, n, lips) {
        (Some(seed), Some(n), Some(lips_per_posture)) => Ok(TableSettings {
            seed,
            n,
            lips_per_posture,
        }),
        _ => Err(bad(
            file,
            lineno,
            "settings line needs seed=S n=N lips_per_posture=L (1–16)",
        )),
    }
}

/// The table's settings and samples; a malformed line is an error naming `file` and the line.
pub fn parse_table(text: &str, file: &str) -> Result<(TableSettings, Vec<Sample>)> {
    let mut settings = None;
    let mut samples = Vec::new();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let lineno = i + 1;
        let line = raw.trim();
        if let Some(rest) = line.strip_prefix("# settings:") {
            settings = Some(parse_settings(rest, file, lineno)?);
            continue;
        }
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some(s) = settings else {
            return Err(bad(file, lineno, "data before the # settings: line"));
        };
        if !header_seen {
            if line != header(s.lips_per_posture) {
                return Err(bad(
                    file,
                    lineno,
                    "expected the column header `index,tx1,…`",
                ));
            }
            header_seen = true;
            continue;
        }
        samples.extend(parse_row(&Row::split(file, lineno, line), &s)?);
    }
    match settings {
        Some(s) if header_seen => Ok((s, samples)),
        _ => Err(bad(
            file,
            text.lines().count(),
            "no settings line or header",
        )),
    }
}

/// The samples of one row.
fn parse_row(row: &Row, s: &TableSettings) -> Result<Vec<Sample>> {
    let want = 25 + 4 * s.lips_per_posture;
    row.expect_fields(want, "index, 24 posture coordinates, F1–F4 per lip variant")?;
    let index: u64 = row.integer(0, "index")?;
    if index >= s.n {
        return Err(row.error(format!("index {index} not below n = {}", s.n)));
    }
    let coordinate = |k: usize| row.number(k, &format!("posture coordinate {k}"));
    let v: Vec<f64> = (1..25).map(coordinate).collect::<Result<_>>()?;
    let posture: [f64; 24] = std::array::from_fn(|k| v[k]);
    let mut out = Vec::new();
    for variant in 0..s.lips_per_posture {
        let c = 25 + 4 * variant;
        if row.fields[c..c + 4].iter().all(|x| x.is_empty()) {
            continue;
        }
        let formant = |k: usize| row.number(k, &format!("F{} of lip variant {variant}", k - c + 1));
        let hz: Vec<f64> = (c..c + 4).map(formant).collect::<Result<_>>()?;
        if hz.iter().any(|&x| x < 0.0) {
            return Err(row.error(format!("negative formant in lip variant {variant}")));
        }
        out.push(Sample {
            index,
            variant,
            posture,
            lips: sample_lips(s.seed, index, variant),
            formants_hz: std::array::from_fn(|k| hz[k]),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(index: u64, variant: usize) -> Sample {
        Sample {
            index,
            variant,
            posture: std::array::from_fn(|k| k as f64 * 0.1234567 - 1.0),
            lips: sample_lips(3, index, variant),
            formants_hz: [501.4, 1500.6, 2500.0, 0.0],
        }
    }

    #[test]
    fn a_table_round_trips_to_its_rounding_and_restores_the_lips() {
        let s = TableSettings {
            seed: 3,
            n: 10,
            lips_per_posture: 2,
        };
        // Posture 4 lost its second variant; posture 7 has both.
        let samples = vec![sample(4, 0), sample(7, 0), sample(7, 1)];
        let text = to_table(&samples, &s);
        let (back_s, back) = parse_table(&text, "t.csv").unwrap();
        assert_eq!(back_s, s);
        assert_eq!(back.len(), 3);
        for (a, b) in samples.iter().zip(&back) {
            assert_eq!((a.index, a.variant, a.lips), (b.index, b.variant, b.lips));
            assert!(a
                .posture
                .iter()
                .zip(&b.posture)
                .all(|(x, y)| (x - y).abs() <= 5e-4));
            assert!(a
                .formants_hz
                .iter()
                .zip(&b.formants_hz)
                .all(|(x, y)| (x - y).abs() <= 0.5));
        }
    }

    #[test]
    fn a_bad_line_names_the_file_and_line() {
        let s = TableSettings {
            seed: 3,
            n: 10,
            lips_per_posture: 1,
        };
        let text = to_table(&[sample(4, 0)], &s);
        let broken = text.replace(",1501,", ",x,");
        let e = parse_table(&broken, "t.csv").unwrap_err().to_string();
        assert!(e.contains("t.csv") && e.contains('6'), "{e}");
        let e = parse_table("index\n", "t.csv").unwrap_err().to_string();
        assert!(e.contains("settings"), "{e}");
    }
}
