//! `glossa acoustics`: owned by the acoustics work.
use clap::Args;

/// Formants and audio from an area function.
#[derive(Debug, Args)]
pub struct AcousticsArgs {}

pub fn run(_args: &AcousticsArgs) -> crate::error::Result<()> {
    Err(crate::error::GlossaError::Invalid(
        "acoustics: not built yet".into(),
    ))
}
