//! Ensembles: sweeps and Monte Carlo samples of the gear dynamics, run in batches on any
//! backend, sharded over cluster job arrays, checkpointed and merged.
pub mod param;
pub mod rng;
pub mod sample;
pub mod shard;
pub mod spec;
pub mod sweep;
