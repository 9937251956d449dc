//! The integrity of a scenario run's files ([`super`]) and the output-directory
//! rule for them.
//!
//! **Seals.** Every block file's SHA-256 is recorded in `checkpoint.json` when the block is
//! counted (`block_sha256`), and the checkpoint carries the SHA-256 of its own content
//! (`sha256`: of its JSON without that field, as gearwear serialises it). A resume and a merge
//! check both before using anything ([`verify`]): a block file of another run (another
//! `--seed`), an edited number in a block file or in the checkpoint (depths, wear
//! coefficients) is refused with the file named, as the ensemble's batches are.
//!
//! **The directory** ([`claim`]): the rule of [`crate::io::outdir`] with the scenario
//! run's own files (`checkpoint.json`, `trajectories.csv`, `summary.json`, `blocks/bNNNNN.json`)
//! recognised by the checkpoint's format tag: a finished run is replaced on a rerun, an
//! unfinished one needs `--resume` (or `--force`), and any other file is foreign.

use super::{EnsembleState, BLOCKS, CHECKPOINT, CHECKPOINT_FORMAT, FILES};
use crate::ensemble::checkpoint::sha256_hex;
use crate::error::{Error, Result};
use crate::io::outdir::{Earlier, OutputDir, Rerun};
use std::path::Path;

/// Format tag of an adaptive scenario run's checkpoint ([`super::adaptive`]).
/// `-2`: a scenario may carry its sampled lubrication and speed (as the uniform format's
/// `-4`).
pub const ADAPTIVE_FORMAT: &str = "gearwear-dynamic-wear-adaptive-checkpoint-2";

/// The seal of a state: the SHA-256 (hex) of its compact JSON without the `sha256` field.
pub fn seal(st: &EnsembleState) -> Result<String> {
    let mut v = serde_json::to_value(st).map_err(|e| Error::Numerical(e.to_string()))?;
    if let Some(o) = v.as_object_mut() {
        o.remove("sha256");
    }
    let bytes = serde_json::to_vec(&v).map_err(|e| Error::Numerical(e.to_string()))?;
    Ok(sha256_hex(&bytes))
}

/// Check the state read from `dir` against its seal and its block files against the
/// SHA-256s it records; the error names the file that does not verify and what to do.
pub fn verify(dir: &Path, st: &EnsembleState) -> Result<()> {
    let sealed = !st.sha256.is_empty() && seal(st)? == st.sha256;
    verify_parts(dir, sealed, &st.block_sha256, st.blocks_done)
}

/// [`verify`] for any sealed state: `sealed` whether its content matches its seal,
/// `block_sha256` the SHA-256s of its `done` block (or round) files.
pub fn verify_parts(dir: &Path, sealed: bool, block_sha256: &[String], done: usize) -> Result<()> {
    let ck = dir.join(CHECKPOINT);
    if !sealed {
        return Err(Error::Inconsistent(format!(
            "{}: its content does not match its SHA-256 seal (the file was edited or damaged); \
             this run cannot be continued or merged: rerun it with --force",
            ck.display()
        )));
    }
    if block_sha256.len() != done {
        return Err(Error::Inconsistent(format!(
            "{}: it records {} block SHA-256s for {} finished blocks; rerun it with --force",
            ck.display(),
            block_sha256.len(),
            done
        )));
    }
    for (b, want) in block_sha256.iter().enumerate() {
        let p = dir.join(BLOCKS).join(format!("b{b:05}.json"));
        let got = std::fs::read(&p).map(|bytes| sha256_hex(&bytes));
        if got.as_ref().ok() != Some(want) {
            return Err(Error::Inconsistent(format!(
                "{} does not match the SHA-256 that {} records for block {b} (edited, or taken \
                 from another run: another --seed, shard or configuration); this run cannot be \
                 continued or merged: rerun it with --force",
                p.display(),
                ck.display()
            )));
        }
    }
    Ok(())
}

/// What `dir` holds of a scenario run, by its checkpoint's format tag.
pub fn earlier(dir: &Path) -> Earlier {
    #[derive(serde::Deserialize)]
    struct Spec {
        blocks: usize,
    }
    #[derive(serde::Deserialize)]
    struct Head {
        format: String,
        spec: Spec,
        blocks_done: usize,
    }
    #[derive(serde::Deserialize)]
    struct AdaptiveHead {
        format: String,
        scenarios_done: usize,
        scenarios_total: usize,
    }
    let bytes = std::fs::read(dir.join(CHECKPOINT)).ok();
    if let Some(h) = bytes
        .as_ref()
        .and_then(|b| serde_json::from_slice::<AdaptiveHead>(b).ok())
        .filter(|h| h.format == ADAPTIVE_FORMAT)
    {
        return if h.scenarios_done >= h.scenarios_total {
            Earlier::Finished
        } else {
            Earlier::Unfinished {
                done: h.scenarios_done as u64,
                total: h.scenarios_total as u64,
                unit: "scenarios",
            }
        };
    }
    let head = bytes
        .and_then(|b| serde_json::from_slice::<Head>(&b).ok())
        .filter(|h| h.format == CHECKPOINT_FORMAT);
    match head {
        None => Earlier::Nothing,
        Some(h) if h.blocks_done > h.spec.blocks => Earlier::Finished,
        Some(h) => Earlier::Unfinished {
            done: h.blocks_done as u64,
            total: h.spec.blocks as u64 + 1,
            unit: "blocks",
        },
    }
}

/// Whether an entry of a scenario directory (as [`crate::io::outdir::listing`] names it)
/// is one the run writes.
pub fn owned(name: &str) -> bool {
    FILES.contains(&name)
        || name == super::TRANSITIONS_CSV
        || name == "blocks/"
        || name.strip_prefix("blocks/").is_some_and(|n| {
            // A kill during an atomic write leaves its temporary beside the block files.
            super::is_block_file(n) || crate::io::outdir::is_temp(n)
        })
}

/// Claim `dir` (`--out`) for a scenario run (`resume`, `force`: its flags) or a merge
/// (`resumable` false): see the module documentation.
pub fn claim(dir: &Path, force: bool, resume: bool, resumable: bool) -> Result<OutputDir> {
    let rerun = match (force, resume) {
        (true, _) => Rerun::Force,
        (false, true) => Rerun::Resume,
        (false, false) => Rerun::Plain,
    };
    OutputDir::claim_rerun(dir, "--out", rerun, resumable, &earlier, &owned)
}
