//! The core library's integration tests, one module per topic, in one test binary: each binary
//! links the library (wgpu, the plots) once, so one binary instead of one per file saves minutes
//! of every CI run on two cores. Tests that need a process of their own stay beside this
//! directory: `tests/gpu_no_adapter.rs` (sets `WGPU_BACKEND` for the whole process) and
//! `tests/gpu_quiet_loader.rs` (runs its own binary as a child and reads its stderr).
//!
//! One topic's tests: `cargo test --release --test suite -- summary::`.

mod ensemble_common;
mod gpu_support;

mod adaptive_scenarios;
mod adaptive_wear;
mod analysis;
mod basins;
mod basins_gpu;
mod classify;
mod config;
mod contact;
mod cpu_backend;
mod duty_cycle;
mod duty_cycle_dynamic;
mod duty_transitions;
mod duty_uniform;
mod dynamic_wear;
mod dynamic_wear_gpu;
mod dynamic_wear_scenarios;
mod dynamic_wear_shards;
mod ensemble_determinism;
mod ensemble_wear;
mod fourier;
mod friction;
mod fuzz_config;
mod fuzz_grammars;
mod geometry;
mod gpu_agreement;
mod gpu_robustness;
mod gpu_select;
mod gpu_study;
mod hostile_inputs;
mod hostile_scenarios;
mod keyword_spelling;
mod lubricated_scenarios;
mod lubrication;
mod mdof;
mod model_interface;
mod nondim;
mod pairwise;
mod planar;
mod plot_layout;
mod profile;
mod report;
mod reproduce;
mod response;
mod response_text;
mod rk4;
mod runup;
mod runup_convergence;
mod spectrum_scenarios;
mod stiffness;
mod stiffness_validity;
mod summary;
mod wear;
mod wear_adaptive_history;
mod wear_depth;
