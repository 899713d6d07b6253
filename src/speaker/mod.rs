//! Speakers: anatomy files, the mesher, importers of foreign meshes.
pub mod import;
pub mod mesh;
pub mod quality;
