//! The measurements of docs/design/control.md (issue 5), as ignored tests that print tables:
//!   cargo test --release --test control_experiments -- --ignored --nocapture --test-threads 1
//! They use the default posture model `runs/demo/posture-model.json` (built on first use,
//! as `glossa demo` does). Each table prints the load average (/proc/loadavg) when it starts:
//! wall times on a shared machine are upper bounds.
// Index loops over the 18 units mirror the thesis's per-unit tables.
#![allow(clippy::needless_range_loop)]
use crate::common::gauss;
use glossa::cli::reach::{load_model, reach_simulator};
use glossa::control::feedback::{self, workspace_vectors, FeedbackOptions};
use glossa::control::jaw::{force_moment, release_stop, stop_moment};
use glossa::control::qp::{self, QpOptions};
use glossa::control::targets::{load_target, VOWELS};
use glossa::control::{settle, ReachOptions, ReachResult};
use glossa::muscle::units::{unit_index, N_UNITS, UNIT_NAMES};
use glossa::posture::corpus::SplitMix64;
use glossa::posture::model_file::PostureModel;
use glossa::posture::Posture;
use nalgebra::Vector3;
use std::time::Instant;

fn pm() -> PostureModel {
    load_model(None).expect("default posture model")
}

/// The 1, 5 and 15 min load averages, to state with every wall time.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

#[derive(Clone, Copy, PartialEq)]
enum Ctl {
    Feedback,
    Faithful,
    Qp,
}

/// Reach from rest; returns the result and the wall time (ms, including the rest solve).
fn run(
    pm: &PostureModel,
    target: &Posture,
    ctl: Ctl,
    units: [bool; N_UNITS],
    force: Option<Vector3<f64>>,
    start: Option<&[f64; N_UNITS]>,
    threshold: f64,
) -> (ReachResult, f64) {
    let t0 = Instant::now();
    let mut sim = reach_simulator(units, force).unwrap();
    let zero = [0.0; N_UNITS];
    settle(&mut sim, &zero, &zero).unwrap();
    let a0 = start.copied().unwrap_or(zero);
    if start.is_some() {
        settle(&mut sim, &zero, &a0).unwrap();
    }
    let ro = ReachOptions {
        enabled: units,
        threshold,
        ..Default::default()
    };
    let r = match ctl {
        Ctl::Feedback => feedback::reach(
            &mut sim,
            pm,
            target,
            &a0,
            &FeedbackOptions {
                reach: ro,
                ..Default::default()
            },
        ),
        Ctl::Faithful => feedback::reach(&mut sim, pm, target, &a0, &FeedbackOptions::faithful(ro)),
        Ctl::Qp => qp::reach(
            &mut sim,
            target,
            &a0,
            &QpOptions {
                reach: ro,
                ..Default::default()
            },
        ),
    }
    .unwrap();
    (r, t0.elapsed().as_secs_f64() * 1e3)
}

fn row(name: &str, r: &ReachResult, ms: f64) {
    println!(
        "| {name} | {:.4} | {} | {} | {:.0} | {} |",
        r.distance_cm,
        r.iterations,
        r.solves,
        ms,
        r.stop_reason.as_str()
    );
}

#[test]
#[ignore]
fn vowels_from_rest() {
    let pm = pm();
    for (ctl, name) in [
        (Ctl::Feedback, "feedback"),
        (Ctl::Faithful, "faithful"),
        (Ctl::Qp, "qp"),
    ] {
        println!("\n{name} (load {})\n| vowel | D (cm) | iterations | solves | wall (ms) | stop |\n|---|---|---|---|---|---|", load());
        for v in VOWELS {
            let t = load_target(v).unwrap();
            let (r, ms) = run(&pm, &t, ctl, [true; N_UNITS], None, None, 0.05);
            row(&format!("/{v}/"), &r, ms);
        }
    }
}

#[test]
#[ignore]
fn random_and_noisy_targets() {
    let pm = pm();
    println!("\nrandom held-out patterns (3-5 units, a ~ U[0.05, 0.5], SplitMix64 seed 4242; D from rest > 0.15 cm), load {}\n| target | D rest | feedback D | its | solves | ms | stop | qp D | qp its | qp ms |\n|---|---|---|---|---|---|---|---|---|---|", load());
    let mut ds = Vec::new();
    let mut rng = SplitMix64(4242);
    let mut k = 0;
    while k < 8 {
        let mut a = [0.0; N_UNITS];
        let n = 3 + rng.below(3);
        for _ in 0..n {
            a[rng.below(N_UNITS)] = 0.05 + 0.45 * rng.f64();
        }
        let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
        let zero = [0.0; N_UNITS];
        settle(&mut sim, &zero, &zero).unwrap();
        let Ok(t) = settle(&mut sim, &zero, &a) else {
            continue;
        };
        let d_rest = t.distance(&pm.rest_posture);
        if d_rest < 0.15 {
            continue;
        }
        k += 1;
        let (r, ms) = run(&pm, &t, Ctl::Feedback, [true; N_UNITS], None, None, 0.05);
        let (q, qms) = run(&pm, &t, Ctl::Qp, [true; N_UNITS], None, None, 0.05);
        ds.push(r.distance_cm);
        let pat: Vec<String> = (0..N_UNITS)
            .filter(|&u| a[u] > 0.0)
            .map(|u| format!("{} {:.2}", UNIT_NAMES[u], a[u]))
            .collect();
        println!(
            "| {} | {:.3} | {:.4} | {} | {} | {:.0} | {} | {:.4} | {} | {:.0} |",
            pat.join(", "),
            d_rest,
            r.distance_cm,
            r.iterations,
            r.solves,
            ms,
            r.stop_reason.as_str(),
            q.distance_cm,
            q.iterations,
            qms
        );
    }
    ds.sort_by(f64::total_cmp);
    println!("median D (feedback) {:.4}", (ds[3] + ds[4]) / 2.0);

    println!("\nnoisy vowel targets (sigma 0.05 cm per coordinate, SplitMix64 seed 5), TH 0.001, load {}\n| vowel | D(noisy, clean) | feedback D | its | solves | ms | stop | qp D (best) | qp its | qp solves | qp ms | feedback - best |\n|---|---|---|---|---|---|---|---|---|---|---|---|", load());
    let mut rng = SplitMix64(5);
    for v in VOWELS {
        let clean = load_target(v).unwrap();
        let mut t = clean;
        for p in t.0.iter_mut() {
            p[0] += 0.05 * gauss(&mut rng);
            p[1] += 0.05 * gauss(&mut rng);
        }
        let (r, ms) = run(&pm, &t, Ctl::Feedback, [true; N_UNITS], None, None, 0.001);
        // Best reachable D estimated by the QP run to convergence.
        let (q, qms) = run(&pm, &t, Ctl::Qp, [true; N_UNITS], None, None, 0.001);
        println!(
            "| /{v}/ | {:.4} | {:.4} | {} | {} | {:.0} | {} | {:.4} | {} | {} | {:.0} | {:+.4} |",
            t.distance(&clean),
            r.distance_cm,
            r.iterations,
            r.solves,
            ms,
            r.stop_reason.as_str(),
            q.distance_cm,
            q.iterations,
            q.solves,
            qms,
            r.distance_cm - q.distance_cm
        );
    }
}

/// TH = 0.01 with all units (feedback and QP), and the extrinsic units only (thesis Fig. 5.4).
#[test]
#[ignore]
fn th_001_and_extrinsic_only() {
    let pm = pm();
    let ext: [bool; N_UNITS] =
        std::array::from_fn(|u| glossa::muscle::units::EXTRINSIC.contains(&UNIT_NAMES[u]));
    println!("\nTH 0.01, load {}\n| vowel | all fb: D | its | solves | ms | stop | all qp: D | its | solves | ms | ext fb: D | its | solves | ms | stop | ext qp: D | its | ms |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", load());
    for v in VOWELS {
        let t = load_target(v).unwrap();
        let (a, ams) = run(&pm, &t, Ctl::Feedback, [true; N_UNITS], None, None, 0.01);
        let (aq, aqms) = run(&pm, &t, Ctl::Qp, [true; N_UNITS], None, None, 0.01);
        let (e, ms) = run(&pm, &t, Ctl::Feedback, ext, None, None, 0.01);
        let (q, qms) = run(&pm, &t, Ctl::Qp, ext, None, None, 0.01);
        println!(
            "| /{v}/ | {:.4} | {} | {} | {:.0} | {} | {:.4} | {} | {} | {:.0} | {:.4} | {} | {} | {:.0} | {} | {:.4} | {} | {:.0} |",
            a.distance_cm,
            a.iterations,
            a.solves,
            ams,
            a.stop_reason.as_str(),
            aq.distance_cm,
            aq.iterations,
            aq.solves,
            aqms,
            e.distance_cm,
            e.iterations,
            e.solves,
            ms,
            e.stop_reason.as_str(),
            q.distance_cm,
            q.iterations,
            qms
        );
    }
    println!("\nextrinsic only, TH 0.05, load {}\n| vowel | ext fb: D | its | ms | stop |\n|---|---|---|---|---|", load());
    for v in VOWELS {
        let t = load_target(v).unwrap();
        let (e, ms) = run(&pm, &t, Ctl::Feedback, ext, None, None, 0.05);
        println!(
            "| /{v}/ | {:.4} | {} | {:.0} | {} |",
            e.distance_cm,
            e.iterations,
            ms,
            e.stop_reason.as_str()
        );
    }
}

/// Reach `target` from the simulator's current state, the equilibrium of `a0`.
fn reach_in(
    sim: &mut glossa::sim::Simulator,
    pm: &PostureModel,
    target: &Posture,
    ctl: Ctl,
    a0: &[f64; N_UNITS],
) -> (ReachResult, f64) {
    let t0 = Instant::now();
    let ro = ReachOptions::default();
    let r = match ctl {
        Ctl::Qp => qp::reach(
            sim,
            target,
            a0,
            &QpOptions {
                reach: ro,
                ..Default::default()
            },
        ),
        _ => feedback::reach(
            sim,
            pm,
            target,
            a0,
            &FeedbackOptions {
                reach: ro,
                ..Default::default()
            },
        ),
    }
    .unwrap();
    (r, t0.elapsed().as_secs_f64() * 1e3)
}

/// Thesis §5.4: 5 N down on the jaw's centre of mass at /i/ and /o/. Per vowel: the pattern the
/// loop reaches, and — where the teeth stop carries part of the jaw's closing moment — the same
/// pattern with JC lowered to the least that keeps D within 0.005 cm (`release_stop`), so the
/// muscles hold it (see `jaw_release_sweep_at_i` for D and the stop's moment against JC).
/// Every state follows from the one before (the force is switched on at the unperturbed
/// equilibrium, the re-adaptation starts at the perturbed one), as in the thesis.
#[test]
#[ignore]
fn jaw_perturbation() {
    let pm = pm();
    let f = Vector3::new(0.0, -5.0, 0.0);
    let jc = unit_index("JC").unwrap();
    let zero = [0.0; N_UNITS];
    let all = [true; N_UNITS];
    println!("\nload {}", load());
    for v in ["i", "o"] {
        let t = load_target(v).unwrap();
        let mut s0 = reach_simulator(all, None).unwrap();
        settle(&mut s0, &zero, &zero).unwrap();
        let (r0, ms0) = reach_in(&mut s0, &pm, &t, Ctl::Feedback, &zero);
        println!(
            "\n/{v}/ reached from rest: D {:.4} in {} its ({:.0} ms)",
            r0.distance_cm, r0.iterations, ms0
        );
        let mut starts = vec![("as reached", r0.activations, s0.q().to_vec())];
        if stop_moment(&s0) > 0.0 {
            let tr = Instant::now();
            let rel =
                release_stop(&mut s0, &t, &r0.activations, jc, r0.distance_cm + 0.005, 14).unwrap();
            println!(
                "release_stop (D <= D + 0.005): JC {:.4} -> {:.4}, D {:.4} -> {:.4} ({} solves, {:.0} ms)",
                r0.activations[jc],
                rel.activations[jc],
                r0.distance_cm,
                rel.distance_cm,
                rel.solves,
                tr.elapsed().as_secs_f64() * 1e3
            );
            starts.push(("JC released", rel.activations, s0.q().to_vec()));
        }
        println!("| /{v}/ start | D before | jaw (deg) | stop (N m) | 5 N moment (N m) | D with 5 N | jaw (deg) | stop (N m) | fb re-adapted D | its | ms | jaw (deg) | stop (N m) | qp re-adapted D | its | ms |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        let mut changes = Vec::new();
        for (label, a0, q0) in &starts {
            let mut s = reach_simulator(all, None).unwrap();
            s.set_q(q0);
            let d_b = s.posture().distance(&t);
            let (th_b, m_b) = (s.jaw_angle_deg(), stop_moment(&s));
            let mut sf = reach_simulator(all, Some(f)).unwrap();
            sf.set_q(q0);
            let fm = force_moment(&sf, &f);
            let d_f = settle(&mut sf, a0, a0).unwrap().distance(&t);
            let (th_f, m_f) = (sf.jaw_angle_deg(), stop_moment(&sf));
            let qf = sf.q().to_vec();
            let (r2, ms) = reach_in(&mut sf, &pm, &t, Ctl::Feedback, a0);
            let (th2, m2) = (sf.jaw_angle_deg(), stop_moment(&sf));
            let mut sq = reach_simulator(all, Some(f)).unwrap();
            sq.set_q(&qf);
            let (q2, qms) = reach_in(&mut sq, &pm, &t, Ctl::Qp, a0);
            println!(
                "| {label} | {d_b:.4} | {th_b:.3} | {m_b:.4} | {fm:.4} | {d_f:.4} | {th_f:.3} | {m_f:.4} | {:.4} | {} | {ms:.0} | {th2:.3} | {m2:.4} | {:.4} | {} | {qms:.0} |",
                r2.distance_cm, r2.iterations, q2.distance_cm, q2.iterations
            );
            changes.push((*label, *a0, r2.activations, q2.activations));
        }
        for (label, a0, a2, q2) in changes {
            println!("\n/{v}/ {label}: activations (> 0.0005) before, re-adapted by feedback, by qp\n| unit | before | after (fb) | change | after (qp) | change |\n|---|---|---|---|---|---|");
            for u in 0..N_UNITS {
                if a0[u] > 5e-4 || a2[u] > 5e-4 || q2[u] > 5e-4 {
                    println!(
                        "| {} | {:.4} | {:.4} | {:+.4} | {:.4} | {:+.4} |",
                        UNIT_NAMES[u],
                        a0[u],
                        a2[u],
                        a2[u] - a0[u],
                        q2[u],
                        q2[u] - a0[u]
                    );
                }
            }
        }
    }
}

#[test]
#[ignore]
fn muscle_loss() {
    let pm = pm();
    let targets: Vec<Posture> = VOWELS.iter().map(|v| load_target(v).unwrap()).collect();
    println!("\nfeedback, TH 0.05, D (iterations), load {}\n| without | /a/ | /i/ | /u/ | /e/ | /o/ | wall (s) |\n|---|---|---|---|---|---|---|", load());
    for u in 0..N_UNITS {
        let mut m = [true; N_UNITS];
        m[u] = false;
        let t0 = Instant::now();
        let ds: Vec<String> = targets
            .iter()
            .map(|t| {
                let (r, _) = run(&pm, t, Ctl::Feedback, m, None, None, 0.05);
                let why = match r.stop_reason.as_str() {
                    "threshold" => String::new(),
                    s => format!(" {s}"),
                };
                format!("{:.5} ({}{why})", r.distance_cm, r.iterations)
            })
            .collect();
        println!(
            "| {} | {} | {:.1} |",
            UNIT_NAMES[u],
            ds.join(" | "),
            t0.elapsed().as_secs_f64()
        );
    }
    println!("load at the end {}", load());
}

fn cos(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nb: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    if na * nb > 0.0 {
        d / (na * nb)
    } else {
        0.0
    }
}

/// Eq. 4.7 contribution C_i = V_i·V_t/|V_t|.
fn contribution(v: &[f64], vt: &[f64]) -> f64 {
    let n: f64 = vt.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
    v.iter().zip(vt).map(|(x, y)| x * y).sum::<f64>() / n
}

/// Eq. 4.9 measured at the equilibrium of `a` (the simulator's state), in the 6-D PCA space.
fn local_vectors(
    sim: &mut glossa::sim::Simulator,
    pm: &PostureModel,
    a: &[f64; N_UNITS],
    du: &[f64; N_UNITS],
) -> Vec<Vec<f64>> {
    let c0 = pm.project(&sim.posture());
    (0..N_UNITS)
        .map(|u| {
            let (b, sign) = feedback::probe_pattern(a, du, u);
            let q = sim.q().to_vec();
            let p = settle(sim, a, &b);
            sim.set_q(&q);
            match p {
                Ok(p) => {
                    let c = pm.project(&p);
                    (0..6).map(|k| sign * (c[k] - c0[k])).collect()
                }
                Err(_) => vec![0.0; 6],
            }
        })
        .collect()
}

/// Why the thesis-faithful loop (Fig. 4.4 as written) misses /a/: its trace, the units it
/// saturates, and at each accepted state the unit the dynamic workspace picks against what
/// Eq. 4.9 measured there would pick; then candidate faithful-compatible settings.
#[test]
#[ignore]
fn faithful_loop_at_a() {
    let pm = pm();
    let t = load_target("a").unwrap();
    let all = [true; N_UNITS];
    println!("\nload {}", load());
    let (r, ms) = run(&pm, &t, Ctl::Faithful, all, None, None, 0.05);
    let rejected = r.history.iter().filter(|h| !h.accepted).count();
    println!(
        "faithful /a/: D {:.4}, {} iterations ({} accepted, {} failures), {:.0} ms, stop {}",
        r.distance_cm,
        r.iterations,
        r.iterations - rejected,
        rejected,
        ms,
        r.stop_reason.as_str()
    );
    let fin: Vec<String> = (0..N_UNITS)
        .filter(|&u| r.activations[u] > 5e-4)
        .map(|u| format!("{} {:.3}", UNIT_NAMES[u], r.activations[u]))
        .collect();
    println!("final pattern: {}", fin.join(", "));
    // Trace: each candidate's change against the last accepted pattern.
    println!("| it | accepted | D | changes (unit Δa) |\n|---|---|---|---|");
    let mut prev = r.history[0].activations;
    for h in &r.history[1..] {
        let ch: Vec<String> = (0..N_UNITS)
            .filter(|&u| (h.activations[u] - prev[u]).abs() > 1e-9)
            .map(|u| format!("{} {:+.3}", UNIT_NAMES[u], h.activations[u] - prev[u]))
            .collect();
        println!(
            "| {} | {} | {:.4} | {} |",
            h.iteration,
            h.accepted as u8,
            h.distance_cm,
            ch.join(" ")
        );
        if h.accepted {
            prev = h.activations;
        }
    }
    // Workspace (Eq. 4.10) against local (Eq. 4.9) muscle functions along the accepted path.
    let du: [f64; N_UNITS] = std::array::from_fn(|u| pm.unit_increments()[u].max(0.01));
    println!("\nalong the accepted path: best unit by the workspace vs by Eq. 4.9 measured there\n| it | D | |V_t| 6-D / |P_t-P| 24-D | ws best (C_ws, C_loc) | local best (C_loc) | units with C_ws > 0 > C_loc |\n|---|---|---|---|---|---|");
    let zero = [0.0; N_UNITS];
    let mut sim = reach_simulator(all, None).unwrap();
    settle(&mut sim, &zero, &zero).unwrap();
    let mut from = zero;
    let mut last_ws = Vec::new();
    let mut last_loc = Vec::new();
    let mut last_vt = Vec::new();
    for h in r.history.iter().filter(|h| h.accepted) {
        let p = settle(&mut sim, &from, &h.activations).unwrap();
        from = h.activations;
        let (vt, vws) = workspace_vectors(&pm, &p, &t, &du);
        let vloc = local_vectors(&mut sim, &pm, &h.activations, &du);
        let full: f64 = glossa::posture::pca::to_pca_vector(&t)
            .iter()
            .zip(glossa::posture::pca::to_pca_vector(&p).iter())
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let vtn: f64 = vt.iter().map(|x| x * x).sum::<f64>().sqrt();
        let cws: Vec<f64> = vws.iter().map(|v| contribution(v, &vt)).collect();
        let cloc: Vec<f64> = vloc.iter().map(|v| contribution(v, &vt)).collect();
        let bw = (0..N_UNITS)
            .max_by(|&x, &y| cws[x].total_cmp(&cws[y]))
            .unwrap();
        let bl = (0..N_UNITS)
            .max_by(|&x, &y| cloc[x].total_cmp(&cloc[y]))
            .unwrap();
        let wrong: Vec<&str> = (0..N_UNITS)
            .filter(|&u| cws[u] > 0.0 && cloc[u] < 0.0)
            .map(|u| UNIT_NAMES[u])
            .collect();
        println!(
            "| {} | {:.4} | {:.3} | {} ({:+.4}, {:+.4}) | {} ({:+.4}) | {} |",
            h.iteration,
            h.distance_cm,
            vtn / full.max(1e-12),
            UNIT_NAMES[bw],
            cws[bw],
            cloc[bw],
            UNIT_NAMES[bl],
            cloc[bl],
            wrong.join(" ")
        );
        (last_ws, last_loc, last_vt) = (vws, vloc, vt);
    }
    println!("\nat the final state, per unit\n| unit | a | C_ws | C_loc | cos(V_ws, V_loc) | |V_ws|/|V_loc| |\n|---|---|---|---|---|---|");
    for u in 0..N_UNITS {
        let nw: f64 = last_ws[u].iter().map(|x| x * x).sum::<f64>().sqrt();
        let nl: f64 = last_loc[u].iter().map(|x| x * x).sum::<f64>().sqrt();
        println!(
            "| {} | {:.3} | {:+.4} | {:+.4} | {:+.2} | {:.2} |",
            UNIT_NAMES[u],
            r.activations[u],
            contribution(&last_ws[u], &last_vt),
            contribution(&last_loc[u], &last_vt),
            cos(&last_ws[u], &last_loc[u]),
            nw / nl.max(1e-12)
        );
    }
    // Faithful-compatible settings.
    println!(
        "\nfaithful variants at /a/\n| setting | D | its | ms | stop |\n|---|---|---|---|---|"
    );
    let ro = ReachOptions::default();
    let variants: Vec<(&str, FeedbackOptions)> = vec![
        (
            "clamp negatives (Eq. 4.7 + clamp, allow_decrease off)",
            FeedbackOptions {
                allow_decrease: false,
                ..FeedbackOptions::faithful(ro.clone())
            },
        ),
        (
            "increment floor 0.005",
            FeedbackOptions {
                min_increment: 0.005,
                ..FeedbackOptions::faithful(ro.clone())
            },
        ),
        (
            "increment floor 0.02",
            FeedbackOptions {
                min_increment: 0.02,
                ..FeedbackOptions::faithful(ro.clone())
            },
        ),
        (
            "increment floor 0.05",
            FeedbackOptions {
                min_increment: 0.05,
                ..FeedbackOptions::faithful(ro.clone())
            },
        ),
    ];
    for (name, o) in variants {
        let t0 = Instant::now();
        let mut sim = reach_simulator(all, None).unwrap();
        settle(&mut sim, &zero, &zero).unwrap();
        let r = feedback::reach(&mut sim, &pm, &t, &zero, &o).unwrap();
        println!(
            "| {name} | {:.4} | {} | {:.0} | {} |",
            r.distance_cm,
            r.iterations,
            t0.elapsed().as_secs_f64() * 1e3,
            r.stop_reason.as_str()
        );
    }
    // A ninth reference workspace where /a/ lives (jaw open, tongue lowered and retracted by
    // HG), built exactly as the eight of docs/design/control.md (no contact, the model's increments).
    for spec in ["HG=1.0,JO=0.4", "HG=0.5,JO=0.45"] {
        let t0 = Instant::now();
        let mut pm2 = pm.clone();
        let mut ws = glossa::sim::Simulator::new(
            glossa::model::Model::default_model(1).unwrap(),
            &glossa::system::build::EffectOptions::default(),
        );
        let act = glossa::muscle::units::parse_activations(spec).unwrap();
        let w = glossa::posture::workspace::build_reference(&mut ws, &pm.pca, &pm.fits, spec, act)
            .unwrap();
        pm2.workspaces.push(w);
        let mut sim = reach_simulator(all, None).unwrap();
        settle(&mut sim, &zero, &zero).unwrap();
        let o = FeedbackOptions::faithful(ro.clone());
        let r = feedback::reach(&mut sim, &pm2, &t, &zero, &o).unwrap();
        println!(
            "| + reference workspace {spec} | {:.4} | {} | {:.0} | {} |",
            r.distance_cm,
            r.iterations,
            t0.elapsed().as_secs_f64() * 1e3,
            r.stop_reason.as_str()
        );
        // The other vowels with that workspace (does it cost elsewhere?).
        for v in VOWELS {
            let tv = load_target(v).unwrap();
            let mut sim = reach_simulator(all, None).unwrap();
            settle(&mut sim, &zero, &zero).unwrap();
            let r = feedback::reach(&mut sim, &pm2, &tv, &zero, &o).unwrap();
            println!(
                "|   /{v}/ faithful with it | {:.4} | {} | | {} |",
                r.distance_cm,
                r.iterations,
                r.stop_reason.as_str()
            );
        }
    }
}

/// How D, the jaw angle and the teeth stop's moment change at /i/ as JC is lowered from the
/// loop's pattern (each solve warm-started from the previous, 5 N off and on).
#[test]
#[ignore]
fn jaw_release_sweep_at_i() {
    let pm = pm();
    let t = load_target("i").unwrap();
    let jc = unit_index("JC").unwrap();
    let zero = [0.0; N_UNITS];
    let f = Vector3::new(0.0, -5.0, 0.0);
    let mut s0 = reach_simulator([true; N_UNITS], None).unwrap();
    settle(&mut s0, &zero, &zero).unwrap();
    let (r0, _) = reach_in(&mut s0, &pm, &t, Ctl::Feedback, &zero);
    println!("\nload {}\n| JC | D | jaw (deg) | stop (N m) | D with 5 N | jaw (deg) | stop (N m) |\n|---|---|---|---|---|---|---|", load());
    let mut a = r0.activations;
    let mut sf = reach_simulator([true; N_UNITS], Some(f)).unwrap();
    sf.set_q(s0.q());
    let mut prev = a;
    for k in 0..=14 {
        a[jc] = r0.activations[jc] * (1.0 - k as f64 / 14.0);
        let d = settle(&mut s0, &prev, &a).unwrap().distance(&t);
        let df = settle(&mut sf, &prev, &a).unwrap().distance(&t);
        prev = a;
        println!(
            "| {:.3} | {d:.4} | {:.3} | {:.4} | {df:.4} | {:.3} | {:.4} |",
            a[jc],
            s0.jaw_angle_deg(),
            stop_moment(&s0),
            sf.jaw_angle_deg(),
            stop_moment(&sf)
        );
    }
}
