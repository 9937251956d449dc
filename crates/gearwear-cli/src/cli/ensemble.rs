//! `gearwear ensemble`: sweeps and Monte Carlo ensembles of the gear dynamics, on the CPU or a
//! GPU, sharded over SLURM / Kubernetes arrays, checkpointed and resumable. See docs/cluster.md.

use anyhow::Context;
use gearwear::backend::select::BackendKind;
use gearwear::dynamics::Precision;
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::options::EnsembleOptions;
use gearwear::ensemble::runner::{self, RunOptions};
use gearwear::ensemble::shard::{detect_from_env, ShardOrigin};
use gearwear::simulation::inputs::flag_name;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Where the ensemble runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// The CPU path (rayon, blocked RK4).
    Cpu,
    /// A GPU through wgpu; an error when none works.
    Gpu,
    /// A hardware GPU when there is one, else the faster CPU path (with a warning).
    Auto,
}

/// Flags of `gearwear ensemble`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Grid axis `NAME=LO:HI:N` (repeatable; the grid is the cartesian product, the first
    /// --sweep varying slowest). NAME: load, wear_cycles, wear_coefficient, omega, damping,
    /// backlash, fh, x0, v0.
    #[arg(long, value_name = "NAME=LO:HI:N")]
    pub sweep: Vec<String>,
    /// Monte Carlo distribution `NAME=lognormal:MEDIAN:SIGMA`, `NAME=normal:MEAN:SD` or
    /// `NAME=uniform:LO:HI` (repeatable).
    #[arg(long, value_name = "NAME=DIST:A:B")]
    pub sample: Vec<String>,
    /// Monte Carlo draws per grid point (the whole ensemble when there is no --sweep).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub trajectories: Option<u64>,
    /// Seed of the counter-based generator: trajectory id's draws depend on (seed, id) only.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub seed: u64,
    /// Mean load F_m (fixed for every trajectory).
    #[arg(long, allow_hyphen_values = true)]
    pub load: Option<f64>,
    /// Damping ratio xi.
    #[arg(long, allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Excitation amplitude factor f_h.
    #[arg(long, allow_hyphen_values = true)]
    pub fh: Option<f64>,
    /// Mesh frequency ratio w_h.
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<f64>,
    /// Half backlash b.
    #[arg(long, allow_hyphen_values = true)]
    pub backlash: Option<f64>,
    /// Initial displacement x(0).
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<f64>,
    /// Initial velocity x'(0).
    #[arg(long, allow_hyphen_values = true)]
    pub v0: Option<f64>,
    /// Excitation phase psi, rad.
    #[arg(long, value_name = "RAD", allow_hyphen_values = true)]
    pub psi: Option<f64>,
    /// Wear cycles N.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub wear_cycles: Option<f64>,
    /// Archard wear coefficient k_w, m^2/N (default: the configured, calibrated one).
    #[arg(long, value_name = "M2_PER_N", allow_hyphen_values = true)]
    pub wear_coefficient: Option<f64>,
    /// Mesh periods integrated, transient included.
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..))]
    pub periods: Option<u32>,
    /// Mesh periods discarded as transient.
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(0..))]
    pub transient: Option<u32>,
    /// RK4 steps per mesh period S (any value in range: the spectrum's series takes the largest
    /// sampling of at most 16 per period that divides S).
    #[arg(
        long,
        value_name = "S",
        allow_hyphen_values = true,
        value_parser = clap::value_parser!(u32).range(8..=65536)
    )]
    pub steps_per_period: Option<u32>,
    /// A Fourier stiffness file (the JSON `fourier` object of `gearwear stiffness`) used for every
    /// trajectory instead of the configured gear pair (no wear variation then).
    #[arg(long, value_name = "FILE")]
    pub stiffness: Option<PathBuf>,
    /// Dynamic model (default `[dynamics] model`). With a per-pair model (`pairwise`, `mdof`)
    /// wear cycles, the wear coefficient and the configured relief act as geometry.
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<gearwear::dynamics::ModelKind>,
    /// cpu, gpu or auto.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// GPU adapter name (substring).
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// f32 or f64 (default: f32 on a GPU, f64 on the CPU).
    #[arg(long)]
    pub precision: Option<Precision>,
    /// Print summary.json on stdout.
    #[arg(long)]
    pub json: bool,
    /// Output directory (also the checkpoint).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// No progress bar, no notes on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Compute shard I of N (0-based). Default: from SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX, else the whole run.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Shard count for Kubernetes Indexed Jobs (JOB_COMPLETION_INDEX gives only the index);
    /// default: the GEARWEAR_SHARD_COUNT environment variable.
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub shard_count: Option<u64>,
    /// Continue the run in --out, skipping finished batches (a missing or empty --out starts it).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Replace gearwear's files in --out (other files there are left alone).
    #[arg(long)]
    pub force: bool,
    /// Trajectories per batch (default: from available memory and the backend's limits).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub batch_size: Option<u64>,
}

/// The ensemble's inputs from the flags (checked by the library, naming the flags).
fn options(a: &Args, file_series: Option<gearwear::fourier::FourierSeries>) -> EnsembleOptions {
    EnsembleOptions {
        sweep: a.sweep.clone(),
        sample: a.sample.clone(),
        trajectories: a.trajectories,
        seed: a.seed,
        load: a.load,
        damping: a.damping,
        fh: a.fh,
        omega: a.omega,
        backlash: a.backlash,
        x0: a.x0,
        v0: a.v0,
        psi: a.psi,
        wear_cycles: a.wear_cycles,
        wear_coefficient: a.wear_coefficient,
        periods: a.periods.map(i64::from),
        transient: a.transient.map(i64::from),
        steps_per_period: a.steps_per_period.map(i64::from),
        stiffness: file_series,
        model: a.model,
        precision: a.precision,
    }
}

/// The backend kind a `--backend` value names.
fn backend_kind(b: BackendArg) -> BackendKind {
    match b {
        BackendArg::Cpu => BackendKind::Cpu,
        BackendArg::Gpu => BackendKind::Gpu,
        BackendArg::Auto => BackendKind::Auto,
    }
}

/// Run `gearwear ensemble`.
pub fn run(a: Args, g: &super::Global) -> anyhow::Result<()> {
    let file_series = match &a.stiffness {
        Some(p) => Some(gearwear::ensemble::inputs::read_stiffness_file(p)?),
        None => None,
    };
    let r = gearwear::ensemble::inputs::resolve(g.config.as_deref(), file_series.is_none())?;
    let o = options(&a, file_series);
    let (shard, origin) = detect_from_env(a.shard.as_deref(), a.shard_count)?;
    let prepared = o.prepare(r, backend_kind(a.backend), a.adapter.as_deref(), &flag_name)?;
    let quiet = a.quiet;
    if let Some(w) = &prepared.warning {
        if !quiet {
            eprintln!("warning: {w}");
        }
    }
    if !quiet && origin != ShardOrigin::None && origin != ShardOrigin::Flag {
        eprintln!("note: shard {shard} from the {origin:?} environment");
    }
    let mode = if a.resume {
        DirMode::Resume
    } else if a.force {
        DirMode::Force
    } else {
        DirMode::Fresh
    };
    let runner = prepared.runner();
    let opts = RunOptions {
        out: a.out.clone(),
        mode,
        batch_size: a.batch_size,
        shard,
        progress: !quiet && std::io::stderr().is_terminal(),
        max_batches: None,
    };
    let report = runner::run(&runner, &opts)
        .with_context(|| format!("ensemble into {}", a.out.display()))?;
    // A recomputed checkpoint batch is reported even with --quiet: a job log must show it.
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    if !quiet {
        for n in &report.notes {
            eprintln!("note: {n}");
        }
    }
    let summary = report
        .summary
        .ok_or_else(|| anyhow::anyhow!("run stopped before its last batch"))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(
            &summary,
            &report.run_id,
            report.batches_computed,
            report.batches_skipped,
            &a.out,
        );
    }
    Ok(())
}

fn print_summary(
    s: &gearwear::ensemble::output::Summary,
    id: &str,
    computed: u64,
    skipped: u64,
    out: &std::path::Path,
) {
    println!(
        "run {id}{}: {} trajectories ({} batches computed, {} already done)",
        s.shard.map(|sh| format!(" shard {sh}")).unwrap_or_default(),
        s.trajectories,
        computed,
        skipped
    );
    for (c, n) in &s.overall.counts_by_class {
        println!("  {:<15} {n}", c.name());
    }
    if !s.overall.counts_by_period.is_empty() {
        let p: Vec<String> = s
            .overall
            .counts_by_period
            .iter()
            .map(|(k, v)| format!("{k}: {v}"))
            .collect();
        println!("  periods         {}", p.join(", "));
    }
    let w = &s.wear_states;
    println!(
        "  wear states     {} ({}; table error {:.1e}, quantisation error {:.1e} in k/K_m)",
        w.states,
        if w.exact {
            "one per severity"
        } else {
            "quantised"
        },
        w.table_error_kbar,
        w.quantisation_error_kbar
    );
    for n in &s.notes {
        println!("  note: {n}");
    }
    println!(
        "  {:.3e} trajectory-steps/s end to end on {} ({:.2} s compute)",
        s.timing.trajectory_steps_per_s,
        s.timing.backends.join(", "),
        s.timing.compute_time_s
    );
    println!("  files in {}: {}", out.display(), s.files.join(", "));
}
