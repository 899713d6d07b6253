//! Vocal-tract acoustics (issue 7): tube model, formants, synthesis. Filled in by the acoustics work.
