//! Cost of one tangent evaluation, one force evaluation and one numeric LDLᵀ (faer's automatic
//! choice, forced simplicial, forced supernodal) at the GGp 0.2 equilibrium. Arg: mesh level.
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};
use glossa::model::Model;
use glossa::muscle::units::N_UNITS;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use std::time::Instant;
fn main() {
    let level: u32 = std::env::args()
        .filter(|a| a != "--bench")
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let mut s = Simulator::new(
        Model::default_model(level).unwrap(),
        &EffectOptions::default(),
    );
    let mut a = [0.0; N_UNITS];
    a[2] = 0.2;
    s.equilibrate(&a, 0.0).unwrap();
    let q = s.q().to_vec();
    let mut ev = s.new_eval();
    s.evaluate(&q, &a, 0.0, true, &mut ev).unwrap();
    let (pn, pcol, prow) = (
        s.system().pattern().n(),
        s.system().pattern().col_ptr().to_vec(),
        s.system().pattern().row_idx().to_vec(),
    );
    let vals: Vec<f64> = ev.kf.iter().zip(&ev.ko).map(|(a, b)| a + b).collect();
    let t = Instant::now();
    for _ in 0..20 {
        s.evaluate(&q, &a, 0.0, true, &mut ev).unwrap();
    }
    println!("eval+K {:.3} ms", t.elapsed().as_secs_f64() * 1e3 / 20.0);
    let t = Instant::now();
    for _ in 0..100 {
        s.evaluate(&q, &a, 0.0, false, &mut ev).unwrap();
    }
    println!(
        "eval forces {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / 100.0
    );
    for (name, thr) in [
        ("auto", SupernodalThreshold::AUTO),
        ("simplicial", SupernodalThreshold::FORCE_SIMPLICIAL),
        ("supernodal", SupernodalThreshold::FORCE_SUPERNODAL),
    ] {
        let sym = SymbolicSparseColMatRef::new_checked(pn, pn, &pcol, None, &prow);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: thr,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(sym, Side::Upper, Default::default(), params).unwrap();
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let mut buf = MemBuffer::new(req);
        let mut l = vec![0.0; symbolic.len_val()];
        let signs = vec![1i8; pn];
        let a = SparseColMatRef::new(sym, &vals);
        let md = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let n = 50;
        let t = Instant::now();
        for _ in 0..n {
            let reg = LdltRegularization {
                dynamic_regularization_signs: Some(&signs),
                dynamic_regularization_delta: md * 1e-8,
                dynamic_regularization_epsilon: md * 1e-13,
            };
            symbolic
                .factorize_numeric_ldlt(
                    &mut l,
                    a,
                    Side::Upper,
                    reg,
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .unwrap();
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
        println!(
            "{name}: n {} nnzL {} factor {:.3} ms",
            pn,
            symbolic.len_val(),
            ms
        );
    }
}
