//! A small iterative radix-2 FFT (Cooley–Tukey), enough for synthesis by spectral
//! multiplication; avoids a dependency for one routine.
use super::C64;
use std::f64::consts::PI;

/// In-place FFT of a power-of-two-length buffer. `inverse` uses e^(+j…) and scales by 1/n,
/// so `fft(fft(x), inverse) == x`.
pub fn fft_in_place(x: &mut [C64], inverse: bool) {
    let n = x.len();
    assert!(n.is_power_of_two(), "fft length {n} is not a power of two");
    if n < 2 {
        return;
    }
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            x.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        // Twiddles for this stage, computed directly (not by recurrence) to keep accuracy.
        let tw: Vec<C64> = (0..half)
            .map(|k| C64::from_polar(1.0, sign * 2.0 * PI * k as f64 / len as f64))
            .collect();
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let a = x[start + k];
                let b = x[start + k + half] * tw[k];
                x[start + k] = a + b;
                x[start + k + half] = a - b;
            }
        }
        len *= 2;
    }
    if inverse {
        let s = 1.0 / n as f64;
        x.iter_mut().for_each(|v| *v *= s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_dft_and_inverts() {
        let n = 64;
        let x: Vec<C64> = (0..n)
            .map(|i| C64::new((i as f64 * 0.37).sin(), (i % 5) as f64))
            .collect();
        let mut y = x.clone();
        fft_in_place(&mut y, false);
        for (k, yk) in y.iter().enumerate() {
            let d: C64 = x
                .iter()
                .enumerate()
                .map(|(i, &v)| v * C64::from_polar(1.0, -2.0 * PI * (i * k) as f64 / n as f64))
                .sum();
            assert!((d - yk).norm() < 1e-9);
        }
        fft_in_place(&mut y, true);
        assert!(x.iter().zip(&y).all(|(a, b)| (a - b).norm() < 1e-12));
    }
}
