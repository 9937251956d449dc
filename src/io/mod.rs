//! Low-level input and output, below the physics: atomic file writes (a temporary beside the
//! target, then a rename, so no half-written file is ever seen), CSV tables, output directories
//! (the lock, the own-files record and the rerun rule), capped reads of input files and the
//! plain-text number formatting the writers share. Nothing here knows a gear.

pub mod atomic;
pub mod csv;
pub mod outdir;
pub mod read;
pub mod text;

pub use atomic::{write_atomic, write_json_atomic, write_text_atomic};
