//! Subcommands of the `gearwear` binary, one file each. Every subcommand parses its flags,
//! calls the library and prints or writes the result; no physics here.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

mod basins;
mod config;
mod contact;
mod devices;
mod ensemble;
mod geometry;
mod merge;
mod modes;
mod nondim;
mod reproduce;
mod response;
mod runup;
mod simulate;
mod stiffness;
mod tribology;
mod wear;
mod wear_duty;

/// `gearwear --version`: the version, whether the GPU backend is compiled in, and the output
/// format versions ([`gearwear::version::long_version`]); `-V` prints the version alone.
static LONG_VERSION: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(gearwear::version::long_version);

/// gearwear: surface wear and nonlinear dynamics of high-contact-ratio spur gears.
#[derive(Debug, Parser)]
#[command(name = "gearwear", version, long_version = LONG_VERSION.as_str(), about, long_about = None)]
pub struct Cli {
    /// TOML configuration file (every field optional; the study's Table 1 is the default).
    #[arg(long, global = true, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Worker threads (default: SLURM_CPUS_PER_TASK under SLURM, else one per core).
    #[arg(long, global = true, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<String>,
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the full default configuration, one comment per field.
    Config(config::Args),
    /// Geometry of the gear pair: working pressure angle, centre distance, radii, contact ratio.
    Geometry(geometry::Args),
    /// Mesh stiffness over one mesh period (potential-energy method) and its Fourier fit.
    Stiffness(stiffness::Args),
    /// Archard wear of both profiles over cycles and the worn mesh stiffness.
    Wear(Box<wear::Args>),
    /// Loaded tooth contact over a mesh period: static transmission error, load sharing,
    /// effective stiffness and Hertz pressure, with profile modifications and wear.
    Contact(contact::Args),
    /// Integrate one trajectory of the gear dynamics and classify it.
    Simulate(Box<simulate::Args>),
    /// Reproduce the study end to end: tables, the eight dynamic cases, bifurcation diagrams.
    Reproduce(reproduce::Args),
    /// Frequency-response curves: sweep w_h (or the load, the damping) up and down carrying
    /// the state, with jumps and the hysteresis band.
    Response(Box<response::Args>),
    /// Run-up and coast-down through the resonances: the speed ramps (linear or a CSV
    /// profile), the phase is the integral of the mesh frequency; envelope, RMS, dynamic
    /// factor and contact loss per window against the speed, the jumps, beside `response`.
    Runup(Box<runup::Args>),
    /// Basins of attraction over a grid of initial states: the attractors, their basin
    /// fractions, the basin image, and the fractions continued against wear or load.
    Basins(Box<basins::Args>),
    /// Integrate an ensemble (sweeps or Monte Carlo) on the CPU or the GPU.
    Ensemble(Box<ensemble::Args>),
    /// Merge the outputs of ensemble shards (or of dynamic wear scenario shards) into one result.
    Merge(merge::Args),
    /// Convert physical gear-pair data (speed, torque, backlash, damping) to the model's
    /// nondimensional parameters, and print the derived omega_n, w_h, F_m, l, m_e.
    Nondim(nondim::Args),
    /// Linearised natural frequencies and mode shapes at the mean mesh stiffness, and the
    /// speeds at which mesh harmonics cross them (Campbell table and plot).
    Modes(modes::Args),
    /// List GPU adapters with their backend, type, f64 support and key limits.
    Devices(devices::Args),
    /// Lubricated contact along the path of contact: film thickness, lambda, friction, power
    /// loss, efficiency, flash temperature, subsurface stress (needs `[lubricant]`).
    Tribology(Box<tribology::Args>),
}

/// Options every subcommand sees.
#[derive(Debug, Clone)]
pub struct Global {
    /// `--config FILE`.
    pub config: Option<PathBuf>,
}

/// The `--model` value parser of every command: the registry's models, each with its summary,
/// so that `--help` lists every model (`dynamics::model::models!`).
pub fn model_parser() -> impl clap::builder::TypedValueParser<Value = gearwear::dynamics::ModelKind>
{
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    use gearwear::dynamics::ModelKind;
    PossibleValuesParser::new(
        ModelKind::ALL
            .iter()
            .map(|m| PossibleValue::new(m.name()).help(m.summary())),
    )
    .try_map(|s| s.parse::<ModelKind>())
}

/// Parse a whole-number flag (`u64`); a negative or fractional value gets the range.
pub fn whole_u64(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("`{s}` is not allowed: a whole number in [0, {}]", u64::MAX))
}

/// Parse a whole-number flag (`usize`); a negative or fractional value gets the range.
pub fn whole_usize(s: &str) -> Result<usize, String> {
    s.trim().parse::<usize>().map_err(|_| {
        format!(
            "`{s}` is not allowed: a whole number in [0, {}]",
            usize::MAX
        )
    })
}

/// Most worker threads accepted.
pub const MAX_THREADS: u64 = 4096;

/// The worker-thread count: `--threads N`, else `SLURM_CPUS_PER_TASK` (the allocation; rayon
/// would otherwise start one thread per core of the node), else `None` (one per core).
pub fn thread_count(
    flag: Option<&str>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<usize>, gearwear::Error> {
    let (name, text) = match (flag, env("SLURM_CPUS_PER_TASK")) {
        (Some(t), _) => ("--threads", t.to_string()),
        (None, Some(t)) if !t.trim().is_empty() => ("SLURM_CPUS_PER_TASK", t),
        _ => return Ok(None),
    };
    match text.trim().parse::<u64>() {
        Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(Some(n as usize)),
        _ => Err(gearwear::Error::invalid(
            name,
            format!("`{text}`"),
            format!("a whole number in [1, {MAX_THREADS}]"),
        )),
    }
}

/// Give the Vulkan loader (and Mesa's device-select layer it loads) a valid `XDG_RUNTIME_DIR`
/// when there is none, first thing, before any thread starts: the library's
/// [`gearwear::backend::gpu::context::quiet_loader_env`], which every wgpu instance also goes
/// through (the reason is told there).
pub fn quiet_loader_env() {
    gearwear::backend::gpu::context::quiet_loader_env();
}

/// Run the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    quiet_loader_env();
    // Every command checks the whole configuration file first (syntax and every section), even
    // those that use little of it (`devices`, `geometry`, `config`).
    if let Some(p) = &cli.config {
        gearwear::config::Config::load(Some(p))?;
    }
    let env = |k: &str| std::env::var(k).ok();
    if let Some(n) = thread_count(cli.threads.as_deref(), &env)? {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| anyhow::anyhow!("cannot start {n} worker threads: {e}"))?;
    }
    let g = Global { config: cli.config };
    match cli.command {
        Command::Config(a) => config::run(a, &g),
        Command::Geometry(a) => geometry::run(a, &g),
        Command::Stiffness(a) => stiffness::run(a, &g),
        Command::Wear(a) => wear::run(*a, &g),
        Command::Contact(a) => contact::run(a, &g),
        Command::Simulate(a) => simulate::run(*a, &g),
        Command::Reproduce(a) => reproduce::run(a, &g),
        Command::Ensemble(a) => ensemble::run(*a, &g),
        Command::Response(a) => response::run(*a, &g),
        Command::Runup(a) => runup::run(*a, &g),
        Command::Basins(a) => basins::run(*a, &g),
        Command::Merge(a) => merge::run(a, &g),
        Command::Nondim(a) => nondim::run(a, &g),
        Command::Modes(a) => modes::run(a, &g),
        Command::Devices(a) => devices::run(a, &g),
        Command::Tribology(a) => tribology::run(*a, &g),
    }
}
