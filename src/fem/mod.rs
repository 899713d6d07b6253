#![warn(missing_docs)]
//! Continuum finite elements: hex8 element, tissue laws (corotated in its own file),
//! incompressibility.
pub mod corotated;
pub mod hex8;
pub mod incompressibility;
pub mod kernel;
pub mod material;
pub mod tissue;
