//! The run id: a hash of everything that decides an ensemble's results — the full configuration,
//! the ensemble description (fixed values, sweeps, samples, seed, settings, stiffness content),
//! the precision and backend family, and the gearwear version. Shards of one run share it;
//! `gearwear merge` and `--resume` refuse directories whose id differs.
//!
//! Not part of it: the batch size, the shard split, the output path, the adapter name and the
//! stiffness file's path — none of them changes a result on the CPU path.

use super::spec::EnsembleSpec;
use crate::dynamics::Precision;
use crate::error::{Error, Result};
use serde::Serialize;
use sha2::{Digest, Sha256};

/// Format tag hashed into every run id, bumped when the output format changes.
pub const FORMAT: &str = crate::version::ENSEMBLE_FORMAT;

#[derive(Serialize)]
struct Identity<'a> {
    format: &'a str,
    gearwear_version: &'a str,
    config: &'a str,
    spec: &'a EnsembleSpec,
    precision: Precision,
    backend_family: &'a str,
}

/// The run id: the first 20 hex digits (80 bits) of SHA-256 over the canonical JSON of the inputs.
pub fn run_id(config: &str, spec: &EnsembleSpec, backend_family: &str) -> Result<String> {
    let identity = Identity {
        format: FORMAT,
        gearwear_version: env!("CARGO_PKG_VERSION"),
        config,
        spec,
        precision: spec.settings.precision,
        backend_family,
    };
    let bytes = serde_json::to_vec(&identity)
        .map_err(|e| Error::Numerical(format!("run id: cannot serialise the inputs: {e}")))?;
    let digest = Sha256::digest(&bytes);
    Ok(digest.iter().take(10).map(|b| format!("{b:02x}")).collect())
}
