//! Vocal-tract acoustics from an area function: a frequency-domain chain-matrix tube
//! model (Sondhi & Schroeter 1987), formants and bandwidths, vowel synthesis and WAV output.
//!
//! SI units inside (m, m², s, Pa, m³/s); centimetres only at the edges (CSV, CLI, JSON).
//! Pipeline: [`AreaFunction`] → [`transfer_function`] → [`formants`] / [`synthesize`] → [`wav`].
#![warn(missing_docs)]
pub mod area;
pub mod area3d;
pub mod area_csv;
pub mod auditory;
pub mod bench;
pub mod fft;
pub mod formants;
pub mod lips;
pub mod losses;
pub mod lpc;
pub mod synth;
pub mod synth_td;
pub mod tube;
pub mod vowel_plane;
pub mod vowels;
pub mod wav;

pub use area::{AreaFunction, Section, AREA_FLOOR_CM2};
pub use area_csv::{parse_area_csv, read_area_csv};
pub use formants::{formant_frequencies, formants, Formant, FORMANT_MAX_HZ};
pub use lips::{LipTable, LipTube, LIP_SECTION_CM};
pub use losses::TractOptions;
pub use synth::{synthesize, SynthParams};
pub use tube::{pressure_at_distance, transfer_function, transfer_function_at};
pub use vowels::{nearest_vowel, vowel_distances, vowel_margin, JAPANESE_MALE};

/// Complex number type used for all frequency-domain quantities.
pub type C64 = nalgebra::Complex<f64>;

/// Speed of sound in warm, humid air of the vocal tract, m/s: 35 000 cm/s as used by
/// Sondhi & Schroeter (1987) and Story's chain-matrix code; gives 500 Hz for a 17.5 cm tube.
pub const SOUND_SPEED: f64 = 350.0;

/// Density of air at body temperature, kg/m³: 1.14 × 10⁻³ g/cm³ (Flanagan 1972, *Speech
/// Analysis, Synthesis and Perception*, used by Sondhi & Schroeter 1987).
pub const AIR_DENSITY: f64 = 1.14;
