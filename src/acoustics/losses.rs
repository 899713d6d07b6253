//! Loss model of the tube sections and the lip load, after Sondhi & Schroeter (1987),
//! "A hybrid time-frequency domain articulatory speech synthesizer", IEEE Trans. ASSP 35(7),
//! Appendix: yielding walls, viscous friction and heat conduction enter one complex
//! propagation constant σ and a modified characteristic impedance factor γ per frequency.
use super::{AIR_DENSITY, C64, SOUND_SPEED};
use std::f64::consts::PI;

/// Wall resistance / wall mass, rad/s (S&S 1987: a = 130π, from Ishizaka et al. 1975 walls).
pub const WALL_A: f64 = 130.0 * PI;
/// Wall stiffness / wall mass, (rad/s)² (S&S 1987: b = (30π)², a 15 Hz wall resonance).
pub const WALL_B: f64 = 30.0 * PI * 30.0 * PI;
/// Lowest resonance of the tract closed at both ends, rad/s (S&S 1987: ω₀ = 406π, 203 Hz);
/// this is what raises F1 of closed vowels: F1² ≈ F1_rigid² + (ω₀/2π)² (Fant 1972).
pub const WALL_OMEGA0: f64 = 406.0 * PI;
/// Heat-conduction (and viscosity) correction, rad/s (S&S 1987: c₁ = 4): α = √(jωc₁).
pub const THERMAL_C1: f64 = 4.0;
/// Viscous-friction term, rad/s (r = 408 in Story's implementation of S&S 1987).
pub const VISCOUS_R: f64 = 408.0;

/// Which physics the tube model includes. `Default` is the full lossy model with radiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TractOptions {
    /// Yielding walls (mass–resistance–stiffness per unit area; S&S β wall term).
    pub walls: bool,
    /// Viscous friction at the walls (S&S r).
    pub viscous: bool,
    /// Heat conduction at the walls (S&S α).
    pub thermal: bool,
    /// Lip radiation impedance; `false` is an ideal open end, Z_load = 0.
    pub radiation: bool,
}

impl Default for TractOptions {
    fn default() -> Self {
        TractOptions {
            walls: true,
            viscous: true,
            thermal: true,
            radiation: true,
        }
    }
}

impl TractOptions {
    /// No wall, viscous or thermal losses; radiation stays as given by `radiation`.
    pub fn lossless(radiation: bool) -> Self {
        TractOptions {
            walls: false,
            viscous: false,
            thermal: false,
            radiation,
        }
    }

    /// True when no per-section loss is on: then σ = jω and γ = 1 exactly.
    pub fn is_lossless(&self) -> bool {
        !(self.walls || self.viscous || self.thermal)
    }
}

/// Per-frequency propagation data, independent of the section area in the S&S model
/// (which is why one evaluation serves all sections of the same length).
#[derive(Debug, Clone, Copy)]
pub struct Propagation {
    /// γ = √((r + jω)/(β + jω)): scales ρc/A in B and divides it in C.
    pub gamma: C64,
    /// σ/c, 1/m: the section matrix uses cosh(σl/c), sinh(σl/c).
    pub sigma_over_c: C64,
}

/// S&S (1987), Appendix: α = √(jωc₁), β = jωω₀²/((jω + a)jω + b) + α,
/// γ = √((r + jω)/(β + jω)), σ = γ(β + jω). Lossless: γ = 1, σ = jω.
pub fn propagation(omega: f64, opts: &TractOptions) -> Propagation {
    let jw = C64::new(0.0, omega);
    if opts.is_lossless() {
        return Propagation {
            gamma: C64::new(1.0, 0.0),
            sigma_over_c: jw / SOUND_SPEED,
        };
    }
    let mut beta = C64::new(0.0, 0.0);
    if opts.walls {
        beta += jw * (WALL_OMEGA0 * WALL_OMEGA0) / ((jw + WALL_A) * jw + WALL_B);
    }
    if opts.thermal {
        beta += (jw * THERMAL_C1).sqrt();
    }
    let r = if opts.viscous { VISCOUS_R } else { 0.0 };
    let gamma = ((jw + r) / (beta + jw)).sqrt();
    Propagation {
        gamma,
        sigma_over_c: gamma * (beta + jw) / SOUND_SPEED,
    }
}

/// Lip radiation impedance (acoustic, Pa·s/m³) for lip area `area_m2`: Flanagan's (1972)
/// parallel R–L approximation of a piston in an infinite baffle, R = 128ρc/(9π²A),
/// L = 8ρ/(3π√(πA)). Low frequencies: Z ≈ jωL (end correction 8a/3π); high: Z → R.
pub fn radiation_impedance(omega: f64, area_m2: f64) -> C64 {
    let r = 128.0 * AIR_DENSITY * SOUND_SPEED / (9.0 * PI * PI * area_m2);
    let l = 8.0 * AIR_DENSITY / (3.0 * PI * (PI * area_m2).sqrt());
    let jwl = C64::new(0.0, omega * l);
    jwl * r / (jwl + r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lossless_limit_and_attenuation() {
        let w = 2.0 * PI * 1000.0;
        let p0 = propagation(w, &TractOptions::lossless(true));
        assert_eq!(p0.gamma, C64::new(1.0, 0.0));
        let p = propagation(w, &TractOptions::default());
        // Losses attenuate (Re σ > 0) and barely change the phase speed at 1 kHz.
        assert!(p.sigma_over_c.re > 0.0);
        assert!((p.sigma_over_c.im / (w / SOUND_SPEED) - 1.0).abs() < 0.02);
    }

    #[test]
    fn radiation_limits() {
        let a = 5e-4;
        let lo = radiation_impedance(2.0 * PI * 10.0, a);
        let l = 8.0 * AIR_DENSITY / (3.0 * PI * (PI * a).sqrt());
        assert!(
            (lo.im / (2.0 * PI * 10.0 * l) - 1.0).abs() < 1e-3,
            "inductive at low f"
        );
        let hi = radiation_impedance(2.0 * PI * 1e6, a);
        let r = 128.0 * AIR_DENSITY * SOUND_SPEED / (9.0 * PI * PI * a);
        assert!((hi.re / r - 1.0).abs() < 1e-3, "resistive at high f");
    }
}
