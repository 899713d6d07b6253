#![warn(missing_docs)]
//! The one-iteration fast path's extras (see [`super::DynamicSolver`]): the passive start
//! matrix cached per start state, and the damping product carried from step to step.
use super::{DynamicSolver, StepStats};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::solve::linear::zeros_mapped;
use crate::solve::statics::eval_error;
use crate::system::System;

/// The parts of the factored step matrix S = (1 + βc_v) K_F + K_o + (cmm M + shift I) besides
/// K_F: its few K_o entries (row, column, value; jaw terms), the diagonal shift, and whether
/// faer factored S itself (no pivot corrected by its dynamic regularisation).
#[derive(Debug, Clone, Default)]
pub(super) struct FactorMeta {
    pub(super) ko: Vec<(usize, usize, f64)>,
    pub(super) shift: f64,
    pub(super) exact: bool,
}

/// The fast path's damping product w = K_F,damp v for the state's velocity v. One iteration
/// per step gives v_{n+1} = v_n + c_v Δ and S Δ = r, so K_F Δ = (r − K_o Δ − (cmm M + shift) Δ)
/// / (1 + βc_v) costs a few vector operations instead of the K_F mat-vec (a large share of a
/// level-1 step); refreshed by a mat-vec every [`CARRY_STEPS`] steps and on every
/// new factorisation, so round-off cannot build up.
#[derive(Debug, Clone, Default)]
pub(super) struct Carry {
    pub(super) v: Vec<f64>,
    pub(super) w: Vec<f64>,
    pub(super) r0: Vec<f64>,
    pub(super) valid: bool,
    pub(super) age: u32,
}

/// Largest secant mismatch ‖y − K₀s‖/‖y‖ at a passive start's second step that keeps the passive
/// matrix. Level 1 from rest: GGp 0.3 0.21, GGp 0.2 + MH 0.1 + SG 0.2 0.45 (kept); GGp 0.7 +
/// MH 0.5 + JC 0.5 0.81, whose run on the passive matrix inverts an element at 26 ms (renewed).
pub(super) const START_SECANT_TOL: f64 = 0.5;

/// Steps a carried damping product may be updated before it is recomputed.
pub(super) const CARRY_STEPS: u32 = 32;

/// The one-iteration fast path's first step matrix S = (1 + βc_v) K_F + K_o + (c_M + αc_v) M at
/// a run's start state with zero activation, factorised. The lagged step matrix is only an
/// iteration matrix, so it is taken passive: then it depends on the start state, time and dt
/// alone, and every later run from the same rest state (controller probes, response-time
/// studies, the bench) starts on it without a tangent evaluation or factorisation, with results
/// that do not depend on which run built it.
pub(super) struct StartFactor {
    h: f64,
    t: f64,
    q: Vec<f64>,
    l_vals: Vec<f64>,
    kf_damp: Vec<f64>,
    k_lag: Vec<f64>,
    meta: FactorMeta,
}

impl StartFactor {
    /// Empty buffers for a system of n unknowns, nnz matrix entries and a factor of `len`
    /// values, their pages mapped (a fresh simulator's first run should not pay for them).
    pub(super) fn new(n: usize, nnz: usize, len: usize) -> StartFactor {
        StartFactor {
            h: 0.0,
            t: 0.0,
            q: Vec::with_capacity(n),
            l_vals: zeros_mapped(len),
            kf_damp: zeros_mapped(nnz),
            k_lag: zeros_mapped(nnz),
            meta: FactorMeta::default(),
        }
    }
}

impl DynamicSolver {
    /// Forget the cached start factorisation (call after changing the system's effects in
    /// place, as [`super::statics::StaticSolver::clear_rest_cache`]).
    pub fn clear_start_cache(&mut self) {
        if let Some(c) = self.start_cache.take() {
            self.start_spare = Some(c);
        }
        self.start_loaded = None;
    }

    /// Make the passive start step matrix at q (time t, step h) the current factorisation,
    /// from the cache or factored now and cached. `cv`, `cmm` are the step's velocity and mass
    /// coefficients. Returns whether it was cached.
    pub(super) fn load_start_factor(
        &mut self,
        sys: &mut System,
        q: &[f64],
        t: f64,
        h: f64,
        (cv, cmm): (f64, f64),
        stats: &mut StepStats,
    ) -> Result<bool> {
        if let Some(c) = self.start_cache.as_ref() {
            if c.h == h && c.t == t && c.q == q {
                // Solves leave the factor as it is, so after a run that did not refactor the
                // solver still holds the cached start (not copied again).
                if self.start_loaded != Some(self.lin.factorizations) {
                    self.lin.load_factor(&c.l_vals);
                    self.kf_damp.copy_from_slice(&c.kf_damp);
                    self.k_lag.copy_from_slice(&c.k_lag);
                    self.meta.clone_from(&c.meta);
                    self.start_loaded = Some(self.lin.factorizations);
                }
                self.factored_h = Some(h);
                return Ok(true);
            }
        }
        sys.evaluate(q, &[0.0; N_UNITS], t, true, &mut self.eval)
            .map_err(|e| eval_error(e, "dynamic step"))?;
        self.kf_damp.copy_from_slice(&self.eval.kf);
        self.factor_step_matrix(sys, h, cv, cmm, stats)?;
        // Into the buffers allocated with the solver (or the previous cache's).
        let mut c = self
            .start_cache
            .take()
            .or_else(|| self.start_spare.take())
            .expect("start buffers");
        (c.h, c.t) = (h, t);
        c.q.clear();
        c.q.extend_from_slice(q);
        c.l_vals
            .copy_from_slice(self.lin.factor_values().expect("just factored"));
        c.kf_damp.copy_from_slice(&self.kf_damp);
        c.k_lag.copy_from_slice(&self.k_lag);
        c.meta.clone_from(&self.meta);
        self.start_cache = Some(c);
        self.start_loaded = Some(self.lin.factorizations);
        Ok(false)
    }

    /// w_{n+1} = K_F v_{n+1} = w_n + c_v K_F Δ after a one-iteration step (see [`Carry`]):
    /// `self.kv` holds w_n, `self.r` the update Δ, `self.carry.r0` the residual it solved.
    pub(super) fn carry_damping(&mut self, sys: &System, cv: f64, cmm: f64, v: &[f64]) {
        let n = v.len();
        let c = &mut self.carry;
        let d = &self.r;
        // K_o Δ (symmetric, upper entries), into w before the rest is added.
        c.w.clear();
        c.w.resize(n, 0.0);
        for &(i, j, k) in &self.meta.ko {
            c.w[i] += k * d[j];
            if i != j {
                c.w[j] += k * d[i];
            }
        }
        let f = cv / (1.0 + sys.beta() * cv);
        for i in 0..n {
            let kfd = c.r0[i] - c.w[i] - (cmm * sys.mass()[i] + self.meta.shift) * d[i];
            c.w[i] = self.kv[i] + f * kfd;
        }
        c.v.clear();
        c.v.extend_from_slice(v);
        c.valid = true;
        c.age += 1;
    }
}
