//! The ensemble runner: batches of trajectory ids → one [`EnsembleProblem`] each → a backend →
//! classification of every trajectory on the CPU (rayon) → rows streamed to a batch file, written
//! atomically and recorded in the manifest → the output files assembled from the batch files.
//! On a backend whose solve leaves the host idle (a hardware GPU) the host's work on one batch
//! runs beside the solve of the next ([`pipelines`]).
//!
//! Host memory is bounded by one batch in flight, two when pipelined (see
//! [`host_bytes_per_trajectory`]; the default batch size is halved then), plus
//! per-run aggregates that do not grow with the number of trajectories (counts, wear bins; a
//! regime map grows with the number of *grid cells*, 36 bytes each, capped): a run of 10^6
//! trajectories needs no more memory than a run of 10^4 with the same batch size.

use super::checkpoint::{prepare, DirMode, Manifest};
use super::output::{finalize, format_row, FinalInputs, Outcome, Summary, Timing};
use super::param::Param;
use super::run_id::{run_id, FORMAT};
use super::shard::Shard;
use super::spec::EnsembleSpec;
use super::wear_states::{WearModel, WearStates};
use crate::analysis::classify::ZeroOne;
use crate::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use crate::dynamics::{EnsembleProblem, IntegrationSettings, TrajectoryParams};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Classifies trajectory `i` of a solved batch (the CLI passes the same classifier `simulate`
/// uses). Must be callable from several threads.
pub type Classifier<'a> =
    &'a (dyn Fn(&EnsembleSolution, usize, &EnsembleProblem) -> Outcome + Sync);

/// Host memory budget for one batch in flight when `--batch-size` is not given.
pub const BATCH_MEMORY_BUDGET_BYTES: u64 = 512 << 20;
/// Largest default batch on the CPU path (finer checkpoints; throughput is flat above this).
pub const MAX_DEFAULT_BATCH_CPU: u64 = 8192;
/// Largest default batch on a GPU backend (it splits batches by its binding limits itself).
pub const MAX_DEFAULT_BATCH_GPU: u64 = 262_144;

/// Estimated host bytes per trajectory of a batch in flight: the solution's arrays (Poincaré
/// points, series, Lyapunov sum, final state, status), counted twice for a backend's readback
/// copy, plus the parameters (64 B), the classification and its CSV row (~256 B).
pub fn host_bytes_per_trajectory(s: &IntegrationSettings) -> u64 {
    let solution = (s.poincare_points as u64 * 2 + s.series_len() as u64 + 1 + 2) * 8 + 1;
    2 * solution + std::mem::size_of::<TrajectoryParams>() as u64 + 256
}

/// `MemAvailable` from `/proc/meminfo`, bytes.
fn mem_available_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let l = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    Some(l.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// The default batch size: what fits a quarter of the available memory (at most
/// [`BATCH_MEMORY_BUDGET_BYTES`]), capped per backend family (a pipelined run, see
/// [`pipelines`], takes half of it: it holds two batches).
pub fn default_batch_size(s: &IntegrationSettings, backend_family: &str) -> u64 {
    let budget = mem_available_bytes()
        .map(|m| m / 4)
        .unwrap_or(BATCH_MEMORY_BUDGET_BYTES)
        .min(BATCH_MEMORY_BUDGET_BYTES);
    let cap = if backend_family == "gpu" {
        MAX_DEFAULT_BATCH_GPU
    } else {
        MAX_DEFAULT_BATCH_CPU
    };
    (budget / host_bytes_per_trajectory(s)).clamp(1, cap)
}

/// Everything that decides the results, plus where they are computed.
pub struct Runner<'a> {
    /// The ensemble.
    pub spec: &'a EnsembleSpec,
    /// The resolved configuration as canonical JSON text (hashed into the run id).
    pub config: String,
    /// Where batches are integrated.
    pub backend: &'a dyn Backend,
    /// `cpu` or `gpu` (hashed into the run id: results of the two differ in the last digits).
    pub backend_family: String,
    /// Wear → stiffness.
    pub model: &'a dyn WearModel,
    /// Trajectory classifier.
    pub classify: Classifier<'a>,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output directory (also the checkpoint).
    pub out: PathBuf,
    /// Fresh, `--force` or `--resume`.
    pub mode: DirMode,
    /// Trajectories per batch (`None`: [`default_batch_size`]).
    pub batch_size: Option<u64>,
    /// This process's shard.
    pub shard: Shard,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Stop after this many batches of this session (for tests of resume; `None`: all).
    pub max_batches: Option<u64>,
}

/// The outcome of [`run`].
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The run id.
    pub run_id: String,
    /// The summary written (`None` when stopped early by `max_batches`).
    pub summary: Option<Summary>,
    /// Batches computed in this session.
    pub batches_computed: u64,
    /// Batches skipped because a previous session finished them.
    pub batches_skipped: u64,
    /// Notes for the user (batch size taken from the manifest, ...).
    pub notes: Vec<String>,
    /// What the user must see even with `--quiet`: finished batches that did not verify and
    /// were recomputed, and why.
    pub warnings: Vec<String>,
}

/// Build a batch's trajectory parameters.
fn batch_params(
    spec: &EnsembleSpec,
    wear: &WearStates,
    model: &dyn WearModel,
    ids: std::ops::Range<u64>,
) -> Result<(
    Vec<TrajectoryParams>,
    Vec<crate::config::param::ParamValues>,
)> {
    let v: Vec<(TrajectoryParams, crate::config::param::ParamValues)> = ids
        .into_par_iter()
        .map(
            |id| -> Result<(TrajectoryParams, crate::config::param::ParamValues)> {
                let v = spec.values(id)?;
                let g = |p: Param| v[p.index()];
                let idx =
                    wear.index_of(model, g(Param::WearCoefficient), g(Param::WearCycles), id)?;
                let load = if spec.varies(Param::TorqueNm) {
                    Param::Load.check(
                        &format!(
                            "load F_m = T / (r_b1 K_m l) of torque_nm = {}",
                            g(Param::TorqueNm)
                        ),
                        g(Param::TorqueNm) * spec.load_per_torque_nm,
                    )?
                } else {
                    g(Param::Load)
                };
                // A varied parameter the model carries sets its `model_params` entry: the
                // `i`-th name of the model's `SWEEPABLE` is `model_params[i]`.
                let mut model_params = spec.model_params();
                for (i, name) in spec.model().sweepable().iter().enumerate() {
                    if let Some(&p) = Param::MODEL_CARRIED.iter().find(|p| p.name() == *name) {
                        if spec.varies(p) {
                            model_params[i] = g(p);
                        }
                    }
                }
                Ok((
                    TrajectoryParams {
                        load,
                        damping: g(Param::Damping),
                        fh: g(Param::Fh),
                        omega: g(Param::Omega),
                        backlash: g(Param::Backlash),
                        x0: g(Param::X0),
                        v0: g(Param::V0),
                        stiffness_index: idx,
                        _pad: 0,
                        model_params,
                    },
                    v,
                ))
            },
        )
        .collect::<Result<_>>()?;
    Ok(v.into_iter().unzip())
}

/// Classify every trajectory of a solved batch; diverged ones need no classifier, and a
/// non-finite figure from the classifier becomes "not known" rather than a NaN in a file.
pub fn classify_batch(
    sol: &EnsembleSolution,
    problem: &EnsembleProblem,
    classify: Classifier,
) -> Vec<Outcome> {
    (0..sol.len)
        .into_par_iter()
        .map(|i| {
            if sol.status[i] == TrajectoryStatus::Diverged {
                return Outcome::diverged();
            }
            let mut o = classify(sol, i, problem);
            let fin = |x: Option<f64>| x.filter(|v| v.is_finite());
            o.lyapunov_per_period = fin(o.lyapunov_per_period);
            o.dominant_frequency_ratio = fin(o.dominant_frequency_ratio);
            o
        })
        .collect()
}

fn check_solution(sol: &EnsembleSolution, n: usize) -> Result<()> {
    if sol.len != n || sol.status.len() != n {
        return Err(Error::Inconsistent(format!(
            "backend returned {} trajectories for a batch of {n}",
            sol.len
        )));
    }
    Ok(())
}

/// The `manifest.json` of this run and shard before any batch.
fn fresh_manifest(
    r: &Runner,
    id: &str,
    shard: Shard,
    batch_size: u64,
    wear: &WearStates,
) -> Manifest {
    let total = r.spec.total();
    let range = shard.range(total);
    let n = range.end - range.start;
    Manifest {
        format: FORMAT.into(),
        run_id: id.into(),
        gearwear_version: env!("CARGO_PKG_VERSION").into(),
        shard,
        total_trajectories: total,
        first_id: range.start,
        end_id: range.end,
        batch_size,
        batches: n.div_ceil(batch_size),
        completed: BTreeMap::new(),
        complete: false,
        backends: vec![],
        spec: r.spec.clone(),
        config: r.config.clone(),
        backend_family: r.backend_family.clone(),
        wear_states: wear.info.clone(),
        merged_from: vec![],
        adapter: if r.backend_family == "gpu" {
            super::inputs::adapter_identity(r.backend)
        } else {
            String::new()
        },
        wall_time_s: 0.0,
        hosts: vec![],
    }
}

/// One session on an output directory: its lock, the manifest and what it says.
struct Session {
    id: String,
    wear: WearStates,
    m: Manifest,
    notes: Vec<String>,
    warnings: Vec<String>,
    /// Wall seconds of earlier sessions, and when this one started: the manifest's
    /// `wall_time_s` is brought up to date with every batch, so a killed session counts too.
    wall_before_s: f64,
    started: Instant,
    _lock: crate::io::outdir::OutputDir,
}

/// Check the inputs, lock and prepare the directory, and record this session's backend and
/// host in the manifest.
fn open_session(r: &Runner, o: &RunOptions, started: Instant) -> Result<Session> {
    let spec = r.spec;
    spec.validate()?;
    let id = run_id(&r.config, spec, &r.backend_family)?;
    let wear = WearStates::build(spec, r.model)?;
    let requested = match o.batch_size {
        Some(0) => return Err(Error::invalid("--batch-size", 0, ">= 1")),
        Some(b) => b,
        // A pipelined run holds two batches (one solving, one being written).
        None => {
            let in_flight = if pipelines(r.backend) { 2 } else { 1 };
            (default_batch_size(&spec.settings, &r.backend_family) / in_flight).max(1)
        }
    };
    let p = prepare(
        &o.out,
        o.mode,
        fresh_manifest(r, &id, o.shard, requested, &wear),
    )?;
    let (mut m, warnings, mut notes) = (p.manifest, p.notes, Vec::new());
    if m.batch_size != requested && o.batch_size.is_some() {
        notes.push(format!(
            "--resume: keeping the run's batch size {} (asked for {requested})",
            m.batch_size
        ));
    }
    let name = r.backend.name();
    if m.backends.last() != Some(&name) {
        m.backends.push(name);
    }
    if let Some(h) = crate::io::outdir::host_name() {
        if m.hosts.last() != Some(&h) {
            m.hosts.push(h);
        }
    }
    m.complete &= (m.completed.len() as u64) >= m.batches;
    m.save(&o.out)?;
    Ok(Session {
        id,
        wear,
        wall_before_s: m.wall_time_s,
        started,
        m,
        notes,
        warnings,
        _lock: p.dir,
    })
}

/// A progress bar over `total` trajectory-periods on stderr.
fn progress_bar(total: u64) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::with_draw_target(
        Some(total),
        indicatif::ProgressDrawTarget::stderr(),
    );
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% trajectory-periods, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

/// The Poincaré file of a 1-D sweep's batch: per trajectory its id and the x of its last
/// [`super::output::BIFURCATION_POINTS`] finite section points.
fn poincare_text(sol: &EnsembleSolution, outcomes: &[Outcome], first_id: u64) -> String {
    let kp = sol.poincare_points.min(super::output::BIFURCATION_POINTS);
    // One line per trajectory, formatted on all cores (a million numbers per batch at the
    // defaults: serial formatting was a third of the host work), joined in order.
    let lines: Vec<String> = outcomes
        .par_iter()
        .enumerate()
        .map(|(k, oc)| {
            let mut line = (first_id + k as u64).to_string();
            if oc.class != super::output::Class::Diverged {
                let pts: Vec<[f64; 2]> = sol.poincare_of(k).collect();
                for p in &pts[pts.len() - kp..] {
                    if p[0].is_finite() {
                        line.push(',');
                        crate::io::csv::push_num(&mut line, p[0]);
                    }
                }
            }
            line.push('\n');
            line
        })
        .collect();
    lines.concat()
}

/// Batch `b`'s problem, built from the run's template before its solve.
struct Prepared {
    b: u64,
    ids: std::ops::Range<u64>,
    values: Vec<crate::config::param::ParamValues>,
    problem: EnsembleProblem,
}

/// Build and check batch `b`'s problem.
fn prepare_batch(r: &Runner, s: &Session, template: &EnsembleProblem, b: u64) -> Result<Prepared> {
    let ids = s.m.batch_range(b);
    let (params, values) = batch_params(r.spec, &s.wear, r.model, ids.clone())?;
    let problem = EnsembleProblem {
        trajectories: params,
        ..template.clone()
    };
    problem.validate()?;
    Ok(Prepared {
        b,
        ids,
        values,
        problem,
    })
}

/// Classify and write a solved batch; its record (with `seconds` of compute) goes into the
/// manifest (saved).
fn finish_batch(
    r: &Runner,
    s: &mut Session,
    out: &Path,
    prep: Prepared,
    sol: EnsembleSolution,
    started: Instant,
) -> Result<()> {
    let spec = r.spec;
    let Prepared {
        b,
        ids,
        values,
        problem,
    } = prep;
    check_solution(&sol, problem.len())?;
    let outcomes = classify_batch(&sol, &problem, r.classify);
    let rows: String = values
        .par_iter()
        .zip(&outcomes)
        .enumerate()
        .map(|(k, (v, oc))| format_row(spec, ids.start + k as u64, v, oc))
        .collect::<Vec<String>>()
        .concat();
    crate::io::write_text_atomic(&Manifest::batch_rows_path(out, b), &rows)?;
    let poincare = (spec.sweeps.len() == 1).then(|| poincare_text(&sol, &outcomes, ids.start));
    if let Some(text) = &poincare {
        crate::io::write_text_atomic(&Manifest::batch_poincare_path(out, b), text)?;
    }
    let name = r.backend.name();
    if s.m.backends.last() != Some(&name) {
        // `auto` fell back from the GPU to the CPU during this batch.
        s.m.backends.push(name);
    }
    let rec = s.m.record(
        b,
        started.elapsed().as_secs_f64(),
        rows.as_bytes(),
        poincare.as_deref().map(str::as_bytes),
    );
    s.m.completed.insert(b, rec);
    s.m.wall_time_s = s.wall_before_s + s.started.elapsed().as_secs_f64();
    // Returning a batch's arrays to the system (tens of MB at the defaults: ~10 ms of page
    // unmapping) is left to a pool thread, off the path to the next batch or the final outputs,
    // which are mostly serial.
    rayon::spawn(move || drop(sol));
    s.m.save(out)
}

/// Whether the runner overlaps the host's work on batch `k` (classification, files) with the
/// backend's solve of batch `k + 1`: when the backend's solve leaves the host idle
/// ([`Backend::leaves_host_idle`]: a hardware GPU), not on the CPU backend or a software
/// adapter, whose solves occupy every core already (measured on lavapipe here: overlapping
/// made runs a few per cent slower). Two batches are then in host memory at once, so the
/// default batch size is half as large.
pub fn pipelines(backend: &dyn Backend) -> bool {
    backend.leaves_host_idle()
}

/// Run (or resume) this process's shard of the ensemble into `o.out`.
pub fn run(r: &Runner, o: &RunOptions) -> Result<RunReport> {
    run_with(r, o, &|_, _| Ok(()))
}

/// After each batch of [`run_with`]: called with the batches finished so far and the shard's
/// batch count; an error stops the run there (finished batches stay checkpointed, so the run
/// can be resumed) and is returned. The Python package checks for Ctrl-C and reports progress
/// here.
pub type OnBatch<'a> = &'a dyn Fn(u64, u64) -> Result<()>;

/// [`run`], calling `on_batch` after each batch computed.
pub fn run_with(r: &Runner, o: &RunOptions, on_batch: OnBatch) -> Result<RunReport> {
    let started = Instant::now();
    let spec = r.spec;
    let mut s = open_session(r, o, started)?;
    let todo: Vec<u64> = (0..s.m.batches)
        .filter(|b| !s.m.completed.contains_key(b))
        .collect();
    let skipped = s.m.batches - todo.len() as u64;
    let periods = spec.settings.periods as u64;
    let size = |m: &Manifest, b: u64| m.batch_range(b).end - m.batch_range(b).start;
    let todo_traj: u64 = todo.iter().map(|&b| size(&s.m, b)).sum();
    let bar = (o.progress && !todo.is_empty()).then(|| progress_bar(todo_traj * periods));
    let template = EnsembleProblem {
        model: spec.model(),
        settings: spec.settings.clone(),
        psi_rad: spec.psi_rad,
        tables: s.wear.tables.clone(),
        trajectories: Vec::new(),
        initial_states: None,
    };
    let todo: Vec<u64> = match o.max_batches {
        Some(mx) => todo.into_iter().take(mx as usize).collect(),
        None => todo,
    };
    let mut computed = 0u64;
    // Trajectory-periods of the batches solved before the one now solving (the progress
    // bar's base).
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
    let solved_periods = AtomicU64::new(0);
    let progress = |n: u64| {
        if let Some(bar) = &bar {
            bar.set_position(solved_periods.load(Relaxed) + n);
        }
    };
    let solved = |m: &Manifest, b: u64| {
        solved_periods.fetch_add(size(m, b) * periods, Relaxed);
        if let Some(bar) = &bar {
            bar.set_position(solved_periods.load(Relaxed));
        }
    };
    // Classify and write a solved batch, then tell `on_batch`. Its compute seconds run from its
    // start, or from the previous batch's end when that is later (a pipelined batch solves
    // while the one before it is written), to its own end, so that they add up to the run's
    // time.
    let mut last_end = Instant::now();
    let mut finish =
        |s: &mut Session, (prep, sol, start): (Prepared, EnsembleSolution, Instant)| {
            finish_batch(r, s, &o.out, prep, sol, start.max(last_end))?;
            last_end = Instant::now();
            computed += 1;
            on_batch(s.m.completed.len() as u64, s.m.batches)
        };
    let backend = r.backend;
    if pipelines(r.backend) && todo.len() > 1 {
        // Batch k's host work beside batch k + 1's solve.
        let mut in_flight: Option<(Prepared, EnsembleSolution, Instant)> = None;
        for &b in &todo {
            let start = Instant::now();
            let prep = match prepare_batch(r, &s, &template, b) {
                Ok(p) => p,
                Err(e) => {
                    // The batch solved before this bad one is still written and recorded.
                    if let Some(previous) = in_flight.take() {
                        finish(&mut s, previous)?;
                    }
                    return Err(e);
                }
            };
            let (sol, previous) = std::thread::scope(|sc| {
                let solving = sc.spawn(|| backend.solve(&prep.problem, &progress));
                let previous = in_flight.take().map(|p| finish(&mut s, p));
                let sol = solving.join().unwrap_or_else(|_| {
                    Err(Error::Inconsistent("the backend's solve panicked".into()))
                });
                (sol, previous)
            });
            // The earlier batch's outcome first: it is recorded even when this solve failed.
            previous.transpose()?;
            let sol = sol?;
            solved(&s.m, b);
            in_flight = Some((prep, sol, start));
        }
        if let Some(previous) = in_flight {
            finish(&mut s, previous)?;
        }
    } else {
        for &b in &todo {
            let start = Instant::now();
            let prep = prepare_batch(r, &s, &template, b)?;
            let sol = backend.solve(&prep.problem, &progress)?;
            solved(&s.m, b);
            finish(&mut s, (prep, sol, start))?;
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    s.m.wall_time_s = s.wall_before_s + started.elapsed().as_secs_f64();
    let report = |summary| RunReport {
        run_id: s.id.clone(),
        summary,
        batches_computed: computed,
        batches_skipped: skipped,
        notes: s.notes.clone(),
        warnings: s.warnings.clone(),
    };
    if (s.m.completed.len() as u64) < s.m.batches {
        s.m.save(&o.out)?;
        return Ok(report(None));
    }
    let timing = shard_timing(&s.m, spec, started.elapsed().as_secs_f64());
    let summary = finalize(&o.out, &final_inputs(&s.m, &o.out, timing))?;
    s.m.complete = true;
    s.m.save(&o.out)?;
    Ok(report(Some(summary)))
}

/// The `timing` object of a shard's (or a whole run's) summary.
fn shard_timing(m: &Manifest, spec: &EnsembleSpec, wall_s: f64) -> Timing {
    let n_traj = m.end_id - m.first_id;
    let compute = m.compute_seconds();
    let steps = n_traj * spec.steps_per_trajectory();
    Timing {
        wall_time_s: wall_s,
        compute_time_s: compute,
        trajectory_steps: steps,
        trajectory_steps_per_s: if compute > 0.0 {
            steps as f64 / compute
        } else {
            0.0
        },
        backends: m.backends.clone(),
        batch_size: m.batch_size,
        host_bytes_per_trajectory_in_batch: host_bytes_per_trajectory(&spec.settings),
        peak_rss_bytes: super::output::peak_rss_bytes(),
        hosts: m.hosts.clone(),
        shards: vec![],
    }
}

/// The batch files of a finished shard directory, in id order.
pub fn batch_files(m: &Manifest, dir: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let rows = (0..m.batches)
        .map(|b| Manifest::batch_rows_path(dir, b))
        .collect();
    let poincare = if m.spec.sweeps.len() == 1 {
        (0..m.batches)
            .map(|b| Manifest::batch_poincare_path(dir, b))
            .collect()
    } else {
        vec![]
    };
    (rows, poincare)
}

fn final_inputs<'a>(m: &'a Manifest, dir: &Path, timing: Timing) -> FinalInputs<'a> {
    let (rows, poincare) = batch_files(m, dir);
    FinalInputs {
        spec: &m.spec,
        run_id: &m.run_id,
        wear: &m.wear_states,
        backend_family: &m.backend_family,
        shard: (!m.shard.is_whole()).then_some(m.shard),
        rows,
        poincare,
        timing,
    }
}

/// The ensemble's view of the analysis classifier's verdict (the same [`crate::analysis::Regime`] vocabulary;
/// a period only for periodic trajectories).
pub fn outcome_of(c: &crate::analysis::Classification) -> Outcome {
    use crate::analysis::Regime;
    Outcome {
        class: c.regime,
        period: if c.regime == Regime::Periodic {
            c.period
        } else {
            None
        },
        lyapunov_per_period: c.lyapunov_per_period,
        dominant_frequency_ratio: c.dominant_frequency_ratio,
    }
}

/// The classifier `simulate` uses ([`crate::analysis::classify()`]), as an ensemble classifier:
/// the same class, period, exponent and dominant frequency, with the 0-1 test run only where
/// it can change the class ([`ZeroOne::WhenNeeded`]; the ensemble reports no `K`) and no
/// reason written ([`crate::analysis::verdict`]).
pub fn analysis_classifier(sol: &EnsembleSolution, i: usize, problem: &EnsembleProblem) -> Outcome {
    let v = crate::analysis::verdict(sol, i, problem, ZeroOne::WhenNeeded);
    Outcome {
        class: v.regime,
        period: v.period,
        lyapunov_per_period: v.lyapunov.map(|l| l.per_period),
        dominant_frequency_ratio: v.dominant_frequency_ratio,
    }
}
