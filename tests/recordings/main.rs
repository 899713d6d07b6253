//! Rerun recordings, written and read back through rerun's decoder; without the `record` feature, the one line that says so.
//! One test binary; each module is one former test file (see docs/verification.md).
#[cfg(feature = "record")]
mod record;
#[cfg(feature = "record")]
mod record_cli;
#[cfg(feature = "record")]
mod record_speak;
#[cfg(not(feature = "record"))]
mod without_feature;
