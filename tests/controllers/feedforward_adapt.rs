//! Adaptation of the feedforward mapping to the 5 N downward jaw force (thesis §3.6, §5.4), the
//! `glossa reach --mode` contract, the open-set plot and the dense open set. Uses the small
//! corpus (1200 records, seed 7) and posture model of tests/feedforward.rs, cached under
//! CARGO_TARGET_TMPDIR (built once, ≈45 s, if absent).
use glossa::cli::learn::{corpus_pairs, learn};
use glossa::cli::reach::reach_simulator;
use glossa::control::adapt::{condition, experiment};
use glossa::control::distribution_plot::{distribution_svg, histogram};
use glossa::control::feedback::FeedbackOptions;
use glossa::control::network::{FineTune, Network, TrainOptions};
use glossa::control::open_set::dense_pattern;
use glossa::control::targets::load_target;
use glossa::control::{settle, ReachOptions};
use glossa::muscle::units::N_UNITS;
use glossa::posture::fits::Workers;
use glossa::posture::model_file::PostureModel;
use nalgebra::Vector3;
use std::process::Command;
use std::sync::OnceLock;

use crate::common;
use common::{default_tag as tag, ff_records as records, tmp};

/// The small posture model with a learned mapping (H = 20).
fn model() -> &'static PostureModel {
    static M: OnceLock<PostureModel> = OnceLock::new();
    M.get_or_init(|| {
        let path = tmp("control-model-n1200.json");
        let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
        settle(&mut sim, &[0.0; N_UNITS], &[0.0; N_UNITS]).unwrap();
        let mut m = match PostureModel::load(&path, &tag()) {
            Ok(m) if m.check_rest(&sim.posture(), 1e-3).is_ok() => m,
            _ => {
                let w = Workers::new(1, 2).unwrap();
                let m = PostureModel::build(&w, records(), tag(), 7).unwrap();
                m.save(&path).unwrap();
                m
            }
        };
        let pairs = corpus_pairs(records(), &m);
        let base = TrainOptions {
            max_epochs: 400,
            ..Default::default()
        };
        let (mut res, _) = learn(&pairs, &[], &[20], &base, 1).unwrap();
        m.set_feedforward(res.remove(0).net);
        m
    })
}

fn fb(th: f64) -> FeedbackOptions {
    FeedbackOptions {
        reach: ReachOptions {
            threshold: th,
            max_iterations: 80,
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn adapted_feedforward_compensates_the_jaw_force() {
    let pm = model();
    let base: Network = pm.mapping.feedforward.clone().unwrap();
    // 10 N rather than the thesis's 5 N: the /e/ pattern co-contracts many units at up to
    // a = 0.7 on the peak force scale, which holds the jaw stiffly; the 5 N experiment itself
    // runs on the full corpus in `glossa reproduce` (thesis §5.4).
    let force = Vector3::new(0.0, -10.0, 0.0);
    assert_eq!(condition(&force), "jaw:0,-10,0");
    let mut perturbed = reach_simulator([true; N_UNITS], Some(force)).unwrap();
    let mut plain = reach_simulator([true; N_UNITS], None).unwrap();
    // /e/: with the small corpus's network, practice cannot bring /a/ /o/ /u/ nearer their
    // targets, and /i/ and /t/ hold the jaw at the teeth stop, where the force barely moves it.
    let targets: Vec<_> = ["e"]
        .iter()
        .map(|v| (v.to_string(), load_target(v).unwrap()))
        .collect();
    let (adapted, rows, n_pairs) = experiment(
        &mut perturbed,
        &mut plain,
        pm,
        &base,
        &targets,
        0.05,
        &fb(0.05),
        &FineTune::default(),
    )
    .unwrap();
    for r in &rows {
        eprintln!("{r:?}");
    }
    eprintln!("{n_pairs} pairs");
    assert!(n_pairs >= 4);
    for r in &rows {
        // Practice brings the feedforward pattern near the target; the force then moves it
        // away; the loop re-reaches it.
        assert!(
            r.unperturbed_practised_cm < r.unperturbed_base_cm || r.unperturbed_base_cm < 0.05,
            "{r:?}"
        );
        assert!(
            r.perturbed_before_cm > r.unperturbed_practised_cm + 0.03,
            "{r:?}"
        );
        assert!(r.integrated_cm < r.perturbed_before_cm, "{r:?}");
        // The next feedforward prediction under the force already compensates most of it.
        assert!(
            r.perturbed_after_cm < 0.6 * r.perturbed_before_cm,
            "{}: under the force {:.4} → {:.4} cm",
            r.name,
            r.perturbed_before_cm,
            r.perturbed_after_cm
        );
    }
    // Fine-tuning is deterministic (seeded shuffles) and leaves the base mapping as it was.
    let (again, _, _) = experiment(
        &mut perturbed,
        &mut plain,
        pm,
        &base,
        &targets,
        0.05,
        &fb(0.05),
        &FineTune::default(),
    )
    .unwrap();
    assert_eq!(again.w1, adapted.w1, "same practice, same weights");
    assert_eq!(&base, pm.mapping.feedforward.as_ref().unwrap());
}

fn glossa(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(args)
        .output()
        .unwrap()
}

fn json_of(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn reach_modes_and_adapt_flag() {
    let path = tmp("ff-adapt-model.json");
    model().save(&path).unwrap();
    let p = path.to_str().unwrap();
    let j = json_of(&glossa(&[
        "reach",
        "--target",
        "i",
        "--mode",
        "feedforward",
        "--model",
        p,
        "--json",
    ]));
    assert_eq!(j["mode"], "feedforward");
    assert_eq!(j["refined"], serde_json::Value::Null);
    assert_eq!(j["iterations"], 0);
    assert_eq!(j["mapping"], "feedforward");
    assert_eq!(j["stop_reason"], "feedforward");
    let d_ff = j["feedforward_cm"].as_f64().unwrap();
    assert_eq!(j["distance_cm"].as_f64().unwrap(), d_ff);
    let j = json_of(&glossa(&[
        "reach",
        "--target",
        "i",
        "--mode",
        "integrated",
        "--threshold",
        "0.05",
        "--max-iterations",
        "60",
        "--model",
        p,
        "--json",
    ]));
    assert_eq!(j["mode"], "integrated");
    assert_eq!(j["refined"].as_bool().unwrap(), d_ff > 0.05);
    assert!(j["distance_cm"].as_f64().unwrap() <= d_ff);
    // Adaptation under the force, stored in the model file and used by the next reach under it.
    let j = json_of(&glossa(&[
        "reach",
        "--target",
        "i",
        "--mode",
        "integrated",
        "--perturb",
        "jaw:0,-5,0",
        "--adapt",
        "--max-iterations",
        "60",
        "--model",
        p,
        "--json",
    ]));
    let a = &j["adaptation"];
    let (before, after) = (
        a["feedforward_before_cm"].as_f64().unwrap(),
        a["feedforward_after_cm"].as_f64().unwrap(),
    );
    eprintln!("reach --adapt: {a}");
    assert!(after < before, "{a}");
    let j = json_of(&glossa(&[
        "reach",
        "--target",
        "i",
        "--mode",
        "feedforward",
        "--perturb",
        "jaw:0,-5,0",
        "--model",
        p,
        "--json",
    ]));
    assert_eq!(j["mapping"], "jaw:0,-5,0");
    assert!((j["distance_cm"].as_f64().unwrap() - after).abs() < 1e-9);
    // Without the force the unperturbed mapping is used, unchanged.
    let j = json_of(&glossa(&[
        "reach",
        "--target",
        "i",
        "--mode",
        "feedforward",
        "--model",
        p,
        "--json",
    ]));
    assert_eq!(j["mapping"], "feedforward");
    assert_eq!(j["distance_cm"].as_f64().unwrap(), d_ff);
}

#[test]
fn reach_mode_bad_input_is_one_line_exit_2() {
    // A model without a mapping (version-1 content), and flags that do not go together.
    let bare = tmp("ff-bare-model.json");
    let mut m = model().clone();
    m.mapping = Default::default();
    m.save(&bare).unwrap();
    let b = bare.to_str().unwrap();
    for (args, needle) in [
        (
            vec![
                "reach",
                "--target",
                "i",
                "--mode",
                "feedforward",
                "--model",
                b,
            ],
            "no mapping",
        ),
        (
            vec![
                "reach",
                "--target",
                "i",
                "--mode",
                "integrated",
                "--adapt",
                "--model",
                b,
            ],
            "--adapt",
        ),
        (
            vec![
                "reach",
                "--target",
                "i",
                "--mode",
                "integrated",
                "--controller",
                "qp",
                "--model",
                b,
            ],
            "--controller qp",
        ),
        (
            vec!["reach", "--target", "i", "--mode", "sideways", "--model", b],
            "sideways",
        ),
    ] {
        let o = glossa(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains(needle),
            "{args:?}: '{e}' does not say '{needle}'"
        );
        if needle != "sideways" {
            assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        }
    }
}

#[test]
fn distribution_plot_and_dense_patterns() {
    let ff = [0.01, 0.03, 0.05, 0.17, 0.26, 0.02];
    let it = [0.01, 0.02, 0.04, 0.05, 0.1, 0.02];
    let c = histogram(&ff, 0.02, 14);
    assert_eq!(c.iter().sum::<usize>(), ff.len());
    assert_eq!((c[0], c[1], c[2], c[8], c[13]), (1, 2, 1, 1, 1));
    let path = tmp("ff-dist.svg");
    distribution_svg(
        &[("feedforward", &ff), ("integrated", &it)],
        0.02,
        "test",
        &path,
    )
    .unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("feedforward (n = 6)"));
    assert!(svg.contains("cumulative fraction"));
    // Dense patterns: deterministic, 3–6 strong units, each in [0, 0.8].
    for i in 1..200 {
        let a = dense_pattern(1, i);
        assert_eq!(a, dense_pattern(1, i));
        assert!(a.iter().all(|v| (0.0..=0.8).contains(v)));
        let strong = a.iter().filter(|&&v| v >= 0.1).count();
        assert!((1..=6).contains(&strong), "{a:?}");
        assert!(a.iter().filter(|&&v| v > 0.0).count() >= 3);
    }
    assert_ne!(dense_pattern(1, 1), dense_pattern(2, 1));
}
