//! Speakers: anatomy files, the mesher, importers of foreign meshes.
pub mod mesh;
pub mod import; pub mod quality;
