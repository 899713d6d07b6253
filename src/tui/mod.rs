//! Interactive terminal dashboard (issue 9). The `Simulator` lives on a worker thread; the UI
//! (or a script) only sends commands and reads plain-data replies, so views never block on a
//! solve and the engine never depends on the TUI.
pub mod app;
pub mod gestures;
pub mod keys;
pub mod script;
pub mod term;
pub mod view;
pub mod worker;

pub use app::{Action, App, Mode, MuscleSet};
