//! The terminal dashboard: keys, scripts, rendering and its controllers.
//! One test binary; each module is one former test file (see docs/verification.md).
mod tui_controllers;
mod tui_formants;
mod tui_keys_script;
mod tui_render;
mod tui_speak;
