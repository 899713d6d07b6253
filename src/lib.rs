//! glossa — a physiological articulatory model of speech production.
//!
//! Pipeline (one direction): speaker file → mesher/importer → `Model` → scene effects →
//! solver → `State` → posture / area function / acoustics → views.
pub mod acoustics;
pub mod cli;
pub mod error;
pub mod speaker;
