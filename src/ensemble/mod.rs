//! Ensembles: sweeps and Monte Carlo samples of the gear dynamics, run in batches on any
//! backend, sharded over cluster job arrays, checkpointed and merged.
pub mod checkpoint;
pub mod inputs;
pub mod merge;
pub mod options;
pub mod output;
/// The parameter table (it lives with the configuration, which reads it too).
pub use crate::config::param;
pub mod rng;
pub mod run_id;
pub mod runner;
pub mod sample;
pub mod shard;
pub mod spec;
pub mod sweep;
pub mod wear_states;
