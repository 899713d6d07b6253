//! Speakers: anatomy files, the mesher, importers of foreign meshes.
pub mod anatomy;
pub mod import;
pub mod mesh;
pub mod mesher;
pub mod quality;
pub mod surfaces;
