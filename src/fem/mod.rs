//! Continuum finite elements: hex8 element, tissue laws, incompressibility.
pub mod hex8;
pub mod incompressibility;
pub mod material;
pub mod tissue;
