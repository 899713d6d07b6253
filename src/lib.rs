//! glossa — a physiological articulatory model of speech production.
//!
//! Pipeline (one direction): speaker file → mesher/importer → `Model` → scene effects →
//! solver → `State` → posture / area function / acoustics → views.
// Index loops mirror the tensor notation of the FEM formulas; `!(x > 0.0)` rejects NaN on purpose.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]
#![warn(missing_docs)]

pub mod acoustics;
pub mod body;
pub mod cli;
pub mod contact;
pub mod control;
pub mod effect;
pub mod error;
pub mod fem;
pub mod model;
pub mod muscle;
pub mod posture;
pub mod record;
pub mod reproduce;
pub mod rng;
pub mod scene;
pub mod sim;
pub mod solve;
pub mod speaker;
pub mod speech;
pub mod study;
pub mod system;
pub mod table;
pub mod tui;
