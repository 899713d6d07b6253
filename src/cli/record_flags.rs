//! The command line's side of recordings (the recorder is `crate::record`): the `--record`
//! flags every simulating command flattens into its arguments, where a name goes, and the line
//! printed when a recording is finished.
use crate::error::{GlossaError, Result};
use crate::record::{available, Acoustics, Field, RecordOptions, Recorder};
use crate::sim::Simulator;
use std::path::{Path, PathBuf};

/// Where `--record FILE` writes: a bare file name goes under `recordings/`, a path with a folder
/// (relative or absolute) as given. The name must end in `.rrd` (what the viewer opens).
pub fn resolve_path(name: &str) -> Result<PathBuf> {
    let p = Path::new(name);
    if name.trim().is_empty() || p.file_name().is_none() {
        return Err(GlossaError::Invalid(format!(
            "recording '{name}': expected a file name ending in .rrd"
        )));
    }
    if p.extension().and_then(|e| e.to_str()) != Some("rrd") {
        return Err(GlossaError::Invalid(format!(
            "recording {name}: the file name must end in .rrd"
        )));
    }
    // A bad name is bad input whatever the build; a good one needs the `record` feature.
    available()?;
    let bare = p.parent().is_none_or(|d| d.as_os_str().is_empty());
    Ok(if bare {
        Path::new("recordings").join(p)
    } else {
        p.to_path_buf()
    })
}

/// Open a recording for `--record NAME` (None: no recording), with the scene of `sim`.
pub fn open(name: Option<&str>, sim: &Simulator, opts: &RecordOptions) -> Result<Option<Recorder>> {
    name.map(|n| Recorder::create(&resolve_path(n)?, sim, opts))
        .transpose()
}

/// Finish an optional recording and say where it went (stderr, so `--json` stays clean).
pub fn finish(rec: Option<Recorder>) -> Result<()> {
    if let Some(r) = rec {
        let s = r.finish()?;
        eprintln!(
            "recording: {} ({} frames, view with `rerun {}`)",
            s.path.display(),
            s.frames,
            s.path.display()
        );
    }
    Ok(())
}

/// `--record-acoustics-every N|auto`.
fn parse_acoustics_every(s: &str) -> std::result::Result<Acoustics, String> {
    if s == "auto" {
        return Ok(Acoustics::Auto);
    }
    match s.parse::<usize>() {
        Ok(n) if (1..=100_000).contains(&n) => Ok(Acoustics::Every(n)),
        _ => Err(format!(
            "expected 'auto' or a whole number 1…100000, got '{s}'"
        )),
    }
}

/// The `--record FILE.rrd` flags every simulating command flattens into its arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RecordArgs {
    /// Stream the run to a rerun recording (a bare name goes to recordings/); view with
    /// `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<String>,
    /// Field that colours the tongue surface in the recording.
    #[arg(long, value_enum, default_value = "displacement")]
    pub record_field: Field,
    /// Leave the area function and formants out of the recording.
    #[arg(long)]
    pub record_no_acoustics: bool,
    /// Which frames get the area function and formants: `auto` (the first, as many as fit in 2 %
    /// of the run's time, and the last) or N (the first, every N-th after it, and the last).
    #[arg(long, value_name = "N|auto", default_value = "auto", value_parser = parse_acoustics_every)]
    pub record_acoustics_every: Acoustics,
    /// Record every N-th step only (the first and each N-th after it).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub record_every: u64,
}

impl RecordArgs {
    /// The recording's options from the flags.
    pub fn options(&self) -> RecordOptions {
        RecordOptions {
            field: self.record_field,
            acoustics: if self.record_no_acoustics {
                Acoustics::Off
            } else {
                self.record_acoustics_every
            },
            every: self.record_every as usize,
        }
    }
    /// Open the recording if `--record` was given.
    pub fn open(&self, sim: &Simulator) -> Result<Option<Recorder>> {
        open(self.record.as_deref(), sim, &self.options())
    }
}
