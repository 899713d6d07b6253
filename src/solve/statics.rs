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
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol_force: 1e-7,
            tol_step: 1e-9,
            max_iterations: 60,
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

    /// Drive q to equilibrium under activations `act` at time `time` (for switched forces).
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
        for it in 0..opt.max_iterations {
            sys.evaluate(q, act, time, true, &mut self.eval)
                .map_err(|e| eval_error(e, "static solve"))?;
            let r = &self.eval.force;
            st.residual = inf_norm(r);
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
            // Newton direction, shifting the diagonal until it is a descent direction.
            let mut shift = 0.0;
            let diag_scale: f64 = (0..n)
                .map(|d| {
                    let k = sys.pattern.diag_index(d);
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
                        let k = sys.pattern.diag_index(d);
                        self.s_vals[k] += shift * diag_scale;
                    }
                }
                let ok = self.lin.factor(&self.s_vals);
                self.d.copy_from_slice(&self.eval.force);
                if ok {
                    self.lin.solve(&mut self.d);
                }
                let slope = dot(&self.d, &self.eval.force);
                if ok && slope > 0.0 && self.d.iter().all(|v| v.is_finite()) {
                    break;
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
            let slope = dot(&self.d, &self.eval.force);
            let e0 = self.eval.energy;
            let mut step = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                for i in 0..n {
                    self.trial[i] = q[i] + step * self.d[i];
                }
                match sys.energy(&self.trial, act, time, &mut self.scratch) {
                    Ok(e)
                        if e <= e0 - 1e-4 * step * slope
                            || (e - e0).abs() <= 1e-13 * (1.0 + e0.abs()) =>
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
            if !accepted {
                return Err(GlossaError::Solver(format!(
                    "static solve: line search failed at iteration {it} (residual {:.3e})",
                    st.residual
                )));
            }
            q.copy_from_slice(&self.trial);
            if step == 1.0 && inf_norm(&self.d) < opt.tol_step {
                st.iterations = it + 1;
                sys.evaluate(q, act, time, false, &mut self.scratch)
                    .map_err(|e| eval_error(e, "static solve"))?;
                st.residual = inf_norm(&self.scratch.force);
                st.converged = true;
                break;
            }
            st.iterations = it + 1;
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
