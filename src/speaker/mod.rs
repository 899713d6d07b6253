//! Speakers: anatomy files, the mesher, importers of foreign meshes.
#![warn(missing_docs)]
pub mod anatomy;
pub mod import;
pub mod mesh;
pub mod mesher;
pub mod quality;
pub mod surfaces;
