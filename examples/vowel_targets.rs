//! The vowel targets' acoustics (issue 5/7): evaluate, search and regenerate
//! `data/targets/{a,i,u,e,o}.csv` (see `data/targets/README.md`).
//!
//! ```text
//! cargo run --release --example vowel_targets -- report            # each shipped target reached
//!                                                                   # by QP from rest: F1–F4, distances
//! cargo run --release --example vowel_targets -- act V "GGp=0.5,…"  # one pattern: shape + formants
//! cargo run --release --example vowel_targets -- search V "GGp=0.5,…" [ROUNDS]
//! cargo run --release --example vowel_targets -- write V "GGp=0.5,…" # → data/targets/V.csv
//! ```
//! `LIPS=area_cm2,length_cm` replaces the vowel's lip tube and `SPEAKER=FILE.toml` the speaker
//! (what-if runs); `CHORDS=1` also
//! prints each plane's midsagittal chord and centre.
//! Every evaluation: static equilibrium from rest (level 1, all contact pairs, as `glossa
//! reach` and the targets use), the model's own 3D area function, the lip tube of the vowel from
//! `data/lips.toml`, formants with all losses and radiation, distance to the Japanese means.
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::{formants, vowel_distances, vowel_margin, LipTable, TractOptions};
use glossa::cli::reach::reach_simulator;
use glossa::control::qp::{self, QpOptions};
use glossa::control::targets::{load_target, target_csv, targets_dir, VOWELS};
use glossa::muscle::units::{parse_activations, N_UNITS, UNIT_NAMES};
use glossa::posture::Posture;
use glossa::rng::SplitMix64;
use glossa::sim::Simulator;

/// Shape measures of thesis Fig. 5.2 relative to rest: body (mean of points 4–9) Δx, Δy, the
/// highest tongue point y, the jaw angle (°, + open), D from rest.
struct Shape {
    dx: f64,
    dy: f64,
    top: f64,
    jaw: f64,
    d_rest: f64,
    /// Hyoid displacement from rest (cm): where a larynx that follows the hyoid would go.
    hyoid: [f64; 3],
}

fn shape(p: &Posture, rest: &Posture, jaw: f64, hyoid: [f64; 3]) -> Shape {
    let body = |q: &Posture| {
        let (mut x, mut y) = (0.0, 0.0);
        for k in 3..9 {
            x += q.0[k][0] / 6.0;
            y += q.0[k][1] / 6.0;
        }
        (x, y)
    };
    let (bx, by) = body(p);
    let (rx, ry) = body(rest);
    Shape {
        dx: bx - rx,
        dy: by - ry,
        top: p.0[..11].iter().map(|q| q[1]).fold(f64::MIN, f64::max),
        jaw,
        d_rest: p.distance(rest),
        hyoid,
    }
}

/// Does the shape look like the vowel (thesis Fig. 5.2)? Rest: top 0.95 cm, jaw +0.30°.
fn looks_like(v: &str, s: &Shape) -> bool {
    match v {
        "i" => s.dx > 0.25 && s.dy > 0.15 && s.top > 1.1 && s.jaw < 0.3,
        "a" => s.jaw > 3.0 && s.top < 0.9,
        "u" => s.dx < -0.2 && s.top > 0.95,
        "o" => s.dx < -0.3 && s.top > 0.75 && s.top < 1.1,
        "e" => s.d_rest < 0.3 && s.dx > 0.0,
        _ => false,
    }
}

struct Eval {
    f: Vec<f64>,
    margin: f64,
    shape: Shape,
    areas: Vec<f64>,
    posture: Posture,
}

/// `rest`: the rest posture and the rest hyoid position (cm).
fn eval_current(sim: &Simulator, rest: &(Posture, [f64; 3]), v: &str, lips: &LipTable) -> Eval {
    let tract = Extractor::new(sim.model()).extract_sim(sim).unwrap();
    let areas: Vec<f64> = tract.sections_cm().iter().map(|s| s.1).collect();
    if std::env::var("CHORDS").is_ok() {
        let c: Vec<String> = tract
            .planes
            .iter()
            .map(|p| {
                format!(
                    "{:.2}@({:.1},{:.1})",
                    (p.section.wall_v - p.section.floor_v) * 100.0,
                    p.plane.o.x * 100.0,
                    p.plane.o.y * 100.0
                )
            })
            .collect();
        println!("  midsagittal chords (cm) @ plane centre: {}", c.join(" "));
    }
    let af = tract
        .area_function()
        .unwrap()
        .with_lips(&lip_of(lips, v), 0.5)
        .unwrap();
    let f: Vec<f64> = formants(&af, &TractOptions::default())
        .iter()
        .map(|x| x.freq_hz)
        .collect();
    let margin = if f.len() >= 2 {
        vowel_margin(f[0], f[1], v)
    } else {
        f64::NEG_INFINITY
    };
    let p = sim.posture();
    Eval {
        margin,
        shape: shape(&p, &rest.0, sim.jaw_angle_deg(), {
            let h = sim.snapshot(0.0, &[0.0; N_UNITS]).hyoid_cm;
            [h[0] - rest.1[0], h[1] - rest.1[1], h[2] - rest.1[2]]
        }),
        f,
        areas,
        posture: p,
    }
}

/// The vowel's lip tube, or `LIPS=area_cm2,length_cm` from the environment (what-if runs).
fn lip_of(lips: &LipTable, v: &str) -> glossa::acoustics::LipTube {
    match std::env::var("LIPS") {
        Ok(s) => {
            let p: Vec<f64> = s.split(',').map(|x| x.parse().unwrap()).collect();
            glossa::acoustics::LipTube {
                area_cm2: p[0],
                length_cm: p[1],
            }
        }
        Err(_) => lips.get(v).unwrap(),
    }
}

fn print_eval(v: &str, e: &Eval) {
    let d = if e.f.len() >= 2 {
        vowel_distances(e.f[0], e.f[1])
    } else {
        [f64::INFINITY; 5]
    };
    let s = &e.shape;
    println!(
        "/{v}/ F {:?}  dist a {:.3} i {:.3} u {:.3} e {:.3} o {:.3}  margin {:+.3}  body ({:+.2},{:+.2}) top {:.2} jaw {:+.2} hyoid ({:+.2},{:+.2}) D_rest {:.3} looks {}",
        e.f.iter().map(|x| x.round()).collect::<Vec<_>>(),
        d[0], d[1], d[2], d[3], d[4], e.margin, s.dx, s.dy, s.top, s.jaw, s.hyoid[0], s.hyoid[1], s.d_rest,
        looks_like(v, s)
    );
    let a: Vec<String> = e.areas.iter().map(|x| format!("{x:.2}")).collect();
    println!("  areas: {}", a.join(" "));
}

fn pattern_string(a: &[f64; N_UNITS]) -> String {
    (0..N_UNITS)
        .filter(|&u| a[u] > 0.0)
        .map(|u| format!("{}={:.4}", UNIT_NAMES[u], a[u]))
        .collect::<Vec<_>>()
        .join(",")
}

/// Equilibrium of `a` from rest; false if it does not converge.
fn settle_from_rest(sim: &mut Simulator, a: &[f64; N_UNITS]) -> bool {
    sim.reset_to_rest();
    let zero = [0.0; N_UNITS];
    sim.equilibrate(&zero, 0.0).is_ok()
        && glossa::control::settle(sim, &zero, a).is_ok()
        && sim.is_finite()
}

fn score(v: &str, e: &Eval) -> f64 {
    // Maximise the margin; a shape that does not look like the vowel is rejected.
    if looks_like(v, &e.shape) {
        e.margin
    } else {
        f64::NEG_INFINITY
    }
}

/// Deterministic uniform in [0, 1): the library's SplitMix64 on `state`.
fn rng(state: &mut u64) -> f64 {
    let mut g = SplitMix64(*state);
    let v = g.f64();
    *state = g.0;
    v
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let lips = LipTable::builtin().unwrap();
    let mut sim = match std::env::var("SPEAKER") {
        // What-if speaker (e.g. a copy with other F_max): same effects as `glossa reach`.
        Ok(path) => {
            let sp = glossa::speaker::anatomy::Speaker::load(std::path::Path::new(&path)).unwrap();
            let opts = glossa::system::build::EffectOptions {
                contact: glossa::system::build::ContactPair::ALL.to_vec(),
                ..Default::default()
            };
            Simulator::new(glossa::model::Model::build(sp, 1).unwrap(), &opts)
        }
        Err(_) => reach_simulator([true; N_UNITS], None).unwrap(),
    };
    let zero = [0.0; N_UNITS];
    sim.equilibrate(&zero, 0.0).unwrap();
    let rest = (sim.posture(), sim.snapshot(0.0, &zero).hyoid_cm);
    match args.first().map(String::as_str) {
        Some("report") => {
            for v in VOWELS {
                let target = load_target(v).unwrap();
                sim.reset_to_rest();
                sim.equilibrate(&zero, 0.0).unwrap();
                let t0 = std::time::Instant::now();
                let r = qp::reach(&mut sim, &target, &zero, &QpOptions::default()).unwrap();
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                println!(
                    "/{v}/ reached by QP: D {:.4} cm, {} iterations, {} solves, {ms:.0} ms",
                    r.distance_cm, r.iterations, r.solves
                );
                print_eval(v, &eval_current(&sim, &rest, v, &lips));
            }
        }
        Some("act") | Some("write") => {
            let v = args[1].as_str();
            let a = parse_activations(&args[2]).unwrap();
            assert!(settle_from_rest(&mut sim, &a), "no equilibrium");
            let e = eval_current(&sim, &rest, v, &lips);
            print_eval(v, &e);
            if args[0] == "write" {
                let path = targets_dir().join(format!("{v}.csv"));
                let mut p = e.posture;
                for q in p.0.iter_mut() {
                    q[0] = (q[0] * 1e5).round() / 1e5;
                    q[1] = (q[1] * 1e5).round() / 1e5;
                }
                std::fs::write(&path, target_csv(&p)).unwrap();
                println!("wrote {}", path.display());
            }
        }
        Some("search") => {
            let v = args[1].as_str();
            let mut best = parse_activations(&args[2]).unwrap();
            let rounds: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(60);
            assert!(settle_from_rest(&mut sim, &best), "no equilibrium");
            let mut be = eval_current(&sim, &rest, v, &lips);
            let mut bs = score(v, &be);
            print_eval(v, &be);
            let mut seed = 7u64;
            let mut step = 0.15;
            for round in 0..rounds {
                // Perturb 1–3 units (active ones twice as likely), clamp to [0, 1].
                let mut a = best;
                let k = 1 + (rng(&mut seed) * 3.0) as usize;
                for _ in 0..k {
                    let u = (rng(&mut seed) * N_UNITS as f64) as usize % N_UNITS;
                    let u = if best[u] == 0.0 && rng(&mut seed) < 0.5 {
                        (0..N_UNITS)
                            .filter(|&w| best[w] > 0.0)
                            .nth((rng(&mut seed) * 8.0) as usize)
                            .unwrap_or(u)
                    } else {
                        u
                    };
                    a[u] = (a[u] + step * (2.0 * rng(&mut seed) - 1.0)).clamp(0.0, 1.0);
                }
                if !settle_from_rest(&mut sim, &a) {
                    continue;
                }
                let e = eval_current(&sim, &rest, v, &lips);
                let s = score(v, &e);
                if s > bs {
                    best = a;
                    be = e;
                    bs = s;
                    println!("round {round}: score {bs:+.4}  {}", pattern_string(&best));
                    print_eval(v, &be);
                } else if round % 20 == 19 {
                    step = (step * 0.8).max(0.03);
                }
            }
            println!("best /{v}/ score {bs:+.4}: {}", pattern_string(&best));
            print_eval(v, &be);
        }
        _ => eprintln!("usage: vowel_targets report | act V PATTERN | search V PATTERN [ROUNDS] | write V PATTERN"),
    }
}
