//! `gearwear response`: frequency-response curves with up and down sweeps (state carried from
//! one value to the next), jumps and the hysteresis band; chains over loads and wear states run
//! side by side on the chosen backend.

use gearwear::config::Config;
use gearwear::dynamics::{ModelKind, Precision};
use gearwear::response::inputs::ResponseInputs;
use std::path::PathBuf;

/// Flags of `gearwear response`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The swept parameter and its values, NAME=LO:HI:N (NAME: omega, load or damping).
    #[arg(long, default_value = "omega=0.5:1.5:101")]
    pub sweep: String,
    /// Mean load F_m of the chains, one or comma-separated several (default: `dynamics.load`);
    /// `--load` as in every other command (`--loads` is accepted as its old name).
    #[arg(
        long = "load",
        visible_alias = "loads",
        value_name = "F",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub loads: Vec<f64>,
    /// Wear cycles of the chains, comma-separated (default: 0, unworn).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub wear_cycles: Vec<f64>,
    /// Dynamic model (default `[dynamics] model`).
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<ModelKind>,
    /// Mesh periods integrated at each value, from the state the previous value ended in.
    #[arg(long, default_value_t = 200)]
    pub periods: u32,
    /// Of those, periods settling before the record (default 120).
    #[arg(long)]
    pub transient: Option<u32>,
    /// Series samples per mesh period for the statistics (a divisor of the steps per period).
    #[arg(long, default_value_t = 64)]
    pub samples_per_period: u32,
    /// Where to integrate: cpu, gpu or auto.
    #[arg(long, default_value = "cpu")]
    pub backend: String,
    /// Arithmetic precision (f64 default; f32 on a GPU without SHADER_F64).
    #[arg(long, default_value = "f64")]
    pub precision: Precision,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write `response.csv`, `response.json` and `response.svg` into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory.
    #[arg(long)]
    pub force: bool,
}

/// Files written by `--out`.
const FILES: [&str; 3] = ["response.csv", "response.json", "response.svg"];

/// Run `gearwear response`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    let inputs = ResponseInputs {
        sweep: args.sweep,
        loads: args.loads,
        wear_cycles: args.wear_cycles,
        model: args.model,
        periods: args.periods,
        transient: args.transient,
        samples_per_period: args.samples_per_period,
        precision: args.precision,
        backend: args.backend,
    };
    let resolved = inputs.resolve(&config)?;
    // Claimed once every flag is checked: a refused run leaves no trace in --out.
    let _lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d, "response", args.force, &FILES,
        )?),
        None => None,
    };
    let run = resolved.run(&|w| eprintln!("warning: {w}"))?;
    if let Some(dir) = &args.out {
        run.write(dir)?;
        if !args.json {
            eprintln!("wrote {} to {}", FILES.join(", "), dir.display());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.json()?)?);
    } else {
        print!("{}", run.text());
    }
    Ok(())
}
