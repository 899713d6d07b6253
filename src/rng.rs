//! The one pseudo-random generator of the library: SplitMix64 (Steele, Lea & Flood 2014), used
//! for the corpus's activation patterns, the controllers' samples and the synthesis's jitter and
//! noise. Sixty-four bits of state, passes BigCrush, a dozen lines — and it keeps every file and
//! sound independent of a crate's versioning.
#![warn(missing_docs)]

/// SplitMix64: the state is the whole generator; `SplitMix64(seed)` starts a stream.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The stream of record `index` under `seed` (two mixing rounds decorrelate neighbours).
    pub fn for_record(seed: u64, index: u64) -> Self {
        let mut a = SplitMix64(seed);
        let s = a.next_u64() ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut b = SplitMix64(s);
        SplitMix64(b.next_u64())
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1) with 53 random bits.
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [−1, 1) with 53 random bits.
    pub fn signed(&mut self) -> f64 {
        2.0 * self.f64() - 1.0
    }
    /// Uniform integer in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 11) as u128 * n as u128) >> 53) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn signed_is_in_range_and_centred() {
        let mut r = SplitMix64(7);
        let xs: Vec<f64> = (0..100_000).map(|_| r.signed()).collect();
        assert!(xs.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0 / 3.0).abs() < 0.01, "variance {var}");
    }
}
