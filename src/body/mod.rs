//! Rigid bodies and their joints: the jaw on its condylar hinge, the hyoid on an elastic
//! suspension, gravity on every lumped mass, and external forces.
#![warn(missing_docs)]
pub mod forces;
pub mod hyoid;
pub mod jaw;
