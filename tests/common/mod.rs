//! Helpers shared by the integration tests (each test binary includes this module with
//! `mod common;` and uses what it needs, hence the `dead_code` allowance).
#![allow(dead_code)]
use glossa::posture::corpus::{parse_lines, solve_record, Record, SplitMix64};
use glossa::posture::fits::Workers;
use glossa::posture::model_file::Tag;
use glossa::speaker::mesh::HexMesh;
use nalgebra::Vector3;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

/// A standard normal sample (Box–Muller) from the corpus's SplitMix64 stream.
pub fn gauss(r: &mut SplitMix64) -> f64 {
    let (u, v) = (r.f64().max(1e-300), r.f64());
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// A file in this test run's scratch folder (Cargo's per-target tmp dir).
pub fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// The real ArtiSynth tongue folder in `../shared/reference/` (read there, never copied), or
/// `None` with a skip notice when a fresh clone does not have it.
pub fn artisynth_dir() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/reference/artisynth-tongue");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("skipped: ../shared/reference/artisynth-tongue not found");
        None
    }
}

/// Runs the `glossa` binary built for this test run.
pub fn glossa<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(args)
        .output()
        .expect("glossa binary runs")
}

/// Stdout of a run that must succeed, parsed as one JSON object.
pub fn json_ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// The posture-model tag of the default speaker at level 1 with the default material.
pub fn default_tag() -> Tag {
    Tag {
        speaker: "default-adult-male".into(),
        level: 1,
        material: "neo-hookean".into(),
    }
}

/// Records in the feedforward tests' corpus (seed 7).
pub const FF_CORPUS: u64 = 1200;

/// The feedforward tests' corpus (seed 7, 1200 records), solved once and cached as corpus CSV
/// lines in the scratch folder, so the feedforward test binaries share one solve.
pub fn ff_records() -> &'static Vec<Record> {
    static R: OnceLock<Vec<Record>> = OnceLock::new();
    R.get_or_init(|| {
        let path = tmp("feedforward-corpus-n1200.csv");
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(r) = parse_lines(&text, "cache", 1) {
                if r.len() == FF_CORPUS as usize {
                    return r;
                }
            }
        }
        let w = Workers::new(1, 2).unwrap();
        let idx: Vec<u64> = (0..FF_CORPUS).collect();
        let recs = w.map(&idx, |sim, &i| solve_record(sim, 7, i));
        let text: String = recs.iter().map(|r| r.to_csv() + "\n").collect();
        std::fs::write(&path, text).unwrap();
        recs
    })
}

/// A box [lo, hi] (m) meshed with 2×2×2 hex8 elements, as the tongue mesh is (the rig's box,
/// shifted to `lo`).
pub fn box_mesh_at(lo: [f64; 3], hi: [f64; 3]) -> HexMesh {
    let mut m = glossa::system::rig::box_mesh(
        [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
        [2, 2, 2],
        0.0,
    );
    for p in &mut m.nodes {
        *p += Vector3::new(lo[0], lo[1], lo[2]);
    }
    m
}

/// The default effects with all four contact pairs on, or with contact off.
pub fn effects_with_contact(contact: bool) -> glossa::system::build::EffectOptions {
    glossa::system::build::EffectOptions {
        contact: if contact {
            glossa::system::build::ContactPair::ALL.to_vec()
        } else {
            vec![]
        },
        ..Default::default()
    }
}

/// The factor of the default speaker's muscle law on Eq. 2.7 as printed (1 for the thesis's law,
/// 1/0.174 when F_max is the peak force).
pub fn law_gain() -> f64 {
    static GAIN: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *GAIN.get_or_init(|| {
        glossa::speaker::anatomy::Speaker::default_speaker()
            .muscle_law
            .law()
            .gain
    })
}

/// An activation pattern from (unit name, level) pairs, the rest 0, with the levels on the
/// thesis's force scale (Eq. 2.7 as printed): converted to the default speaker's law, a level
/// gives the same active force at every strain the thesis's law covers, so the solver tests
/// keep their loads whichever law is the default.
pub fn act(pairs: &[(&str, f64)]) -> [f64; glossa::muscle::units::N_UNITS] {
    let mut a = [0.0; glossa::muscle::units::N_UNITS];
    for (n, v) in pairs {
        a[glossa::muscle::units::unit_index(n).unwrap()] = *v / law_gain();
    }
    a
}

/// [`act`] as a `--act` argument.
pub fn act_arg(pairs: &[(&str, f64)]) -> String {
    let a = act(pairs);
    pairs
        .iter()
        .map(|(n, _)| format!("{n}={}", a[glossa::muscle::units::unit_index(n).unwrap()]))
        .collect::<Vec<_>>()
        .join(",")
}

/// The /i/-like closure pressed into the palate: GGp at `g` with the transverse units, MH and JC.
pub fn closure_pattern(g: f64) -> [f64; glossa::muscle::units::N_UNITS] {
    act(&[
        ("GGp", g),
        ("Ta", 1.0),
        ("Tm", 1.0),
        ("Tp", 1.0),
        ("MH", 1.0),
        ("JC", 0.5),
    ])
}

/// A level-1 simulator solving by exact Newton to 1e-11 N: the reference the fast solvers are
/// checked against.
pub fn exact_newton_sim(opts: &glossa::system::build::EffectOptions) -> glossa::sim::Simulator {
    let mut s = glossa::sim::Simulator::new(glossa::model::Model::default_model(1).unwrap(), opts);
    s.set_newton_options(glossa::solve::statics::NewtonOptions {
        tol_force: 1e-11,
        tol_step: 1e-13,
        max_iterations: 100,
        lagged: false,
        ..Default::default()
    });
    s
}

/// The /k/ closure pattern (found by a random search over all units, a ≤ 0.7, on the soft velum;
/// the shipped /k/ target's, data/targets/k.csv): the strongest pattern the tests ship.
pub const VELAR_SEAL: &str = glossa::control::targets::CONSONANT_PATTERNS[1].1;

/// The small posture model of the controller tests (1200-record corpus, seed 7), built once
/// per test binary and cached on disk across runs (checked against the engine's rest first).
pub fn control_model() -> &'static glossa::posture::model_file::PostureModel {
    use glossa::posture::model_file::PostureModel;
    static M: OnceLock<PostureModel> = OnceLock::new();
    M.get_or_init(|| {
        let path = tmp("control-model-n1200.json");
        let zero = [0.0; glossa::muscle::units::N_UNITS];
        let mut sim =
            glossa::cli::reach::reach_simulator([true; glossa::muscle::units::N_UNITS], None)
                .unwrap();
        glossa::control::settle(&mut sim, &zero, &zero).unwrap();
        if let Ok(m) = PostureModel::load(&path, &default_tag()) {
            if m.check_rest(&sim.posture(), 1e-3).is_ok() {
                return m;
            }
        }
        let w = Workers::new(1, 2).unwrap();
        let m = PostureModel::build(&w, ff_records(), default_tag(), 7).unwrap();
        m.save(&path).unwrap();
        m
    })
}
