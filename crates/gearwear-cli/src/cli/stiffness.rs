//! `gearwear stiffness`: the mesh stiffness over one mesh period (potential-energy method),
//! optionally worn, with its Fourier fit; CSV and SVG plots with `--out DIR`.

use super::Global;
use gearwear::config::Config;
use gearwear::simulation::inputs::flag_name;
use gearwear::study::stiffness_summary::report_for;
use std::path::PathBuf;

/// Flags of `gearwear stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wear the profiles for N cycles (driven-gear load cycles) at the configured wear
    /// coefficient first.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub wear_cycles: f64,
    /// Samples per mesh period (default: `stiffness.samples_per_period` of the config).
    #[arg(long, value_name = "M", allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub samples: Option<usize>,
    /// Fourier harmonics (default: `dynamics.harmonics` of the config).
    #[arg(long, value_name = "H", allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub harmonics: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write CSV files and SVG plots to this directory (new or empty unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into a --out directory that already holds files: replace the files this command
    /// writes, leave every other file alone.
    #[arg(long)]
    pub force: bool,
}

/// Run `gearwear stiffness`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    let _out_lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d,
            "stiffness",
            args.force,
            &[],
        )?),
        None => None,
    };
    let config = Config::load(g.config.as_deref())?;
    let rep = report_for(
        config,
        args.wear_cycles,
        args.samples.map(|m| m as i64),
        args.harmonics.map(|h| h as i64),
        &flag_name,
    )?;
    if let Some(dir) = &args.out {
        rep.write(dir)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rep.summary)?);
    } else {
        print!("{}", rep.text(args.out.as_deref()));
    }
    Ok(())
}
