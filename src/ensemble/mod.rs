//! Ensembles: sweeps and Monte Carlo samples of the gear dynamics, run in batches on any
//! backend, sharded over cluster job arrays, checkpointed and merged.
pub mod param;
pub mod rng;
pub mod sample;
pub mod shard;
pub mod spec;
pub mod sweep;
pub mod run_id;
pub mod wear_states;
pub mod checkpoint;
pub mod output;
pub mod runner;
pub mod merge;
