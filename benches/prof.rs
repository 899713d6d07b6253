//! One level's costs at the GGp 0.2 pattern: a force evaluation with and without the tangent,
//! a numeric LDLᵀ and a solve, and the effects' times (`cargo bench --bench prof -- LEVEL`).
use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::solve::linear::SymSolver;
use glossa::system::build::EffectOptions;
use std::time::Instant;
fn main() {
    let level: u32 = std::env::args()
        .filter(|a| a != "--bench")
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let m = Model::default_model(level).unwrap();
    let mut s = Simulator::new(m, &EffectOptions::default());
    let mut a = [0.0; N_UNITS];
    a[2] = 0.2;
    let q = s.q().to_vec();
    let mut ev = s.new_eval();
    let n = 50;
    let t = Instant::now();
    for _ in 0..n {
        s.evaluate(&q, &a, 0.0, true, &mut ev).unwrap();
    }
    let tk = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    let t = Instant::now();
    for _ in 0..n {
        s.evaluate(&q, &a, 0.0, false, &mut ev).unwrap();
    }
    let tf = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    s.evaluate(&q, &a, 0.0, true, &mut ev).unwrap();
    let vals: Vec<f64> = ev.kf.iter().zip(&ev.ko).map(|(x, y)| x + y).collect();
    let p = s.system().pattern();
    let mut lin = SymSolver::new(p.n(), p.col_ptr(), p.row_idx());
    let t = Instant::now();
    for _ in 0..n {
        lin.factor(&vals);
    }
    let tfac = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    let mut r = ev.force.clone();
    let t = Instant::now();
    for _ in 0..n {
        r.copy_from_slice(&ev.force);
        lin.solve(&mut r);
    }
    let tsol = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    s.reset_stats();
    s.evaluate(&q, &a, 0.0, true, &mut ev).unwrap();
    println!("L len {}", lin.factor_len());
    println!("level {level}: dofs {} nnz {}: eval+K {tk:.3} ms, eval {tf:.3} ms, factor {tfac:.3} ms, solve {tsol:.3} ms", s.n_dofs(), s.system().pattern().nnz());
    for st in s.effect_stats() {
        if st.ms > 0.01 {
            println!("  {} {:.3}", st.name, st.ms);
        }
    }
}
