//! `glossa reach`: drive the model to a 12-point posture target with the feedback error learning
//! loop of thesis Fig. 4.4 (Eq. 4.5–4.10) or the ArtiSynth-style QP inverse, from rest; or with
//! the learned feedforward mapping (§4.3), alone or refined by the loop (integrated, Fig. 5.9),
//! and under a perturbation fine-tune the mapping from the loop's pairs (`--adapt`, §5.4).
use crate::control::adapt;
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::integrated;
use crate::control::network::FineTune;
use crate::control::network::Network;
use crate::control::qp::{self, QpOptions};
use crate::control::targets::load_target;
use crate::control::{history_csv, ReachOptions, ReachResult};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::{unit_index, EXTRINSIC, N_UNITS, UNIT_NAMES};
use crate::posture::model_file::{PostureModel, Tag};
use crate::posture::{Posture, N_POINTS};
use crate::sim::Simulator;
use crate::system::build::{ContactPair, EffectOptions};
use clap::{Args, ValueEnum};
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Controller {
    /// Thesis Fig. 4.4 with the dynamic PCA workspace (plus step control and refinement).
    Feedback,
    /// The loop exactly as Fig. 4.4 (no step control, stops after n failures).
    Faithful,
    /// Bounded least squares on finite-difference sensitivities (Stavness et al. 2012).
    Qp,
}

/// How the pattern is found (thesis Fig. 3.2): the learned mapping alone, the feedback loop
/// alone, or the mapping refined by the loop where D > threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    Feedforward,
    Feedback,
    Integrated,
}

/// Reach a posture target (12 points, cm) from rest; contact (all pairs) on.
///
/// Examples:
///   glossa reach --target i --json
///   glossa reach --target my.csv --threshold 0.03 --muscles extrinsic
///   glossa reach --target o --perturb jaw:0,-5,0 --controller qp
///   glossa reach --area-function fant_i.csv --json
///   glossa reach --formants 700,1200 --json
///   glossa reach --wav my_a.wav --json
#[derive(Debug, Args)]
pub struct ReachArgs {
    /// A CSV of 12 rows x_cm,y_cm (tongue tip → root, then the incisor) or a vowel a|i|u|e|o.
    #[arg(
        long,
        required_unless_present_any = ["area_function", "formants", "wav"],
        conflicts_with_all = ["area_function", "formants", "wav"]
    )]
    pub target: Option<String>,
    /// Formants to reach, Hz: F1,F2 or F1,F2,F3 (the auditory loop: it corrects the PCA
    /// posture target and the lip tube until each is within 3 %, or no move improves).
    #[arg(
        long,
        value_name = "F1,F2[,F3]",
        group = "auditory",
        conflicts_with = "area_function"
    )]
    pub formants: Option<String>,
    /// A recording of a steady vowel: its F1–F3 (LPC at 10 kHz over the middle 80 %) become the
    /// formant target (acoustic-to-articulatory inversion of a sound).
    #[arg(
        long,
        value_name = "FILE.wav",
        group = "auditory",
        conflicts_with = "area_function"
    )]
    pub wav: Option<PathBuf>,
    /// With --formants or --wav: `auto` (the default) fits the lip tube, a vowel (a i u e o)
    /// holds its tube.
    #[arg(long, requires = "auditory")]
    pub lips: Option<String>,
    /// With --formants or --wav: a vowel-space sample folder for the target generator to
    /// learn from instead of the shipped table (data/vowel-space/table.csv), built there with
    /// seed 1 if it holds none. Without the shipped table, runs/demo/vowel-space is built.
    #[arg(long, value_name = "DIR", requires = "auditory")]
    pub vowel_space: Option<PathBuf>,
    /// A measured tract to reach (articulatory inversion): `length_cm,area_cm2` rows from the
    /// glottis to the lips, as `glossa acoustics` reads. The activations and a lip tube whose
    /// tract best matches it (log-area distance over the normalised length plus a formant term).
    #[arg(long, value_name = "FILE.csv")]
    pub area_function: Option<PathBuf>,
    /// With --area-function: a speaker file instead of the default speaker.
    #[arg(long, value_name = "FILE.toml", requires = "area_function")]
    pub speaker: Option<PathBuf>,
    /// With --area-function: the largest activation any unit may take.
    #[arg(long, default_value_t = 1.0, value_name = "A")]
    pub max_activation: f64,
    /// Stop when the Eq. 4.5 distance is below this (cm).
    #[arg(long, default_value_t = 0.05)]
    pub threshold: f64,
    /// Units to use: all, extrinsic (thesis Fig. 5.4), all but some (-SG,-HG) or a list (GGp,MH).
    #[arg(long, default_value = "all", allow_hyphen_values = true)]
    pub muscles: String,
    /// External force on the jaw, N: jaw:FX,FY,FZ (e.g. jaw:0,-5,0, thesis §5.4).
    #[arg(long, allow_hyphen_values = true)]
    pub perturb: Option<String>,
    /// Cap on simulated candidate patterns.
    #[arg(long, default_value_t = 300)]
    pub max_iterations: usize,
    #[arg(long, value_enum, default_value = "feedback")]
    pub controller: Controller,
    /// feedforward (the learned mapping, one simulation), feedback (the loop from rest) or
    /// integrated (the mapping, then the loop where D > --threshold).
    #[arg(long, value_enum, default_value = "feedback")]
    pub mode: Mode,
    /// With --mode integrated and --perturb: fine-tune the mapping for that perturbation from
    /// the loop's pairs and store it in the model file (used by later reaches under it).
    #[arg(long)]
    pub adapt: bool,
    /// Posture model file (default: runs/demo/posture-model.json, built on first use).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write every simulated (activation, posture) pair here as CSV (feedforward training data).
    #[arg(long)]
    pub history_csv: Option<PathBuf>,
    /// (The recording replays the accepted candidates: one static solve each.)
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

/// Parse `--muscles`.
pub fn parse_muscles(s: &str) -> Result<[bool; N_UNITS]> {
    let s = s.trim();
    if s == "all" {
        return Ok([true; N_UNITS]);
    }
    if s == "extrinsic" {
        return Ok(std::array::from_fn(|u| EXTRINSIC.contains(&UNIT_NAMES[u])));
    }
    let parts: Vec<&str> = s
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    let minus = parts.first().is_some_and(|p| p.starts_with('-'));
    // Removals start from all units, a list from none.
    let mut m = [minus; N_UNITS];
    for p in &parts {
        let (neg, name) = match p.strip_prefix('-') {
            Some(n) => (true, n),
            None => (false, *p),
        };
        if neg != minus {
            return Err(GlossaError::Invalid(format!(
                "--muscles {s}: mix of removals (-X) and a list; use one form"
            )));
        }
        let u = unit_index(name).ok_or_else(|| {
            GlossaError::Invalid(format!(
                "--muscles: unknown unit '{name}' (all, extrinsic, or of: {})",
                UNIT_NAMES.join(" ")
            ))
        })?;
        m[u] = !minus;
    }
    if !m.iter().any(|&e| e) {
        return Err(GlossaError::Invalid(format!("--muscles {s}: no unit left")));
    }
    Ok(m)
}

/// Parse `--perturb jaw:FX,FY,FZ` (N).
pub fn parse_perturb(s: &str) -> Result<Vector3<f64>> {
    let bad = || GlossaError::Invalid(format!("--perturb {s}: expected jaw:FX,FY,FZ in N"));
    let rest = s.strip_prefix("jaw:").ok_or_else(bad)?;
    let v: Vec<f64> = rest
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad())?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(bad());
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// The simulator of a reach: level 1, all contact pairs, the enabled units, an optional jaw force.
pub fn reach_simulator(
    units: [bool; N_UNITS],
    jaw_force: Option<Vector3<f64>>,
) -> Result<Simulator> {
    let model = Model::default_model(1)?;
    let mut opts = EffectOptions {
        units,
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    if let Some(f) = jaw_force {
        opts.forces.push(("jaw".into(), model.jaw_com, f, 0.0));
    }
    Ok(Simulator::new(model, &opts))
}

/// Load the posture model; without a path, the default one (built on first use, see
/// `cli::default_model`).
pub fn load_model(path: Option<&Path>) -> Result<PostureModel> {
    Ok(load_named(path, false)?.1)
}

/// Load the posture model and give its path; without a path the default one, built on first use
/// and, with `need_mapping`, with its feedforward mapping learned on first use.
pub fn load_named(path: Option<&Path>, need_mapping: bool) -> Result<(PathBuf, PostureModel)> {
    let Some(p) = path else {
        return crate::cli::default_model::ensure_default(need_mapping);
    };
    if !p.exists() {
        return Err(GlossaError::Invalid(format!(
            "posture model {} not found: build it with `glossa corpus --out runs/c2k --n 2000` then `glossa pca --corpus runs/c2k --out {}`, or leave out --model for the default one",
            p.display(),
            p.display()
        )));
    }
    let tag = Tag {
        speaker: "default-adult-male".into(),
        level: 1,
        material: "neo-hookean".into(),
    };
    Ok((p.to_path_buf(), PostureModel::load(p, &tag)?))
}

/// What `glossa reach --json` prints.
#[derive(Serialize)]
pub struct ReachReport {
    /// Eq. 4.5 distance to the target at the end (cm).
    pub distance_cm: f64,
    /// Largest distance of one posture point from its target (cm).
    pub max_point_distance_cm: f64,
    /// Controller iterations.
    pub iterations: usize,
    /// Static solves.
    pub solves: usize,
    /// The reached pattern, by unit name.
    pub activations: BTreeMap<String, f64>,
    /// The reached posture (cm).
    pub posture_cm: [[f64; 2]; N_POINTS],
    /// Jaw opening angle at the end (°).
    pub jaw_angle_deg: f64,
    /// Every candidate the controller simulated.
    pub history: Vec<HistoryReport>,
    /// Why the controller stopped (`feedforward` for the mapping alone).
    pub stop_reason: &'static str,
    /// `feedback`, `faithful` or `qp`.
    pub controller: String,
    /// `feedforward`, `feedback` or `integrated`.
    pub mode: String,
    /// Integrated: whether the feedback stage ran.
    pub refined: Option<bool>,
    /// With the mapping: D of the feedforward pattern (cm).
    pub feedforward_cm: Option<f64>,
    /// With the mapping: `feedforward` or the condition of the adapted mapping used.
    pub mapping: Option<String>,
    /// With --adapt: what the fine-tune did.
    pub adaptation: Option<AdaptationReport>,
    /// Wall time of the reach (ms).
    pub wall_ms: f64,
}

/// One candidate of [`ReachReport`]'s history.
#[derive(Serialize)]
pub struct HistoryReport {
    /// Controller iteration.
    pub iteration: usize,
    /// Its Eq. 4.5 distance to the target (cm).
    pub distance_cm: f64,
    /// Whether the controller kept it.
    pub accepted: bool,
}

/// The fine-tune of `--adapt`.
#[derive(Serialize)]
pub struct AdaptationReport {
    /// The perturbation adapted to.
    pub condition: String,
    /// Pairs this reach added.
    pub new_pairs: u64,
    /// Pairs the adapted mapping has learned from in all.
    pub total_pairs: u64,
    /// Feedforward D under the perturbation before the fine-tune (cm).
    pub feedforward_before_cm: f64,
    /// And after it (cm).
    pub feedforward_after_cm: f64,
    /// The posture model file it was stored in.
    pub model: String,
}

/// The checked request of a posture reach.
struct Request {
    target: Posture,
    enabled: [bool; N_UNITS],
    force: Option<Vector3<f64>>,
    uses_mapping: bool,
}

fn request(args: &ReachArgs) -> Result<Request> {
    if !(args.threshold > 0.0) || !args.threshold.is_finite() {
        return Err(GlossaError::Invalid(format!(
            "--threshold {}: must be a positive number of cm",
            args.threshold
        )));
    }
    let target = load_target(args.target.as_deref().unwrap_or_default())?;
    let enabled = parse_muscles(&args.muscles)?;
    let force = args.perturb.as_deref().map(parse_perturb).transpose()?;
    let uses_mapping = args.mode != Mode::Feedback;
    if uses_mapping && args.controller == Controller::Qp {
        return Err(GlossaError::Invalid(format!(
            "--mode {:?}: the feedforward mapping is refined by the feedback loop; --controller qp only with --mode feedback",
            args.mode
        )
        .to_lowercase()));
    }
    if args.adapt && (args.mode != Mode::Integrated || force.is_none()) {
        return Err(GlossaError::Invalid(
            "--adapt: needs --mode integrated and a --perturb to adapt to".into(),
        ));
    }
    Ok(Request {
        target,
        enabled,
        force,
        uses_mapping,
    })
}

/// What a reach did beyond the controller's result: the feedforward stage and the adaptation.
#[derive(Default)]
struct Extra {
    /// D of the feedforward pattern, and whether the mapping was the adapted one.
    feedforward: Option<(f64, bool)>,
    /// Integrated: whether the feedback stage ran.
    refined: Option<bool>,
    adaptation: Option<AdaptationReport>,
}

/// The posture model and the simulator a reach runs on, settled at rest.
struct Plant {
    model_path: PathBuf,
    pm: PostureModel,
    sim: Simulator,
    rest_q: Vec<f64>,
}

/// The formant target of a steady vowel recording, as `--formants` takes it ("F1,F2,F3").
fn wav_formant_spec(path: &std::path::Path) -> Result<String> {
    let (rate, samples) = crate::acoustics::wav::read_wav(path)?;
    let f = crate::acoustics::lpc::vowel_formants(&samples, f64::from(rate))
        .map_err(|e| GlossaError::Invalid(format!("{}: {e}", path.display())))?;
    Ok(format!("{:.1},{:.1},{:.1}", f[0], f[1], f[2]))
}

/// `glossa reach`.
pub fn run(args: &ReachArgs) -> Result<()> {
    if let Some(path) = &args.area_function {
        return super::reach_area::run(args, path);
    }
    if let Some(spec) = &args.formants {
        return super::reach_formants::run(args, spec);
    }
    if let Some(wav) = &args.wav {
        return super::reach_formants::run(args, &wav_formant_spec(wav)?);
    }
    let req = request(args)?;
    let (model_path, pm) = load_named(args.model.as_deref(), req.uses_mapping)?;
    let t0 = Instant::now();
    let mut sim = reach_simulator(req.enabled, req.force)?;
    let zero = [0.0; N_UNITS];
    crate::control::settle(&mut sim, &zero, &zero)?;
    let mut rec = args.rec.open(&sim)?;
    // A recording reads the controller's accepted states instead of solving them again.
    sim.keep_states(rec.is_some());
    let rest_q = sim.q().to_vec();
    pm.check_rest(&sim.posture(), 1e-3).or_else(|e| {
        if req.force.is_some() {
            Ok(()) // a perturbed rest legitimately differs
        } else {
            Err(e)
        }
    })?;
    let mut plant = Plant {
        model_path,
        pm,
        sim,
        rest_q,
    };
    let (r, extra) = reach(args, &req, &mut plant)?;
    let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    if let Some(r_) = rec.as_mut() {
        let name = args.target.as_deref().unwrap_or_default();
        let lips = crate::control::targets::VOWELS
            .contains(&name)
            .then_some(name);
        crate::record::replay::replay_reach(
            r_,
            &mut plant.sim,
            &plant.rest_q,
            &zero,
            &r.history,
            &req.target,
            lips,
            0,
        )?;
    }
    crate::record::finish(rec)?;
    if let Some(path) = &args.history_csv {
        std::fs::write(path, history_csv(&r.history))
            .map_err(|e| GlossaError::Invalid(format!("{}: {e}", path.display())))?;
    }
    let rep = report(args, &req, &plant.sim, r, extra, wall_ms);
    super::print_report(&rep, args.json, print_text)
}

/// The controller's result, by the feedback loop or QP from rest, or through the mapping.
fn reach(args: &ReachArgs, req: &Request, plant: &mut Plant) -> Result<(ReachResult, Extra)> {
    let ro = ReachOptions {
        threshold: args.threshold,
        max_iterations: args.max_iterations,
        enabled: req.enabled,
    };
    let fb_opts = match args.controller {
        Controller::Faithful => FeedbackOptions::faithful(ro.clone()),
        _ => FeedbackOptions {
            reach: ro.clone(),
            ..Default::default()
        },
    };
    if req.uses_mapping {
        return reach_with_mapping(args, req, plant, &fb_opts);
    }
    let zero = [0.0; N_UNITS];
    let sim = &mut plant.sim;
    let r = match args.controller {
        Controller::Qp => qp::reach(
            sim,
            &req.target,
            &zero,
            &QpOptions {
                reach: ro,
                ..Default::default()
            },
        )?,
        _ => feedback::reach(sim, &plant.pm, &req.target, &zero, &fb_opts)?,
    };
    Ok((r, Extra::default()))
}

/// The mapping's prediction (feedforward), refined by the loop where D > threshold
/// (integrated), and with --adapt the fine-tune from the loop's pairs.
fn reach_with_mapping(
    args: &ReachArgs,
    req: &Request,
    plant: &mut Plant,
    fb_opts: &FeedbackOptions,
) -> Result<(ReachResult, Extra)> {
    let condition = req.force.as_ref().map(adapt::condition);
    let name = plant.model_path.display().to_string();
    let (net, adapted) = plant.pm.mapping_for(&name, condition.as_deref())?;
    let net = net.clone();
    let Plant {
        pm, sim, rest_q, ..
    } = plant;
    let o = if args.mode == Mode::Feedforward {
        feedforward_only(sim, rest_q, pm, &net, &req.target)
    } else {
        integrated::reach(sim, rest_q, pm, &net, &req.target, args.threshold, fb_opts)?
    };
    let mut extra = Extra {
        feedforward: Some((o.feedforward_cm, adapted)),
        refined: (args.mode == Mode::Integrated).then_some(o.refined),
        adaptation: None,
    };
    if args.adapt {
        let cond = condition.unwrap_or_default();
        extra.adaptation = Some(adapt_mapping(plant, &net, &cond, &o, &req.target)?);
    }
    let r = ReachResult {
        activations: o.activations,
        posture: o.posture,
        distance_cm: o.distance_cm,
        iterations: o.iterations,
        solves: o.solves,
        // Feedforward alone, or a feedforward pattern already within TH, stops at once.
        stop_reason: o
            .stop_reason
            .unwrap_or(crate::control::StopReason::Threshold),
        history: o.history,
    };
    Ok((r, extra))
}

/// The mapping's prediction alone: one simulation from rest, as an integrated outcome.
fn feedforward_only(
    sim: &mut Simulator,
    rest_q: &[f64],
    pm: &PostureModel,
    net: &Network,
    target: &Posture,
) -> integrated::Outcome {
    let t = Instant::now();
    let (a, p, d) = integrated::feedforward(sim, rest_q, pm, net, target);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    integrated::Outcome {
        activations: a,
        posture: p,
        distance_cm: d,
        feedforward_cm: d,
        feedforward_ms: ms,
        refined: false,
        iterations: 0,
        ms,
        stop_reason: None,
        solves: 1,
        history: vec![crate::control::Iterate {
            iteration: 0,
            activations: a,
            posture: p,
            distance_cm: d,
            accepted: true,
            state: None,
        }],
    }
}

/// Fine-tune the mapping for `cond` from the reach's pairs, store it in the model file and
/// leave the simulator at the reach's result (for the jaw angle of the report).
fn adapt_mapping(
    plant: &mut Plant,
    net: &Network,
    cond: &str,
    o: &integrated::Outcome,
    target: &Posture,
) -> Result<AdaptationReport> {
    let Plant {
        model_path,
        pm,
        sim,
        rest_q,
    } = plant;
    let previous = pm.adapted(cond).cloned();
    let a = adapt::fine_tune(
        pm,
        net,
        previous.as_ref(),
        cond,
        &[&o.history],
        &FineTune::default(),
    )?;
    let after = integrated::feedforward(sim, rest_q, pm, &a.network, target).2;
    let rep = AdaptationReport {
        condition: cond.to_string(),
        new_pairs: a.pairs - previous.as_ref().map_or(0, |p| p.pairs),
        total_pairs: a.pairs,
        feedforward_before_cm: o.feedforward_cm,
        feedforward_after_cm: after,
        model: model_path.display().to_string(),
    };
    pm.set_adapted(a);
    pm.save(model_path)?;
    let zero = [0.0; N_UNITS];
    crate::control::settle(sim, &zero, &o.activations)?;
    Ok(rep)
}

fn report(
    args: &ReachArgs,
    req: &Request,
    sim: &Simulator,
    r: ReachResult,
    extra: Extra,
    wall_ms: f64,
) -> ReachReport {
    let condition = req.force.as_ref().map(adapt::condition);
    ReachReport {
        distance_cm: r.distance_cm,
        max_point_distance_cm: r.posture.max_distance(&req.target),
        iterations: r.iterations,
        solves: r.solves,
        activations: super::simulate::activation_map(&r.activations),
        posture_cm: r.posture.0,
        jaw_angle_deg: sim.jaw_angle_deg(),
        history: r
            .history
            .iter()
            .map(|h| HistoryReport {
                iteration: h.iteration,
                distance_cm: h.distance_cm,
                accepted: h.accepted,
            })
            .collect(),
        // Feedforward alone does not stop on a criterion: it is one prediction.
        stop_reason: if args.mode == Mode::Feedforward {
            "feedforward"
        } else {
            r.stop_reason.as_str()
        },
        controller: format!("{:?}", args.controller).to_lowercase(),
        mode: format!("{:?}", args.mode).to_lowercase(),
        refined: extra.refined,
        feedforward_cm: extra.feedforward.map(|f| f.0),
        mapping: extra.feedforward.map(|(_, adapted)| match adapted {
            true => condition.unwrap_or_default(),
            false => "feedforward".into(),
        }),
        adaptation: extra.adaptation,
        wall_ms,
    }
}

/// The text printer of `glossa reach`: the feedforward stage, the adaptation, D and the pattern.
fn print_text(r: &ReachReport) {
    if let (Some(d), Some(mapping)) = (r.feedforward_cm, &r.mapping) {
        println!(
            "feedforward D = {d:.4} cm ({} mapping){}",
            if mapping == "feedforward" {
                "unperturbed"
            } else {
                "adapted"
            },
            match r.refined {
                Some(true) => ", refined by the feedback loop",
                Some(false) => ", within the threshold: no feedback stage",
                None => "",
            }
        );
    }
    if let Some(a) = &r.adaptation {
        println!(
            "adapted to {}: feedforward D under it {:.4} → {:.4} cm ({} new pairs) → {}",
            a.condition, a.feedforward_before_cm, a.feedforward_after_cm, a.new_pairs, a.model
        );
    }
    println!(
        "D = {:.4} cm after {} iterations ({} solves, {:.0} ms), stop: {}",
        r.distance_cm, r.iterations, r.solves, r.wall_ms, r.stop_reason
    );
    for n in UNIT_NAMES {
        match r.activations.get(n) {
            Some(&a) if a > 0.0 => println!("  {n:4} {a:.4}"),
            _ => {}
        }
    }
}
