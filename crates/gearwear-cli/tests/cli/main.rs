//! The `gearwear` binary's tests, one module per topic, in one test binary (one link instead of
//! one per file; every test runs the binary built by cargo, `CARGO_BIN_EXE_gearwear`).
//!
//! One topic's tests: `cargo test --release -p gearwear-cli --test cli -- readme_commands::`.

mod ensemble_common;

mod cli_basins;
mod cli_dynamic_wear;
mod cli_physics;
mod contact;
mod duty_cycle;
mod ensemble_faults;
mod ensemble_gpu;
mod ensemble_memory;
mod gpu_stderr;
mod hostile_cli;
mod input_checks;
mod model_cli;
mod nondim;
mod output_safety;
mod profile;
mod readme_commands;
mod rerun_own_output;
mod response;
mod resume_kill;
mod runup;
mod runup_check;
mod runup_ramps;
mod shard_examples;
mod shard_merge;
mod simulate_cli;
mod slurm_pitfalls;
mod tribology;
mod wear_depth;
