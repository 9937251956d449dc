//! `gearwear wear`: Archard wear of both profiles over cycles and the worn mesh stiffness,
//! optionally calibrating the wear coefficient to a target stiffness reduction first.

use super::Global;
use gearwear::config::Config;
use gearwear::error::Error;
use gearwear::study::wear_command::{DynamicInputs, WearInputs};
use gearwear::wear::duty_cycle::total_cycles;
use gearwear::wear::duty_cycle_csv;
use gearwear::wear::{check_cycles, DepthMeasure};
use std::path::PathBuf;

/// Flags of `gearwear wear`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Cycles to run (driven-gear load cycles; default `wear.cycles` of the config, 1e7).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub cycles: Option<f64>,
    /// K uniform profile updates over the run (every --cycles / K) instead of the adaptive
    /// step (--wear-tol, the default).
    #[arg(long, value_name = "K", allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub steps: Option<usize>,
    /// Comma-separated cycle counts to report (default: the study's 2e6, 6e6, 1e7 that do not
    /// exceed --cycles; --cycles itself is always reported).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub report_at: Option<Vec<f64>>,
    /// Calibrate the wear coefficient so that the mean mesh stiffness drops by PERCENT at
    /// --at cycles, then run with it.
    #[arg(
        long,
        value_name = "PERCENT",
        requires = "at",
        conflicts_with = "calibrate_depth",
        allow_hyphen_values = true
    )]
    pub calibrate_reduction: Option<f64>,
    /// Calibrate the wear coefficient so that the wear depth (--where: the largest, or the mean
    /// over the active profile of both flanks) reaches UM micrometres at --at cycles, then run
    /// with it.
    #[arg(long, value_name = "UM", requires = "at", allow_hyphen_values = true)]
    pub calibrate_depth: Option<f64>,
    /// Which depth --calibrate-depth targets: `max` or `mean`.
    #[arg(
        long = "where",
        value_name = "max|mean",
        default_value = "max",
        requires = "calibrate_depth"
    )]
    pub depth_measure: DepthMeasure,
    /// Cycles at which --calibrate-reduction or --calibrate-depth applies.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub at: Option<f64>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// With a [duty_cycle]: also find the spectrum's equivalent single torque (the constant
    /// torque at the [operating] speed giving the same largest depth at the end; one
    /// constant-load run per search step) (docs/duty_cycle.md).
    #[arg(long)]
    pub equivalent_torque: bool,
    /// Write CSV files and SVG plots to this directory (new or empty unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into a --out directory that already holds files: replace the files this command
    /// writes, leave every other file alone.
    #[arg(long)]
    pub force: bool,
    /// Wear and dynamics as one loop: in --blocks blocks of cycles, the pair-wise dynamic
    /// model's mesh force of each pair (averaged over the recorded periods) drives Archard's
    /// law, and the worn profiles drive the dynamics (docs/dynamic_wear.md).
    #[arg(long, conflicts_with_all = ["steps", "report_at"])]
    pub dynamic: bool,
    #[command(flatten)]
    pub dyn_args: DynamicArgs,
}

/// The flags of `gearwear wear --dynamic` (each model flag defaults to `[dynamics]`).
#[derive(Debug, clap::Args)]
pub struct DynamicArgs {
    /// Uniform blocks K of the dynamic loop (also of --scenarios) instead of the adaptive
    /// block length.
    #[arg(long, value_name = "K", requires = "dynamic", allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub blocks: Option<usize>,
    /// Cycles per block dN instead of --blocks (must divide --cycles).
    #[arg(
        long,
        value_name = "DN",
        requires = "dynamic",
        conflicts_with = "blocks",
        allow_hyphen_values = true
    )]
    pub block_cycles: Option<f64>,
    /// Mean load F_m of the dynamics (it stands for the configured torque's normal force).
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub load: Option<f64>,
    /// Mesh frequency ratio w_h.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub omega: Option<f64>,
    /// Damping ratio xi.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Excitation amplitude factor f_h.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub fh: Option<f64>,
    /// Half backlash b.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub backlash: Option<f64>,
    /// Initial displacement x(0) of the first block.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub x0: Option<f64>,
    /// Initial velocity x'(0) of the first block.
    #[arg(long, requires = "dynamic", allow_hyphen_values = true)]
    pub v0: Option<f64>,
    /// Mesh periods per block, transient included (default `[dynamics] periods`).
    #[arg(long, requires = "dynamic", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub periods: Option<u64>,
    /// Transient periods per block (default `[dynamics] transient`).
    #[arg(long, requires = "dynamic", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub transient: Option<u64>,
    /// RK4 steps per mesh period S (default `[dynamics] steps_per_period`).
    #[arg(long, requires = "dynamic", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub steps_per_period: Option<u64>,
    /// Recorded periods the pair forces are averaged over (default 240, at most the recorded
    /// periods).
    #[arg(long, requires = "dynamic", allow_hyphen_values = true, value_parser = super::whole_u64)]
    pub series_periods: Option<u64>,
    /// Compare the fast worn stiffness with the exact one every R blocks (0: never).
    #[arg(long, value_name = "R", default_value_t = 10, requires = "dynamic", value_parser = super::whole_usize)]
    pub exact_every: usize,
    /// Rerun at a quarter of --wear-tol and say how far the result moved (also without
    /// --dynamic); with --dynamic --blocks K, also run 2K blocks and report the final figures at
    /// K and 2K (convergence in dN).
    #[arg(long, conflicts_with = "steps")]
    pub check_convergence: bool,
    /// Adaptive step (block) length: local error per step relative to the largest depth, in
    /// (0, 1) (absolute floor: the mesh deflection, F_m l with --dynamic, F_n / K_m0 without);
    /// the default when --steps, --blocks and --block-cycles are absent (docs/dynamic_wear.md).
    #[arg(long, value_name = "TOL", conflicts_with_all = ["steps", "blocks", "block_cycles"], allow_hyphen_values = true)]
    pub wear_tol: Option<f64>,
    /// Bracket of a located regime transition relative to its cycles, > 0 (default 0.02;
    /// absolute floor 1e-5 of --cycles).
    #[arg(long, value_name = "R", requires = "dynamic", conflicts_with_all = ["blocks", "block_cycles"], allow_hyphen_values = true)]
    pub regime_resolution: Option<f64>,
    /// Run N sampled scenarios in lockstep (one ensemble solve per round: each scenario's own
    /// adaptive step, or per uniform block with --blocks) instead of one trajectory; needs
    /// --out (checkpoint per round, trajectories.csv, summary.json; adaptive: transitions.csv).
    #[arg(long, value_name = "N", requires_all = ["dynamic", "out"], conflicts_with_all = ["check_convergence"], value_parser = super::whole_usize)]
    pub scenarios: Option<usize>,
    /// A sampled scenario input NAME=lognormal:MEDIAN:SIGMA | normal:MEAN:SD | uniform:LO:HI |
    /// choice:V1:V2:... (wear_coefficient, torque_nm, omega, tip_relief_um, x0, v0, damping,
    /// fh, backlash, load; with [wear] law = "lambda" and [lubricant]: oil_temperature_c (degC),
    /// roughness_ra_um (Ra of both flanks, um; Rq keeps its ratio to Ra), viscosity_grade
    /// (choice: of built-in ISO VG grades only); driven_speed_rpm (sets the film's speed and
    /// omega = w_h x speed / [operating] driven_speed_rpm; not with omega)); repeatable.
    #[arg(long = "sample", value_name = "NAME=DIST", requires = "scenarios")]
    pub samples: Vec<String>,
    /// Seed of the scenarios' random streams.
    #[arg(long, default_value_t = 1, requires = "scenarios", value_parser = super::whole_u64)]
    pub seed: u64,
    /// Backend of the scenario ensemble: cpu, gpu or auto.
    #[arg(long, default_value = "cpu", requires = "scenarios")]
    pub backend: String,
    /// Precision of the scenario ensemble's integration (default f64).
    #[arg(long, requires = "scenarios")]
    pub precision: Option<gearwear::dynamics::Precision>,
    /// Continue a killed scenario run in --out after its last finished block (its
    /// checkpoint.json; a missing or empty --out starts it).
    #[arg(long, requires = "scenarios", conflicts_with = "force")]
    pub resume: bool,
    /// Run shard I of N (0-based) of the scenarios (ids [I N_s / N, (I + 1) N_s / N));
    /// combine the shards' --out directories with `gearwear merge`. Default: from
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, else the whole run.
    #[arg(
        long,
        value_name = "I/N",
        allow_hyphen_values = true,
        requires = "scenarios"
    )]
    pub shard: Option<String>,
    /// Shard count for Kubernetes Indexed Jobs (JOB_COMPLETION_INDEX gives only the index);
    /// default: the GEARWEAR_SHARD_COUNT environment variable.
    #[arg(long, value_name = "N", allow_hyphen_values = true, requires = "scenarios", value_parser = super::whole_u64)]
    pub shard_count: Option<u64>,
    /// The dynamic factor whose exceedance probability is reported.
    #[arg(
        long,
        default_value_t = 2.0,
        requires = "scenarios",
        allow_hyphen_values = true
    )]
    pub dynamic_factor_threshold: f64,
}

/// Run `gearwear wear`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    use gearwear::io::outdir::OutputDir;
    let _out_lock = match &args.out {
        // A scenario run claims its --out once its flags are checked (run_scenarios).
        Some(_) if args.dyn_args.scenarios.is_some() => None,
        Some(d) => Some(OutputDir::for_files(d, "wear", args.force, &[])?),
        None => None,
    };
    let (config, classes) = duty_cycle_csv::resolve(&Config::load(g.config.as_deref())?)?;
    let cycles = match &config.duty_cycle {
        Some(d) => {
            refuse_with_duty_cycle(&args)?;
            total_cycles(&config, d, args.cycles)?
        }
        None if args.equivalent_torque => {
            anyhow::bail!("--equivalent-torque needs a [duty_cycle] in the configuration")
        }
        None => check_cycles("--cycles", args.cycles.unwrap_or(config.wear.cycles))?,
    };
    if args.dynamic {
        return run_dynamic(&args, config, cycles);
    }
    let inputs = wear_inputs(&args);
    let run = inputs.run(config, cycles, classes)?;
    if let Some(dir) = &args.out {
        run.write(dir)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.output)?);
    } else {
        print!("{}", run.text(args.out.as_deref()));
    }
    Ok(())
}

/// What a `[duty_cycle]` run does not take yet (each refused, not ignored).
fn refuse_with_duty_cycle(args: &Args) -> anyhow::Result<()> {
    for (set, what) in [
        (
            args.steps.is_some(),
            "--steps (a duty cycle takes the adaptive step)",
        ),
        (
            args.calibrate_reduction.is_some() || args.calibrate_depth.is_some(),
            "--calibrate-reduction / --calibrate-depth over a duty cycle",
        ),
    ] {
        if set {
            anyhow::bail!(
                "not yet: {what} with a [duty_cycle] (issue 22); remove [duty_cycle] for the \
                 constant [operating] load"
            );
        }
    }
    Ok(())
}

/// The quasi-static run's inputs (also the calibration's of `--dynamic`).
fn wear_inputs(args: &Args) -> WearInputs {
    WearInputs {
        steps: args.steps,
        wear_tol: args.dyn_args.wear_tol,
        check_convergence: args.dyn_args.check_convergence,
        report_at: args.report_at.clone(),
        calibrate_reduction: args.calibrate_reduction,
        calibrate_depth: args.calibrate_depth,
        depth_measure: args.depth_measure,
        at: args.at,
        equivalent_torque: args.equivalent_torque,
    }
}

/// `gearwear wear --dynamic`.
fn run_dynamic(args: &Args, mut config: Config, cycles: f64) -> anyhow::Result<()> {
    let a = &args.dyn_args;
    // The loop's flags first (they do not read the wear coefficient), then the calibration.
    let spec = DynamicInputs {
        blocks: a.blocks,
        block_cycles: a.block_cycles,
        load: a.load,
        omega: a.omega,
        damping: a.damping,
        fh: a.fh,
        backlash: a.backlash,
        x0: a.x0,
        v0: a.v0,
        periods: a.periods,
        transient: a.transient,
        steps_per_period: a.steps_per_period,
        series_periods: a.series_periods,
        exact_every: a.exact_every,
        check_convergence: a.check_convergence,
        wear_tol: a.wear_tol,
        regime_resolution: a.regime_resolution,
    }
    .spec(&config, cycles)?;
    let calibration = wear_inputs(args).calibrate(&mut config)?;
    if let (Some(n), Some(_)) = (a.scenarios, &config.duty_cycle) {
        return super::wear_duty::run_scenarios(args, &config, &spec, n);
    }
    if let Some(n) = a.scenarios {
        return run_scenarios(args, &config, spec, n);
    }
    if config.duty_cycle.is_some() {
        return super::wear_duty::run(args, &config, &spec);
    }
    let result =
        gearwear::wear::dynamic::run(&config, &spec, &gearwear::backend::CpuBackend::new())?;
    if let Some(dir) = &args.out {
        result.write(dir)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&result)?);
    } else {
        print!(
            "{}",
            result.text(calibration.as_deref(), args.out.as_deref())
        );
    }
    Ok(())
}

/// `gearwear wear --dynamic --scenarios N`.
fn run_scenarios(
    args: &Args,
    config: &Config,
    spec: gearwear::wear::dynamic::DynamicWearSpec,
    n: usize,
) -> anyhow::Result<()> {
    use gearwear::wear::scenarios::{self, ScenarioSpec};
    let a = &args.dyn_args;
    let dir = args.out.as_ref().expect("clap requires --out");
    let samples = a
        .samples
        .iter()
        .map(|t| gearwear::ensemble::sample::Sample::parse(t))
        .collect::<Result<Vec<_>, _>>()?;
    let kind: gearwear::backend::select::BackendKind = a.backend.parse()?;
    let precision = a.precision.unwrap_or(gearwear::dynamics::Precision::F64);
    let sspec = ScenarioSpec {
        scenarios: n,
        seed: a.seed,
        samples,
        cycles: spec.cycles,
        blocks: spec.blocks,
        params: spec.params,
        psi_rad: spec.psi_rad,
        settings: gearwear::dynamics::IntegrationSettings {
            precision,
            ..spec.settings
        },
        series_periods: a
            .series_periods
            .map_or(32, |v| v.min(u32::MAX as u64) as u32),
        dynamic_factor_threshold: a.dynamic_factor_threshold,
    };
    // Check everything that needs no backend before opening one.
    refuse_fixed_and_sampled(a, &sspec.samples)?;
    let lp = gearwear::wear::dynamic::WearLoop::new(config)?;
    sspec.validate(&lp)?;
    // Adaptive unless --blocks or --block-cycles is given (the single-pair rule).
    let adaptive = spec
        .adaptive
        .map(|ad| scenarios::adaptive::AdaptiveScenarioSpec::of(&sspec, ad))
        .transpose()?;
    let (shard, origin) =
        gearwear::ensemble::shard::detect_from_env(a.shard.as_deref(), a.shard_count).map_err(
            |e| gearwear::ensemble::shard::naming_script(e, "wear-scenarios.sh of docs/cluster.md"),
        )?;
    scenarios::check_shard(&sspec, shard)?;
    // The shard's draws too: a lubrication or speed draw out of its range names its scenario
    // before --out is claimed.
    for i in shard.range(sspec.scenarios as u64) {
        sspec.scenario(config, i as usize)?;
    }
    if !matches!(
        origin,
        gearwear::ensemble::shard::ShardOrigin::None | gearwear::ensemble::shard::ShardOrigin::Flag
    ) {
        eprintln!("note: shard {shard} from the {origin:?} environment");
    }
    // Every flag is checked: now claim --out (a refused run leaves nothing there).
    let _lock = scenarios::claim_out(dir, args.force, a.resume)?;
    let (backend, warning) = gearwear::backend::select::select_backend(kind, None, precision)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let t0 = std::time::Instant::now();
    if let Some(ad) = adaptive {
        let r = scenarios::adaptive::run_shard(config, &ad, shard, backend.as_ref(), dir, None)?
            .expect("runs to the end");
        let secs = t0.elapsed().as_secs_f64();
        if args.json {
            println!("{}", serde_json::to_string_pretty(&r)?);
            return Ok(());
        }
        print_adaptive_scenarios(&r, &format!("on {}", backend.name()));
        print_shard_line(shard, n);
        println!(
            "  wrote trajectories.csv, transitions.csv, summary.json and checkpoint.json to {} \
             ({secs:.1} s)",
            dir.display()
        );
        return Ok(());
    }
    let r = scenarios::run_shard(config, &sspec, shard, backend.as_ref(), dir, None)?
        .expect("runs to the end");
    let secs = t0.elapsed().as_secs_f64();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    print_scenarios(&r, &format!("on {}", backend.name()));
    print_shard_line(shard, n);
    println!(
        "  wrote trajectories.csv, summary.json and checkpoint.json to {} ({secs:.1} s)",
        dir.display()
    );
    Ok(())
}

/// The shard line of a scenario run's text output (nothing for the whole run).
fn print_shard_line(shard: gearwear::ensemble::shard::Shard, n: usize) {
    if !shard.is_whole() {
        let ids = shard.range(n as u64);
        println!(
            "  shard {shard}: scenarios {}..{} (combine the shards with `gearwear merge`)",
            ids.start, ids.end
        );
    }
}

/// A model flag given for a sampled input would be silently overridden by the draws (and a
/// sampled torque sets the load): refuse it, as `gearwear ensemble` does.
fn refuse_fixed_and_sampled(
    a: &DynamicArgs,
    samples: &[gearwear::ensemble::sample::Sample],
) -> Result<(), Error> {
    use gearwear::config::param::Param;
    let given = [
        (Param::Load, "--load", a.load),
        (Param::Omega, "--omega", a.omega),
        (Param::Damping, "--damping", a.damping),
        (Param::Fh, "--fh", a.fh),
        (Param::Backlash, "--backlash", a.backlash),
        (Param::X0, "--x0", a.x0),
        (Param::V0, "--v0", a.v0),
    ];
    for s in samples {
        for (p, flag, v) in given {
            let clash = s.param == p || (s.param == Param::TorqueNm && p == Param::Load);
            if let (true, Some(v)) = (clash, v) {
                return Err(Error::invalid(
                    flag,
                    v,
                    format!(
                        "not given together with --sample {} (the draws set it; leave out {flag})",
                        s.param.name()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The table of a scenario ensemble's result (`how`: the backend, or where it was merged from).
pub fn print_scenarios(r: &gearwear::wear::scenarios::ScenarioResult, how: &str) {
    let sspec = &r.spec;
    let n = match r.shard {
        Some(sh) => format!(
            "{} of {} scenarios (shard {sh})",
            sh.range(sspec.scenarios as u64).count(),
            sspec.scenarios
        ),
        None => format!("{} scenarios", sspec.scenarios),
    };
    println!(
        "Dynamic wear scenarios: {n} x {} blocks of {:e} cycles {}{}",
        sspec.blocks,
        sspec.cycles / sspec.blocks as f64,
        how,
        if r.resumed_blocks > 0 {
            format!(" (resumed after block {})", r.resumed_blocks)
        } else {
            String::new()
        }
    );
    print_statistics(&r.blocks, sspec.dynamic_factor_threshold);
}

/// The adaptive scenario ensemble's text output: the grid's statistics and the transitions.
pub fn print_adaptive_scenarios(
    r: &gearwear::wear::scenarios::adaptive::AdaptiveScenarioResult,
    how: &str,
) {
    let sspec = &r.spec;
    let n = match r.shard {
        Some(sh) => format!(
            "{} of {} scenarios (shard {sh})",
            sh.range(sspec.scenarios as u64).count(),
            sspec.scenarios
        ),
        None => format!("{} scenarios", sspec.scenarios),
    };
    let steps: Vec<usize> = r.scenarios.iter().map(|s| s.stats.accepted).collect();
    let (lo, hi) = (
        steps.iter().copied().min().unwrap_or(0),
        steps.iter().copied().max().unwrap_or(0),
    );
    println!(
        "Dynamic wear scenarios: {n} x {:e} cycles, adaptive blocks: --wear-tol {}, \
         --regime-resolution {}; {lo}..{hi} accepted steps per scenario in {} rounds {how}{}",
        sspec.cycles,
        sspec.wear_tol,
        sspec.regime_resolution,
        r.rounds,
        if r.resumed_rounds > 0 {
            format!(" (resumed after round {})", r.resumed_rounds)
        } else {
            String::new()
        }
    );
    println!("  at the grid's cycles: {}", r.interpolation);
    print_statistics(&r.blocks, sspec.dynamic_factor_threshold);
    let with: Vec<_> = r
        .scenarios
        .iter()
        .filter(|s| !s.transitions.is_empty())
        .collect();
    let total: usize = with.iter().map(|s| s.transitions.len()).sum();
    println!(
        "  located transitions: {total} in {} of {} scenarios (transitions.csv)",
        with.len(),
        r.scenarios.len()
    );
    for s in with.iter().take(3) {
        let t: Vec<String> = s
            .transitions
            .iter()
            .map(|t| {
                format!(
                    "{} -> {} in [{:.4e}, {:.4e}]{}",
                    t.from,
                    t.to,
                    t.cycles_low,
                    t.cycles_high,
                    if t.multistable {
                        format!(" (multistable, {} switches)", t.switches)
                    } else {
                        String::new()
                    }
                )
            })
            .collect();
        println!("    scenario {}: {}", s.scenario, t.join("; "));
    }
    let forced: usize = r.scenarios.iter().map(|s| s.stats.forced_accepts).sum();
    if forced > 0 {
        println!(
            "  NOT converged: {forced} steps accepted at the smallest step above the tolerance"
        );
    }
}

/// The per-cycles statistics table of a scenario ensemble.
fn print_statistics(blocks: &[gearwear::wear::scenarios::BlockStatistics], threshold: f64) {
    println!(
        "  {:>11}  {:>22}  {:>22}  {:>22}  {:>24}  {:>24}",
        "cycles",
        "P(non-periodic) [CI]",
        "P(contact loss) [CI]",
        format!("P(DF > {threshold}) [CI]"),
        "STE p-p µm 5/50/95 %",
        "max wear µm 5/50/95 %"
    );
    let worn: Vec<String> = blocks
        .iter()
        .filter(|b| b.worn_through > 0.0)
        .map(|b| format!("{:.3} at {:.3e}", b.worn_through, b.cycles))
        .collect();
    for b in blocks {
        let f = |p: f64, c: [f64; 2]| format!("{p:.3} [{:.3}, {:.3}]", c[0], c[1]);
        let q = |v: [f64; 3]| format!("{:.2}/{:.2}/{:.2}", v[0], v[1], v[2]);
        println!(
            "  {:>11.4e}  {:>22}  {:>22}  {:>22}  {:>24}  {:>24}",
            b.cycles,
            f(b.non_periodic, b.non_periodic_ci),
            f(b.contact_loss, b.contact_loss_ci),
            f(b.dynamic_factor_exceeded, b.dynamic_factor_exceeded_ci),
            q(b.ste_peak_to_peak_um_percentiles),
            q(b.max_wear_depth_um_percentiles)
        );
    }
    if let Some(last) = worn.last() {
        println!("  fraction of scenarios with a tooth worn through (they stop there): {last}");
    }
}
