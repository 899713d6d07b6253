//! Muscles: the Hill law (Eq. 2.7–2.9), the 18 control units and their fibres.
#![warn(missing_docs)]
pub mod effect;
pub mod hill;
pub mod units;
