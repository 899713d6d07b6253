//! `glossa demo`: end to end on the default speaker — corpus (cached), posture model (cached),
//! the feedforward network learned from the corpus (cached) with its open-set result, the five
//! vowel targets reached by feedback error learning, each tract's formants and audio, and a
//! summary table.
use crate::acoustics::area3d::Extractor;
use crate::acoustics::{formants, synthesize, wav::write_wav, LipTable, SynthParams, TractOptions};
use crate::cli::{corpus, pca, reach};
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::targets::{load_target, VOWELS};
use crate::control::ReachOptions;
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

/// Run the whole pipeline on the default speaker (first run builds and caches the corpus and
/// the posture model in --out; later runs reuse them).
///
/// Example: glossa demo --out runs/demo
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder for the corpus, the posture model, the WAV files and the summary.
    #[arg(long, default_value = "runs/demo")]
    pub out: PathBuf,
    /// Corpus size (equilibria) for the posture model.
    #[arg(long, default_value_t = 3000)]
    pub n: u64,
    /// Worker threads for the corpus (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Threshold of the feedback loop (cm).
    #[arg(long, default_value_t = 0.05)]
    pub threshold: f64,
    /// (The five reaches follow each other on the iteration timeline, 1000 apart.)
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

/// `glossa demo`.
pub fn run(args: &DemoArgs) -> Result<()> {
    let t_all = Instant::now();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| GlossaError::io(args.out.display().to_string(), e))?;
    let corpus_dir = args.out.join("corpus");
    let model_path = args.out.join("posture-model.json");
    let t0 = Instant::now();
    eprintln!(
        "demo 1/3: corpus of {} equilibria in {} (resumes or reuses what is there)",
        args.n,
        corpus_dir.display()
    );
    corpus::run(&corpus::CorpusArgs::single(
        corpus_dir.clone(),
        args.n,
        1,
        args.jobs,
    ))?;
    let t_corpus = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let mut pm = match reach::load_model(Some(&model_path)) {
        Ok(pm) => {
            eprintln!("demo 2/3: posture model {} (cached)", model_path.display());
            pm
        }
        Err(_) => {
            eprintln!(
                "demo 2/3: PCA, fits and workspaces → {}",
                model_path.display()
            );
            pca::run(&pca::PcaArgs {
                corpus: corpus_dir.clone(),
                components: 6,
                json: false,
                out: Some(model_path.clone()),
                no_model: false,
                jobs: args.jobs,
            })?;
            reach::load_model(Some(&model_path))?
        }
    };
    let t_model = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let learned = learning_step(args, &mut pm, &model_path, &corpus_dir)?;
    let t_learn = t0.elapsed().as_secs_f64();
    eprintln!("demo 3/3: the five vowels, their tracts and audio");
    let table = LipTable::builtin()?;
    let mut rows = Vec::new();
    let mut sim = reach::reach_simulator([true; N_UNITS], None)?;
    let zero = [0.0; N_UNITS];
    let mut rec = args.rec.open(&sim)?;
    // A recording reads the controller's accepted states instead of solving them again.
    sim.keep_states(rec.is_some());
    for (k, v) in VOWELS.iter().copied().enumerate() {
        let target = load_target(v)?;
        sim.reset_to_rest();
        crate::control::settle(&mut sim, &zero, &zero)?;
        let rest_q = sim.q().to_vec();
        let t0 = Instant::now();
        let opts = FeedbackOptions {
            reach: ReachOptions {
                threshold: args.threshold,
                max_iterations: 300,
                enabled: [true; N_UNITS],
            },
            ..Default::default()
        };
        let r = feedback::reach(&mut sim, &pm, &target, &zero, &opts)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if let Some(rc) = rec.as_mut() {
            let (h, off) = (&r.history, 1000 * k);
            crate::record::replay::replay_reach(
                rc,
                &mut sim,
                &rest_q,
                &zero,
                h,
                &target,
                Some(v),
                off,
            )?;
        }
        let af = Extractor::new(sim.model()).tract_with_lips(&sim, &table.get(v)?)?;
        let to = TractOptions::default();
        let f = formants(&af, &to);
        let wav = args.out.join(format!("vowel_{v}.wav"));
        write_wav(
            &wav,
            &synthesize(
                &af,
                &to,
                &SynthParams {
                    f0_hz: 120.0,
                    duration_s: 0.6,
                    sample_rate: 16_000,
                    ..Default::default()
                },
            )?,
            16_000,
        )?;
        // Never NaN in output: a missing formant prints as "–".
        let fz = |i: usize| {
            f.get(i)
                .map(|x| format!("{:.0}", x.freq_hz))
                .unwrap_or_else(|| "–".into())
        };
        let near = match (f.first(), f.get(1)) {
            (Some(a), Some(b)) => crate::acoustics::vowels::nearest_vowel(a.freq_hz, b.freq_hz),
            _ => "?",
        };
        rows.push((
            v,
            r.distance_cm,
            r.iterations,
            ms,
            fz(0),
            fz(1),
            fz(2),
            near,
        ));
    }
    crate::record::finish(rec)?;
    let mut md = String::from("| vowel | D (cm) | iterations | ms | F1 | F2 | F3 | nearest Japanese vowel |\n|---|---|---|---|---|---|---|---|\n");
    for (v, d, it, ms, f1, f2, f3, n) in &rows {
        md.push_str(&format!(
            "| /{v}/ | {d:.4} | {it} | {ms:.0} | {f1} | {f2} | {f3} | /{n}/ |\n"
        ));
    }
    let total = t_all.elapsed().as_secs_f64();
    md.push_str(&format!("\n{learned}\n"));
    md.push_str(&format!("\ncorpus {t_corpus:.1} s, posture model {t_model:.1} s, learning {t_learn:.1} s, total {total:.1} s; audio: {}/vowel_*.wav\n", args.out.display()));
    std::fs::write(args.out.join("summary.md"), &md)
        .map_err(|e| GlossaError::io(args.out.join("summary.md").display().to_string(), e))?;
    print!("{md}");
    Ok(())
}

/// Held-out corpus postures the demo's integrated-control check runs on.
const LEARN_TARGETS: usize = 60;
/// Threshold of the integrated control check (cm; the thesis's tighter one, §5.3).
const LEARN_THRESHOLD: f64 = 0.16;

/// Learning (thesis §4.3, §5.2–5.3): train the feedforward network (H = 20) on the corpus's 70 %
/// split, then run integrated control on held-out postures. The network goes into the posture
/// model file as its mapping (what `reach`, `evaluate` and the dashboard use); the result is
/// cached in --out (`learning.md`), so a cached demo only reads them.
fn learning_step(
    args: &DemoArgs,
    pm: &mut crate::posture::model_file::PostureModel,
    model_path: &std::path::Path,
    corpus_dir: &std::path::Path,
) -> Result<String> {
    use crate::cli::default_model::{DEFAULT_HIDDEN, DEFAULT_SEED};
    use crate::cli::learn::{corpus_pairs, learn};
    use crate::control::integrated::{self, rest_state, Summary};
    use crate::control::network::TrainOptions;
    let result_path = args.out.join("learning.md");
    if let (Some(_), Ok(text)) = (
        &pm.mapping.feedforward,
        std::fs::read_to_string(&result_path),
    ) {
        eprintln!(
            "demo: feedforward mapping in {} (cached)",
            model_path.display()
        );
        return Ok(text.trim_end().to_string());
    }
    eprintln!("demo: learning the feedforward network (H = {DEFAULT_HIDDEN}) from the corpus");
    let (_, recs) = crate::posture::corpus::read_corpus(corpus_dir)?;
    let pairs = corpus_pairs(&recs, pm);
    let (mut trained, test) = learn(
        &pairs,
        &[],
        &[DEFAULT_HIDDEN],
        &TrainOptions::default(),
        DEFAULT_SEED,
    )?;
    let t = trained.remove(0);
    let mut net = t.net;
    net.posture_rest_coords = pm.rest_coords;
    pm.set_feedforward(net.clone());
    pm.save(model_path)?;
    let pm: &crate::posture::model_file::PostureModel = pm;
    let targets: Vec<_> = test
        .iter()
        .take(LEARN_TARGETS)
        .filter_map(|p| recs.iter().find(|r| Some(r.index) == p.index))
        .map(|r| r.posture())
        .collect();
    let mut sim = reach::reach_simulator([true; N_UNITS], None)?;
    let rest_q = rest_state(&mut sim)?;
    let fb = FeedbackOptions {
        reach: ReachOptions {
            threshold: LEARN_THRESHOLD,
            max_iterations: 300,
            enabled: [true; N_UNITS],
        },
        ..Default::default()
    };
    let (mut ff, mut it, mut ms) = (Vec::new(), Vec::new(), Vec::new());
    for target in &targets {
        let o = integrated::reach(&mut sim, &rest_q, pm, &net, target, LEARN_THRESHOLD, &fb)?;
        ff.push(o.feedforward_cm);
        it.push(o.distance_cm);
        ms.push(o.ms);
    }
    let (f, i) = (Summary::of(&ff, &[]), Summary::of(&it, &ms));
    let text = format!(
        "Feedforward network (6 → 20 → 18, {} training pairs): test activation RMS {:.4} (thesis 0.003). On {} held-out postures: feedforward mean D {:.4} cm, {:.1} % within 0.25 cm; integrated control (TH {LEARN_THRESHOLD} cm) mean D {:.4} cm, {:.1} % within {LEARN_THRESHOLD} cm, {:.1} ms per target.",
        pairs.len() - test.len(),
        t.test_rms,
        targets.len(),
        f.mean_cm,
        100.0 * f.within_0_25,
        i.mean_cm,
        100.0 * i.within_0_16,
        i.ms_per_target
    );
    std::fs::write(&result_path, format!("{text}\n"))
        .map_err(|e| GlossaError::io(result_path.display().to_string(), e))?;
    Ok(text)
}
