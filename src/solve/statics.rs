#![warn(missing_docs)]
//! Static equilibrium Q(q) = 0 by Newton–Raphson on the total potential energy: sparse LDLᵀ of the
//! tangent (pattern reused), a diagonal shift when the tangent is not positive definite, and a
//! backtracking (Armijo) line search that also refuses steps that invert an element.
use super::lbfgs::Lbfgs;
use super::linear::SymSolver;
use crate::effect::EvalError;
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::system::{Eval, System};
use std::time::Instant;

#[derive(Debug, Clone, Copy)]
/// Convergence and strategy options of the static Newton solve.
pub struct NewtonOptions {
    /// Converged when the largest generalized force is below this (N, or N·m for θ).
    pub tol_force: f64,
    /// …or when a full Newton step moves no coordinate more than this (m, or rad).
    pub tol_step: f64,
    /// Most Newton iterations before the solve fails.
    pub max_iterations: usize,
    /// Modified Newton: keep the factorised tangent while the residual contracts fast.
    pub lagged: bool,
    /// A lagged solve that runs out of iterations continues by exact Newton (see
    /// [`StaticSolver::solve`]).
    pub exact_fallback: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol_force: 1e-7,
            tol_step: 1e-9,
            max_iterations: 60,
            lagged: true,
            exact_fallback: true,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
/// What one static solve did.
pub struct SolveStats {
    /// Newton iterations taken.
    pub iterations: usize,
    /// Largest generalized force at the end (N, or N·m for θ).
    pub residual: f64,
    /// Wall-clock time of the solve (ms).
    pub wall_ms: f64,
    /// Backtracking cuts of the line search.
    pub line_search_cuts: usize,
    /// Diagonal shifts needed to factor a tangent that was not positive definite.
    pub shifts: usize,
    /// Numeric factorisations of the tangent.
    pub factorizations: usize,
    /// Whether the solve met its tolerance.
    pub converged: bool,
    /// The solve started from rest on the cached rest factorisation (none computed for it).
    pub rest_cache_hit: bool,
    /// The lagged solver ran out of iterations and exact Newton finished the solve.
    pub exact_fallback: bool,
    /// Solves of nearly incompressible tissue: multiplier updates of the augmented Lagrangian
    /// (each after a converged solve; 0 when the bulk law is solved directly).
    pub multiplier_updates: usize,
}

/// Most multiplier updates a nearly incompressible solve makes before it gives up.
pub const MAX_MULTIPLIER_UPDATES: usize = 40;

/// The largest absolute value of `v` (the ∞-norm).
pub fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// No Newton step of this model moves a coordinate by a metre or a radian: a larger one comes
/// from a nearly singular factor (a pivot just above the regularisation threshold), and is
/// treated as no descent direction (the diagonal is shifted).
const MAX_STEP: f64 = 1.0;

/// How the lagged solver (`NewtonOptions::lagged`) keeps one factorised tangent for many
/// iterations: L-BFGS corrections on top of it (`lbfgs.rs`), renewed when that stops working.
#[derive(Debug, Clone, Copy)]
pub struct QuasiNewton {
    /// Secant pairs kept (0: plain modified Newton on the stale factorisation).
    pub memory: usize,
    /// A quasi-Newton direction whose line search would have to cut below this step renews the
    /// tangent instead (a poor model of the energy, not a reason to crawl).
    pub min_step: f64,
    /// Renew when the residual is not below `stall_ratio` × the residual `stall_window`
    /// iterations earlier (the secant model has stopped helping).
    pub stall_window: usize,
    /// See `stall_window`.
    pub stall_ratio: f64,
    /// Solves that start at the rest configuration begin with the factorised tangent of rest at
    /// zero activation, computed once and kept (the same matrix for every such solve, so the
    /// result does not depend on which solve ran first).
    pub rest_cache: bool,
}

impl Default for QuasiNewton {
    fn default() -> Self {
        QuasiNewton {
            memory: 8,
            min_step: 0.25,
            stall_window: 4,
            stall_ratio: 0.3,
            rest_cache: true,
        }
    }
}

/// The factorised tangent of the rest configuration at zero activation, for `time`.
struct RestFactor {
    time: f64,
    l_vals: Vec<f64>,
}

/// Newton solver state kept across solves: the analysed pattern and buffers.
pub struct StaticSolver {
    /// Sparse symmetric solver of the tangent.
    lin: SymSolver,
    /// How the lagged solver uses its factorisation (settable so benchmarks can compare).
    quasi_newton: QuasiNewton,
    eval: Eval,
    scratch: Eval,
    s_vals: Vec<f64>,
    d: Vec<f64>,
    trial: Vec<f64>,
    lbfgs: Lbfgs,
    rest: Option<RestFactor>,
    history: Vec<f64>,
}

impl StaticSolver {
    /// A solver for `sys`'s sparse pattern, its buffers allocated.
    pub fn new(sys: &System) -> StaticSolver {
        let p = sys.pattern();
        let qn = QuasiNewton::default();
        StaticSolver {
            lin: SymSolver::new(p.n(), p.col_ptr(), p.row_idx()),
            quasi_newton: qn,
            eval: sys.new_eval(),
            scratch: sys.new_eval(),
            s_vals: vec![0.0; p.nnz()],
            d: vec![0.0; p.n()],
            trial: vec![0.0; p.n()],
            lbfgs: Lbfgs::new(p.n(), qn.memory),
            rest: None,
            history: Vec::new(),
        }
    }

    /// How the lagged solver uses its factorisation.
    pub fn quasi_newton(&self) -> &QuasiNewton {
        &self.quasi_newton
    }

    /// See [`StaticSolver::quasi_newton`].
    pub fn quasi_newton_mut(&mut self) -> &mut QuasiNewton {
        &mut self.quasi_newton
    }

    /// Forget the cached rest factorisation (call after changing the system's effects in place;
    /// a stale one would only cost iterations, never accuracy).
    pub fn clear_rest_cache(&mut self) {
        self.rest = None;
    }

    /// Factor K = K_F + K_o held in `self.eval`, shifting the diagonal (×10 from 1e-6 of its
    /// largest entry) until the factorisation succeeds and, when `force` is given, until
    /// K⁻¹ Q is a descent direction. Leaves that direction in `self.d`; returns its slope Q·d.
    fn factor_and_solve(
        &mut self,
        sys: &System,
        it: usize,
        st: &mut SolveStats,
        with_force: bool,
    ) -> Result<f64> {
        let n = self.d.len();
        let mut shift = 0.0;
        let diag_scale: f64 = (0..n)
            .map(|d| {
                let k = sys.pattern().diag_index(d);
                (self.eval.kf[k] + self.eval.ko[k]).abs()
            })
            .fold(0.0, f64::max);
        loop {
            for (s, (a, b)) in self
                .s_vals
                .iter_mut()
                .zip(self.eval.kf.iter().zip(&self.eval.ko))
            {
                *s = a + b;
            }
            if shift > 0.0 {
                for d in 0..n {
                    self.s_vals[sys.pattern().diag_index(d)] += shift * diag_scale;
                }
            }
            let ok = self.lin.factor(&self.s_vals);
            st.factorizations += 1;
            if ok && !with_force {
                return Ok(0.0);
            }
            if ok {
                self.d.copy_from_slice(&self.eval.force);
                self.lin.solve(&mut self.d);
                let slope = dot(&self.d, &self.eval.force);
                if slope > 0.0 && inf_norm(&self.d) < MAX_STEP {
                    return Ok(slope);
                }
            }
            st.shifts += 1;
            shift = if shift == 0.0 { 1e-6 } else { shift * 10.0 };
            if shift > 1e3 {
                return Err(GlossaError::Solver(format!(
                    "static solve: no descent direction at iteration {it} (residual {:.3e})",
                    st.residual
                )));
            }
        }
    }

    /// The quasi-Newton direction d = H Q on the kept factorisation; its slope Q·d, or None
    /// when it is not a descent direction.
    fn secant_direction(&mut self) -> Option<f64> {
        self.d.copy_from_slice(&self.eval.force);
        let lin = &mut self.lin;
        self.lbfgs.apply(&mut self.d, |v| lin.solve(v));
        let slope = dot(&self.d, &self.eval.force);
        (slope > 0.0 && inf_norm(&self.d) < MAX_STEP).then_some(slope)
    }

    /// Start a solve from the rest configuration on the cached factorisation of its tangent at
    /// zero activation (computed now if missing). Returns whether it was already cached.
    fn load_rest_factor(
        &mut self,
        sys: &mut System,
        q: &[f64],
        time: f64,
        st: &mut SolveStats,
    ) -> Result<bool> {
        if let Some(r) = self.rest.as_ref().filter(|r| r.time == time) {
            self.lin.load_factor(&r.l_vals);
            return Ok(true);
        }
        sys.evaluate(q, &[0.0; N_UNITS], time, true, &mut self.eval)
            .map_err(|e| eval_error(e, "static solve"))?;
        self.factor_and_solve(sys, 0, st, false)?;
        let l_vals = self.lin.factor_values().expect("just factored").to_vec();
        self.rest = Some(RestFactor { time, l_vals });
        Ok(false)
    }

    /// Drive q to equilibrium under activations `act` at time `time` (for switched forces).
    ///
    /// Exact Newton (`!opt.lagged`) factors a fresh tangent every iteration. The lagged solver
    /// keeps one factorisation and corrects its direction by L-BFGS pairs; it renews the
    /// tangent when the direction is not a descent direction, when the line search would cut
    /// below `quasi_newton.min_step`, or when the residual stalls. Such iterations cost one force
    /// evaluation and one triangular solve. A lagged solve that has not converged within its
    /// iterations (soft tissue, strong muscles, contact switching: the secant model keeps being
    /// renewed) continues by exact Newton from where it stopped, with the same budget again;
    /// its iteration count includes the lagged budget spent. On failure `q` holds the last accepted iterate (the lowest
    /// energy reached).
    pub fn solve(
        &mut self,
        sys: &mut System,
        q: &mut [f64],
        act: &[f64; N_UNITS],
        time: f64,
        opt: &NewtonOptions,
    ) -> Result<SolveStats> {
        if sys.has_multipliers() {
            sys.use_multipliers(true);
            let r = self.solve_augmented(sys, q, act, time, opt);
            sys.use_multipliers(false);
            r
        } else {
            self.solve_direct(sys, q, act, time, opt)
        }
    }

    /// Nearly incompressible tissue by the method of multipliers: the multipliers start from the
    /// target bulk law at q, then each converged solve updates them until the update changes no
    /// nodal force by more than the force tolerance.
    fn solve_augmented(
        &mut self,
        sys: &mut System,
        q: &mut [f64],
        act: &[f64; N_UNITS],
        time: f64,
        opt: &NewtonOptions,
    ) -> Result<SolveStats> {
        let t0 = Instant::now();
        sys.update_multipliers(q, time, true);
        let mut total = SolveStats::default();
        for _ in 0..MAX_MULTIPLIER_UPDATES {
            let st = self.solve_direct(sys, q, act, time, opt)?;
            total.iterations += st.iterations;
            total.line_search_cuts += st.line_search_cuts;
            total.shifts += st.shifts;
            total.factorizations += st.factorizations;
            total.rest_cache_hit |= st.rest_cache_hit;
            total.exact_fallback |= st.exact_fallback;
            total.residual = st.residual;
            total.converged = st.converged;
            total.multiplier_updates += 1;
            if sys.update_multipliers(q, time, false) < opt.tol_force {
                total.wall_ms = t0.elapsed().as_secs_f64() * 1e3;
                return Ok(total);
            }
        }
        Err(GlossaError::Solver(format!(
            "static solve: the incompressibility multipliers did not settle in \
             {MAX_MULTIPLIER_UPDATES} updates"
        )))
    }

    /// Newton (lagged, falling back to exact) on the system as it stands.
    fn solve_direct(
        &mut self,
        sys: &mut System,
        q: &mut [f64],
        act: &[f64; N_UNITS],
        time: f64,
        opt: &NewtonOptions,
    ) -> Result<SolveStats> {
        let t0 = Instant::now();
        let first = self.solve_once(sys, q, act, time, opt);
        if !opt.lagged || !opt.exact_fallback || !matches!(&first, Err(GlossaError::Solver(_))) {
            return first;
        }
        let exact = NewtonOptions {
            lagged: false,
            ..*opt
        };
        let mut st = self.solve_once(sys, q, act, time, &exact)?;
        st.iterations += opt.max_iterations;
        st.wall_ms = t0.elapsed().as_secs_f64() * 1e3;
        st.exact_fallback = true;
        Ok(st)
    }

    fn solve_once(
        &mut self,
        sys: &mut System,
        q: &mut [f64],
        act: &[f64; N_UNITS],
        time: f64,
        opt: &NewtonOptions,
    ) -> Result<SolveStats> {
        let t0 = Instant::now();
        let mut st = SolveStats::default();
        let n = q.len();
        let qn = self.quasi_newton;
        if self.lbfgs.memory() != qn.memory {
            self.lbfgs = Lbfgs::new(n, qn.memory);
        }
        self.lbfgs.clear();
        self.history.clear();
        // `fresh`: self.eval holds the tangent at q, to be factored; otherwise the kept
        // factorisation (with the secant pairs) gives the direction.
        let mut fresh = true;
        if opt.lagged && qn.rest_cache && sys.points().rest_q() == q {
            st.rest_cache_hit = self.load_rest_factor(sys, q, time, &mut st)?;
            fresh = false;
        }
        sys.evaluate(q, act, time, fresh, &mut self.eval)
            .map_err(|e| eval_error(e, "static solve"))?;
        for it in 0..opt.max_iterations {
            st.residual = inf_norm(&self.eval.force);
            st.iterations = it;
            if !st.residual.is_finite() {
                return Err(GlossaError::Solver(
                    "static solve: residual is not finite".into(),
                ));
            }
            if st.residual < opt.tol_force {
                st.converged = true;
                break;
            }
            self.history.push(st.residual);
            let slope = if fresh {
                self.lbfgs.clear();
                self.history.clear();
                self.history.push(st.residual);
                self.factor_and_solve(sys, it, &mut st, true)?
            } else {
                match self.secant_direction() {
                    Some(s) => s,
                    None => {
                        self.renew(sys, q, act, time)?;
                        fresh = true;
                        continue;
                    }
                }
            };
            let newton_step = fresh;
            let e0 = self.eval.energy;
            let r0 = st.residual;
            let mut step = 1.0;
            let mut accepted = false;
            // Exact Newton evaluates the tangent at the trial point (usually accepted).
            let want_k = !opt.lagged;
            let min_step = if newton_step { 1e-9 } else { qn.min_step };
            while step >= min_step {
                for i in 0..n {
                    self.trial[i] = q[i] + step * self.d[i];
                }
                match sys.evaluate(&self.trial, act, time, want_k, &mut self.scratch) {
                    // Armijo on the energy; near convergence, where energy differences are at
                    // round-off, a step that lowers the residual is accepted.
                    Ok(())
                        if self.scratch.energy <= e0 - 1e-4 * step * slope
                            || ((self.scratch.energy - e0).abs() <= 1e-10 * (1.0 + e0.abs())
                                && inf_norm(&self.scratch.force) < r0) =>
                    {
                        accepted = true;
                        break;
                    }
                    _ => {
                        step *= 0.5;
                        st.line_search_cuts += 1;
                    }
                }
            }
            if !accepted && !newton_step {
                // The kept factorisation's direction failed: renew the tangent at q.
                self.renew(sys, q, act, time)?;
                fresh = true;
                continue;
            }
            if !accepted {
                return Err(GlossaError::Solver(format!(
                    "static solve: line search failed at iteration {it} (residual {:.3e})",
                    st.residual
                )));
            }
            if opt.lagged {
                self.lbfgs
                    .push(q, &self.trial, &self.eval.force, &self.scratch.force);
            }
            q.copy_from_slice(&self.trial);
            std::mem::swap(&mut self.eval, &mut self.scratch);
            st.iterations = it + 1;
            if newton_step && step == 1.0 && inf_norm(&self.d) < opt.tol_step {
                st.residual = inf_norm(&self.eval.force);
                st.converged = true;
                break;
            }
            if want_k {
                fresh = true;
                continue;
            }
            fresh = false;
            // Stalled: the residual did not fall enough over the last `stall_window` iterations.
            let r1 = inf_norm(&self.eval.force);
            let h = &self.history;
            if r1 >= opt.tol_force
                && h.len() >= qn.stall_window
                && r1 > qn.stall_ratio * h[h.len() - qn.stall_window]
            {
                self.renew(sys, q, act, time)?;
                fresh = true;
            }
        }
        st.wall_ms = t0.elapsed().as_secs_f64() * 1e3;
        if !st.converged {
            return Err(GlossaError::Solver(format!(
                "static solve did not converge in {} iterations (residual {:.3e})",
                opt.max_iterations, st.residual
            )));
        }
        Ok(st)
    }

    /// Evaluate the tangent at q (the next iteration factors it).
    fn renew(
        &mut self,
        sys: &mut System,
        q: &[f64],
        act: &[f64; N_UNITS],
        time: f64,
    ) -> Result<()> {
        sys.evaluate(q, act, time, true, &mut self.eval)
            .map_err(|e| eval_error(e, "static solve"))
    }
}

/// A solver error naming `what` failed and why (an inverted element).
pub fn eval_error(e: EvalError, what: &str) -> GlossaError {
    match e {
        EvalError::Inverted { element, det } => GlossaError::Solver(format!(
            "{what}: element {element} inverted (det F = {det:.3e})"
        )),
    }
}
