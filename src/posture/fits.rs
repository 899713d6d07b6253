//! Muscle-function fits of thesis Eq. 4.4, `ML = x ln(y a + 1)`, and the *unit increment*
//! (§4.1.2): the activation step that adds 1/10 of the module reached at a = 0.8.
//!
//! ML is the module of the 6-D PCA vector measured from the rest equilibrium's PCA coordinates
//! (the zero-activation equilibrium under gravity), so that ML(0) = 0 as Eq. 4.4 requires.
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::posture::corpus::{solve_from, Status};
use crate::posture::pca::{to_pca_vector, Pca};
use crate::sim::Simulator;
use crate::system::build::EffectOptions;
use std::sync::Mutex;

/// Activation steps of the sweep: 20 equal steps in (0, 1] (thesis §4.1.2).
pub const SWEEP_STEPS: usize = 20;

/// Fitted coefficients of Eq. 4.4 for one unit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UnitFit {
    /// The unit's name.
    pub unit: String,
    /// Coefficient x of Eq. 4.4 (PCA units, cm).
    pub x: f64,
    /// Coefficient y of Eq. 4.4 (per unit of activation).
    pub y: f64,
    /// Root-mean-square residual of the fit (PCA units, cm).
    pub rms: f64,
    /// Unit increment from rest (activation).
    pub unit_increment: f64,
    /// Sweep points that converged and entered the fit (of `SWEEP_STEPS`).
    pub points: usize,
}

fn sse(x: f64, y: f64, a: &[f64], ml: &[f64]) -> f64 {
    a.iter()
        .zip(ml)
        .map(|(a, m)| (x * (y * a).ln_1p() - m).powi(2))
        .sum()
}

/// Least-squares (x, y) of `ml = x ln(y a + 1)`: a log-spaced scan of y (for each y the best x is
/// linear), then Levenberg–Marquardt on (x, ln y). Returns (x, y, rms).
pub fn fit_log(a: &[f64], ml: &[f64]) -> (f64, f64, f64) {
    let n = a.len().max(1) as f64;
    if ml.iter().all(|m| m.abs() < 1e-12) || a.len() < 2 {
        return (0.0, 1.0, (ml.iter().map(|m| m * m).sum::<f64>() / n).sqrt());
    }
    let best_x = |y: f64| {
        let (num, den) = a.iter().zip(ml).fold((0.0, 0.0), |(p, q), (a, m)| {
            let g = (y * a).ln_1p();
            (p + m * g, q + g * g)
        });
        num / den
    };
    let (mut x, mut t) = (0.0, 0.0);
    let mut e = f64::INFINITY;
    for k in 0..=160 {
        let tt = (-4.0 + 10.0 * k as f64 / 160.0) * std::f64::consts::LN_10;
        let xx = best_x(tt.exp());
        let ee = sse(xx, tt.exp(), a, ml);
        if ee < e {
            (x, t, e) = (xx, tt, ee);
        }
    }
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let y = t.exp();
        // Normal equations of the 2-parameter Gauss–Newton step, damped (Marquardt).
        let (mut jtj, mut jtr) = ([[0.0; 2]; 2], [0.0; 2]);
        for (a, m) in a.iter().zip(ml) {
            let g = (y * a).ln_1p();
            let r = x * g - m;
            let j = [g, x * y * a / (1.0 + y * a)];
            for p in 0..2 {
                jtr[p] += j[p] * r;
                for q in 0..2 {
                    jtj[p][q] += j[p] * j[q];
                }
            }
        }
        let mut improved = false;
        for _ in 0..20 {
            let m00 = jtj[0][0] * (1.0 + lambda);
            let m11 = jtj[1][1] * (1.0 + lambda);
            let det = m00 * m11 - jtj[0][1] * jtj[1][0];
            if det.abs() < 1e-300 {
                lambda *= 10.0;
                continue;
            }
            let dx = -(m11 * jtr[0] - jtj[0][1] * jtr[1]) / det;
            let dt = -(m00 * jtr[1] - jtj[1][0] * jtr[0]) / det;
            let (xn, tn) = (x + dx, (t + dt).clamp(-30.0, 30.0));
            let en = sse(xn, tn.exp(), a, ml);
            if en < e {
                (x, t, e) = (xn, tn, en);
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved || e < 1e-30 {
            break;
        }
    }
    (x, t.exp(), (e / n).sqrt())
}

/// Unit increment from rest: ML(a_u) = ML(0.8)/10 on the Eq. 4.4 curve, i.e.
/// a_u = ((1 + 0.8 y)^0.1 − 1)/y (x cancels; → 0.08 as y → 0).
pub fn unit_increment(y: f64) -> f64 {
    if y < 1e-9 {
        0.08
    } else {
        ((0.8 * y).ln_1p() / 10.0).exp_m1() / y
    }
}

/// The increment that adds the same scale from activation `a0`: (1 + y a0)·a_u.
pub fn increment_at(y: f64, a0: f64) -> f64 {
    (1.0 + y * a0.max(0.0)) * unit_increment(y)
}

/// Per-thread simulators on a fixed pool: a Simulator is not Sync, so each worker owns one.
pub struct Workers {
    pool: rayon::ThreadPool,
    sims: Vec<Mutex<Simulator>>,
}

impl Workers {
    /// `jobs` workers, each with its own simulator of the default model at `level`.
    pub fn new(level: u32, jobs: usize) -> Result<Workers> {
        Workers::with_options(level, jobs, &EffectOptions::default())
    }
    /// Workers whose simulators are built with `opts` (e.g. contact on, as the controllers').
    pub fn with_options(level: u32, jobs: usize, opts: &EffectOptions) -> Result<Workers> {
        let sims = (0..jobs.max(1))
            .map(|_| {
                Ok(Mutex::new(Simulator::new(
                    Model::default_model(level)?,
                    opts,
                )))
            })
            .collect::<Result<_>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.max(1))
            .build()
            .map_err(|e| GlossaError::Invalid(format!("thread pool: {e}")))?;
        Ok(Workers { pool, sims })
    }
    /// `f(sim, item)` for every item, in parallel, results in item order.
    pub fn map<T: Sync, R: Send>(
        &self,
        items: &[T],
        f: impl Fn(&mut Simulator, &T) -> R + Sync,
    ) -> Vec<R> {
        use rayon::prelude::*;
        self.pool.install(|| {
            items
                .par_iter()
                .map(|it| {
                    let t = rayon::current_thread_index().unwrap_or(0);
                    f(&mut self.sims[t].lock().unwrap(), it)
                })
                .collect()
        })
    }
    /// Any simulator, for serial work.
    pub fn sim(&self) -> std::sync::MutexGuard<'_, Simulator> {
        self.sims[0].lock().unwrap()
    }
}

/// 6-D PCA coordinates of the current posture of `sim`.
pub fn coords6(pca: &Pca, sim: &Simulator) -> [f64; 6] {
    let c = pca.project_vec(&to_pca_vector(&sim.posture()), 6);
    std::array::from_fn(|k| c[k])
}

/// Equilibrium at zero activation from rest: the origin of ML and of workspace No. 1.
pub fn rest_equilibrium(sim: &mut Simulator) -> Result<Vec<f64>> {
    let rest = sim.rest_q();
    match solve_from(sim, &rest, &[0.0; N_UNITS]) {
        (Status::Failed, _) => Err(GlossaError::Solver(
            "rest equilibrium did not converge".into(),
        )),
        _ => Ok(sim.q().to_vec()),
    }
}

/// Sweep unit `u` over a = k/20, k = 1..20, each warm-started from the previous equilibrium
/// (a deterministic continuation), and fit Eq. 4.4 to (a, ML).
pub fn fit_unit(sim: &mut Simulator, pca: &Pca, u: usize) -> Result<(UnitFit, Vec<[f64; 2]>)> {
    let q0 = rest_equilibrium(sim)?;
    let p0 = coords6(pca, sim);
    let mut q = q0;
    let mut pts = Vec::new();
    for k in 1..=SWEEP_STEPS {
        let mut act = [0.0; N_UNITS];
        act[u] = k as f64 / SWEEP_STEPS as f64;
        if solve_from(sim, &q, &act).0 == Status::Failed {
            continue;
        }
        q = sim.q().to_vec();
        let p = coords6(pca, sim);
        let ml = (0..6).map(|d| (p[d] - p0[d]).powi(2)).sum::<f64>().sqrt();
        pts.push([act[u], ml]);
    }
    let (a, ml): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p[0], p[1])).unzip();
    let (x, y, rms) = fit_log(&a, &ml);
    Ok((
        UnitFit {
            unit: UNIT_NAMES[u].to_string(),
            x,
            y,
            rms,
            unit_increment: unit_increment(y),
            points: pts.len(),
        },
        pts,
    ))
}

/// Fits of all 18 units, in parallel over units.
pub fn fit_all(w: &Workers, pca: &Pca) -> Result<Vec<UnitFit>> {
    let units: Vec<usize> = (0..N_UNITS).collect();
    w.map(&units, |sim, &u| fit_unit(sim, pca, u).map(|r| r.0))
        .into_iter()
        .collect()
}
