//! Static equilibrium Q(q) = 0 by Newton–Raphson on the total potential energy: sparse LDLᵀ of the
//! tangent (pattern reused), a diagonal shift when the tangent is not positive definite, and a
//! backtracking (Armijo) line search that also refuses steps that invert an element.
use super::linear::SymSolver;
use crate::effect::EvalError;
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::system::{Eval, System};
use std::time::Instant;

#[derive(Debug, Clone, Copy)]
pub struct NewtonOptions {
    /// Converged when the largest generalized force is below this (N, or N·m for θ).
    pub tol_force: f64,
    /// …or when a full Newton step moves no coordinate more than this (m, or rad).
    pub tol_step: f64,
    pub max_iterations: usize,
    /// Modified Newton: keep the factorised tangent while the residual contracts fast.
    pub lagged: bool,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol_force: 1e-7,
            tol_step: 1e-9,
            max_iterations: 60,
            lagged: true,
        }
    }
}

#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct SolveStats {
    pub iterations: usize,
    pub residual: f64,
    pub wall_ms: f64,
    pub line_search_cuts: usize,
    pub shifts: usize,
    pub factorizations: usize,
    pub converged: bool,
}

pub fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Newton solver state kept across solves: the analysed pattern and buffers.
pub struct StaticSolver {
    pub lin: SymSolver,
    eval: Eval,
    scratch: Eval,
    s_vals: Vec<f64>,
    d: Vec<f64>,
    trial: Vec<f64>,
}

impl StaticSolver {
    pub fn new(sys: &System) -> StaticSolver {
        let p = &sys.pattern;
        StaticSolver {
            lin: SymSolver::new(p.n, &p.col_ptr, &p.row_idx),
            eval: sys.new_eval(),
            scratch: sys.new_eval(),
            s_vals: vec![0.0; p.nnz()],
            d: vec![0.0; p.n],
            trial: vec![0.0; p.n],
        }
    }

    /// Factor K (+ a diagonal shift when needed) at the state held in `self.eval`; returns the
    /// Newton direction in `self.d` with its slope r·d > 0, or an error.
    fn direction(
        &mut self,
        sys: &System,
        n: usize,
        it: usize,
        st: &mut SolveStats,
        factor: bool,
    ) -> Result<f64> {
        let mut shift = 0.0;
        let diag_scale: f64 = (0..n)
            .map(|d| {
                let k = sys.pattern.diag_index(d);
                (self.eval.kf[k] + self.eval.ko[k]).abs()
            })
            .fold(0.0, f64::max);
        let mut need_factor = factor;
        loop {
            let mut ok = true;
            if need_factor {
                for (s, (a, b)) in self
                    .s_vals
                    .iter_mut()
                    .zip(self.eval.kf.iter().zip(&self.eval.ko))
                {
                    *s = a + b;
                }
                if shift > 0.0 {
                    for d in 0..n {
                        self.s_vals[sys.pattern.diag_index(d)] += shift * diag_scale;
                    }
                }
                ok = self.lin.factor(&self.s_vals);
                st.factorizations += 1;
            }
            self.d.copy_from_slice(&self.eval.force);
            if ok {
                self.lin.solve(&mut self.d);
            }
            let slope = dot(&self.d, &self.eval.force);
            if ok && slope > 0.0 && self.d.iter().all(|v| v.is_finite()) {
                return Ok(slope);
            }
            if !need_factor {
                return Err(GlossaError::Solver("stale factorisation".into()));
            }
            st.shifts += 1;
            shift = if shift == 0.0 { 1e-6 } else { shift * 10.0 };
            need_factor = true;
            if shift > 1e3 {
                return Err(GlossaError::Solver(format!(
                    "static solve: no descent direction at iteration {it} (residual {:.3e})",
                    st.residual
                )));
            }
        }
    }

    /// Drive q to equilibrium under activations `act` at time `time` (for switched forces).
    ///
    /// With `opt.lagged`, the factorised tangent is kept while Newton contracts well (modified
    /// Newton): such iterations cost one force evaluation and one triangular solve.
    pub fn solve(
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
        sys.evaluate(q, act, time, true, &mut self.eval)
            .map_err(|e| eval_error(e, "static solve"))?;
        // `fresh`: self.eval holds the tangent at q, to be factored; otherwise the previous
        // factorisation is reused (modified Newton).
        let mut fresh = true;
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
            let slope = match self.direction(sys, n, it, &mut st, fresh) {
                Ok(s) => s,
                Err(_) if !fresh => {
                    // The lagged factorisation no longer gives a descent direction: renew it.
                    sys.evaluate(q, act, time, true, &mut self.eval)
                        .map_err(|e| eval_error(e, "static solve"))?;
                    self.direction(sys, n, it, &mut st, true)?
                }
                Err(e) => return Err(e),
            };
            let newton_step = fresh;
            let e0 = self.eval.energy;
            let r0 = st.residual;
            let mut step = 1.0;
            let mut accepted = false;
            // Exact Newton evaluates the tangent at the trial point (usually accepted).
            let want_k = !opt.lagged;
            for _ in 0..30 {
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
                // The lagged direction failed: renew the tangent at q and try again.
                sys.evaluate(q, act, time, true, &mut self.eval)
                    .map_err(|e| eval_error(e, "static solve"))?;
                fresh = true;
                continue;
            }
            if !accepted {
                return Err(GlossaError::Solver(format!(
                    "static solve: line search failed at iteration {it} (residual {:.3e})",
                    st.residual
                )));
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
            } else {
                // Keep the factorisation while the residual falls fast; else renew the tangent.
                let contraction = inf_norm(&self.eval.force) / r0;
                fresh = !(step == 1.0 && contraction < 0.5);
                if fresh {
                    sys.evaluate(q, act, time, true, &mut self.eval)
                        .map_err(|e| eval_error(e, "static solve"))?;
                }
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
}

pub fn eval_error(e: EvalError, what: &str) -> GlossaError {
    match e {
        EvalError::Inverted { element, det } => GlossaError::Solver(format!(
            "{what}: element {element} inverted (det F = {det:.3e})"
        )),
    }
}
