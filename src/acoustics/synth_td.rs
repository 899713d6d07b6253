//! Time-domain synthesis on a time-varying area function: a Kelly–Lochbaum
//! reflection-type line (Kelly & Lochbaum 1962; the staggered half-sample form of Liljencrants
//! 1985 and Story 1995) with the same losses as the chain-matrix model of [`super::tube`]
//! (Sondhi & Schroeter 1987): yielding walls as a lumped mass–resistance–stiffness shunt at every
//! junction, viscous and thermal losses as a per-section attenuation, Flanagan's R–L radiation
//! load at the lips as a first-order reflection filter; an ideal flow source at the glottis
//! (Rosenberg pulses, F0 and voicing contours) and noise bursts at releases. For speech it also
//! takes a nasal branch (a second line from the velum to the nostrils, [`nasal`], joined to the
//! oral line by a three-way scattering junction) and a turbulence pressure source just
//! downstream of a fricative's constriction ([`frication`]); see [`synthesize_speech`].
//!
//! The line has `N` sections of Δx = c/(2R) at an internal rate R ≥ 40 kHz (48 kHz for 16 kHz
//! output, decimated by 3 through a windowed-sinc low-pass; 44.1 kHz used as is): a wave crosses
//! one section per half-sample, and the even and odd junctions are updated on alternate
//! half-samples (Story 1995, ch. 3), so each junction costs one update per sample. `N` is fixed
//! per utterance (the mean length of the frames over Δx); each frame's area function is
//! resampled onto `N` equal sections spanning its own length (harmonic mean, which keeps the
//! inertance of a constriction and so a closure closed) and the areas are interpolated linearly
//! between frames, sample by sample.
use super::area::AreaFunction;
use super::losses::{TractOptions, THERMAL_C1, VISCOUS_R, WALL_A, WALL_B, WALL_OMEGA0};
use super::synth::{jitter_stream, noise_stream, rosenberg};
use super::{AIR_DENSITY, SOUND_SPEED};
use crate::error::{GlossaError, Result};
use crate::rng::SplitMix64;
use std::f64::consts::PI;

pub mod frication;
pub mod nasal;

/// Peak glottal volume velocity of a fully voiced frame, m³/s (300 cm³/s, a typical adult male
/// peak glottal flow in modal voice; Holmberg, Hillman & Perkell 1988 report 200–400 cm³/s).
pub const GLOTTAL_PEAK_M3S: f64 = 3e-4;
/// Peak noise volume velocity of a release burst, m³/s (set so a /k/ burst lies ≈ 10–20 dB
/// below the vowels around it, as measured bursts do; docs/design/acoustics.md).
pub const BURST_PEAK_M3S: f64 = 1e-4;
/// Decay time constant of a release burst, s (bursts last 5–40 ms; 20 ms shown here = 4 τ).
pub const BURST_TAU_S: f64 = 0.005;
/// Frequency at which the √ω thermal loss is evaluated for its constant attenuation, Hz (the
/// middle of F1–F3).
pub const THERMAL_REF_HZ: f64 = 1000.0;
/// Internal rates below this are raised by an integer factor (kHz bandwidth of the line).
pub const MIN_INTERNAL_RATE: u32 = 40_000;
/// The interpolated areas and the junction coefficients are renewed every this many internal
/// samples (0.33 ms at 48 kHz: a 5 ms frame's change in 15 steps).
pub const COEFFICIENT_BLOCK: usize = 16;

/// One control frame of the tract: an area function (glottis → lips) at time `t_s`, with the
/// glottal source's voicing amplitude (0 silent … 1 modal) and F0 there.
#[derive(Debug, Clone)]
pub struct TractFrame {
    /// Time of the frame, s.
    pub t_s: f64,
    /// The area function at that time, glottis → lips.
    pub area: AreaFunction,
    /// Voicing amplitude, 0 (silent) … 1 (modal).
    pub voicing: f64,
    /// Fundamental frequency F0, Hz.
    pub f0_hz: f64,
}

/// A release burst: noise injected at `at_m` from the glottis (just in front of the opening
/// constriction) from `t_s` on, decaying with [`BURST_TAU_S`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Burst {
    /// Onset time, s.
    pub t_s: f64,
    /// Where the noise is injected: distance from the glottis along the tract, m.
    pub at_m: f64,
}

/// The nasal branch: the nasal tract (port → nostrils; its first line section takes the port's
/// area), where it joins the oral tract and the velopharyngeal port's area per frame.
#[derive(Debug, Clone, Copy)]
pub struct NasalBranch<'a> {
    /// The nasal tract, velopharyngeal port → nostrils.
    pub tract: &'a AreaFunction,
    /// Where it joins the oral tract: distance from the glottis along the tract, m.
    pub at_m: f64,
    /// Area of the velopharyngeal port at each frame, m² (0: the velum raised, the port shut).
    pub port_m2: &'a [f64],
}

/// A fricative's turbulence source at one frame: a pressure source of rms `pressure_pa` at
/// `at_m` from the glottis (0 Pa: silent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Frication {
    /// Where the source sits: distance from the glottis along the tract, m.
    pub at_m: f64,
    /// Rms of the source pressure, Pa.
    pub pressure_pa: f64,
}

/// What drives and branches the line besides the glottis.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sources<'a> {
    /// Release bursts (flow noise in front of an opening closure).
    pub bursts: &'a [Burst],
    /// The nasal branch (None: the velum shut throughout, no branch).
    pub nasal: Option<NasalBranch<'a>>,
    /// The frication source of each frame (empty: none).
    pub frication: &'a [Frication],
}

/// The source driving the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Rosenberg pulses scaled by the frames' voicing, F0 from the frames (linear in time).
    Glottal,
    /// One unit volume-velocity sample at t = 0 (the impulse response; tests).
    Impulse,
}

/// Settings of a time-domain synthesis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdOptions {
    /// Output rate, Hz (16 000 or 44 100 in the CLI; 8 000–192 000 accepted).
    pub sample_rate: u32,
    /// Which losses (walls, viscous, thermal) and radiation the line includes.
    pub losses: TractOptions,
    /// What drives the line.
    pub source: Source,
    /// Period-to-period jitter of the glottal source, fraction of the period (uniform ±).
    pub jitter: f64,
    /// Seed of the jitter and noise sequences.
    pub seed: u64,
}

impl Default for TdOptions {
    fn default() -> Self {
        TdOptions {
            sample_rate: 16_000,
            losses: TractOptions::default(),
            source: Source::Glottal,
            jitter: 0.005,
            seed: 7,
        }
    }
}

/// What a synthesis produced: the radiated pressure at 1 m (Pa, not normalised) and the line.
#[derive(Debug, Clone)]
pub struct TdOutput {
    /// Radiated pressure at 1 m, Pa, at `sample_rate`.
    pub samples: Vec<f64>,
    /// Output sample rate, Hz.
    pub sample_rate: u32,
    /// Sections of the line (its length is `sections` × `section_cm`).
    pub sections: usize,
    /// Length of each section, cm.
    pub section_cm: f64,
    /// Rate the line ran at, Hz: the smallest multiple of `sample_rate` ≥ [`MIN_INTERNAL_RATE`].
    pub internal_rate: u32,
}

impl TdOptions {
    /// The oversampling factor: the smallest integer m with m·sample_rate ≥ 40 kHz.
    pub fn oversampling(&self) -> u32 {
        MIN_INTERNAL_RATE.div_ceil(self.sample_rate).max(1)
    }

    /// Section length Δx = c/(2R) of the line, m.
    pub fn section_m(&self) -> f64 {
        SOUND_SPEED / (2.0 * (self.sample_rate * self.oversampling()) as f64)
    }

    fn check(&self) -> Result<()> {
        if !(8000..=192_000).contains(&self.sample_rate) {
            return Err(GlossaError::Invalid(format!(
                "sample rate {} Hz out of range 8000..192000",
                self.sample_rate
            )));
        }
        if !(self.jitter.is_finite() && (0.0..0.2).contains(&self.jitter)) {
            return Err(GlossaError::Invalid(format!(
                "jitter {} out of range [0, 0.2)",
                self.jitter
            )));
        }
        Ok(())
    }
}

/// Checks frames: at least one, times finite and increasing, voicing in [0, 1], F0 in 20–1000 Hz.
fn check_frames(frames: &[TractFrame]) -> Result<()> {
    let bad = |m: String| Err(GlossaError::Invalid(m));
    if frames.is_empty() {
        return bad("no tract frames to synthesise".into());
    }
    for (i, f) in frames.iter().enumerate() {
        if !f.t_s.is_finite() || (i > 0 && f.t_s <= frames[i - 1].t_s) {
            return bad(format!("frame {i}: time {} s not increasing", f.t_s));
        }
        if !(f.voicing.is_finite() && (0.0..=1.0).contains(&f.voicing)) {
            return bad(format!("frame {i}: voicing {} outside [0, 1]", f.voicing));
        }
        if !(f.f0_hz.is_finite() && (20.0..=1000.0).contains(&f.f0_hz)) {
            return bad(format!(
                "frame {i}: F0 {} Hz out of range 20..1000",
                f.f0_hz
            ));
        }
    }
    Ok(())
}

/// `af` resampled onto `n` equal sections over its own length: per new section the
/// length-weighted harmonic mean of the areas it covers (m²).
pub fn resample_harmonic(af: &AreaFunction, n: usize) -> Vec<f64> {
    let dl = af.length_m() / n as f64;
    let mut out = vec![0.0; n];
    let (mut k, mut start) = (0usize, 0.0);
    for s in &af.sections {
        let end = start + s.length_m;
        let mut x = start;
        while x < end - 1e-15 && k < n {
            let cell_end = (k + 1) as f64 * dl;
            let stop = end.min(cell_end);
            out[k] += (stop - x) / s.area_m2;
            x = stop;
            if stop >= cell_end - 1e-15 {
                k += 1;
            }
        }
        start = end;
    }
    out.iter().map(|inv| dl / inv.max(1e-300)).collect()
}

/// Coefficients of the normalised wall admittance ŝ/(s² + a s + b), bilinear at `rate`:
/// y = g0·x + s1; s1 ← −d1·y + s2; s2 ← −g0·x − d2·y (the numerator is g0(1 − z⁻²)).
#[derive(Debug, Clone, Copy)]
struct WallFilter {
    g0: f64,
    d1: f64,
    d2: f64,
}

impl WallFilter {
    fn new(rate: f64) -> WallFilter {
        let k = 2.0 * rate;
        let d0 = k * k + WALL_A * k + WALL_B;
        WallFilter {
            g0: k / d0,
            d1: (2.0 * WALL_B - 2.0 * k * k) / d0,
            d2: (k * k - WALL_A * k + WALL_B) / d0,
        }
    }
}

/// The lips: Flanagan's parallel R–L load seen from a section of area A, as the pressure
/// reflection R(s) = (sτ(1 − 1/κ) − 1)/(sτ(1 + 1/κ) + 1), τ = L·A/ρc, κ = R/Z_c = 128/9π²,
/// bilinear at `rate`: b[n] = (n0 f[n] + n1 f[n−1] − e1 b[n−1])/e0.
fn lip_reflection(area_m2: f64, rate: f64) -> [f64; 4] {
    let kappa = 128.0 / (9.0 * PI * PI);
    let tau = 8.0 * area_m2.sqrt() / (3.0 * PI * PI.sqrt() * SOUND_SPEED);
    let kt = 2.0 * rate * tau;
    let (al, be) = (1.0 - 1.0 / kappa, 1.0 + 1.0 / kappa);
    [kt * al - 1.0, -kt * al - 1.0, kt * be + 1.0, 1.0 - kt * be]
}

/// The running line: pressure waves per section, wall states per junction, lip filter state.
struct Line {
    n: usize,
    /// f[k]: right-going wave arriving at the lip end of section k; b[k]: left-going wave
    /// arriving at its glottis end.
    f: Vec<f64>,
    b: Vec<f64>,
    s1: Vec<f64>,
    s2: Vec<f64>,
    /// Current areas (m²), and per junction the coefficients of its pressure
    /// P = cl·f + cr·b + cs·ρcU − cw·s₁ (see [`Line::set_coefficients`]).
    area: Vec<f64>,
    cl: Vec<f64>,
    cr: Vec<f64>,
    cs: Vec<f64>,
    cw: Vec<f64>,
    lip: [f64; 4],
    wall: WallFilter,
    walls: bool,
    /// Attenuation of a wave per section (viscous + thermal).
    atten: f64,
    radiation: bool,
    lip_state: (f64, f64),
    lip_flow: f64,
    dx: f64,
    rate: f64,
    /// Whether junction 0 is the glottis (a flow source); else it is the junction a parent
    /// line couples this one at (a nasal line's port end), updated by the parent.
    driven: bool,
    /// The junction a branch line joins at and that junction's coefficient of the branch's
    /// incoming wave (cb = 2A_b/D).
    branch_at: Option<usize>,
    cb: f64,
}

impl Line {
    fn new(n: usize, dx: f64, rate: f64, opts: &TractOptions) -> Line {
        let mut loss = 0.0;
        if opts.viscous {
            loss += VISCOUS_R;
        }
        if opts.thermal {
            loss += (PI * THERMAL_REF_HZ * THERMAL_C1).sqrt();
        }
        Line {
            n,
            f: vec![0.0; n],
            b: vec![0.0; n],
            s1: vec![0.0; n + 1],
            s2: vec![0.0; n + 1],
            area: vec![1e-4; n],
            cl: vec![0.0; n + 1],
            cr: vec![0.0; n + 1],
            cs: vec![0.0; n + 1],
            cw: vec![0.0; n + 1],
            lip: [0.0; 4],
            wall: WallFilter::new(rate),
            walls: opts.walls,
            atten: (-loss * dx / (2.0 * SOUND_SPEED)).exp(),
            radiation: opts.radiation,
            lip_state: (0.0, 0.0),
            lip_flow: 0.0,
            dx,
            rate,
            driven: true,
            branch_at: None,
            cb: 0.0,
        }
    }

    /// The junction coefficients for the current areas: with W = ½(A₁ + A₂)·Δx·ω₀²/c (the
    /// wall of the two half-sections, 0 without walls) and D = A₁ + A₂ + W g₀, cl = 2A₁/D,
    /// cr = 2A₂/D, cs = 1/D, cw = W/D; and the lip reflection filter.
    fn set_coefficients(&mut self) {
        let wk = if self.walls {
            self.dx * WALL_OMEGA0 * WALL_OMEGA0 / SOUND_SPEED
        } else {
            0.0
        };
        for j in 1..self.n {
            let (al, ar) = (self.area[j - 1], self.area[j]);
            let w = 0.5 * (al + ar) * wk;
            let inv = 1.0 / (al + ar + w * self.wall.g0);
            (self.cl[j], self.cr[j]) = (2.0 * al * inv, 2.0 * ar * inv);
            (self.cs[j], self.cw[j]) = (inv, w * inv);
        }
        self.lip = lip_reflection(self.area[self.n - 1], self.rate);
    }

    /// The coefficients of the junction a branch whose first section has area `branch_m2` joins
    /// at: the three-way scattering junction, pressure continuous and the volume velocities
    /// summing to zero, P = (2(A₁f₁ + A₂b₂ + A_b b_b) − W s₁)/(A₁ + A₂ + A_b + W g₀), the wall
    /// shunt W of the three half-sections. Called after [`Line::set_coefficients`].
    fn set_branch_coefficients(&mut self, at: usize, branch_m2: f64) {
        let wk = if self.walls {
            self.dx * WALL_OMEGA0 * WALL_OMEGA0 / SOUND_SPEED
        } else {
            0.0
        };
        let (al, ar) = (self.area[at - 1], self.area[at]);
        let w = 0.5 * (al + ar + branch_m2) * wk;
        let inv = 1.0 / (al + ar + branch_m2 + w * self.wall.g0);
        (self.cl[at], self.cr[at]) = (2.0 * al * inv, 2.0 * ar * inv);
        (self.cs[at], self.cw[at]) = (inv, w * inv);
        self.cb = 2.0 * branch_m2 * inv;
        self.branch_at = Some(at);
    }

    /// Junctions of one parity (0: even, 1: odd), with source flow `u_glottis` at junction 0,
    /// `noise` = (junction, flow) injected, `dipole` = (junction, pressure) a series pressure
    /// source across a junction, and `branch` the line coupled at [`Line::branch_at`]; updates
    /// the lip flow when the lip junction (index n) has this parity.
    fn half_step(
        &mut self,
        parity: usize,
        u_glottis: f64,
        noise: (usize, f64),
        dipole: (usize, f64),
        mut branch: Option<&mut Line>,
    ) {
        let rho_c = AIR_DENSITY * SOUND_SPEED;
        let g = self.atten;
        if parity == 0 && self.driven {
            self.f[0] = g * (self.b[0] + rho_c / self.area[0] * u_glottis);
        }
        let WallFilter { g0, d1, d2 } = self.wall;
        let first = if parity == 0 { 2 } else { 1 };
        for j in (first..self.n).step_by(2) {
            let (fi, bi) = (self.f[j - 1], self.b[j]);
            let mut p = self.cl[j] * fi + self.cr[j] * bi - self.cw[j] * self.s1[j];
            if noise.0 == j {
                p += self.cs[j] * rho_c * noise.1;
            }
            let coupled = match branch.as_deref_mut() {
                Some(nose) if self.branch_at == Some(j) => {
                    p += self.cb * nose.b[0];
                    Some(nose)
                }
                _ => None,
            };
            if self.walls {
                let y = g0 * p + self.s1[j];
                self.s1[j] = -d1 * y + self.s2[j];
                self.s2[j] = -g0 * p - d2 * y;
            }
            if let Some(nose) = coupled {
                nose.f[0] = nose.atten * (p - nose.b[0]);
            }
            if dipole.0 == j {
                // A pressure jump p_s across the junction with the volume velocity continuous:
                // the glottis side sees P − A₂p_s/ΣA, the lip side P + A₁p_s/ΣA.
                let ps = dipole.1;
                self.b[j - 1] = g * (p - 0.5 * self.cr[j] * ps - fi);
                self.f[j] = g * (p + 0.5 * self.cl[j] * ps - bi);
            } else {
                self.b[j - 1] = g * (p - fi);
                self.f[j] = g * (p - bi);
            }
        }
        if self.n % 2 == parity {
            self.lips();
        }
        if let (Some(nose), Some(at)) = (branch, self.branch_at) {
            nose.half_step((parity + at) % 2, 0.0, NO_SOURCE, NO_SOURCE, None);
        }
    }

    /// The lip junction: the reflected wave and the flow out of the lips.
    fn lips(&mut self) {
        let k = self.n - 1;
        let fi = self.f[k];
        let refl = if self.radiation {
            let [n0, n1, e0, e1] = self.lip;
            let (f_prev, b_prev) = self.lip_state;
            let r = (n0 * fi + n1 * f_prev - e1 * b_prev) / e0;
            self.lip_state = (fi, r);
            r
        } else {
            -fi
        };
        self.lip_flow = (fi - refl) * self.area[k] / (AIR_DENSITY * SOUND_SPEED);
        self.b[k] = self.atten * refl;
    }
}

/// No injected source (a junction index no line has).
const NO_SOURCE: (usize, f64) = (usize::MAX, 0.0);

/// Windowed-sinc (Blackman) low-pass taps at the internal rate for decimation by `m`: cut-off
/// 0.45 of the output rate, 32·m + 1 taps, unit DC gain.
fn decimation_taps(m: usize) -> Vec<f64> {
    let n = 32 * m + 1;
    let fc = 0.45 / m as f64;
    let mid = (n / 2) as f64;
    let mut h: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 - mid;
            let sinc = if x == 0.0 {
                2.0 * fc
            } else {
                (2.0 * PI * fc * x).sin() / (PI * x)
            };
            let w = 0.42 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos()
                + 0.08 * (4.0 * PI * i as f64 / (n - 1) as f64).cos();
            sinc * w
        })
        .collect();
    let sum: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= sum);
    h
}

/// The glottal source: a phase accumulator with per-period jitter.
struct Glottis {
    phase: f64,
    period_scale: f64,
    rng: SplitMix64,
    jitter: f64,
}

impl Glottis {
    fn new(opts: &TdOptions) -> Glottis {
        Glottis {
            phase: 0.0,
            period_scale: 1.0,
            rng: jitter_stream(opts.seed),
            jitter: opts.jitter,
        }
    }

    /// Flow (m³/s) for one internal sample at F0 `f0` and voicing `v`.
    fn next(&mut self, f0: f64, v: f64, rate: f64) -> f64 {
        let u = GLOTTAL_PEAK_M3S * v * rosenberg(self.phase);
        self.phase += f0 / (rate * self.period_scale);
        if self.phase >= 1.0 {
            self.phase -= 1.0;
            self.period_scale = 1.0 + self.jitter * self.rng.signed();
        }
        u
    }
}

/// Synthesises the sound of the tract moving through `frames` (held before the first and after
/// the last), with `bursts`, for `duration_s`: the pressure radiated to 1 m (Pa), p = ρ/4π ·
/// dU_lips/dt (Flanagan 1972), the same radiation as [`super::synth`].
pub fn synthesize_td(
    frames: &[TractFrame],
    bursts: &[Burst],
    duration_s: f64,
    opts: &TdOptions,
) -> Result<TdOutput> {
    let sources = Sources {
        bursts,
        ..Default::default()
    };
    synthesize_speech(frames, &sources, duration_s, opts)
}

/// [`synthesize_td`] with every source and branch of speech: release bursts, the nasal branch
/// (its radiated flow at the nostrils added to the lips', p = ρ/4π · d(U_lips + U_nose)/dt) and
/// the frication source. Without a nasal branch or frication it is [`synthesize_td`], sample
/// for sample.
pub fn synthesize_speech(
    frames: &[TractFrame],
    sources: &Sources,
    duration_s: f64,
    opts: &TdOptions,
) -> Result<TdOutput> {
    opts.check()?;
    check_frames(frames)?;
    check_sources(sources, frames.len())?;
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= 60.0) {
        return Err(GlossaError::Invalid(format!(
            "duration {duration_s} s out of range (0, 60]"
        )));
    }
    let m = opts.oversampling() as usize;
    let rate = (opts.sample_rate as usize * m) as f64;
    let dx = opts.section_m();
    let mean_len = frames.iter().map(|f| f.area.length_m()).sum::<f64>() / frames.len() as f64;
    let n = ((mean_len / dx).round() as usize).max(2);
    let areas: Vec<Vec<f64>> = frames
        .iter()
        .map(|f| resample_harmonic(&f.area, n))
        .collect();
    let mut line = Line::new(n, dx, rate, &opts.losses);
    let mut nose = sources
        .nasal
        .map(|b| NasalLine::new(&b, n, mean_len, rate, opts));
    let total = (duration_s * rate).round() as usize;
    let drive = Drive {
        frames,
        areas: &areas,
        sources,
        total,
        rate,
    };
    let out = run(&mut line, nose.as_mut(), &drive, opts);
    let samples = decimate(&out, m);
    if samples.iter().any(|v| !v.is_finite()) {
        return Err(GlossaError::Solver("time-domain synthesis diverged".into()));
    }
    Ok(TdOutput {
        samples,
        sample_rate: opts.sample_rate,
        sections: n,
        section_cm: dx * 100.0,
        internal_rate: rate as u32,
    })
}

/// Checks the sources against the frames: the port's area and the frication given per frame
/// (or not at all), finite and ≥ 0.
fn check_sources(s: &Sources, frames: usize) -> Result<()> {
    let bad = |m: String| Err(GlossaError::Invalid(m));
    if let Some(b) = &s.nasal {
        if b.port_m2.len() != frames {
            return bad(format!(
                "{} port areas for {frames} frames",
                b.port_m2.len()
            ));
        }
        if b.port_m2.iter().any(|a| !(a.is_finite() && *a >= 0.0)) || !b.at_m.is_finite() {
            return bad("nasal branch: port areas must be finite and ≥ 0".into());
        }
    }
    if !s.frication.is_empty() && s.frication.len() != frames {
        return bad(format!(
            "{} frication frames for {frames} frames",
            s.frication.len()
        ));
    }
    if s.frication
        .iter()
        .any(|f| !(f.at_m.is_finite() && f.pressure_pa.is_finite() && f.pressure_pa >= 0.0))
    {
        return bad("frication: positions and pressures must be finite, pressures ≥ 0".into());
    }
    Ok(())
}

/// The nasal line and where it joins the oral one: its sections are the nasal tract resampled
/// (harmonic mean) onto Δx, its first section the port, driven by the port's area per frame.
struct NasalLine<'a> {
    line: Line,
    /// The oral junction it joins at.
    at: usize,
    port_m2: &'a [f64],
}

impl<'a> NasalLine<'a> {
    fn new(b: &NasalBranch<'a>, n_oral: usize, oral_len: f64, rate: f64, opts: &TdOptions) -> Self {
        let dx = opts.section_m();
        let n = ((b.tract.length_m() / dx).round() as usize).max(2);
        let mut line = Line::new(n, dx, rate, &opts.losses);
        line.driven = false;
        line.area = resample_harmonic(b.tract, n);
        line.area[0] = b.port_m2.first().copied().unwrap_or(0.0);
        line.set_coefficients();
        let at = ((b.at_m / oral_len * n_oral as f64).round() as usize).clamp(1, n_oral - 1);
        NasalLine {
            line,
            at,
            port_m2: b.port_m2,
        }
    }

    /// The port's area between frames k and k1 at weight w, and the coefficients that follow.
    fn set_port(&mut self, k: usize, k1: usize, w: f64, oral: &mut Line) {
        let port = lerp(self.port_m2[k], self.port_m2[k1], w);
        self.line.area[0] = port;
        self.line.set_coefficients();
        oral.set_branch_coefficients(self.at, port);
    }
}

/// What the sample loop reads: the frames, their resampled areas, the sources, the length.
struct Drive<'a> {
    frames: &'a [TractFrame],
    areas: &'a [Vec<f64>],
    sources: &'a Sources<'a>,
    total: usize,
    rate: f64,
}

/// The oral junction of each frame's frication source (by the frame's own length).
fn frication_junctions(frames: &[TractFrame], fr: &[Frication], n: usize) -> Vec<usize> {
    frames
        .iter()
        .zip(fr)
        .map(|(f, s)| ((s.at_m / f.area.length_m() * n as f64).round() as usize).clamp(1, n - 1))
        .collect()
}

/// The sample loop at the internal rate: interpolated areas (and port), sources, two
/// half-steps, radiation from the lips (and the nostrils).
fn run(line: &mut Line, mut nose: Option<&mut NasalLine>, d: &Drive, opts: &TdOptions) -> Vec<f64> {
    let (frames, areas, rate) = (d.frames, d.areas, d.rate);
    let bursts = d.sources.bursts;
    let frication = d.sources.frication;
    let mut glottis = Glottis::new(opts);
    let mut rng = noise_stream(opts.seed);
    let mut turbulence = SplitMix64::for_record(opts.seed, 2);
    let burst_at: Vec<usize> = bursts
        .iter()
        .map(|b| {
            let at = frames.iter().rev().find(|f| f.t_s <= b.t_s);
            let len = at.unwrap_or(&frames[0]).area.length_m();
            ((b.at_m / len * line.n as f64).ceil() as usize).clamp(1, line.n - 1)
        })
        .collect();
    let fric_at = frication_junctions(frames, frication, line.n);
    let mut out = Vec::with_capacity(d.total);
    let (mut k, mut prev_flow) = (0usize, 0.0);
    for i in 0..d.total {
        let t = i as f64 / rate;
        while k + 1 < frames.len() && frames[k + 1].t_s <= t {
            k += 1;
        }
        let w = interpolation_weight(frames, k, t);
        let k1 = (k + 1).min(frames.len() - 1);
        if i % COEFFICIENT_BLOCK == 0 {
            for (a, (a0, a1)) in line.area.iter_mut().zip(areas[k].iter().zip(&areas[k1])) {
                *a = a0 + (a1 - a0) * w;
            }
            line.set_coefficients();
            if let Some(nl) = nose.as_deref_mut() {
                nl.set_port(k, k1, w, line);
            }
        }
        let (f0, v) = (
            lerp(frames[k].f0_hz, frames[k1].f0_hz, w),
            lerp(frames[k].voicing, frames[k1].voicing, w),
        );
        let u = match opts.source {
            Source::Glottal => glottis.next(f0, v, rate),
            Source::Impulse => f64::from(i == 0),
        };
        let noise = burst_noise(bursts, &burst_at, t, &mut rng);
        let dipole = match frication.get(k) {
            Some(fk) => {
                let rms = lerp(fk.pressure_pa, frication[k1].pressure_pa, w);
                // Uniform noise of rms 1/√3, scaled to the source's rms.
                let ps = rms * 3f64.sqrt() * turbulence.signed();
                (fric_at[k], ps)
            }
            None => NO_SOURCE,
        };
        let mut branch = nose.as_deref_mut().map(|nl| &mut nl.line);
        line.half_step(0, u, noise, dipole, branch.as_deref_mut());
        line.half_step(1, 0.0, noise, dipole, branch.as_deref_mut());
        let flow = match &branch {
            Some(nl) => line.lip_flow + nl.lip_flow,
            None => line.lip_flow,
        };
        let p = AIR_DENSITY / (4.0 * PI) * (flow - prev_flow) * rate;
        prev_flow = flow;
        out.push(p);
    }
    out
}

fn lerp(a: f64, b: f64, w: f64) -> f64 {
    a + (b - a) * w
}

/// Weight of frame k+1 at time t (0 before the first frame and after the last).
fn interpolation_weight(frames: &[TractFrame], k: usize, t: f64) -> f64 {
    match frames.get(k + 1) {
        Some(next) if t > frames[k].t_s => {
            ((t - frames[k].t_s) / (next.t_s - frames[k].t_s)).clamp(0.0, 1.0)
        }
        _ => 0.0,
    }
}

/// The burst noise at t: (junction, flow) of the most recent burst still sounding (4 τ).
fn burst_noise(bursts: &[Burst], at: &[usize], t: f64, rng: &mut SplitMix64) -> (usize, f64) {
    for (b, &j) in bursts.iter().zip(at).rev() {
        let age = t - b.t_s;
        if (0.0..4.0 * BURST_TAU_S).contains(&age) {
            return (
                j,
                BURST_PEAK_M3S * (-age / BURST_TAU_S).exp() * rng.signed(),
            );
        }
    }
    (usize::MAX, 0.0)
}

/// Low-pass and keep every m-th sample (m = 1: unchanged).
fn decimate(x: &[f64], m: usize) -> Vec<f64> {
    if m <= 1 {
        return x.to_vec();
    }
    let h = decimation_taps(m);
    let half = h.len() / 2;
    let mut padded = vec![0.0; half];
    padded.extend_from_slice(x);
    padded.resize(x.len() + 2 * half, 0.0);
    (0..x.len() / m)
        .map(|o| {
            let win = &padded[o * m..o * m + h.len()];
            win.iter().zip(&h).map(|(a, b)| a * b).sum()
        })
        .collect()
}

/// Samples scaled to peak `peak` (for a WAV); all zero stays zero.
pub fn normalised(x: &[f64], peak: f64) -> Vec<f64> {
    let max = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if max > 0.0 {
        x.iter().map(|v| v * peak / max).collect()
    } else {
        x.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_resampling_is_exact_on_uniform_and_keeps_closures() {
        let af = AreaFunction::uniform(17.5, 3.0, 76).unwrap();
        let a = resample_harmonic(&af, 48);
        assert!(a.iter().all(|v| (v / 3e-4 - 1.0).abs() < 1e-9), "{a:?}");
        let closed = AreaFunction::from_cm(&[(1.0, 2.0), (0.5, 0.0), (1.0, 2.0)]).unwrap();
        let a = resample_harmonic(&closed, 5);
        assert!(a[2] < 1e-5 * 1.01, "{a:?}");
    }

    #[test]
    fn rejects_bad_input() {
        let af = AreaFunction::uniform(17.5, 3.0, 10).unwrap();
        let frame = |t, v, f0| TractFrame {
            t_s: t,
            area: af.clone(),
            voicing: v,
            f0_hz: f0,
        };
        let o = TdOptions::default();
        assert!(synthesize_td(&[], &[], 0.1, &o).is_err());
        assert!(synthesize_td(&[frame(0.0, 2.0, 100.0)], &[], 0.1, &o).is_err());
        assert!(synthesize_td(&[frame(0.0, 1.0, 5.0)], &[], 0.1, &o).is_err());
        assert!(synthesize_td(
            &[frame(0.1, 1.0, 100.0), frame(0.0, 1.0, 100.0)],
            &[],
            0.1,
            &o
        )
        .is_err());
        assert!(synthesize_td(&[frame(0.0, 1.0, 100.0)], &[], f64::NAN, &o).is_err());
        let frames = [frame(0.0, 1.0, 100.0), frame(0.01, 1.0, 100.0)];
        let with = |port: &[f64], fr: &[Frication]| {
            let s = Sources {
                bursts: &[],
                nasal: Some(NasalBranch {
                    tract: &af,
                    at_m: 0.09,
                    port_m2: port,
                }),
                frication: fr,
            };
            synthesize_speech(&frames, &s, 0.02, &o)
        };
        let loud = Frication {
            at_m: 0.15,
            pressure_pa: 1.0,
        };
        assert!(with(&[0.0, 0.0], &[loud, loud]).is_ok());
        assert!(with(&[0.0], &[]).is_err(), "one port area for two frames");
        assert!(with(&[0.0, -1e-5], &[]).is_err());
        assert!(
            with(&[0.0, 0.0], &[loud]).is_err(),
            "one source for two frames"
        );
        let bad = Frication {
            pressure_pa: f64::NAN,
            ..loud
        };
        assert!(with(&[0.0, 0.0], &[loud, bad]).is_err());
    }
}
