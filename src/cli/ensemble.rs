//! `gearwear ensemble`: sweeps and Monte Carlo ensembles of the gear dynamics, on the CPU or a
//! GPU, sharded over SLURM / Kubernetes arrays, checkpointed and resumable. See docs/cluster.md.

use anyhow::Context;
use gearwear::backend::Backend;
use gearwear::dynamics::nodes::STEPS_PER_PERIOD_RANGE;
use gearwear::dynamics::{IntegrationSettings, Precision};
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::inputs::ResolvedConfig;
use gearwear::ensemble::param::Param;
use gearwear::ensemble::runner::{self, analysis_classifier, RunOptions, Runner};
use gearwear::ensemble::sample::Sample;
use gearwear::ensemble::shard::{detect_from_env, ShardOrigin};
use gearwear::ensemble::spec::{EnsembleSpec, StiffnessSource};
use gearwear::ensemble::sweep::Sweep;
use gearwear::ensemble::wear_states::{FixedStiffness, WearModel};
use gearwear::error::Error;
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
    /// Dynamic model: `study` (one mesh stiffness, the study's model), `pairwise` (each
    /// tooth pair with its own stiffness and profile deviation: wear cycles, the wear
    /// coefficient and the configured relief act as geometry) or `mdof` (the pair-wise mesh
    /// between gear bodies on the bearings and shafts of `[mdof]`). Default: `[dynamics] model`.
    #[arg(long)]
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

/// Parameters given as fixed values (each flag is [`Param::flag`]).
fn fixed_flags(a: &Args) -> Vec<(Param, Option<f64>)> {
    vec![
        (Param::Load, a.load),
        (Param::Damping, a.damping),
        (Param::Fh, a.fh),
        (Param::Omega, a.omega),
        (Param::Backlash, a.backlash),
        (Param::X0, a.x0),
        (Param::V0, a.v0),
        (Param::WearCycles, a.wear_cycles),
        (Param::WearCoefficient, a.wear_coefficient),
    ]
}

/// The series sampling per period for `S` steps: the largest divisor of `S` not above the
/// default `max` (16), so that any accepted `--steps-per-period` works (as in `simulate`).
pub fn series_sampling(steps_per_period: u32, max: u32) -> u32 {
    (1..=max.max(1))
        .rev()
        .find(|d| steps_per_period % d == 0)
        .unwrap_or(1)
}

/// Build the spec from the flags.
fn build_spec(
    a: &Args,
    r: &ResolvedConfig,
    stiffness: StiffnessSource,
    default_precision: Precision,
) -> anyhow::Result<EnsembleSpec> {
    let d = &r.dynamics;
    let sweeps = a
        .sweep
        .iter()
        .map(|s| Sweep::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let samples = a
        .sample
        .iter()
        .map(|s| Sample::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let mut fixed = [0.0; Param::ALL.len()];
    fixed[Param::Load.index()] = d.load;
    fixed[Param::Damping.index()] = d.damping;
    fixed[Param::Fh.index()] = d.fh;
    fixed[Param::Omega.index()] = d.omega;
    fixed[Param::Backlash.index()] = d.backlash;
    fixed[Param::X0.index()] = d.x0;
    fixed[Param::V0.index()] = d.v0;
    fixed[Param::WearCycles.index()] = 0.0;
    fixed[Param::WearCoefficient.index()] = r.wear_coefficient_m2_per_n;
    // Not varied, a trajectory carries no relief of its own (the configured relief is in the
    // tables) and the torque is the configured one (informational: the load is [dynamics] load).
    fixed[Param::TipReliefUm.index()] = 0.0;
    fixed[Param::TorqueNm.index()] = r.config.operating.torque_nm;
    let varied: Vec<Param> = sweeps
        .iter()
        .map(|s| s.param)
        .chain(samples.iter().map(|s| s.param))
        .collect();
    for (p, v) in fixed_flags(a) {
        let flag = &p.flag();
        if let Some(v) = v {
            if varied.contains(&p) {
                return Err(Error::invalid(
                    flag,
                    v,
                    format!("not given together with --sweep/--sample {}", p.name()),
                )
                .into());
            }
            fixed[p.index()] = p.check(flag, v)?;
        }
    }
    if !samples.is_empty() && a.trajectories.is_none() {
        return Err(Error::invalid(
            "--trajectories",
            "(missing)",
            "the number of Monte Carlo draws (per grid point), required with --sample",
        )
        .into());
    }
    if samples.is_empty() && a.trajectories.is_some_and(|n| n > 1) {
        return Err(Error::invalid(
            "--trajectories",
            a.trajectories.unwrap_or(0),
            "1 without --sample: with nothing random, every draw of a grid point would be the \
             same trajectory",
        )
        .into());
    }
    let precision = a.precision.unwrap_or(default_precision);
    let mut dyn_cfg = d.clone();
    if let Some(p) = a.periods {
        if p == 0 {
            return Err(Error::invalid("--periods", p, "a whole number >= 1").into());
        }
        dyn_cfg.periods = p;
        if a.transient.is_none() {
            dyn_cfg.transient = p / 2;
        }
    }
    if let Some(t) = a.transient {
        if t >= dyn_cfg.periods {
            return Err(Error::invalid(
                "--transient",
                t,
                format!("< the periods integrated ({})", dyn_cfg.periods),
            )
            .into());
        }
        dyn_cfg.transient = t;
    }
    if let Some(s) = a.steps_per_period {
        let (lo, hi) = STEPS_PER_PERIOD_RANGE;
        if !(lo..=hi).contains(&s) {
            return Err(Error::invalid(
                "--steps-per-period",
                s,
                format!("integer in [{lo}, {hi}]"),
            )
            .into());
        }
        dyn_cfg.steps_per_period = s;
    }
    let mut settings: IntegrationSettings = dyn_cfg.settings(precision);
    settings.series_samples_per_period = series_sampling(
        settings.steps_per_period,
        settings.series_samples_per_period,
    );
    // F_m per N m of driving torque, for a varied torque_nm: F / (K_m l), F = T / r_b1.
    let torque_varied = sweeps
        .iter()
        .map(|s| s.param)
        .chain(samples.iter().map(|s| s.param))
        .any(|p| p == Param::TorqueNm);
    let load_per_torque_nm = if torque_varied {
        let pair = gearwear::gear::GearPair::new(&r.config)?;
        let km = gearwear::stiffness::unworn(&r.config)?.reference_mean_n_per_m;
        let l = gearwear::gear::backlash::reference_length_m(&r.config)?;
        1.0 / (pair.driving.base_radius_m * km * l)
    } else {
        0.0
    };
    let spec = EnsembleSpec {
        fixed,
        load_per_torque_nm,
        psi_rad: a.psi.unwrap_or(d.psi_rad),
        sweeps,
        samples,
        replicates: a.trajectories.unwrap_or(1),
        seed: a.seed,
        settings,
        stiffness,
    };
    spec.validate()?;
    Ok(spec)
}

/// The backend for the flags, with its family (`cpu`/`gpu`) and a warning when `auto` fell back.
fn make_backend(
    a: &Args,
    precision: Precision,
) -> anyhow::Result<(Box<dyn Backend + Send + Sync>, String, Option<String>)> {
    gearwear::ensemble::inputs::select(
        match a.backend {
            BackendArg::Cpu => "cpu",
            BackendArg::Gpu => "gpu",
            BackendArg::Auto => "auto",
        },
        a.adapter.as_deref(),
        precision,
    )
    .map_err(Into::into)
}

/// Run `gearwear ensemble`.
pub fn run(a: Args, g: &super::Global) -> anyhow::Result<()> {
    let file_series = match &a.stiffness {
        Some(p) => Some(gearwear::ensemble::inputs::read_stiffness_file(p)?),
        None => None,
    };
    let mut r = gearwear::ensemble::inputs::resolve(g.config.as_deref(), file_series.is_none())?;
    let dyn_model = a.model.unwrap_or(r.dynamics.model);
    let per_pair = matches!(
        dyn_model,
        gearwear::dynamics::ModelKind::Pairwise | gearwear::dynamics::ModelKind::Mdof
    );
    if per_pair && file_series.is_some() {
        anyhow::bail!("--stiffness FILE gives one mesh stiffness, which the {dyn_model} model cannot use (it needs each pair's stiffness and deviation from the gear geometry); use --model study");
    }
    let (source, model): (StiffnessSource, Box<dyn WearModel>) = match file_series {
        None if per_pair => (
            if dyn_model == gearwear::dynamics::ModelKind::Mdof {
                StiffnessSource::Mdof {
                    model_params: gearwear::dynamics::lumped::LumpedSystem::from_config(&r.config)?
                        .model_params(),
                }
            } else {
                StiffnessSource::Pairwise
            },
            Box::new(gearwear::ensemble::inputs::PairwiseWear {
                config: r.config.clone(),
                relief_per_trajectory: a
                    .sweep
                    .iter()
                    .chain(&a.sample)
                    .any(|s| s.trim_start().starts_with("tip_relief_um")),
            }),
        ),
        Some(series) => (
            StiffnessSource::File {
                series: series.clone(),
            },
            Box::new(FixedStiffness { series }),
        ),
        None => (
            StiffnessSource::Gear {
                representation: r.dynamics.stiffness,
                harmonics: r.dynamics.harmonics,
            },
            r.model
                .take()
                .ok_or_else(|| anyhow::anyhow!("no wear model for the configured gear pair"))?,
        ),
    };
    // Flags first (a bad flag fails before any adapter is opened), then the backend; without
    // --precision a GPU integrates in f32 and the CPU in f64 (its reference precision).
    build_spec(&a, &r, source.clone(), Precision::F64)?;
    let (shard, origin) = detect_from_env(a.shard.as_deref(), a.shard_count)?;
    let (backend, family, warning) = make_backend(&a, a.precision.unwrap_or(Precision::F32))?;
    let default_precision = if family == "gpu" {
        Precision::F32
    } else {
        Precision::F64
    };
    let spec = build_spec(&a, &r, source, default_precision)?;
    let quiet = a.quiet;
    if let Some(w) = warning {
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
    let runner = Runner {
        spec: &spec,
        config: r.canonical.clone(),
        backend: backend.as_ref(),
        backend_family: family,
        model: model.as_ref(),
        classify: &analysis_classifier,
    };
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
