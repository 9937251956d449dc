//! `gearwear merge DIR... --out DIR`: combine the output directories of the shards of one run
//! into the result a single machine would have written: the same `trajectories.csv` (rows sorted
//! by id), `bifurcation.csv`, `wear_bins.csv`, plots, and `summary.json` identical except for
//! its `timing` object.
//!
//! Refused, with a message naming the directories: shards of different runs (run ids differ),
//! shard counts that disagree, a shard given twice, a missing shard, an unfinished shard, and a
//! batch file that does not verify against its shard's manifest (its SHA-256, run id and id
//! range), named. Because merge checks completeness itself, a merge job may run after its array
//! with SLURM's `afterany` (which, unlike `afterok`, is still satisfied after a task was
//! cancelled or failed and then requeued): an incomplete set is refused with the shards to rerun.

use super::checkpoint::{prepare, DirMode, Manifest};
use super::output::{finalize, FinalInputs, ShardTiming, Summary, Timing};
use super::runner::{batch_files, host_bytes_per_trajectory};
use super::shard::Shard;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Merge the shard directories `dirs` into `out`.
pub fn merge(dirs: &[PathBuf], out: &Path, mode: DirMode) -> Result<Summary> {
    let started = Instant::now();
    if dirs.is_empty() {
        return Err(Error::invalid(
            "merge DIR...",
            "(none)",
            "at least one shard directory",
        ));
    }
    let mut shards: Vec<(Manifest, PathBuf)> = Vec::new();
    for d in dirs {
        let m = Manifest::load(d).map_err(|e| match e {
            Error::Io { .. } => Error::Inconsistent(format!(
                "{} is not a gearwear ensemble output (no readable manifest.json): {e}",
                d.display()
            )),
            e => e,
        })?;
        if !m.merged_from.is_empty() {
            return Err(Error::Inconsistent(format!(
                "{} is itself a merged result; give the shard directories",
                d.display()
            )));
        }
        shards.push((m, d.clone()));
    }
    let (first, first_dir) = (&shards[0].0, &shards[0].1);
    for (m, d) in &shards[1..] {
        if m.run_id != first.run_id {
            return Err(Error::Inconsistent(format!(
                "{} holds run {} but {} holds run {}: shards of different runs \
                 (the config, flags, seed or gearwear version differ)",
                d.display(),
                m.run_id,
                first_dir.display(),
                first.run_id
            )));
        }
        if m.shard.count != first.shard.count {
            return Err(Error::Inconsistent(format!(
                "{} is shard {} but {} is shard {}: the shard counts differ",
                d.display(),
                m.shard,
                first_dir.display(),
                first.shard
            )));
        }
    }
    let listed: Vec<_> = shards.iter().map(|(m, d)| (m.shard, d.as_path())).collect();
    let by_index = super::shard::check_complete(&listed, &format!(" of run {}", first.run_id))?;
    for (m, d) in &shards {
        m.check_self(&d.join(super::checkpoint::MANIFEST))?;
        if !m.complete || (m.completed.len() as u64) < m.batches {
            return Err(Error::Inconsistent(format!(
                "shard {} in {} is unfinished ({} of {} batches); rerun it with --resume",
                m.shard,
                d.display(),
                m.completed.len(),
                m.batches
            )));
        }
        for b in 0..m.batches {
            if let Some(why) = m.batch_problem(d, b) {
                return Err(Error::Inconsistent(format!(
                    "{why}; shard {} in {} cannot be merged: rerun it with --resume to \
                     recompute that batch",
                    m.shard,
                    d.display()
                )));
            }
        }
        let expect = m.shard.range(m.total_trajectories);
        if (m.first_id, m.end_id) != (expect.start, expect.end) {
            return Err(Error::Inconsistent(format!(
                "{}: ids {}..{} do not match shard {} ({}..{})",
                d.display(),
                m.first_id,
                m.end_id,
                m.shard,
                expect.start,
                expect.end
            )));
        }
    }
    for d in dirs {
        if same_dir(d, out) {
            return Err(Error::invalid(
                "--out",
                out.display(),
                "a directory other than the shard directories",
            ));
        }
    }
    let order: Vec<&(Manifest, PathBuf)> = by_index.iter().map(|&k| &shards[k]).collect();
    let (mut rows, mut poincare) = (Vec::new(), Vec::new());
    let mut shard_timing = Vec::new();
    let mut backends: Vec<String> = Vec::new();
    let mut compute = 0.0;
    let mut wall = 0.0;
    let mut hosts: Vec<String> = Vec::new();
    for (m, d) in &order {
        let (r, p) = batch_files(m, d);
        rows.extend(r);
        poincare.extend(p);
        let c = m.compute_seconds();
        compute += c;
        wall += m.wall_time_s;
        for b in &m.backends {
            if !backends.contains(b) {
                backends.push(b.clone());
            }
        }
        hosts.extend(m.hosts.iter().cloned());
        shard_timing.push(ShardTiming {
            index: m.shard.index,
            dir: d.display().to_string(),
            wall_time_s: m.wall_time_s,
            compute_time_s: c,
            backends: m.backends.clone(),
            hosts: m.hosts.clone(),
        });
    }
    // The merged directory is the whole run as one shard, already complete.
    let mut merged = first.clone();
    merged.shard = Shard::WHOLE;
    merged.first_id = 0;
    merged.end_id = first.total_trajectories;
    merged.batches = 0;
    merged.completed.clear();
    merged.backends = backends.clone();
    merged.complete = false;
    merged.merged_from = order.iter().map(|(_, d)| d.display().to_string()).collect();
    merged.hosts = hosts.clone();
    let prepared = prepare(out, mode, merged)?;
    let merged = prepared.manifest;
    let steps = merged.total_trajectories * merged.spec.steps_per_trajectory();
    let timing = Timing {
        wall_time_s: wall + started.elapsed().as_secs_f64(),
        compute_time_s: compute,
        trajectory_steps: steps,
        trajectory_steps_per_s: if compute > 0.0 {
            steps as f64 / compute
        } else {
            0.0
        },
        backends,
        batch_size: first.batch_size,
        host_bytes_per_trajectory_in_batch: host_bytes_per_trajectory(&merged.spec.settings),
        peak_rss_bytes: super::output::peak_rss_bytes(),
        hosts,
        shards: shard_timing,
    };
    let summary = finalize(
        out,
        &FinalInputs {
            spec: &merged.spec,
            run_id: &merged.run_id,
            wear: &merged.wear_states,
            backend_family: &merged.backend_family,
            shard: None,
            rows,
            poincare,
            timing,
        },
    )?;
    let mut done = merged;
    done.complete = true;
    done.save(out)?;
    Ok(summary)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
