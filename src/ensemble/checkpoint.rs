//! Checkpoints: the output directory of a run is its checkpoint. `manifest.json` says which run
//! and shard the directory holds and which batches are finished; each finished batch is a file in
//! `batches/` written atomically (temp file, fsync, rename) *before* the manifest that lists it.
//! A kill at any moment leaves either the old or the new manifest, and every batch it lists is
//! complete; a batch written but not yet listed is simply recomputed. `--resume` continues from
//! the manifest; nothing in the directory is ever half-written or ambiguous.

use super::run_id::FORMAT;
use super::shard::Shard;
use super::spec::EnsembleSpec;
use super::wear_states::WearStatesInfo;
use crate::error::{Error, Result};
use crate::report::write_json_atomic;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The manifest file name.
pub const MANIFEST: &str = "manifest.json";
/// The batch directory.
pub const BATCHES: &str = "batches";

/// Names gearwear writes in an output directory; `--force` removes these and only these.
pub const OWNED: &[&str] = &[
    MANIFEST,
    BATCHES,
    "trajectories.csv",
    "summary.json",
    "bifurcation.csv",
    "bifurcation.svg",
    "regime_map.svg",
    "wear_bins.csv",
    "non_periodic_vs_wear.svg",
];

/// A finished batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchRecord {
    /// Seconds the backend and the classifier took for it.
    pub seconds: f64,
}

/// What `manifest.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format tag.
    pub format: String,
    /// The run id ([`super::run_id`]).
    pub run_id: String,
    /// gearwear version that wrote it.
    pub gearwear_version: String,
    /// This directory's shard.
    pub shard: Shard,
    /// Trajectories of the whole run.
    pub total_trajectories: u64,
    /// First id of this shard.
    pub first_id: u64,
    /// One past the last id of this shard.
    pub end_id: u64,
    /// Trajectories per batch (the last batch may be shorter).
    pub batch_size: u64,
    /// Number of batches of this shard.
    pub batches: u64,
    /// Finished batches by index.
    pub completed: BTreeMap<u64, BatchRecord>,
    /// Whether every output file has been written.
    pub complete: bool,
    /// Backend that computed the batches (`Backend::name`), per session, in order.
    pub backends: Vec<String>,
    /// The ensemble.
    pub spec: EnsembleSpec,
    /// The configuration as resolved, canonical JSON text (hashed into the run id).
    pub config: String,
    /// Precision-independent description of the backend family (`cpu`, `gpu`).
    pub backend_family: String,
    /// Wear states of the run.
    pub wear_states: WearStatesInfo,
    /// For a directory written by `gearwear merge`: the shard directories merged into it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<String>,
}

impl Manifest {
    /// Ids of batch `b`.
    pub fn batch_range(&self, b: u64) -> Range<u64> {
        let s = self.first_id + b * self.batch_size;
        s..(s + self.batch_size).min(self.end_id)
    }

    /// Path of batch `b`'s rows file.
    pub fn batch_rows_path(dir: &Path, b: u64) -> PathBuf {
        dir.join(BATCHES).join(format!("b{b:08}.csv"))
    }

    /// Path of batch `b`'s Poincaré file (1-D sweeps only).
    pub fn batch_poincare_path(dir: &Path, b: u64) -> PathBuf {
        dir.join(BATCHES).join(format!("b{b:08}.poincare.csv"))
    }

    /// Read a manifest from a directory.
    pub fn load(dir: &Path) -> Result<Manifest> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: path.clone(),
            message: e.to_string(),
        })?;
        if m.format != FORMAT {
            return Err(Error::Inconsistent(format!(
                "{} has format `{}`, this gearwear reads `{FORMAT}`",
                path.display(),
                m.format
            )));
        }
        Ok(m)
    }

    /// Write atomically into `dir`.
    pub fn save(&self, dir: &Path) -> Result<()> {
        write_json_atomic(&dir.join(MANIFEST), self)
    }

    /// Whether batch `b`'s files exist and hold one complete row per trajectory.
    pub fn batch_intact(&self, dir: &Path, b: u64) -> bool {
        let r = self.batch_range(b);
        let n = (r.end - r.start) as usize;
        let rows_ok = |p: PathBuf| {
            std::fs::read_to_string(p)
                .map(|t| (t.ends_with('\n') && t.lines().count() == n) || (n == 0 && t.is_empty()))
                .unwrap_or(false)
        };
        rows_ok(Self::batch_rows_path(dir, b))
            && (self.spec.sweeps.len() != 1 || rows_ok(Self::batch_poincare_path(dir, b)))
    }

    /// Seconds of compute over finished batches.
    pub fn compute_seconds(&self) -> f64 {
        self.completed.values().fold(0.0, |a, r| a + r.seconds)
    }
}

/// How an existing output directory is treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirMode {
    /// Must be missing or empty (or hold only an unstarted gearwear run).
    Fresh,
    /// Remove gearwear's own files first (others are left alone).
    Force,
    /// Continue the run the directory holds (a missing or empty directory starts fresh).
    Resume,
}

fn entries(dir: &Path) -> Result<Vec<String>> {
    match std::fs::read_dir(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(vec![]),
        Err(e) => Err(Error::io(dir, e)),
        Ok(rd) => {
            let mut v = Vec::new();
            for e in rd {
                let e = e.map_err(|e| Error::io(dir, e))?;
                v.push(e.file_name().to_string_lossy().into_owned());
            }
            v.sort();
            Ok(v)
        }
    }
}

fn is_temp(name: &str) -> bool {
    name.starts_with(".tmp")
}

/// Remove gearwear's files (and leftover temp files) from `dir`.
pub fn remove_owned(dir: &Path) -> Result<()> {
    for name in entries(dir)? {
        if OWNED.contains(&name.as_str()) || is_temp(&name) {
            let p = dir.join(&name);
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            r.map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// Remove temp files a killed run left behind in `dir` and `dir/batches`.
pub fn remove_temp_files(dir: &Path) -> Result<()> {
    for d in [dir.to_path_buf(), dir.join(BATCHES)] {
        for name in entries(&d)? {
            if is_temp(&name) {
                let p = d.join(&name);
                std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            }
        }
    }
    Ok(())
}

/// Make `dir` ready for a run whose manifest would be `fresh`; returns the manifest to continue
/// from (the existing one when resuming, else `fresh`, already saved).
pub fn prepare(dir: &Path, mode: DirMode, fresh: Manifest) -> Result<Manifest> {
    let names = entries(dir)?;
    let foreign: Vec<&String> = names
        .iter()
        .filter(|n| !OWNED.contains(&n.as_str()) && !is_temp(n))
        .collect();
    let has_manifest = names.iter().any(|n| n == MANIFEST);
    match mode {
        DirMode::Force => remove_owned(dir)?,
        DirMode::Resume if has_manifest => {
            let old = Manifest::load(dir)?;
            if !old.merged_from.is_empty() {
                return Err(Error::Inconsistent(format!(
                    "--resume: {} holds a merged result, not a run to continue",
                    dir.display()
                )));
            }
            if old.run_id != fresh.run_id {
                return Err(Error::Inconsistent(format!(
                    "--resume: {} holds run {} but these inputs make run {}; \
                     the config, flags, seed or gearwear version differ (use another --out, \
                     or --force to replace it)",
                    dir.display(),
                    old.run_id,
                    fresh.run_id
                )));
            }
            if old.shard != fresh.shard {
                return Err(Error::Inconsistent(format!(
                    "--resume: {} holds shard {} of run {}, not shard {}",
                    dir.display(),
                    old.shard,
                    old.run_id,
                    fresh.shard
                )));
            }
            remove_temp_files(dir)?;
            let mut m = old;
            // A listed batch whose file is missing or does not hold one row per trajectory
            // (removed or damaged by hand; gearwear never leaves one so) is recomputed.
            let intact: Vec<u64> = m
                .completed
                .keys()
                .copied()
                .filter(|&b| m.batch_intact(dir, b))
                .collect();
            m.completed.retain(|b, _| intact.contains(b));
            return Ok(m);
        }
        DirMode::Resume | DirMode::Fresh => {
            if has_manifest {
                // Fresh mode (Resume with a manifest returned above).
                let what = match Manifest::load(dir) {
                    Ok(m) => format!(
                        "run {} shard {} ({} of {} batches finished{})",
                        m.run_id,
                        m.shard,
                        m.completed.len(),
                        m.batches,
                        if m.complete { ", complete" } else { "" }
                    ),
                    Err(e) => format!("an unreadable manifest ({e})"),
                };
                return Err(Error::invalid(
                    "--out",
                    dir.display(),
                    format!(
                        "a new or empty directory; it holds {what}: pass --resume to continue \
                         it or --force to replace it"
                    ),
                ));
            }
            if !foreign.is_empty() {
                let shown: Vec<&str> = foreign.iter().take(5).map(|s| s.as_str()).collect();
                return Err(Error::invalid(
                    "--out",
                    dir.display(),
                    format!(
                        "a new or empty directory, or one holding a gearwear run; this one holds \
                         other files ({}{}); pass --force to write gearwear's files beside them",
                        shown.join(", "),
                        if foreign.len() > 5 { ", ..." } else { "" }
                    ),
                ));
            }
            remove_owned(dir)?;
        }
    }
    std::fs::create_dir_all(dir.join(BATCHES)).map_err(|e| Error::io(dir.join(BATCHES), e))?;
    fresh.save(dir)?;
    Ok(fresh)
}
