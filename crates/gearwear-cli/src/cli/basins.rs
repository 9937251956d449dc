//! `gearwear basins`: basins of attraction over a grid of initial states `x0 x v0` for one
//! parameter set, the catalogue of attractors with their basin fractions (Wilson 95 %
//! intervals), the basin image as a PNG, and with `--continue` the fractions continued
//! against the wear cycles or the load.

use gearwear::basins::command::{parse_continue, BasinsInputs};
use gearwear::basins::DEFAULT_BATCH;
use gearwear::config::Config;
use gearwear::dynamics::{ModelKind, Precision};
use gearwear::error::Error;
use std::path::PathBuf;

/// Flags of `gearwear basins`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Initial displacements x(0) of the grid, LO:HI:N (N in [2, 4096]).
    #[arg(long, default_value = "-1:1:100", allow_hyphen_values = true)]
    pub x0: String,
    /// Initial velocities x'(0) of the grid, LO:HI:N (N in [2, 4096]).
    #[arg(long, default_value = "-1:1:100", allow_hyphen_values = true)]
    pub v0: String,
    /// Dynamic model (default `[dynamics] model`). For a model with more coordinates (`mdof`)
    /// the grid is over the mesh deflection and its velocity.
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<ModelKind>,
    /// Mean load F_m (default `dynamics.load`).
    #[arg(long, allow_negative_numbers = true)]
    pub load: Option<f64>,
    /// Mesh frequency ratio w_h (default `dynamics.omega`).
    #[arg(long, allow_negative_numbers = true)]
    pub omega: Option<f64>,
    /// Wear cycles of the pair (default 0, unworn).
    #[arg(long, allow_negative_numbers = true)]
    pub wear_cycles: Option<f64>,
    /// Continue the basin fractions against a parameter, NAME=LO:HI:N with NAME
    /// `wear_cycles` or `load` (N >= 2 values; one basin map at each).
    #[arg(long, value_name = "NAME=LO:HI:N")]
    pub r#continue: Option<String>,
    /// Mesh periods integrated per trajectory (T), transient included.
    #[arg(long, default_value_t = 400)]
    pub periods: u32,
    /// Of those, periods settling before the section is recorded.
    #[arg(long, default_value_t = 300)]
    pub transient: u32,
    /// Poincaré points recorded per trajectory (the last ones; 3 n are needed for period n).
    #[arg(long, default_value_t = 96)]
    pub points: u32,
    /// Relative tolerance of period detection and orbit identity (default 10x the
    /// classifier's return tolerance: 1e-5 in f64, 1e-3 in f32).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Relative distance within which an unclosed section counts as converging to a
    /// catalogued orbit.
    #[arg(long, default_value_t = 1e-2)]
    pub proximity: f64,
    /// Aperiodic attractors: statistics (mean + std per component) within this fraction of
    /// the section's extent are the same attractor.
    #[arg(long, default_value_t = 0.25)]
    pub aperiodic_tolerance: f64,
    /// Continuation: attractors of neighbouring values within this Hausdorff distance (state
    /// units, max norm) are the same attractor.
    #[arg(long, default_value_t = 0.1)]
    pub continuation_threshold: f64,
    /// Integrate the tangent for the Lyapunov exponent (used to classify aperiodic
    /// attractors; without it the 0-1 test decides alone).
    #[arg(long)]
    pub lyapunov: bool,
    /// Trajectories per backend solve.
    #[arg(long, default_value_t = DEFAULT_BATCH)]
    pub batch: usize,
    /// Where to integrate: cpu, gpu or auto.
    #[arg(long, default_value = "cpu")]
    pub backend: String,
    /// Arithmetic precision (f64 default; f32 on a GPU without SHADER_F64).
    #[arg(long, default_value = "f64")]
    pub precision: Precision,
    /// Also write every trajectory's label to `labels.u16` in --out (little-endian u16, 0 =
    /// diverged, row-major: v0 rows from the lowest, x0 columns; one grid per value).
    #[arg(long)]
    pub labels: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write `basins.json` and the basin image `basins.png` (with --continue one image per
    /// value, `basins_K.png`, and `basin_fractions.svg`) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory.
    #[arg(long)]
    pub force: bool,
}

/// The continued parameter.
/// Run `gearwear basins`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let inputs = BasinsInputs {
        x0: args.x0,
        v0: args.v0,
        model: args.model,
        load: args.load,
        omega: args.omega,
        wear_cycles: args.wear_cycles,
        continued: args.r#continue.as_deref().map(parse_continue).transpose()?,
        periods: args.periods,
        transient: args.transient,
        points: args.points,
        tolerance: args.tolerance,
        proximity: args.proximity,
        aperiodic_tolerance: args.aperiodic_tolerance,
        continuation_threshold: args.continuation_threshold,
        lyapunov: args.lyapunov,
        batch: args.batch,
        backend: args.backend,
        precision: args.precision,
    };
    let _lock = match &args.out {
        Some(d) => {
            let files = inputs.output_files();
            let names: Vec<&str> = files.iter().map(|s| s.as_str()).collect();
            Some(gearwear::io::outdir::OutputDir::for_files(
                d, "basins", args.force, &names,
            )?)
        }
        None => None,
    };
    if args.labels && args.out.is_none() {
        return Err(Error::invalid(
            "--labels",
            "without --out",
            "with --out DIR (labels.u16 is written there)",
        )
        .into());
    }
    let config = Config::load(g.config.as_deref())?;
    let quiet = args.json;
    let run = inputs.run(&config, &|w| eprintln!("warning: {w}"), &|line| {
        if !quiet {
            eprintln!("{line}");
        }
    })?;
    if let Some(dir) = &args.out {
        let wrote = run.write(dir, args.labels)?;
        if !quiet {
            eprintln!("{wrote}");
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.json(args.labels))?);
    } else {
        print!("{}", run.text());
    }
    Ok(())
}
