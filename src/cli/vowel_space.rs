//! `glossa vowel-space`: the model's reachable vowels in the F1–F2 plane
//! ([`crate::control::vowel_space`] samples, [`crate::acoustics::vowel_plane`] geometry).
//!
//! Layout of DIR: `meta.json` (seed, n, lips per posture), `chunks/cNNNNNN.csv` while running
//! (each written whole, so a Ctrl-C at any instant leaves only finished chunks and a rerun
//! resumes), then `samples.csv` (every tract in index order), `vowel-space.svg` and
//! `report.json`. The samples depend only on (seed, index), so the result is the same whatever
//! `--jobs` and however often the run was interrupted.
use super::corpus::write_atomic;
use crate::acoustics::area3d::Extractor;
use crate::acoustics::vowel_plane::{
    convex_hull, coverage, density, reference_sets, Coverage, MeanSet, Pt,
};
use crate::control::vowel_space::{sample_posture, Sample, LIPS_PER_POSTURE};
use crate::control::vowel_table::{parse_table, shipped_table_path, to_table, TableSettings};
use crate::error::{GlossaError, Result};
use crate::posture::fits::Workers;
use crate::system::build::{ContactPair, EffectOptions};
use crate::table::Row;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Postures sampled by default (each heard through [`LIPS_PER_POSTURE`] lip tubes).
pub const DEFAULT_N: u64 = 2000;
/// Where `glossa reach --formants` keeps the table its target generator learns from.
pub const DEFAULT_TABLE_DIR: &str = "runs/demo/vowel-space";
/// Postures per checkpoint chunk.
const CHUNK: u64 = 50;
const SAMPLES_FILE: &str = "samples.csv";

/// Sample reachable postures and lip tubes, compute their formants, draw the F1–F2 plane.
///
/// Examples:
///   glossa vowel-space
///   glossa vowel-space --n 4000 --seed 2 --jobs 2 --out runs/vs4k --json
///   glossa vowel-space --n 2000 --seed 1 --table data/vowel-space/table.csv
#[derive(Debug, Args)]
pub struct VowelSpaceArgs {
    /// Postures to sample (corpus sampler, solved from rest with contact).
    #[arg(long, default_value_t = DEFAULT_N)]
    pub n: u64,
    /// Seed of the postures and lip tubes (the same seed gives the same samples).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory (an existing one with the same settings is resumed).
    #[arg(long, default_value = "runs/vowel-space")]
    pub out: PathBuf,
    /// Lip tubes per posture.
    #[arg(long, default_value_t = LIPS_PER_POSTURE)]
    pub lips_per_posture: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also write the samples as the compact table `glossa reach --formants` ships with
    /// (data/vowel-space/table.csv; data/vowel-space/README.md).
    #[arg(long, value_name = "FILE.csv")]
    pub table: Option<PathBuf>,
    /// Stop after writing this many chunks, as an interruption would (for resume tests).
    #[arg(long, hide = true)]
    pub stop_after_chunks: Option<usize>,
}

/// The format of a sample directory's `meta.json`: its version names the pattern sampler
/// (`control::vowel_space::sample_pattern`), so samples drawn by an older one are not reused.
pub const FORMAT: &str = "glossa-vowel-space-2";

/// The settings a sample directory was made with.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Meta {
    /// [`FORMAT`].
    pub format: String,
    /// Seed of the postures and lip tubes.
    pub seed: u64,
    /// Postures sampled.
    pub n: u64,
    /// Lip tubes per posture.
    pub lips_per_posture: usize,
}

/// What `--json` prints.
#[derive(Debug, serde::Serialize)]
pub struct VowelSpaceReport {
    /// Seed of the samples.
    pub seed: u64,
    /// Postures sampled.
    pub postures: u64,
    /// Tracts with F1–F3 (the points).
    pub tracts: usize,
    /// [F1, F2] of every sampled tract, Hz.
    pub points: Vec<Pt>,
    /// Their convex hull, counter-clockwise, Hz.
    pub hull: Vec<Pt>,
    /// Coverage of each reference set's polygon by the hull (%), with the means inside it.
    pub coverage: Vec<Coverage>,
    /// The plot's path.
    pub svg: String,
    /// False when the run stopped early (--stop-after-chunks); then nothing else is filled.
    pub complete: bool,
    /// Wall time of the run (ms).
    pub wall_ms: f64,
}

fn io(p: &Path) -> impl FnOnce(std::io::Error) -> GlossaError + '_ {
    move |e| GlossaError::io(p.display().to_string(), e)
}

fn chunk_path(dir: &Path, c: u64) -> PathBuf {
    dir.join("chunks").join(format!("c{c:06}.csv"))
}

/// The samples of a chunk file; `None` when it is missing or was cut short (an unfinished last
/// line: the chunk is computed again). A bad row anywhere else is an error at its line.
fn read_chunk(path: &Path) -> Result<Option<Vec<Sample>>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(path)(e)),
    };
    let name = path.display().to_string();
    let last = text.lines().count();
    let mut samples = Vec::with_capacity(last);
    for (i, line) in text.lines().enumerate() {
        match Sample::parse(&Row::split(&name, i + 1, line)) {
            Ok(s) => samples.push(s),
            Err(_) if i + 1 == last && !text.ends_with('\n') => return Ok(None),
            Err(e) => return Err(e),
        }
    }
    Ok(Some(samples))
}

/// Refuse a sample directory made by another sampler version (its `meta.json` names the format).
fn check_format(dir: &Path) -> Result<()> {
    let path = dir.join("meta.json");
    let Ok(t) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let old: Meta = serde_json::from_str(&t)
        .map_err(|e| GlossaError::Invalid(format!("{}: {e}", path.display())))?;
    if old.format != FORMAT {
        return Err(GlossaError::Invalid(format!(
            "{}: holds a vowel space of format {} (this version samples {FORMAT}); remove it or use another --out",
            dir.display(),
            old.format
        )));
    }
    Ok(())
}

fn check_meta(dir: &Path, meta: &Meta) -> Result<()> {
    check_format(dir)?;
    let path = dir.join("meta.json");
    match std::fs::read_to_string(&path) {
        Ok(t) => {
            let old: Meta = serde_json::from_str(&t)
                .map_err(|e| GlossaError::Invalid(format!("{}: {e}", path.display())))?;
            if &old != meta {
                return Err(GlossaError::Invalid(format!(
                    "{}: holds a vowel space with other settings (seed {}, n {}, {} lips per posture); use another --out",
                    dir.display(), old.seed, old.n, old.lips_per_posture
                )));
            }
            Ok(())
        }
        Err(_) => write_atomic(&path, &(serde_json::to_string_pretty(meta).unwrap() + "\n")),
    }
}

/// Sample `meta.n` postures into `dir` (resuming finished chunks) and return every sample, or
/// `None` when stopped after `stop_after` chunks.
pub fn build(
    dir: &Path,
    meta: &Meta,
    jobs: usize,
    stop_after: Option<usize>,
) -> Result<Option<Vec<Sample>>> {
    std::fs::create_dir_all(dir.join("chunks")).map_err(io(dir))?;
    check_meta(dir, meta)?;
    if let Some(s) = read_chunk(&dir.join(SAMPLES_FILE))? {
        return Ok(Some(s));
    }
    let n_chunks = meta.n.div_ceil(CHUNK);
    let mut todo = Vec::new();
    for c in 0..n_chunks {
        if read_chunk(&chunk_path(dir, c))?.is_none() {
            todo.push(c);
        }
    }
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    let w = Workers::with_options(1, jobs, &opts)?;
    let ext = Extractor::new(w.sim().model());
    let pb = ProgressBar::with_draw_target(Some(meta.n), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template("vowel space {bar:40} {pos}/{len} postures, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.set_position(meta.n - todo.iter().map(|&c| chunk_len(meta.n, c)).sum::<u64>());
    for (written, &c) in todo.iter().enumerate() {
        if stop_after.is_some_and(|s| written >= s) {
            pb.finish_and_clear();
            return Ok(None);
        }
        let idx: Vec<u64> = (c * CHUNK..(c * CHUNK + chunk_len(meta.n, c))).collect();
        let per: Vec<Vec<Sample>> = w.map(&idx, |sim, &i| {
            let s = sample_posture(sim, &ext, meta.seed, i, meta.lips_per_posture);
            pb.inc(1);
            s
        });
        let text: String = per.iter().flatten().map(|s| s.to_csv() + "\n").collect();
        write_atomic(&chunk_path(dir, c), &text)?;
    }
    pb.finish_and_clear();
    let mut all = Vec::new();
    for c in 0..n_chunks {
        all.extend(read_chunk(&chunk_path(dir, c))?.ok_or_else(|| {
            GlossaError::Invalid(format!("{}: chunk {c} unreadable", dir.display()))
        })?);
    }
    let text: String = all.iter().map(|s| s.to_csv() + "\n").collect();
    write_atomic(&dir.join(SAMPLES_FILE), &text)?;
    Ok(Some(all))
}

fn chunk_len(n: u64, c: u64) -> u64 {
    CHUNK.min(n - c * CHUNK)
}

/// The target generator's table: with `dir`, the samples there (built with the defaults, seed
/// 1, if absent); else the shipped table ([`shipped_table_path`]); else the samples in
/// [`DEFAULT_TABLE_DIR`], built on first use.
pub fn default_samples(dir: Option<&Path>) -> Result<Vec<Sample>> {
    if dir.is_none() {
        if let Some(path) = shipped_table_path() {
            let text = std::fs::read_to_string(&path).map_err(io(&path))?;
            return Ok(parse_table(&text, &path.display().to_string())?.1);
        }
    }
    let dir = dir.map_or_else(|| PathBuf::from(DEFAULT_TABLE_DIR), Path::to_path_buf);
    check_format(&dir)?;
    if let Some(s) = read_chunk(&dir.join(SAMPLES_FILE))? {
        return Ok(s);
    }
    eprintln!(
        "building the formant-target table (first use): {DEFAULT_N} postures in {} — Ctrl-C is safe, the next run resumes",
        dir.display()
    );
    let meta = Meta {
        format: FORMAT.into(),
        seed: 1,
        n: DEFAULT_N,
        lips_per_posture: LIPS_PER_POSTURE,
    };
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    build(&dir, &meta, jobs, None)?
        .ok_or_else(|| GlossaError::Invalid("table build stopped".into()))
}

/// With `--table`: the samples as the compact table.
fn write_table(path: &Path, samples: &[Sample], meta: &Meta) -> Result<()> {
    let settings = TableSettings {
        seed: meta.seed,
        n: meta.n,
        lips_per_posture: meta.lips_per_posture,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    write_atomic(path, &to_table(samples, &settings))
}

/// The report of a finished sample set (hull, coverage, SVG written to `svg`).
pub fn report(
    samples: &[Sample],
    meta: &Meta,
    svg: &Path,
    sets: &[MeanSet],
) -> Result<VowelSpaceReport> {
    let points: Vec<Pt> = samples
        .iter()
        .filter(|s| s.usable())
        .map(|s| [s.formants_hz[0], s.formants_hz[1]])
        .collect();
    let hull = convex_hull(&points);
    let cov: Vec<Coverage> = sets.iter().map(|s| coverage(s, &hull)).collect();
    std::fs::write(svg, plane_svg(&points, &hull, sets, &cov)).map_err(io(svg))?;
    Ok(VowelSpaceReport {
        seed: meta.seed,
        postures: meta.n,
        tracts: points.len(),
        points,
        hull,
        coverage: cov,
        svg: svg.display().to_string(),
        complete: true,
        wall_ms: 0.0,
    })
}

/// The plotted ranges (Hz): F1 100–1100 downward, F2 3200–400 to the right.
const F1_AXIS: (f64, f64) = (100.0, 1100.0);
const F2_AXIS: (f64, f64) = (400.0, 3200.0);
const COLOURS: [&str; 4] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"];

/// The F1–F2 plane as SVG: density, hull, reference means and their polygons, a legend.
pub fn plane_svg(points: &[Pt], hull: &[Pt], sets: &[MeanSet], cov: &[Coverage]) -> String {
    let (w, h, m) = (720.0, 560.0, 60.0);
    let x = |f2: f64| m + (F2_AXIS.1 - f2) / (F2_AXIS.1 - F2_AXIS.0) * (w - 2.0 * m);
    let y = |f1: f64| m + (f1 - F1_AXIS.0) / (F1_AXIS.1 - F1_AXIS.0) * (h - 2.0 * m);
    let path = |poly: &[Pt]| -> String {
        poly.iter()
            .map(|p| format!("{:.1},{:.1}", x(p[1]), y(p[0])))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    let bins = 48;
    let grid = density(points, F1_AXIS, F2_AXIS, bins);
    let max = grid.iter().flatten().copied().max().unwrap_or(0).max(1) as f64;
    let (bf1, bf2) = (
        (F1_AXIS.1 - F1_AXIS.0) / bins as f64,
        (F2_AXIS.1 - F2_AXIS.0) / bins as f64,
    );
    for (i, row) in grid.iter().enumerate() {
        for (j, &c) in row.iter().enumerate().filter(|&(_, &c)| c > 0) {
            let (f1, f2) = (F1_AXIS.0 + i as f64 * bf1, F2_AXIS.0 + (j + 1) as f64 * bf2);
            s += &format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#444\" fill-opacity=\"{:.3}\"/>\n",
                x(f2), y(f1), x(f2 - bf2) - x(f2), y(f1 + bf1) - y(f1), 0.1 + 0.8 * (c as f64 / max).sqrt()
            );
        }
    }
    s += &format!(
        "<polygon points=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n",
        path(hull)
    );
    for (k, (set, c)) in sets.iter().zip(cov).enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        s += &format!(
            "<polygon points=\"{}\" fill=\"none\" stroke=\"{col}\" stroke-dasharray=\"5,3\"/>\n",
            path(&c.polygon)
        );
        for v in &set.vowels {
            s += &format!(
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"{col}\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"{col}\">{}</text>\n",
                x(v.f2), y(v.f1), x(v.f2) + 5.0, y(v.f1) - 4.0, v.label
            );
        }
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{col}\">{}: {:.0} % covered</text>\n",
            w - m - 200.0,
            h - m - 14.0 * (sets.len() - k) as f64,
            set.name,
            c.coverage_pct
        );
    }
    s + &axes_svg(w, h, m, &x, &y) + "</svg>\n"
}

fn axes_svg(w: f64, h: f64, m: f64, x: &dyn Fn(f64) -> f64, y: &dyn Fn(f64) -> f64) -> String {
    let mut s = format!(
        "<rect x=\"{m}\" y=\"{m}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
        w - 2.0 * m,
        h - 2.0 * m
    );
    for f2 in (500..=3000).step_by(500) {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{f2}</text>\n",
            x(f2 as f64),
            m - 8.0
        );
    }
    for f1 in (200..=1000).step_by(200) {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{f1}</text>\n",
            m - 6.0,
            y(f1 as f64) + 4.0
        );
    }
    s + &format!(
        "<text x=\"{:.1}\" y=\"20\" text-anchor=\"middle\">F2 (Hz) — decreasing to the right</text>\n<text x=\"16\" y=\"{:.1}\" transform=\"rotate(-90 16 {:.1})\" text-anchor=\"middle\">F1 (Hz) — increasing downward</text>\n",
        w / 2.0, h / 2.0, h / 2.0
    )
}

/// `glossa vowel-space`.
pub fn run(args: &VowelSpaceArgs) -> Result<()> {
    let rep = run_report(args)?;
    super::print_report(&rep, args.json, print_report)
}

fn run_report(args: &VowelSpaceArgs) -> Result<VowelSpaceReport> {
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if args.n == 0 || !(1..=256).contains(&jobs) || !(1..=16).contains(&args.lips_per_posture) {
        return Err(GlossaError::Invalid(
            "--n must be at least 1, --jobs in 1..=256, --lips-per-posture in 1..=16".into(),
        ));
    }
    let meta = Meta {
        format: FORMAT.into(),
        seed: args.seed,
        n: args.n,
        lips_per_posture: args.lips_per_posture,
    };
    let t0 = Instant::now();
    let Some(samples) = build(&args.out, &meta, jobs, args.stop_after_chunks)? else {
        eprintln!("{}: stopped early; run again to resume", args.out.display());
        return Ok(VowelSpaceReport {
            seed: meta.seed,
            postures: meta.n,
            tracts: 0,
            points: vec![],
            hull: vec![],
            coverage: vec![],
            svg: String::new(),
            complete: false,
            wall_ms: t0.elapsed().as_secs_f64() * 1e3,
        });
    };
    if let Some(path) = &args.table {
        write_table(path, &samples, &meta)?;
    }
    let mut rep = report(
        &samples,
        &meta,
        &args.out.join("vowel-space.svg"),
        &reference_sets()?,
    )?;
    rep.wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    let json = serde_json::to_string(&rep).map_err(|e| GlossaError::Invalid(e.to_string()))?;
    write_atomic(&args.out.join("report.json"), &json)?;
    Ok(rep)
}

fn print_report(r: &VowelSpaceReport) {
    if !r.complete {
        return;
    }
    println!(
        "{} postures → {} tracts with F1–F3; hull of {} points; plot {}",
        r.postures,
        r.tracts,
        r.hull.len(),
        r.svg
    );
    let (f1, f2) = r.points.iter().fold(
        ((f64::INFINITY, 0.0f64), (f64::INFINITY, 0.0f64)),
        |((a, b), (c, d)), p| ((a.min(p[0]), b.max(p[0])), (c.min(p[1]), d.max(p[1]))),
    );
    println!(
        "F1 {:.0}–{:.0} Hz, F2 {:.0}–{:.0} Hz",
        f1.0, f1.1, f2.0, f2.1
    );
    for c in &r.coverage {
        println!(
            "  {:<16} {:5.1} % of its polygon covered; means inside: {}",
            c.set,
            c.coverage_pct,
            c.means_inside.join(" ")
        );
    }
    println!("{:.1} s", r.wall_ms / 1e3);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::LipTube;

    fn sample(index: u64) -> Sample {
        Sample {
            index,
            variant: 0,
            posture: [0.5; 24],
            lips: LipTube {
                area_cm2: 1.0,
                length_cm: 1.5,
            },
            formants_hz: [500.0, 1500.0, 2500.0, 3500.0],
        }
    }

    #[test]
    fn a_cut_chunk_is_recomputed_and_a_bad_row_is_an_error_at_its_line() {
        let dir = std::env::temp_dir().join(format!("glossa-chunk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c000000.csv");
        let whole = format!("{}\n{}\n", sample(0).to_csv(), sample(1).to_csv());
        std::fs::write(&path, &whole).unwrap();
        assert_eq!(read_chunk(&path).unwrap(), Some(vec![sample(0), sample(1)]));
        std::fs::write(&path, &whole[..whole.len() - 20]).unwrap();
        assert_eq!(read_chunk(&path).unwrap(), None);
        std::fs::write(&path, format!("1,2,3\n{}\n", sample(1).to_csv())).unwrap();
        let e = read_chunk(&path).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}:1: ", path.display())), "{e}");
        assert_eq!(read_chunk(&dir.join("absent.csv")).unwrap(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
