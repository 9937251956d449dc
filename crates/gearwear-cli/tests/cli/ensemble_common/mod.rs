//! Helpers shared by the ensemble CLI tests: run the real binary; the directory helpers are the
//! core crate's (tests/suite/ensemble_common), included here.
#![allow(dead_code)]

use std::process::{Command, Output};

#[path = "../../../../../tests/suite/ensemble_common/mod.rs"]
mod dirs;
pub use dirs::*;

/// The `gearwear` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gearwear"))
}

/// Run `gearwear` with `args` (and extra environment), panicking with its stderr on failure.
pub fn run_ok(args: &[&str], env: &[(&str, &str)]) -> Output {
    let out = run(args, env);
    assert!(
        out.status.success(),
        "gearwear {} failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run `gearwear` with `args`, returning whatever happened. Scheduler variables of the
/// environment the tests run in are cleared so that they cannot pick a shard.
pub fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = bin();
    c.args(args);
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(k);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("spawn gearwear")
}
