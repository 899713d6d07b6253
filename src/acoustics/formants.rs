//! Formants and bandwidths by peak picking on |H(f)|: local maxima on a grid, each refined by
//! Brent's search on the true function, bandwidths from the −3 dB (half-power) points found by
//! safeguarded regula falsi. Robust by construction: fewer peaks → fewer formants, never NaN.
use super::area::AreaFunction;
use super::losses::TractOptions;
use super::tube::{frequency_grid, transfer_function, transfer_function_at};

/// Upper frequency of the formant search, Hz (plane-wave model valid to about 5 kHz).
pub const FORMANT_MAX_HZ: f64 = 5000.0;
/// Grid points of the coarse search (≈ 9.8 Hz spacing to 5 kHz; peaks are then refined). 512:
/// the same formants and bandwidths as a 4× finer grid to within a few mHz (the refinement's
/// tolerance; test `the_grid_is_fine_enough`, and 1 024 against 512 over 2 000 random tracts:
/// ≤ 0.7 mHz), at half the transfer-function evaluations of 1 024; 256 lost a peak and
/// misplaced −3 dB points by 84 Hz.
pub const FORMANT_GRID: usize = 512;

/// One resonance: centre frequency and −3 dB bandwidth, Hz.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Formant {
    /// Centre frequency, Hz.
    pub freq_hz: f64,
    /// −3 dB bandwidth, Hz.
    pub bandwidth_hz: f64,
}

/// The first `n` formant frequencies (Hz) of the tract with the default losses (fewer if fewer
/// exist below [`FORMANT_MAX_HZ`]).
pub fn formant_frequencies(af: &AreaFunction, n: usize) -> Vec<f64> {
    formants(af, &TractOptions::default())
        .iter()
        .take(n)
        .map(|f| f.freq_hz)
        .collect()
}

/// F1–F4 (or as many as exist below [`FORMANT_MAX_HZ`]) of the tract's |U_lips/U_glottis|.
pub fn formants(af: &AreaFunction, opts: &TractOptions) -> Vec<Formant> {
    formants_on(af, opts, FORMANT_GRID)
}

fn formants_on(af: &AreaFunction, opts: &TractOptions, grid_points: usize) -> Vec<Formant> {
    let grid = frequency_grid(FORMANT_MAX_HZ, grid_points);
    let levels: Vec<f64> = transfer_function(af, opts, &grid)
        .iter()
        .map(|h| db(h.norm()))
        .collect();
    pick_peaks(
        &grid,
        &levels,
        |f| db(transfer_function_at(af, opts, f).norm()),
        4,
    )
}

/// 20·log10 of a magnitude, finite for any input (0 → −6000 dB, ∞ → +6000 dB).
pub fn db(mag: f64) -> f64 {
    if mag.is_nan() {
        return -6000.0;
    }
    20.0 * mag.clamp(1e-300, 1e300).log10()
}

/// Generic peak picker: `levels_db[i]` is the level at `grid[i]` (ascending Hz) and `eval_db`
/// evaluates the same curve anywhere (for refinement). Returns at most `max_count` peaks.
pub fn pick_peaks(
    grid: &[f64],
    levels_db: &[f64],
    eval_db: impl Fn(f64) -> f64,
    max_count: usize,
) -> Vec<Formant> {
    let n = grid.len().min(levels_db.len());
    let lv: Vec<f64> = levels_db[..n]
        .iter()
        .map(|&v| if v.is_nan() { -6000.0 } else { v })
        .collect();
    let eval = |f: f64| {
        let v = eval_db(f);
        if v.is_nan() {
            -6000.0
        } else {
            v
        }
    };
    let peaks: Vec<usize> = (1..n.saturating_sub(1))
        .filter(|&i| lv[i] > lv[i - 1] && lv[i] >= lv[i + 1])
        .collect();
    let mut out = Vec::new();
    for (k, &i) in peaks.iter().enumerate().take(max_count) {
        let (f_pk, l_pk) = brent_max(&eval, grid[i - 1], grid[i + 1]);
        // The −3 dB search stays between the neighbouring troughs.
        let lo_bound = if k == 0 {
            0
        } else {
            argmin(&lv, peaks[k - 1], i)
        };
        let hi_bound = if k + 1 < peaks.len() {
            argmin(&lv, i, peaks[k + 1])
        } else {
            n - 1
        };
        let target = l_pk - 10.0 * 2f64.log10();
        let left = (lo_bound..i).rev().find(|&j| lv[j] < target).map(|j| {
            let b = if j + 1 == i {
                (f_pk, l_pk)
            } else {
                (grid[j + 1], lv[j + 1])
            };
            crossing(&eval, target, (grid[j], lv[j]), b)
        });
        let right = (i + 1..=hi_bound).find(|&j| lv[j] < target).map(|j| {
            let a = if j - 1 == i {
                (f_pk, l_pk)
            } else {
                (grid[j - 1], lv[j - 1])
            };
            crossing(&eval, target, (grid[j], lv[j]), a)
        });
        let bw = match (left, right) {
            (Some(a), Some(b)) => b - a,
            (Some(a), None) => 2.0 * (f_pk - a),
            (None, Some(b)) => 2.0 * (b - f_pk),
            (None, None) => curvature_bandwidth(&eval, f_pk, l_pk),
        };
        let bw = if bw.is_finite() { bw.max(0.0) } else { 0.0 };
        out.push(Formant {
            freq_hz: f_pk,
            bandwidth_hz: bw,
        });
    }
    out
}

fn argmin(v: &[f64], a: usize, b: usize) -> usize {
    (a..=b).fold(a, |m, j| if v[j] < v[m] { j } else { m })
}

/// Brent's search (parabolic steps, golden-section when they fail; Numerical Recipes §10.3) for
/// the maximum of a unimodal `f` on [a, b], to ≈ 0.5 mHz: ≈ 10 evaluations where a golden
/// section needed 22 to 1 mHz (the refinement's evaluations were 40 % of the formant search).
fn brent_max(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    const TOL: f64 = 2.5e-4;
    let h = |x: f64| -f(x);
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + CGOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = h(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    for _ in 0..200 {
        let xm = 0.5 * (a + b);
        let (tol1, tol2) = (TOL, 2.0 * TOL);
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_before = e;
            e = d;
            if !(p.abs() >= (0.5 * q * e_before).abs() || p <= q * (a - x) || p >= q * (b - x)) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = h(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

/// Frequency between `below` and `above` where `f` crosses `target`, given `f` there
/// (`f(below) < target ≤ f(above)`), to a bracket of 0.1 mHz: regula falsi with the Illinois
/// rule (the retained end's value halved when it is retained twice), a bisection step
/// whenever the secant's point falls outside the bracket — ≈ 6 evaluations where bisection
/// needed 17.
fn crossing(
    f: &impl Fn(f64) -> f64,
    target: f64,
    (mut below, f_below): (f64, f64),
    (mut above, f_above): (f64, f64),
) -> f64 {
    let (mut gb, mut ga) = (f_below - target, f_above - target);
    let mut side = 0i8;
    for _ in 0..100 {
        if (above - below).abs() < 1e-4 {
            break;
        }
        let mid = 0.5 * (below + above);
        let secant = (below * ga - above * gb) / (ga - gb);
        let (lo, hi) = (below.min(above), below.max(above));
        let m = if secant > lo && secant < hi && gb < 0.0 && ga >= 0.0 {
            secant
        } else {
            mid
        };
        let g = f(m) - target;
        if g < 0.0 {
            below = m;
            gb = g;
            if side < 0 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            above = m;
            ga = g;
            if side > 0 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (below + above)
}

/// Bandwidth from the curvature of the dB curve at the peak, for a resonance whose −3 dB
/// points are hidden by neighbours: near a pole, L(f) ≈ L₀ − (20/ln10)·(2(f−F)/B)²/2.
fn curvature_bandwidth(f: &impl Fn(f64) -> f64, fp: f64, lp: f64) -> f64 {
    let h = 1.0;
    let curv = (f(fp + h) - 2.0 * lp + f(fp - h)) / (h * h);
    if curv < 0.0 {
        (-(80.0 / std::f64::consts::LN_10) / curv).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two resonances |1/((f−F)² + (B/2)²)|^½ sum: peaks and −3 dB widths come back.
    #[test]
    fn resonance_curve() {
        let curve = |f: f64| {
            let r = |fc: f64, b: f64| 1.0 / ((f - fc).powi(2) + (b / 2.0).powi(2)).sqrt();
            db(r(700.0, 80.0) * 80.0 + r(1800.0, 120.0) * 120.0)
        };
        let grid: Vec<f64> = (1..500).map(|k| k as f64 * 10.0).collect();
        let lv: Vec<f64> = grid.iter().map(|&f| curve(f)).collect();
        let p = pick_peaks(&grid, &lv, curve, 4);
        assert_eq!(p.len(), 2);
        assert!((p[0].freq_hz - 700.0).abs() < 3.0 && (p[1].freq_hz - 1800.0).abs() < 3.0);
        assert!((p[0].bandwidth_hz / 80.0 - 1.0).abs() < 0.05, "{:?}", p);
        assert!((p[1].bandwidth_hz / 120.0 - 1.0).abs() < 0.05, "{:?}", p);
    }

    /// One resonance, 10·log10 of 1/((f − F)² + (B/2)²): its peak is at F and its half-power
    /// points at F ± B/2 exactly. Brent's search and the regula falsi find them to a millihertz
    /// in fewer than 30 evaluations of the curve (golden section and bisection needed ≈ 56).
    #[test]
    fn one_resonance_to_a_millihertz_in_few_evaluations() {
        for (fc, b) in [(1234.567_f64, 87.65_f64), (512.3, 40.0), (3456.7, 250.0)] {
            let calls = std::cell::Cell::new(0);
            let curve = |f: f64| -10.0 * ((f - fc).powi(2) + (b / 2.0).powi(2)).log10();
            let counted = |f: f64| {
                calls.set(calls.get() + 1);
                curve(f)
            };
            let grid: Vec<f64> = (1..500).map(|k| k as f64 * 10.0).collect();
            let lv: Vec<f64> = grid.iter().map(|&f| curve(f)).collect();
            let p = pick_peaks(&grid, &lv, counted, 4);
            assert_eq!(p.len(), 1);
            assert!((p[0].freq_hz - fc).abs() < 1e-3, "{:?} vs {fc}", p[0]);
            assert!((p[0].bandwidth_hz - b).abs() < 1e-3, "{:?} vs {b}", p[0]);
            assert!(calls.get() < 30, "{} evaluations", calls.get());
        }
    }

    /// Random tracts (10–49 sections, 14–20 cm, 0.1–10 cm²): the same formants and bandwidths
    /// on the grid as on a 4× finer one.
    #[test]
    fn the_grid_is_fine_enough() {
        let opts = TractOptions::default();
        let mut seed: u64 = 12345;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut n = 0;
        for _ in 0..300 {
            let k = 10 + (rnd() * 40.0) as usize;
            let len = 14.0 + rnd() * 6.0;
            let pairs: Vec<(f64, f64)> = (0..k)
                .map(|_| (len / k as f64, 0.1 + rnd() * rnd() * 10.0))
                .collect();
            let af = AreaFunction::from_cm(&pairs).unwrap();
            let (a, b) = (
                formants(&af, &opts),
                formants_on(&af, &opts, 4 * FORMANT_GRID),
            );
            assert_eq!(a.len(), b.len(), "{pairs:?}");
            for (x, y) in a.iter().zip(&b) {
                // (The refinements stop at 1 mHz.)
                assert!((x.freq_hz - y.freq_hz).abs() < 5e-3, "{x:?} {y:?}");
                assert!(
                    (x.bandwidth_hz - y.bandwidth_hz).abs() < 5e-3,
                    "{x:?} {y:?}"
                );
                n += 1;
            }
        }
        assert!(n > 1000, "{n} formants compared");
    }

    #[test]
    fn degenerate_inputs_give_no_nan() {
        let flat = vec![0.0; 10];
        let grid: Vec<f64> = (0..10).map(|k| k as f64).collect();
        assert!(pick_peaks(&grid, &flat, |_| 0.0, 4).is_empty());
        assert!(pick_peaks(&[], &[], |_| 0.0, 4).is_empty());
        let nan = vec![f64::NAN; 10];
        assert!(pick_peaks(&grid, &nan, |_| f64::NAN, 4).is_empty());
    }
}
