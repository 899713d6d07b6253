//! Importers of foreign speaker data: the ArtiSynth hexahedral tongue (ANSYS `.node`/`.elem`,
//! APDL muscle macros, attachment lists) and OBJ surfaces, brought into glossa's frame.
//!
//! Entry points: [`load_artisynth_tongue`] for the whole ArtiSynth folder, and the lower-level
//! [`read_node_elem`] / [`read_ansys`] (file frame), [`read_obj`], [`parse_macros`].
pub mod ansys;
pub mod apdl;
pub mod fibres;
pub mod frame;
pub mod model;
pub mod obj;
mod tongue;

pub use ansys::{parse_ansys, read_ansys, read_node_elem, AnsysMesh};
pub use fibres::{parse_macros, parse_max_force, MuscleMacros, CONTROL_UNITS};
pub use frame::{mirror_plane, FrameMap};
pub use obj::{parse_obj, read_obj};
pub use tongue::{load_artisynth_tongue, ImportedFibre, ImportedTongue, ARTISYNTH_VOID_NODES};
