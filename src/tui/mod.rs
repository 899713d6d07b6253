//! Interactive terminal dashboard. The `Simulator` lives on a worker thread; the UI
//! (or a script) only sends commands and reads plain-data replies, so views never block on a
//! solve and the engine never depends on the TUI.
#![warn(missing_docs)]
pub mod app;
pub mod gestures;
pub mod keys;
pub mod messages;
pub mod script;
pub mod speak;
pub mod term;
pub mod view;
pub mod vowels;
pub mod worker;

pub use app::{Action, App, Mode, MuscleSet};

/// Start-up options of a session (interactive or scripted).
#[derive(Debug, Clone)]
pub struct Options {
    /// Posture-model file for the feedback / feedforward / integrated controllers (default:
    /// `worker::MODEL_PATHS`).
    pub model: Option<std::path::PathBuf>,
    /// A target CSV selected at start (`--target FILE.csv`).
    pub target: Option<String>,
    /// Record from the start (`--record FILE.rrd`).
    pub record: Option<std::path::PathBuf>,
    /// The reachable vowel space (`--vowel-space PATH`, else `vowels::default_input`); `None`:
    /// sample it in the background.
    pub vowel_space: Option<vowels::VowelSpaceInput>,
    /// Postures of the background sample (`--vowel-space-n`).
    pub sample_postures: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            model: None,
            target: None,
            record: None,
            vowel_space: None,
            sample_postures: vowels::SAMPLE_POSTURES,
        }
    }
}

impl Options {
    /// The actions the options stand for, applied once the worker is ready. A bad target file
    /// is an error before anything starts.
    pub fn startup_actions(&self) -> crate::error::Result<Vec<Action>> {
        let mut v = Vec::new();
        if let Some(t) = &self.target {
            let p = crate::control::targets::load_target(t)?;
            v.push(Action::FileTarget(t.clone(), p));
        }
        if let Some(r) = &self.record {
            v.push(Action::SetRecord(Some(r.display().to_string())));
        }
        Ok(v)
    }
}
