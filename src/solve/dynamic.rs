#![warn(missing_docs)]
//! Implicit dynamics M q̈ + D q̇ = Q(q) with Rayleigh damping D = αM + βK_F (thesis Eq. 2.10):
//! the trapezoidal rule (Newmark γ = ½, β = ¼, thesis Eq. 2.4–2.5) or backward Euler, each step
//! solved by Newton iterations on the sparse tangent S = c_F K_F + K_o + c_M M. A step that
//! cannot be completed (an element inverts, Newton stalls) is retried (a one-iteration step as
//! exact Newton first) and then as two half steps. The one-iteration fast path's start cache and
//! carried damping product live in [`fast_path`].
use super::linear::{zeros_mapped, SymSolver};

mod fast_path;
use super::statics::{eval_error, inf_norm};
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::system::assembly::sym_upper_matvec;
use crate::system::{Eval, System};
use fast_path::{Carry, FactorMeta, StartFactor, CARRY_STEPS, START_SECANT_TOL};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
/// Time integration rule of each dynamic step.
pub enum Integrator {
    /// The trapezoidal rule (Newmark γ = ½, β = ¼; thesis Eq. 2.4–2.5): second order, no
    /// numerical damping.
    Trapezoidal,
    /// Backward (implicit) Euler: first order, numerically damped.
    BackwardEuler,
}

/// How each dynamic step is solved: what a user trades between accuracy and speed
/// (`glossa simulate --scheme`, scene `solver.scheme`; measured in README's bench section).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Newton to convergence every step on a fresh tangent (thesis Eq. 2.4–2.6 solved exactly).
    #[default]
    Exact,
    /// One Newton iteration per step on one factorisation for the whole run (as ArtiSynth's
    /// semi-implicit step, but lagged): fastest, settles too slowly (frozen βK_F₀); for
    /// contact-free scenes (with contact it inverts elements on most patterns: use `Tracking`).
    SemiImplicit,
    /// The semi-implicit step with the secant renewal: follows exact Newton at level 1.
    Tracking,
}

impl Scheme {
    /// The step options this scheme stands for, with `integrator`.
    pub fn step_options(self, integrator: Integrator) -> StepOptions {
        let o = match self {
            Scheme::Exact => StepOptions::default(),
            Scheme::SemiImplicit => StepOptions::semi_implicit(),
            Scheme::Tracking => StepOptions::semi_implicit_tracking(),
        };
        StepOptions { integrator, ..o }
    }
}

#[derive(Debug, Clone)]
/// State of a dynamic run: configuration, its rates and the time.
pub struct DynState {
    /// Generalized coordinates (m for positions, rad for the jaw).
    pub q: Vec<f64>,
    /// Velocities q̇ (m/s, rad/s).
    pub v: Vec<f64>,
    /// Accelerations q̈ (m/s², rad/s²).
    pub a: Vec<f64>,
    /// Time (s).
    pub t: f64,
}

#[derive(Debug, Clone, Copy)]
/// How each dynamic step is solved (integrator, Newton iterations, tolerances, lagging).
pub struct StepOptions {
    /// Time integration rule.
    pub integrator: Integrator,
    /// Newton iterations per step (1 = semi-implicit, as ArtiSynth).
    pub max_newton: usize,
    /// Converged when the Newton update is below this (m).
    pub tol_step: f64,
    /// How many times a failed step may be halved.
    pub max_halvings: u32,
    /// Keep the factorised step matrix across iterations and steps while Newton contracts
    /// (refactor when it stops contracting or dt changes): most steps then cost one force
    /// evaluation and one triangular solve per iteration. The Rayleigh βK_F lags with it.
    pub lagged: bool,
    /// Lagged runs: renew the factorisation (and the frozen damping K_F) when the secant of two
    /// consecutive force evaluations, y = Q(q₀) − Q(q₁), departs from the factorised tangent's
    /// prediction K₀ s (s = q₁ − q₀) by more than this fraction, ‖y − K₀ s‖ > tol ‖y‖. Along the
    /// motion that mismatch is the relative error of both the damping force βK_F v and the
    /// one-iteration update, which otherwise slow the settling ~6×. ∞ (the default) disables
    /// the check.
    pub secant_tol: f64,
    /// Newton iterations allowed in a step whose secant check failed (the forces are far from
    /// linear over it: contacts closing); more than 1 makes that step converge or be halved,
    /// as exact Newton, instead of leaving a residual the next steps carry.
    pub renewed_iterations: usize,
    /// One-iteration fast path: carry the damping product K_F v from step to step instead of a
    /// mat-vec per step (see [`Carry`]; the same trajectory to round-off).
    pub carry_damping: bool,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            integrator: Integrator::Trapezoidal,
            max_newton: 8,
            tol_step: 1e-9,
            max_halvings: 4,
            lagged: false,
            secant_tol: f64::INFINITY,
            renewed_iterations: 8,
            carry_damping: true,
        }
    }
}

impl StepOptions {
    /// The one-iteration fast path ([`StepOptions::semi_implicit`]): lagged, one Newton
    /// iteration, no secant check.
    pub fn is_fast_path(&self) -> bool {
        self.lagged && self.max_newton == 1 && !self.secant_tol.is_finite()
    }

    /// The fast path (as ArtiSynth, but with one factorisation for the whole run): one Newton
    /// iteration per step. Its frozen damping βK_F₀ slows settling (level 1, GGp 0.3: 0.05 cm
    /// from static after 200 ms); [`StepOptions::semi_implicit_tracking`] fixes that.
    pub fn semi_implicit() -> StepOptions {
        StepOptions {
            max_newton: 1,
            lagged: true,
            ..Default::default()
        }
    }

    /// The semi-implicit scheme with the secant check (renew the factorisation and the damping
    /// when ‖y − K₀s‖ > 0.2‖y‖; such steps are iterated to convergence): follows exact Newton
    /// (level 1: within 0.01 cm of static after 200 ms, t80 within 10 %) for somewhat more work
    /// than [`StepOptions::semi_implicit`] at level 1, but on finer meshes (level 2, the
    /// ArtiSynth tongue) the check fails on most steps and it costs nearly exact Newton.
    pub fn semi_implicit_tracking() -> StepOptions {
        StepOptions {
            secant_tol: 0.2,
            ..StepOptions::semi_implicit()
        }
    }
}

#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
/// What one dynamic step did.
pub struct StepStats {
    /// Newton iterations over the step (and its substeps).
    pub newton_iterations: usize,
    /// Factorisations of the step matrix.
    pub factorizations: usize,
    /// Diagonal shifts needed to factor an indefinite step matrix.
    pub shifts: usize,
    /// Lagged factorisations renewed by the secant check.
    pub renewals: usize,
    /// How many times the step was halved after a failure.
    pub halvings: u32,
    /// Substeps the step was completed in (1 without halving).
    pub substeps: u32,
}

/// Implicit dynamic solver for M q̈ + D q̇ = Q(q) (thesis Eq. 2.1; each step's system Eq. 2.6;
/// Rayleigh damping Eq. 2.10), with its buffers and cached factorisations.
pub struct DynamicSolver {
    /// Sparse symmetric solver of the step matrix.
    lin: SymSolver,
    eval: Eval,
    s_vals: Vec<f64>,
    kv: Vec<f64>,
    r: Vec<f64>,
    /// K_F at the start of the step: the damping matrix βK_F is frozen over one step so that the
    /// Newton Jacobian is exact (as ArtiSynth does).
    kf_damp: Vec<f64>,
    /// Step size of the current factorisation (None: none valid).
    factored_h: Option<f64>,
    /// K = K_F + K_o of the current factorisation, for the secant check.
    k_lag: Vec<f64>,
    /// The last lagged force evaluation (point, force, activations) the secant starts from.
    sec_q: Vec<f64>,
    sec_f: Vec<f64>,
    sec_act: Option<[f64; N_UNITS]>,
    ks: Vec<f64>,
    /// The fast path's first step matrix, cached across runs (see [`StartFactor`]).
    start_cache: Option<StartFactor>,
    /// The start cache's buffers while no start is cached (allocated, pages mapped, with the
    /// solver: a fresh simulator's first run should not pay for their page faults).
    start_spare: Option<StartFactor>,
    /// `lin.factorizations` when the solver's factor, K_F,damp, K and meta last were the cached
    /// start's (None: they are not): then a run from that start copies nothing.
    start_loaded: Option<u64>,
    /// The current run's first step has not been taken yet.
    at_start: bool,
    /// Steps left in the passive start's secant check (2: record the first step's forces,
    /// 1: compare at the second).
    start_check: u8,
    /// Step buffers: the end state being solved, its velocity and acceleration, the state
    /// before the step (restored when a step is halved).
    q1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    backup: Vec<DynState>,
    /// What the current factorisation is of, for carrying the damping product.
    meta: FactorMeta,
    /// The fast path's damping product, carried from step to step.
    carry: Carry,
}

impl DynamicSolver {
    /// A solver for `sys`'s sparse pattern, its buffers allocated.
    pub fn new(sys: &System) -> DynamicSolver {
        let p = sys.pattern();
        let lin = SymSolver::new(p.n(), p.col_ptr(), p.row_idx());
        let lin_len = lin.factor_len();
        DynamicSolver {
            lin,
            eval: sys.new_eval(),
            s_vals: zeros_mapped(p.nnz()),
            kv: vec![0.0; p.n()],
            r: vec![0.0; p.n()],
            kf_damp: zeros_mapped(p.nnz()),
            factored_h: None,
            k_lag: zeros_mapped(p.nnz()),
            sec_q: vec![0.0; p.n()],
            sec_f: vec![0.0; p.n()],
            sec_act: None,
            ks: vec![0.0; p.n()],
            start_cache: None,
            start_spare: Some(StartFactor::new(p.n(), p.nnz(), lin_len)),
            start_loaded: None,
            at_start: false,
            start_check: 0,
            q1: vec![0.0; p.n()],
            v1: vec![0.0; p.n()],
            a1: vec![0.0; p.n()],
            backup: Vec::new(),
            meta: FactorMeta::default(),
            carry: Carry::default(),
        }
    }

    /// Form S = K_F + βc_v K_F,damp + K_o + cmm M from `self.eval` and factor it (shifting the
    /// diagonal if it is indefinite); keeps K_F + K_o for the secant check.
    fn factor_step_matrix(
        &mut self,
        sys: &System,
        h: f64,
        cv: f64,
        cmm: f64,
        stats: &mut StepStats,
    ) -> Result<()> {
        let p = sys.pattern();
        let n = p.n();
        let beta = sys.beta();
        for k in 0..self.s_vals.len() {
            self.s_vals[k] = self.eval.kf[k] + beta * cv * self.kf_damp[k] + self.eval.ko[k];
        }
        for d in 0..n {
            self.s_vals[p.diag_index(d)] += cmm * sys.mass()[d];
        }
        // An indefinite K_F (active muscles past their optimum length, buckling) is
        // amplified by the Rayleigh term; shift the diagonal until the matrix factors without
        // a corrected pivot (one set to ~1e-8 of the diagonal makes the update blow up).
        // Only the iteration matrix changes, so Newton still converges to the step's
        // true residual.
        let mut shift = 0.0;
        let scale = (0..n)
            .map(|d| self.s_vals[p.diag_index(d)].abs())
            .fold(0.0, f64::max);
        while !self.lin.factor(&self.s_vals) || self.lin.exact() == Some(false) {
            let next = if shift == 0.0 { 1e-6 } else { shift * 100.0 };
            if next > 1.0 {
                self.factored_h = None;
                return Err(GlossaError::Solver(
                    "dynamic step: the step matrix could not be factored".into(),
                ));
            }
            for d in 0..n {
                self.s_vals[p.diag_index(d)] += (next - shift) * scale;
            }
            shift = next;
            stats.shifts += 1;
        }
        self.factored_h = Some(h);
        stats.factorizations += 1;
        self.meta.shift = shift * scale;
        self.meta.exact = self.lin.exact().unwrap_or(false);
        self.meta.ko.clear();
        for c in 0..n {
            for k in p.col_ptr()[c]..p.col_ptr()[c + 1] {
                if self.eval.ko[k] != 0.0 {
                    self.meta.ko.push((p.row_idx()[k], c, self.eval.ko[k]));
                }
            }
        }
        for (k, (a, b)) in self
            .k_lag
            .iter_mut()
            .zip(self.eval.kf.iter().zip(&self.eval.ko))
        {
            *k = a + b;
        }
        Ok(())
    }

    /// Relative secant mismatch ‖y − K₀ s‖ / ‖y‖ between the last lagged evaluation and the one
    /// now in `self.eval` at q (None when there is no comparable previous evaluation: other
    /// activations, or no motion), then remember this evaluation as the next secant's start.
    fn secant_mismatch(&mut self, sys: &System, q: &[f64], act: &[f64; N_UNITS]) -> Option<f64> {
        let comparable = self.sec_act == Some(*act);
        let p = sys.pattern();
        let mut out = None;
        if comparable {
            // s = q − q₀, formed in place in the secant-start buffer (refilled with q below).
            for (s, a) in self.sec_q.iter_mut().zip(q) {
                *s = a - *s;
            }
            sym_upper_matvec(
                p.n(),
                p.col_ptr(),
                p.row_idx(),
                &self.k_lag,
                &self.sec_q,
                &mut self.ks,
            );
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..p.n() {
                let y = self.sec_f[i] - self.eval.force[i];
                num += (y - self.ks[i]) * (y - self.ks[i]);
                den += y * y;
            }
            if den > 0.0 {
                out = Some((num / den).sqrt());
            }
        }
        self.sec_q.copy_from_slice(q);
        self.sec_f.copy_from_slice(&self.eval.force);
        self.sec_act = Some(*act);
        out
    }

    /// A state at rest at q with consistent acceleration a = M⁻¹ Q(q).
    pub fn start(
        &mut self,
        sys: &mut System,
        q: Vec<f64>,
        act: &[f64; N_UNITS],
        t: f64,
    ) -> Result<DynState> {
        sys.evaluate(&q, act, t, false, &mut self.eval)
            .map_err(|e| eval_error(e, "dynamic start"))?;
        let a = self
            .eval
            .force
            .iter()
            .zip(sys.mass())
            .map(|(f, m)| if *m > 0.0 { f / m } else { 0.0 })
            .collect();
        let n = q.len();
        // A new run starts with a fresh step matrix (a factorisation of another run's state
        // would only be a worse preconditioner).
        self.factored_h = None;
        self.sec_act = None;
        self.at_start = true;
        self.start_check = 0;
        self.carry.valid = false;
        Ok(DynState {
            q,
            v: vec![0.0; n],
            a,
            t,
        })
    }

    /// Advance by dt (subdividing on failure).
    pub fn step(
        &mut self,
        sys: &mut System,
        st: &mut DynState,
        act: &[f64; N_UNITS],
        dt: f64,
        opt: &StepOptions,
    ) -> Result<StepStats> {
        let mut stats = StepStats::default();
        self.step_rec(sys, st, act, dt, opt, 0, &mut stats)?;
        Ok(stats)
    }

    #[allow(clippy::too_many_arguments)]
    fn step_rec(
        &mut self,
        sys: &mut System,
        st: &mut DynState,
        act: &[f64; N_UNITS],
        dt: f64,
        opt: &StepOptions,
        depth: u32,
        stats: &mut StepStats,
    ) -> Result<()> {
        let d = depth as usize;
        if self.backup.len() <= d {
            self.backup.push(st.clone());
        } else {
            let b = &mut self.backup[d];
            b.q.clone_from(&st.q);
            b.v.clone_from(&st.v);
            b.a.clone_from(&st.a);
            b.t = st.t;
        }
        match self.try_step(sys, st, act, dt, opt, stats) {
            Ok(()) => {
                stats.substeps += 1;
                self.at_start = false;
                Ok(())
            }
            Err(e) => {
                self.restore(st, d);
                // A lagged step that fails (an element inverts: a contact closing, a muscle past
                // its optimum; or the stale tangent stops contracting) is first retried as an
                // exact Newton step of the same size; the run then continues on a fresh
                // factorisation.
                if opt.lagged {
                    let exact = StepOptions {
                        lagged: false,
                        max_newton: opt.renewed_iterations.max(opt.max_newton).max(2),
                        ..*opt
                    };
                    let r = self.try_step(sys, st, act, dt, &exact, stats);
                    self.factored_h = None;
                    self.carry.valid = false;
                    if r.is_ok() {
                        stats.substeps += 1;
                        stats.renewals += 1;
                        self.at_start = false;
                        return Ok(());
                    }
                    self.restore(st, d);
                }
                if depth >= opt.max_halvings {
                    // The one-iteration scheme's frozen tangent does not see a contact closing:
                    // its accepted steps overshoot into the wall until one cannot be solved.
                    let hint = if opt.is_fast_path() && sys.has_contact() {
                        " (hint: the semi-implicit scheme is for contact-free scenes; with \
                         contact use the tracking or exact scheme)"
                    } else {
                        ""
                    };
                    return Err(GlossaError::Solver(format!(
                        "dynamic step at t = {:.4} s failed after {} halvings: {e}{hint}",
                        st.t, depth
                    )));
                }
                stats.halvings = stats.halvings.max(depth + 1);
                // Iterated lagged steps (not the one-iteration fast path) halve as exact Newton
                // steps: the retry above showed the step needs a fresh tangent.
                let halves = if opt.lagged && opt.max_newton > 1 {
                    StepOptions {
                        lagged: false,
                        ..*opt
                    }
                } else {
                    *opt
                };
                self.step_rec(sys, st, act, dt / 2.0, &halves, depth + 1, stats)?;
                self.step_rec(sys, st, act, dt / 2.0, &halves, depth + 1, stats)
            }
        }
    }

    /// Put the state saved before a step at halving depth `d` back.
    fn restore(&self, st: &mut DynState, d: usize) {
        let b = &self.backup[d];
        st.q.clone_from(&b.q);
        st.v.clone_from(&b.v);
        st.a.clone_from(&b.a);
        st.t = b.t;
    }

    fn try_step(
        &mut self,
        sys: &mut System,
        st: &mut DynState,
        act: &[f64; N_UNITS],
        h: f64,
        opt: &StepOptions,
        stats: &mut StepStats,
    ) -> Result<()> {
        let n = st.q.len();
        let alpha = sys.alpha();
        let beta = sys.beta();
        let trap = opt.integrator == Integrator::Trapezoidal;
        // Predictor: constant velocity (an acceleration term overshoots when forces step on).
        let mut q1 = std::mem::take(&mut self.q1);
        let mut v1 = std::mem::take(&mut self.v1);
        q1.resize(n, 0.0);
        v1.resize(n, 0.0);
        for i in 0..n {
            q1[i] = st.q[i] + h * st.v[i];
        }
        let t1 = st.t + h;
        let (cv, cm) = if trap {
            (2.0 / h, 4.0 / (h * h))
        } else {
            (1.0 / h, 1.0 / (h * h))
        };
        let cmm = cm + alpha * cv;
        let vel = |q1: &[f64], i: usize| -> f64 {
            let dq = q1[i] - st.q[i];
            if trap {
                cv * dq - st.v[i]
            } else {
                dq / h
            }
        };
        let acc = |q1: &[f64], i: usize| -> f64 {
            let dq = q1[i] - st.q[i];
            if trap {
                cm * dq - 4.0 / h * st.v[i] - st.a[i]
            } else {
                (dq / h - st.v[i]) / h
            }
        };
        let mut converged = false;
        let mut refactor = !opt.lagged || self.factored_h != Some(h);
        let mut last_norm = f64::INFINITY;
        let mut max_it = opt.max_newton.max(1);
        // The semi-implicit fast path's first step starts on the passive start matrix (cached
        // across runs). Not with the secant check (tracking), whose frozen damping βK_F must be
        // the active one to follow exact Newton (under contact a passive start strays 0.11 cm).
        // Lagged runs iterated to convergence keep their active start (their frozen damping
        // βK_F is physics they converge on, and the study's lagged rows were measured so).
        let fast_start = opt.is_fast_path();
        let carry = fast_start && opt.carry_damping;
        let carried = std::mem::take(&mut self.carry.valid) && self.carry.v == st.v;
        if fast_start && refactor && self.at_start && st.v.iter().all(|v| *v == 0.0) {
            self.load_start_factor(sys, &st.q, st.t, h, (cv, cmm), stats)?;
            refactor = false;
            self.sec_act = None;
            self.start_check = 2;
        }
        let mut it = 0;
        while it < max_it {
            let mut need_k = refactor || !opt.lagged;
            sys.evaluate(&q1, act, t1, need_k, &mut self.eval)
                .map_err(|e| eval_error(e, "dynamic step"))?;
            // A run started on the passive matrix checks it once, at its second step (the first
            // secant): beyond START_SECANT_TOL the active tangent is factored, as a fresh run's.
            if self.start_check > 0 && it == 0 {
                self.start_check -= 1;
                let mismatch = self.secant_mismatch(sys, &q1, act);
                if !need_k && mismatch.is_some_and(|m| m > START_SECANT_TOL) {
                    need_k = true;
                    refactor = true;
                    stats.renewals += 1;
                    sys.evaluate(&q1, act, t1, true, &mut self.eval)
                        .map_err(|e| eval_error(e, "dynamic step"))?;
                }
            }
            // The secant check runs only when it is asked for (the plain semi-implicit fast
            // path pays no mat-vec).
            if opt.lagged && it == 0 && opt.secant_tol.is_finite() {
                let mismatch = self.secant_mismatch(sys, &q1, act);
                if !need_k && mismatch.is_some_and(|m| m > opt.secant_tol) {
                    need_k = true;
                    refactor = true;
                    stats.renewals += 1;
                    max_it = max_it.max(opt.renewed_iterations);
                    sys.evaluate(&q1, act, t1, true, &mut self.eval)
                        .map_err(|e| eval_error(e, "dynamic step"))?;
                }
            }
            if need_k && (opt.lagged || it == 0) {
                self.kf_damp.copy_from_slice(&self.eval.kf);
            }
            for i in 0..n {
                v1[i] = vel(&q1, i);
            }
            let p = sys.pattern();
            if carry && carried && !need_k {
                self.kv.copy_from_slice(&self.carry.w);
            } else {
                sym_upper_matvec(
                    n,
                    p.col_ptr(),
                    p.row_idx(),
                    &self.kf_damp,
                    &v1,
                    &mut self.kv,
                );
                self.carry.age = 0;
            }
            for i in 0..n {
                let m = sys.mass()[i];
                self.r[i] =
                    self.eval.force[i] - alpha * m * v1[i] - beta * self.kv[i] - m * acc(&q1, i);
            }
            if need_k {
                self.factor_step_matrix(sys, h, cv, cmm, stats)?;
                refactor = false;
            }
            if carry {
                self.carry.r0.clone_from(&self.r);
            }
            self.lin.solve(&mut self.r);
            if !self.r.iter().all(|v| v.is_finite()) {
                return Err(GlossaError::Solver(
                    "dynamic step: non-finite update".into(),
                ));
            }
            for i in 0..n {
                q1[i] += self.r[i];
            }
            stats.newton_iterations += 1;
            let norm = inf_norm(&self.r);
            if norm < opt.tol_step {
                converged = true;
                break;
            }
            // A lagged factorisation that no longer contracts well is renewed.
            if opt.lagged && norm > 0.25 * last_norm {
                refactor = true;
            }
            last_norm = norm;
            it += 1;
        }
        // The end state must be admissible (no inverted element); a converged Newton update is
        // too small to invert anything, so only unconverged (semi-implicit) steps are checked.
        if !converged {
            sys.check(&q1, act, t1)
                .map_err(|e| eval_error(e, "dynamic step"))?;
        }
        if !converged && max_it > 1 {
            return Err(GlossaError::Solver(
                "dynamic step: Newton did not converge".into(),
            ));
        }
        let mut a1 = std::mem::take(&mut self.a1);
        a1.resize(n, 0.0);
        for i in 0..n {
            v1[i] = vel(&q1, i);
            a1[i] = acc(&q1, i);
        }
        std::mem::swap(&mut st.q, &mut q1);
        std::mem::swap(&mut st.v, &mut v1);
        std::mem::swap(&mut st.a, &mut a1);
        st.t = t1;
        if carry && self.meta.exact && self.carry.age < CARRY_STEPS {
            self.carry_damping(sys, cv, cmm, &st.v);
        }
        self.q1 = q1;
        self.v1 = v1;
        self.a1 = a1;
        Ok(())
    }
}
