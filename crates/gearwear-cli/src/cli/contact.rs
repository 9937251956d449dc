//! `gearwear contact`: loaded tooth contact analysis over one mesh period (static transmission
//! error, load sharing, effective stiffness, Hertz pressure), with the configured profile
//! modifications and optional wear; CSV and SVG plots with `--out DIR`.

use super::Global;
use gearwear::config::Config;
use gearwear::simulation::inputs::flag_name;
use gearwear::study::contact_summary::run_for;
use std::path::PathBuf;

/// Flags of `gearwear contact`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Torque on the driving gear, N m, in [1e-6, 1e7] (default: `operating.torque_nm` of the
    /// config).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub torque_nm: Option<f64>,
    /// Wear the profiles for N cycles (driven-gear load cycles) at the configured wear
    /// coefficient first; the wear depth adds to the flank deviations and thins the teeth.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub wear_cycles: f64,
    /// Mesh positions per mesh period (default: `stiffness.samples_per_period` of the config).
    #[arg(long, value_name = "M")]
    pub samples: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write CSV files and SVG plots to this directory (with the STE of several wear states).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory (other files are kept).
    #[arg(long)]
    pub force: bool,
}

/// The files `--out` writes.
const FILES: [&str; 8] = [
    "contact.csv",
    "contact_pressure.csv",
    "ste_wear_states.csv",
    "ste.svg",
    "ste_fluctuation.svg",
    "load_share.svg",
    "contact_pressure.svg",
    "contact.json",
];

/// Run `gearwear contact`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    // The one rule for output directories (a lock; nobody else's files overwritten).
    let _lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d, "contact", args.force, &FILES,
        )?),
        None => None,
    };
    let config = Config::load(g.config.as_deref())?;
    let run = run_for(
        config,
        args.torque_nm,
        args.wear_cycles,
        args.samples.map(|m| m as i64),
        args.out.is_some(),
        &flag_name,
    )?;
    if let Some(dir) = &args.out {
        run.write(dir)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.summary)?);
    } else {
        print!("{}", run.text(args.out.as_deref()));
    }
    Ok(())
}
