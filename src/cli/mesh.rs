//! `glossa mesh`: owned by the importer work.
use clap::Args;

/// Load a foreign hexahedral mesh and report its quality.
#[derive(Debug, Args)]
pub struct MeshArgs {}

pub fn run(_args: &MeshArgs) -> crate::error::Result<()> {
    Err(crate::error::GlossaError::Invalid(
        "mesh: not built yet".into(),
    ))
}
