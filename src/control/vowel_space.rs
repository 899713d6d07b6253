//! Sampling the model's reachable vowels: a posture from [`sample_pattern`] (the corpus
//! sampler's patterns and dense co-activations, solved from rest with contact on, as a reach
//! is), its
//! tract, and that tract under several lip tubes drawn within the physiological bounds of
//! `control::tract` (area log-uniform, length uniform): the tongue sets the cavities, the lips
//! round and protrude, and both are how a speaker moves F1–F3.
//!
//! Every sample depends only on (seed, index): the lip draws come from their own SplitMix64
//! stream, so a run is the same whatever the thread count and can be resumed chunk by chunk.
//! The samples are also the table the formant-target generator learns from
//! (`control::target_generator`).
use super::tract::{LIP_AREA_CM2, LIP_LENGTH_CM};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::{formants, LipTube, TractOptions, LIP_SECTION_CM};
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::posture::corpus::{sample_activation, solve_from, SplitMix64, Status};
use crate::posture::pca::to_pca_vector;
use crate::sim::Simulator;
use crate::table::Row;
use std::sync::LazyLock;

/// Lip tubes per posture by default.
pub const LIPS_PER_POSTURE: usize = 4;
/// Mixed into the seed of the lip draws, so they are independent of the activation draws.
const LIP_STREAM: u64 = 0x6c69_7073;
/// Mixed into the seed of the co-activation draws ([`sample_pattern`]).
const DENSE_STREAM: u64 = 0x6465_6e73;
/// Share of the postures drawn as dense co-activations instead of corpus patterns.
pub const DENSE_SHARE: f64 = 0.5;
/// Highest activation of a dense co-activation (the corpus sampler's highest level).
const DENSE_MAX: f64 = 0.8;

/// The activation pattern of posture `index`: a share [`DENSE_SHARE`] of the postures
/// (drawn from their own stream) are dense co-activations (each unit on with probability 0.5,
/// uniform in [0, 0.8], antagonists included), the others the corpus sampler's pattern of
/// (seed, index); posture 0 is rest. The corpus sampler keeps antagonists from being strong
/// together, and the front-high corner needs them (the model's /i/ holds GGp with SLa, SLp and
/// IL at 0.5–0.7): from its patterns alone the table has almost no posture there.
pub fn sample_pattern(seed: u64, index: u64) -> [f64; N_UNITS] {
    let mut rng = SplitMix64::for_record(seed ^ DENSE_STREAM, index);
    if index == 0 || rng.f64() >= DENSE_SHARE {
        return sample_activation(seed, index);
    }
    std::array::from_fn(|_| {
        let (on, level) = (rng.f64() < 0.5, rng.f64());
        if on {
            DENSE_MAX * level
        } else {
            0.0
        }
    })
}

/// Column names of a sample row (what a parse error names).
static COLUMNS: LazyLock<Vec<String>> =
    LazyLock::new(|| Sample::header().split(',').map(String::from).collect());

/// One sampled tract: its posture, lip tube and formants.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Posture index (the corpus sampler's record index).
    pub index: u64,
    /// Lip variant of that posture (0 .. lips per posture).
    pub variant: usize,
    /// The 12-point posture in the corpus's PCA order (tx1..tx11, jx, ty1..ty11, jy), cm.
    pub posture: [f64; 24],
    /// The lip tube of this variant (cm², cm).
    pub lips: LipTube,
    /// F1–F4, Hz (0 where the tract has fewer resonances below 5 kHz).
    pub formants_hz: [f64; 4],
}

impl Sample {
    /// Whether F1–F3 exist (what the plane and the generator need).
    pub fn usable(&self) -> bool {
        self.formants_hz[..3].iter().all(|f| *f > 0.0)
    }

    /// Column names of [`Self::to_csv`].
    pub fn header() -> String {
        let mut h = String::from("index,variant,lip_area_cm2,lip_length_cm,f1,f2,f3,f4");
        for axis in ["x", "y"] {
            for i in 1..=11 {
                h.push_str(&format!(",t{axis}{i}"));
            }
            h.push_str(&format!(",j{axis}"));
        }
        h
    }

    /// One CSV row (shortest round-trip floats, so a resumed run reads back the same numbers).
    pub fn to_csv(&self) -> String {
        let mut s = format!(
            "{},{},{:?},{:?}",
            self.index, self.variant, self.lips.area_cm2, self.lips.length_cm
        );
        for v in self.formants_hz.iter().chain(&self.posture) {
            s.push_str(&format!(",{v:?}"));
        }
        s
    }

    /// Parse a row of [`Self::to_csv`]; errors name the row's file and line.
    pub fn parse(row: &Row) -> Result<Sample> {
        row.expect_fields(
            32,
            "index,variant,lip_area_cm2,lip_length_cm,f1..f4,tx1..jy",
        )?;
        let v = (2..32)
            .map(|k| row.number(k, &COLUMNS[k]))
            .collect::<Result<Vec<f64>>>()?;
        Ok(Sample {
            index: row.integer(0, "index")?,
            variant: row.integer(1, "variant")?,
            lips: LipTube {
                area_cm2: v[0],
                length_cm: v[1],
            },
            formants_hz: std::array::from_fn(|k| v[2 + k]),
            posture: std::array::from_fn(|k| v[6 + k]),
        })
    }
}

/// Lip tube `variant` of posture `index`: area log-uniform in [`LIP_AREA_CM2`], length uniform
/// in [`LIP_LENGTH_CM`].
pub fn sample_lips(seed: u64, index: u64, variant: usize) -> LipTube {
    let mut rng = SplitMix64::for_record(seed ^ LIP_STREAM, index);
    let (mut u, mut v) = (rng.f64(), rng.f64());
    for _ in 0..variant {
        (u, v) = (rng.f64(), rng.f64());
    }
    let (lo, hi) = (LIP_AREA_CM2.0.ln(), LIP_AREA_CM2.1.ln());
    LipTube {
        area_cm2: (lo + (hi - lo) * u).exp(),
        length_cm: LIP_LENGTH_CM.0 + (LIP_LENGTH_CM.1 - LIP_LENGTH_CM.0) * v,
    }
}

/// F1–F4 of the simulator's tract with lip tube `lips` (0 for a missing resonance); `None` when
/// the tract cannot be extracted.
pub fn tract_formants(sim: &Simulator, ext: &Extractor, lips: &LipTube) -> Option<[f64; 4]> {
    let af = ext.extract_sim(sim).ok()?.area_function().ok()?;
    formants_with_lips(&af, lips)
}

/// F1–F4 of area function `af` (no lips) with lip tube `lips`.
pub fn formants_with_lips(af: &crate::acoustics::AreaFunction, lips: &LipTube) -> Option<[f64; 4]> {
    let f = formants(
        &af.with_lips(lips, LIP_SECTION_CM).ok()?,
        &TractOptions::default(),
    );
    Some(std::array::from_fn(|k| f.get(k).map_or(0.0, |x| x.freq_hz)))
}

/// The samples of posture `index`: its pattern solved from rest (contact as the simulator has
/// it), then `lips_per` lip tubes. A pattern whose equilibrium fails, or whose tract cannot be
/// extracted, gives no samples.
pub fn sample_posture(
    sim: &mut Simulator,
    ext: &Extractor,
    seed: u64,
    index: u64,
    lips_per: usize,
) -> Vec<Sample> {
    let act = sample_pattern(seed, index);
    let rest = sim.rest_q();
    let (status, _) = solve_from(sim, &rest, &act);
    if status == Status::Failed || !sim.is_finite() {
        return Vec::new();
    }
    let Some(af) = ext
        .extract_sim(sim)
        .ok()
        .and_then(|t| t.area_function().ok())
    else {
        return Vec::new();
    };
    let posture = to_pca_vector(&sim.posture());
    (0..lips_per)
        .filter_map(|variant| {
            let lips = sample_lips(seed, index, variant);
            let formants_hz = formants_with_lips(&af, &lips)?;
            Some(Sample {
                index,
                variant,
                posture,
                lips,
                formants_hz,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lips_are_in_bounds_deterministic_and_rows_round_trip() {
        for i in 0..50 {
            for k in 0..4 {
                let l = sample_lips(3, i, k);
                assert_eq!(l, sample_lips(3, i, k));
                assert!((LIP_AREA_CM2.0..=LIP_AREA_CM2.1).contains(&l.area_cm2));
                assert!((LIP_LENGTH_CM.0..=LIP_LENGTH_CM.1).contains(&l.length_cm));
            }
        }
        assert_ne!(sample_lips(3, 1, 0), sample_lips(3, 1, 1));
        let s = Sample {
            index: 7,
            variant: 2,
            posture: std::array::from_fn(|k| k as f64 * 0.1 + 1e-17),
            lips: sample_lips(1, 7, 2),
            formants_hz: [501.25, 1500.0, 2500.0, 0.0],
        };
        let csv = s.to_csv();
        assert_eq!(Sample::parse(&Row::split("t.csv", 1, &csv)).unwrap(), s);
        assert_eq!(Sample::header().split(',').count(), 32);
        assert!(!Sample {
            formants_hz: [500.0, 1500.0, 0.0, 0.0],
            ..s
        }
        .usable());
    }
}
