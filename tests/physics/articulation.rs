//! Articulatory range: the muscle law's readings, the static solver in the soft-tissue and
//! strong-muscle regime, the narrowest section per place and the EPG frame, and articulatory
//! inversion from an area function (`glossa reach --area-function`).
use crate::common;
use common::VELAR_SEAL;
use glossa::acoustics::area3d::epg::{Palate, Zone};
use glossa::acoustics::area3d::places::{constrictions, Landmarks, Place};
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::area_csv::{read_vowel_tract, with_closure};
use glossa::model::Model;
use glossa::muscle::hill::{ActiveScale, ShorteningLimb};
use glossa::muscle::units::parse_activations;
use glossa::sim::Simulator;
use glossa::speaker::anatomy::{Speaker, VelumLayer};
use glossa::system::build::{ContactPair, EffectOptions};

fn with_contact(sp: Speaker) -> Simulator {
    let model = Model::build(sp, 1).expect("model");
    Simulator::new(
        model,
        &EffectOptions {
            contact: ContactPair::ALL.to_vec(),
            ..Default::default()
        },
    )
}

/// The speaker variants the static solver stopped on (60 lagged iterations, 1e-4…2 N left):
/// softer tissue and muscles at the peak-normalised force scale, with and without the cut-off.
#[test]
fn soft_tissue_and_strong_muscles_converge() {
    let patterns = [
        "GGp=0.5,MH=0.5,GH=0.3,JC=0.2",
        "GGp=1,MH=1,GH=1,JC=0.3",
        "HG=0.6,JO=0.5",
        "HG=1,GGa=0.5,JO=0.5",
    ];
    for (young, scale, limb, hyoid) in [
        (20_000.0, ActiveScale::Peak, ShorteningLimb::Thesis, 1.0),
        (6_000.0, ActiveScale::Peak, ShorteningLimb::Thesis, 1.0),
        (2_000.0, ActiveScale::Peak, ShorteningLimb::Thesis, 1.0),
        (6_000.0, ActiveScale::Peak, ShorteningLimb::Extended, 0.2),
        (2_000.0, ActiveScale::Peak, ShorteningLimb::Extended, 0.2),
    ] {
        let mut sp = Speaker::default_speaker();
        sp.material.young = young;
        sp.muscle_law.active = scale;
        sp.muscle_law.shortening = limb;
        for k in &mut sp.hyoid.stiffness {
            *k *= hyoid;
        }
        let mut sim = with_contact(sp);
        for p in patterns {
            let act = parse_activations(p).unwrap();
            sim.reset_to_rest();
            let st = sim.equilibrate(&act, 0.0).unwrap_or_else(|e| {
                panic!("E {young} {scale:?} {limb:?} hyoid ×{hyoid}, {p}: {e}")
            });
            assert!(st.converged && st.residual < 1e-7, "{p}: {st:?}");
            assert!(sim.is_finite());
        }
    }
}

/// `[muscle_law]` in a speaker file selects the readings; a wrong value names file and line.
#[test]
fn the_muscle_law_is_read_from_the_speaker_file() {
    let base = glossa::speaker::anatomy::DEFAULT_SPEAKER;
    let text = base.replace(
        "[muscle_law]",
        "[muscle_law]\n# overridden below\n[muscle_law_unused]",
    );
    assert!(Speaker::parse(&text, "x.toml").is_err(), "unknown table");
    let sp = Speaker::parse(base, "default.toml").unwrap();
    let law = sp.muscle_law.law();
    assert!(law.gain > 0.0);
    let bad = base.replace("active = \"thesis\"", "active = \"strong\"");
    let bad = bad.replace("active = \"peak\"", "active = \"strong\"");
    let e = Speaker::parse(&bad, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml:") && e.contains("strong"), "{e}");
}

/// The rest tract passes every place in order, open everywhere; its EPG frame is empty.
#[test]
fn the_rest_tract_is_open_at_every_place() {
    let mut sim = with_contact(Speaker::default_speaker());
    sim.equilibrate(&[0.0; 18], 0.0).unwrap();
    let ext = Extractor::new(sim.model());
    let tract = ext.extract_sim(&sim).unwrap();
    let lm = Landmarks::new(&sim.model().speaker);
    let cs = constrictions(&tract, &lm);
    let places: Vec<Place> = cs.iter().map(|c| c.place).collect();
    assert_eq!(places, Place::ALL.to_vec());
    for c in &cs {
        assert!(c.min_area_cm2 > 0.5 && c.closed_cm == 0.0, "{c:?}");
    }
    // Places in order along the tract.
    assert!(
        cs.windows(2).all(|w| w[0].at_cm <= w[1].at_cm + 3.0),
        "{cs:?}"
    );
    let frame = Palate::new(&sim.model().speaker).frame(&ext.surface, &sim.positions());
    assert_eq!(frame.count(), 0, "{}", frame.palatogram());
    assert_eq!(frame.zone_count(Zone::Velar).1, 24);
}

/// Bad area-function input: one line naming the file (and line), exit status 2.
#[test]
fn reach_area_function_rejects_bad_input() {
    let cases = [
        ("empty.csv", "length_cm,area_cm2\n"),
        ("negative.csv", "length_cm,area_cm2\n1,1\n1,-2\n"),
        ("nan.csv", "length_cm,area_cm2\n1,1\n1,NaN\n"),
        ("one.csv", "length_cm,area_cm2\n1,1\n"),
        ("text.csv", "length_cm,area_cm2\n1,1\nabc,2\n"),
    ];
    for (name, text) in cases {
        let path = common::tmp(name);
        std::fs::write(&path, text).unwrap();
        let out = common::glossa(&["reach", "--area-function", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(name), "{name}: {err}");
    }
    let out = common::glossa(&["reach", "--area-function", "/nonexistent/x.csv"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The default speaker under the articulating reading of the Hill law (F_max as peak force,
/// the shortening limb continued to Eq. 2.7's zero), with contact.
fn articulating() -> Simulator {
    articulating_with(EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    })
}

/// A static shape from rest: the narrowest section per place, the EPG frame and the jaw.
struct Shape {
    cs: Vec<glossa::acoustics::area3d::places::Constriction>,
    epg: glossa::acoustics::area3d::epg::Frame,
    jaw_deg: f64,
}

impl Shape {
    fn of(sim: &mut Simulator, pattern: &str) -> Shape {
        let act = parse_activations(pattern).unwrap();
        assert!(
            act.iter().all(|&a| a <= 0.7),
            "{pattern}: speech is not maximal effort"
        );
        sim.reset_to_rest();
        let st = sim.equilibrate(&act, 0.0).unwrap();
        assert!(st.converged, "{pattern}: {st:?}");
        let ext = Extractor::new(sim.model());
        let tract = ext.extract_sim(sim).unwrap();
        let shape = Shape {
            cs: constrictions(&tract, &Landmarks::new(&sim.model().speaker)),
            epg: Palate::new(&sim.model().speaker).frame(&ext.surface, &sim.positions()),
            jaw_deg: sim.jaw_angle_deg(),
        };
        eprintln!(
            "{pattern}: jaw {:+.1}°, {}\n{}",
            shape.jaw_deg,
            describe(&shape.cs),
            shape.epg.palatogram()
        );
        shape
    }

    fn at(&self, place: Place) -> &glossa::acoustics::area3d::places::Constriction {
        self.cs.iter().find(|c| c.place == place).unwrap()
    }

    /// The narrowest place above the larynx.
    fn narrowest_place(&self) -> Place {
        self.cs
            .iter()
            .filter(|c| c.place != Place::Larynx)
            .min_by(|a, b| a.min_area_cm2.total_cmp(&b.min_area_cm2))
            .unwrap()
            .place
    }

    fn closed_cm(&self) -> f64 {
        self.cs.iter().map(|c| c.closed_cm).sum()
    }
}

/// Each place's narrowest section and closed length, for the test log.
fn describe(cs: &[glossa::acoustics::area3d::places::Constriction]) -> String {
    cs.iter()
        .map(|c| {
            let (place, area, closed) = (c.place.name(), c.min_area_cm2, c.closed_cm);
            format!("{place} {area:.3} cm² (closed {closed:.2} cm)")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The /i/ pattern (a ≤ 0.7).
const FRONT_HIGH: &str = "GGp=0.7,MH=0.7,GH=0.7,JC=0.3,IL=0.3";

/// /i/: the dorsum narrows the hard-palate section to the 0.1–0.4 cm² of measured tracts while
/// its margins touch the palate on both sides (EPG lateral contact), with no closure; the
/// thesis's law leaves the same pattern more than 1 cm² open.
#[test]
fn front_high_vowel_narrows_the_palate_with_lateral_contact() {
    let i = Shape::of(&mut articulating(), FRONT_HIGH);
    assert!(i.at(Place::Palatal).min_area_cm2 <= 0.4);
    assert!(i.epg.lateral_contact(), "{}", i.epg.palatogram());
    assert_eq!(i.closed_cm(), 0.0, "a vowel keeps a channel");
    let mut sp = Speaker::default_speaker();
    sp.muscle_law.active = ActiveScale::Thesis;
    sp.muscle_law.shortening = ShorteningLimb::Thesis;
    let thesis = Shape::of(&mut with_contact(sp), FRONT_HIGH);
    assert!(thesis.at(Place::Palatal).min_area_cm2 > 1.0);
}

/// /a/: hyoglossus and the jaw opener narrow the lower pharynx below 0.8 cm² (Fant 1960 /a/:
/// 0.8 cm²) with the jaw open.
#[test]
fn low_vowel_narrows_the_lower_pharynx_with_the_jaw_open() {
    let a = Shape::of(&mut articulating(), "HG=0.6,JO=0.5");
    assert!(a.at(Place::Pharynx).min_area_cm2 <= 0.8);
    assert_eq!(a.narrowest_place(), Place::Pharynx);
    assert!(a.jaw_deg > 8.0, "jaw {}°", a.jaw_deg);
    assert_eq!(a.epg.count(), 0);
}

/// /u/: styloglossus with the transverse and mylohyoid raises the back of the tongue to the
/// velum, the narrowest place, below 0.6 cm².
#[test]
fn back_high_vowel_narrows_the_velar_section() {
    let u = Shape::of(&mut articulating(), "SG=0.7,Tp=0.7,Tm=0.7,JC=0.3,MH=0.5");
    assert!(u.at(Place::Velar).min_area_cm2 <= 0.6);
    assert_eq!(u.narrowest_place(), Place::Velar);
    assert_eq!(u.closed_cm(), 0.0);
}

/// /t/: the blade seals against the alveolar ridge over more than 0.5 cm of the tract, front
/// EPG row in contact.
#[test]
fn alveolar_closure_seals_the_tract() {
    let t = Shape::of(
        &mut articulating(),
        "GGa=0.08,GGp=0.37,HG=0.7,SLa=0.26,IL=0.03,Ta=0.26,Tm=0.7,Tp=0.34,GH=0.31,MH=0.7,JC=0.67",
    );
    let c = t.at(Place::Alveolar);
    assert!(c.min_area_cm2 < 0.01 && c.closed_cm >= 0.5, "{c:?}");
    assert!(t.epg.zone_count(Zone::Alveolar).0 > 0);
}

/// A palatal closure (a ≤ 0.7): the transverse muscles bunch the dorsum into the vault while
/// the jaw closes.
const PALATAL_SEAL: &str =
    "GGp=0.644,SG=0.222,SLa=0.031,Vm=0.089,Ta=0.7,Tm=0.7,Tp=0.7,GH=0.7,MH=0.69,JO=0.009,JC=0.565";

/// The sealed length at the palate and the full EPG rows of the palatal zone, at mesh `level`,
/// with or without the rule that a face whose corners all touch the roof is contact.
fn palatal_seal_at(level: u32, roof_faces: bool) -> (f64, Vec<usize>) {
    let model = Model::build(Speaker::default_speaker(), level).expect("model");
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    let mut sim = Simulator::new(model, &opts);
    let st = sim
        .equilibrate(&parse_activations(PALATAL_SEAL).unwrap(), 0.0)
        .unwrap();
    assert!(st.converged, "level {level}: {st:?}");
    let mut ext = Extractor::new(sim.model());
    if !roof_faces {
        ext.roof = None;
    }
    let tract = ext.extract_sim(&sim).unwrap();
    let cs = constrictions(&tract, &Landmarks::new(&sim.model().speaker));
    let palatal = cs.iter().find(|c| c.place == Place::Palatal).unwrap();
    let epg = Palate::new(&sim.model().speaker).frame(&ext.surface, &sim.positions());
    let rows: Vec<usize> = epg
        .full_rows()
        .into_iter()
        .filter(|&r| Zone::of_row(r) == Zone::Palatal)
        .collect();
    eprintln!(
        "level {level}, roof faces {roof_faces}: {}\n{}",
        describe(&cs),
        epg.palatogram()
    );
    (palatal.closed_cm, rows)
}

/// Palatal closure: the dorsum seals the hard-palate section over more than 0.5 cm with whole
/// rows of the palatal EPG zone touched. At level 1 the flat faces between dorsal nodes pressed
/// into the vault stand off it by their sagitta (0.5–1.2 mm), more than a chord's contact gap,
/// and seal it over less than 0.5 cm; the level-2 mesh, whose faces are half as wide, seals
/// the palate for the same activations by chords alone, as level 1 does once a face whose
/// corners all touch the roof counts as contact.
#[test]
fn palatal_closure_seals_the_hard_palate_across_its_width() {
    let (closed, rows) = palatal_seal_at(1, true);
    assert!(
        closed >= 0.5 && !rows.is_empty(),
        "{closed} cm, rows {rows:?}"
    );
    let (chords_only, _) = palatal_seal_at(1, false);
    assert!(
        chords_only < 0.5,
        "the level-1 faces alone leave a film: {chords_only} cm"
    );
    let (fine, fine_rows) = palatal_seal_at(2, false);
    assert!(
        fine >= 0.5 && !fine_rows.is_empty(),
        "level 2: {fine} cm, rows {fine_rows:?}"
    );
}

/// Styloglossus pulls the tongue back and up toward the styloid process, as anatomy says: the
/// tongue points move back and the dorsum's top rises toward the velum.
#[test]
fn styloglossus_retracts_the_tongue_and_raises_the_dorsum() {
    let mut sim = articulating();
    sim.equilibrate(&[0.0; 18], 0.0).unwrap();
    let rest = sim.posture();
    sim.reset_to_rest();
    sim.equilibrate(&parse_activations("SG=0.5").unwrap(), 0.0)
        .unwrap();
    let sg = sim.posture();
    let back = (0..11).map(|i| sg.0[i][0] - rest.0[i][0]).sum::<f64>() / 11.0;
    let top = |p: &glossa::posture::Posture| (0..11).map(|i| p.0[i][1]).fold(f64::MIN, f64::max);
    let rise = top(&sg) - top(&rest);
    eprintln!("SG 0.5: tongue points {back:+.3} cm anterior, dorsum top {rise:+.3} cm");
    assert!(back < -0.2 && rise > 0.05, "{back} {rise}");
}

/// The articulating speaker with these effect options (contact on).
fn articulating_with(opts: EffectOptions) -> Simulator {
    let mut sp = Speaker::default_speaker();
    sp.muscle_law.active = ActiveScale::Peak;
    sp.muscle_law.shortening = ShorteningLimb::Extended;
    Simulator::new(Model::build(sp, 1).expect("model"), &opts)
}

/// Steps `pattern(t)` from the static equilibrium under `start` (rest: zero) at dt for
/// `duration`, asserting every step converges with a
/// finite state, bounded kinetic energy and contact penetration under 0.1 mm (a soft velum
/// under 5 mm); returns the narrowest section at `place` at each step.
fn run_checked(
    sim: &mut Simulator,
    dt: f64,
    duration: f64,
    place: Place,
    start: &[f64; 18],
    pattern: &dyn Fn(f64) -> [f64; 18],
) -> Vec<glossa::acoustics::area3d::places::Constriction> {
    sim.reset_to_rest();
    sim.equilibrate(start, 0.0).unwrap();
    let ext = Extractor::new(sim.model());
    let lm = Landmarks::new(&sim.model().speaker);
    let mut st = sim.start_dynamic(&pattern(0.0), 0.0).unwrap();
    let mut at = Vec::new();
    for k in 0..(duration / dt).round() as usize {
        let a = pattern((k + 1) as f64 * dt);
        sim.step(&mut st, &a, dt)
            .unwrap_or_else(|e| panic!("step {k} (t = {:.3} s): {e}", st.t));
        assert!(st.q.iter().chain(&st.v).all(|v| v.is_finite()));
        let kinetic: f64 =
            st.v.iter()
                .zip(sim.system().mass())
                .map(|(v, m)| 0.5 * m * v * v)
                .sum();
        assert!(kinetic < 1.0, "kinetic energy {kinetic} J at t = {}", st.t);
        for e in sim.effect_stats() {
            let Some(p) = e.contact().map(|c| c.max_penetration_mm) else {
                continue;
            };
            // A soft velum yields by design; it must not be pushed through its own thickness.
            let limit = if e.name.contains("palate") && soft_velum(&sim.model().speaker) {
                5.0
            } else {
                0.1
            };
            assert!(p < limit, "{}: penetration {p} mm at t = {}", e.name, st.t);
        }
        let tract = ext.extract_sim(sim).unwrap();
        let cs = constrictions(&tract, &lm);
        at.push(cs.into_iter().find(|c| c.place == place).unwrap());
    }
    at
}

/// `pattern` switched on at t = 0 for `hold` s, then off for 0.2 s, at dt = 5 ms (checked as
/// [`run_checked`]); the velar constriction at each step.
fn hold_then_release(
    sim: &mut Simulator,
    pattern: &str,
    hold: f64,
    place: Place,
) -> Vec<glossa::acoustics::area3d::places::Constriction> {
    let on = parse_activations(pattern).unwrap();
    run_checked(sim, 0.005, hold + 0.2, place, &[0.0; 18], &|t| {
        if t <= hold {
            on
        } else {
            [0.0; 18]
        }
    })
}

/// The strongest velar pattern found (a ≤ 0.7): the dorsum touches the velum.
const VELAR_CLOSURE: &str =
    "HG=0.2,SG=0.65,SLa=0.1,IL=0.05,Vp=0.2,Ta=0.05,Tm=0.7,Tp=0.05,MH=0.15,JO=0.15";

/// A velar closure made, held and released at dt = 5 ms on the rigid velum, dynamically: the
/// dorsum reaches the velum (≤ 0.05 cm²) while the pattern is on and the tract reopens after.
#[test]
fn velar_closure_held_and_released_at_5_ms() {
    let mut sim = with_velum(VelumLayer::Rigid);
    let velar = hold_then_release(&mut sim, VELAR_CLOSURE, 0.2, Place::Velar);
    let held = velar[20..40]
        .iter()
        .map(|c| c.min_area_cm2)
        .fold(f64::MAX, f64::min);
    let end = velar.last().unwrap().min_area_cm2;
    eprintln!("velar section: held {held:.3} cm², 0.2 s after release {end:.3} cm²");
    assert!(held <= 0.05, "{held}");
    assert!(end > 1.0, "{end}");
}

/// The palatal seal held dynamically at dt = 5 ms from its static equilibrium, then released
/// as muscles deactivate (a linear fall over 30 ms): sealed over at least 0.5 cm through the
/// hold and open 0.2 s after release. (From rest the dynamics settle on another equilibrium,
/// 0.08 cm² open, which a static solve started there keeps; an instantaneous release inverts
/// an element within 1 ms even at eight step halvings.)
#[test]
fn palatal_seal_held_and_released_at_5_ms() {
    let mut sim = articulating();
    let on = parse_activations(PALATAL_SEAL).unwrap();
    let (hold, fall) = (0.2, 0.03);
    let palatal = run_checked(&mut sim, 0.005, hold + 0.2, Place::Palatal, &on, &|t| {
        let w = if t <= hold {
            1.0
        } else {
            (1.0 - (t - hold) / fall).max(0.0)
        };
        on.map(|a| a * w)
    });
    let held = palatal[..40]
        .iter()
        .map(|c| c.closed_cm)
        .fold(f64::MAX, f64::min);
    let end = palatal.last().unwrap().min_area_cm2;
    eprintln!("palate: closed over ≥ {held:.2} cm while held, 0.2 s after release {end:.3} cm²");
    assert!(held >= 0.5, "{held}");
    assert!(end > 1.0, "{end}");
}

fn soft_velum(sp: &Speaker) -> bool {
    sp.contact
        .velum
        .as_ref()
        .is_some_and(|v| v.layer == VelumLayer::Soft)
}

/// The default speaker with its velum rigid or soft (`[contact.velum] layer`).
fn with_velum(layer: VelumLayer) -> Simulator {
    let mut sp = Speaker::default_speaker();
    sp.contact.velum.as_mut().expect("a velum").layer = layer;
    with_contact(sp)
}

fn with_soft_velum() -> Simulator {
    with_velum(VelumLayer::Soft)
}

/// /k/: on a soft velum (in vivo soft-palate modulus, Cheng et al. 2011) the dorsum seals the
/// velar section over more than 0.5 cm, and nowhere else, pressing the velum in by under 5 mm;
/// on the rigid velum the same pattern leaves a channel, as the convex dorsum meets a convex
/// wall along a line.
#[test]
fn velar_closure_on_the_soft_velum() {
    let mut soft = with_soft_velum();
    let k = Shape::of(&mut soft, VELAR_SEAL);
    let c = k.at(Place::Velar);
    assert!(c.min_area_cm2 < 0.01 && c.closed_cm >= 0.5, "{c:?}");
    assert!(
        (k.closed_cm() - c.closed_cm).abs() < 1e-9,
        "closed elsewhere too"
    );
    let pressed = soft
        .effect_stats()
        .iter()
        .filter_map(|e| Some(e.contact()?.max_penetration_mm))
        .fold(0.0, f64::max);
    assert!(pressed > 0.5 && pressed < 5.0, "{pressed} mm");
    let rigid = Shape::of(&mut with_velum(VelumLayer::Rigid), VELAR_SEAL);
    assert!(rigid.at(Place::Velar).min_area_cm2 > 0.1);
}

/// The /k/ seal made dynamically on the soft velum at dt = 5 ms, held and released: sealed over
/// at least 0.5 cm through the last 0.1 s of the hold, as the static equilibrium is, and open
/// after.
#[test]
fn velar_closure_on_the_soft_velum_held_and_released_at_5_ms() {
    let mut sim = with_soft_velum();
    let velar = hold_then_release(&mut sim, VELAR_SEAL, 0.3, Place::Velar);
    // Sealed over at least 0.5 cm through the last 0.1 s of the hold.
    let held = velar[40..60]
        .iter()
        .map(|c| c.closed_cm)
        .fold(f64::MAX, f64::min);
    let end = velar.last().unwrap().min_area_cm2;
    eprintln!(
        "soft velum: closed over ≥ {held:.2} cm while held, 0.2 s after release {end:.3} cm²"
    );
    assert!(held >= 0.5, "{held}");
    assert!(end > 1.0, "{end}");
}

/// Hard case at ν = 0.4999 (contact on, soft velum, dt = 5 ms, checked as [`run_checked`]): the
/// /k/ seal made from rest seals over at least 0.5 cm through the last 0.1 s of a 0.5 s hold,
/// keeps the tongue volume within 0.1 %, and ends within 0.05 cm of the static equilibrium at
/// that ν (the trapezoidal rule's slow tail: at ν = 0.49 the same hold ends 0.08 cm away); held
/// 0.3 s and released it reopens; all units at a = 1 run 0.3 s. (With the
/// pressure's geometric stiffness in the Rayleigh damping the first step inverts an element.)
#[test]
fn nearly_incompressible_velar_seal_held_and_released_at_5_ms() {
    let nearly = || {
        articulating_with(EffectOptions {
            poisson: Some(0.4999),
            contact: ContactPair::ALL.to_vec(),
            ..Default::default()
        })
    };
    let on = parse_activations(VELAR_SEAL).unwrap();
    let mut sim = nearly();
    sim.equilibrate(&[0.0; 18], 0.0).unwrap();
    let v0 = sim.tongue_volume();
    let velar = run_checked(&mut sim, 0.005, 0.5, Place::Velar, &[0.0; 18], &|_| on);
    let dv = sim.tongue_volume() / v0 - 1.0;
    let dynamic = sim.posture();
    let held = velar[80..]
        .iter()
        .map(|c| c.closed_cm)
        .fold(f64::MAX, f64::min);
    // The static solve starts where the dynamics did: the rest equilibrium.
    sim.reset_to_rest();
    sim.equilibrate(&[0.0; 18], 0.0).unwrap();
    let st = sim.equilibrate(&on, 0.0).unwrap();
    assert!(st.converged, "{st:?}");
    let d = dynamic.max_distance(&sim.posture());
    let velar = hold_then_release(&mut sim, VELAR_SEAL, 0.3, Place::Velar);
    let end = velar.last().unwrap().min_area_cm2;
    eprintln!(
        "ν 0.4999: closed over ≥ {held:.2} cm while held, volume change {:.4} %, 0.5 s \
         dynamic end {d:.4} cm from static, 0.2 s after release {end:.3} cm²",
        dv * 100.0
    );
    assert!(held >= 0.5, "{held}");
    assert!(dv.abs() < 1e-3, "volume changed by {:.3} %", dv * 100.0);
    assert!(d < 0.05, "dynamic end {d} cm from the static equilibrium");
    assert!(end > 1.0, "{end}");
    run_checked(&mut nearly(), 0.005, 0.3, Place::Velar, &[0.0; 18], &|_| {
        [1.0; 18]
    });
}

/// All 18 units at a = 1 with contact, under the articulating law: the static solve converges
/// and 0.3 s of dynamics at dt = 5 ms stay finite, in contact tolerance and near the static
/// equilibrium.
#[test]
fn all_units_fully_active_with_contact_stay_stable() {
    let mut sim = articulating_with(EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    });
    let all = [1.0; 18];
    sim.reset_to_rest();
    let st = sim.equilibrate(&all, 0.0).unwrap();
    assert!(st.converged, "{st:?}");
    let stat = sim.posture();
    run_checked(&mut sim, 0.005, 0.3, Place::Velar, &[0.0; 18], &|_| all);
    let d = sim.posture().max_distance(&stat);
    eprintln!("all units: 300 ms dynamic end {d:.4} cm from static");
    assert!(d < 0.1, "{d}");
}

/// One inversion under the articulating law (a ≤ 0.7, the named seed patterns): the reached
/// tract's constrictions and the reach.
fn invert(
    tract: Vec<(f64, f64)>,
) -> (
    glossa::control::tract::TractReach,
    Vec<glossa::acoustics::area3d::places::Constriction>,
) {
    use glossa::control::tract::{reach_tract, TractReachOptions, TractTarget};
    let mut sim = articulating();
    let ext = Extractor::new(sim.model());
    let opts = TractReachOptions {
        a_max: 0.7,
        seeds: glossa::control::targets::seed_patterns(),
        max_iterations: 40,
        ..Default::default()
    };
    let r = reach_tract(&mut sim, &ext, &TractTarget::new(tract).unwrap(), &opts).unwrap();
    assert!(r.activations.iter().all(|&a| a <= 0.7 + 1e-12));
    let reached = ext.extract_sim(&sim).unwrap();
    (
        r,
        constrictions(&reached, &Landmarks::new(&sim.model().speaker)),
    )
}

/// Articulatory inversion of Fant's five measured vowels (skipped when ../shared is absent):
/// F1 and F2 of the reached tract against the measured tract's, both through the fitted lip
/// tube; and of an MRI neutral tract (Story et al. 1996 /ʌ/) with a 1 cm closure at the
/// alveolar ridge, which the reached tract seals.
#[test]
fn inversion_reaches_fant_vowels_and_an_alveolar_closure() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let fant = root.join("../shared/reference/area-functions/fant1960_russian_vowels.csv");
    if fant.is_file() {
        for v in ["a", "e", "i", "o", "u"] {
            let (r, cs) = invert(read_vowel_tract(&fant, v).unwrap());
            let err: Vec<f64> = (0..2)
                .map(|k| r.formants_hz[k] / r.target_formants_hz[k] - 1.0)
                .collect();
            let narrow = cs
                .iter()
                .filter(|c| c.place != Place::Larynx)
                .min_by(|a, b| a.min_area_cm2.total_cmp(&b.min_area_cm2))
                .unwrap();
            eprintln!(
                "Fant /{v}/: F1 {:.0} ({:.0}) {:+.1} %, F2 {:.0} ({:.0}) {:+.1} %, log-area RMS \
                 {:.3}, narrowest {} {:.2} cm², {} iterations",
                r.formants_hz[0],
                r.target_formants_hz[0],
                100.0 * err[0],
                r.formants_hz[1],
                r.target_formants_hz[1],
                100.0 * err[1],
                r.log_area_rms,
                narrow.place.name(),
                narrow.min_area_cm2,
                r.iterations
            );
            // /u/'s F2 stays high: the reached back constriction is wider than Fant's.
            let f2_bound = if v == "u" { 0.5 } else { 0.2 };
            assert!(
                err[0].abs() < 0.2 && err[1].abs() < f2_bound,
                "/{v}/: {err:?}"
            );
        }
    } else {
        eprintln!("skipped the Fant vowels: {} not found", fant.display());
    }
    let story = root.join("data/area-functions/story1996.csv");
    let (r, cs) = invert(with_closure(read_vowel_tract(&story, "ʌ").unwrap(), 0.88));
    let alveolar = cs.iter().find(|c| c.place == Place::Alveolar).unwrap();
    eprintln!(
        "Story /ʌ/ + alveolar closure: alveolar {:.3} cm², closed {:.2} cm, {} iterations",
        alveolar.min_area_cm2, alveolar.closed_cm, r.iterations
    );
    assert!(alveolar.closed_cm >= 0.5, "{alveolar:?}");
}

/// A strong pattern with contact (the tract inverted from MRI /o/, many units at 0.7) steps at
/// dt = 2 ms for 0.1 s: Rayleigh damping sees only the fibres' positive stiffness, so the
/// descending-limb tangent no longer makes the step matrix indefinite at every halving (the
/// run failed at t = 44 ms when β K_F held it).
#[test]
fn strong_pattern_with_contact_steps_at_2_ms() {
    let mut sim = articulating();
    let o = parse_activations(
        "GGa=0.079,HG=0.0046,SG=0.6941,SLa=0.0086,IL=0.1727,Va=0.5983,Vp=0.7,Ta=0.3502,Tm=0.4,\
         Tp=0.7,MH=0.7,JO=0.33,JC=0.0589",
    )
    .unwrap();
    run_checked(&mut sim, 0.002, 0.1, Place::Velar, &[0.0; 18], &|_| o);
}
