//! The Japanese vowel space used to judge synthesized vowels: the observed adult male means of
//! thesis Table 5.3 (also in `shared/reference/area-functions/README.md`) and the distance by
//! which a tract's formants are assigned to the nearest of them (the thesis's listening test,
//! done by measurement).
//!
//! Distance: Euclidean in (ln F1, ln F2). Log frequency because formant discrimination is
//! roughly proportional (Weber-like, as Bark is above ~500 Hz), so a 50 Hz F1 error counts more
//! than a 50 Hz F2 error; F3 is left out because the Japanese means differ mostly in F1/F2
//! (F3 2150–2748 Hz, and it is the formant the lip tube and the lateral walls affect most).
//! This is the measure `glossa demo` has used since the first vowel runs.

/// One vowel's observed mean formants, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VowelMean {
    /// Vowel name (`a i u e o`).
    pub vowel: &'static str,
    /// Mean F1, Hz.
    pub f1: f64,
    /// Mean F2, Hz.
    pub f2: f64,
    /// Mean F3, Hz.
    pub f3: f64,
}

/// Japanese adult male vowel means, thesis Table 5.3 (observed), in the order a i u e o.
pub const JAPANESE_MALE: [VowelMean; 5] = [
    VowelMean {
        vowel: "a",
        f1: 620.0,
        f2: 1243.0,
        f3: 2258.0,
    },
    VowelMean {
        vowel: "i",
        f1: 359.0,
        f2: 1981.0,
        f3: 2748.0,
    },
    VowelMean {
        vowel: "u",
        f1: 344.0,
        f2: 1431.0,
        f3: 2150.0,
    },
    VowelMean {
        vowel: "e",
        f1: 414.0,
        f2: 1657.0,
        f3: 2312.0,
    },
    VowelMean {
        vowel: "o",
        f1: 415.0,
        f2: 967.0,
        f3: 2200.0,
    },
];

/// Distance of (F1, F2) from a vowel mean: √((ln F1/F1ᵥ)² + (ln F2/F2ᵥ)²); ∞ for a
/// non-positive or non-finite input (no NaN ever leaves this function).
pub fn vowel_distance(f1: f64, f2: f64, v: &VowelMean) -> f64 {
    if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 > 0.0) {
        return f64::INFINITY;
    }
    ((f1 / v.f1).ln().powi(2) + (f2 / v.f2).ln().powi(2)).sqrt()
}

/// Distances to all five means, in the order of [`JAPANESE_MALE`].
pub fn vowel_distances(f1: f64, f2: f64) -> [f64; 5] {
    std::array::from_fn(|k| vowel_distance(f1, f2, &JAPANESE_MALE[k]))
}

/// The nearest Japanese vowel to (F1, F2), or `"?"` if the formants are unusable.
pub fn nearest_vowel(f1: f64, f2: f64) -> &'static str {
    let d = vowel_distances(f1, f2);
    let (k, best) = d
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, v)| (k, *v))
        .unwrap_or((0, f64::INFINITY));
    if best.is_finite() {
        JAPANESE_MALE[k].vowel
    } else {
        "?"
    }
}

/// How clearly (F1, F2) is vowel `v`: distance to the nearest *other* mean minus the distance
/// to `v`'s own (> 0: nearest to `v`; larger is safer). Used to score target refinements.
pub fn vowel_margin(f1: f64, f2: f64, v: &str) -> f64 {
    let d = vowel_distances(f1, f2);
    let own = JAPANESE_MALE.iter().position(|m| m.vowel == v);
    let Some(own) = own else {
        return f64::NEG_INFINITY;
    };
    let other = (0..5)
        .filter(|&k| k != own)
        .map(|k| d[k])
        .fold(f64::INFINITY, f64::min);
    if d[own].is_finite() {
        other - d[own]
    } else {
        f64::NEG_INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mean_is_its_own_nearest_and_bad_input_is_unknown() {
        for m in &JAPANESE_MALE {
            assert_eq!(nearest_vowel(m.f1, m.f2), m.vowel);
            assert!(vowel_margin(m.f1, m.f2, m.vowel) > 0.1);
        }
        assert_eq!(nearest_vowel(f64::NAN, 1000.0), "?");
        assert_eq!(nearest_vowel(0.0, 1000.0), "?");
        // Rest-like neutral tract 550/1629 Hz: between /e/ and /a/, nearer /e/.
        let d = vowel_distances(550.0, 1629.0);
        assert!(d[3] < d[0] && d[0] < d[1]);
    }
}
