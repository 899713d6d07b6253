#![warn(missing_docs)]
//! Solvers: linear algebra (faer), static equilibrium (Newton), implicit dynamics.
pub mod dynamic;
pub mod lbfgs;
pub mod linear;
pub mod statics;
pub mod supernodal;
