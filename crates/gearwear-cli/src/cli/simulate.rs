//! `gearwear simulate`: integrate one trajectory of the gear dynamics (CPU, f64), classify it,
//! print the verdict (or JSON), and optionally write its CSV files and plots.

use gearwear::config::Config;
use gearwear::simulation::inputs::{flag_name, SimulateInputs, StiffnessInput};
use std::path::PathBuf;

/// Flags of `gearwear simulate`. Every model flag defaults to the `[dynamics]` section of the
/// configuration, whose built-in default is the study's light-load case (`F_m = 0.04`,
/// `f_h = 0.1`, `w_h = 1`, `b = 0.5`, `xi = 0.05`, unworn).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mean load F_m (dimensionless; study: 0.04 light, 0.08 heavy).
    #[arg(long, allow_hyphen_values = true)]
    pub load: Option<f64>,
    /// Wear cycles N of the driven gear (Archard wear with the configured coefficient); 0 = unworn.
    #[arg(long, allow_hyphen_values = true)]
    pub wear_cycles: Option<f64>,
    /// Mesh frequency ratio w_h = omega_h / omega_n.
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<f64>,
    /// Damping ratio xi (>= 0).
    #[arg(long, allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Half backlash b (dimensionless, >= 0).
    #[arg(long, allow_hyphen_values = true)]
    pub backlash: Option<f64>,
    /// Excitation amplitude factor f_h.
    #[arg(long, allow_hyphen_values = true)]
    pub fh: Option<f64>,
    /// Excitation phase psi, rad.
    #[arg(long, allow_hyphen_values = true)]
    pub psi: Option<f64>,
    /// Initial displacement x(0).
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<f64>,
    /// Initial velocity x'(0).
    #[arg(long, allow_hyphen_values = true)]
    pub v0: Option<f64>,
    /// Mesh periods integrated, transient included.
    #[arg(long, allow_hyphen_values = true)]
    pub periods: Option<i64>,
    /// Mesh periods discarded as transient (< periods).
    #[arg(long, allow_hyphen_values = true)]
    pub transient: Option<i64>,
    /// RK4 steps per mesh period S.
    #[arg(long, allow_hyphen_values = true)]
    pub steps_per_period: Option<i64>,
    /// Fourier harmonics of the gear stiffness (when the stiffness is the gear physics' series).
    #[arg(long, allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub harmonics: Option<usize>,
    /// Normalised stiffness from a Fourier JSON file ({harmonics, a0, cos, sin, ...}) instead of
    /// the gear physics (then --wear-cycles is not allowed).
    #[arg(long, value_name = "FILE")]
    pub stiffness: Option<PathBuf>,
    /// Dynamic model (default `[dynamics] model`).
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<gearwear::dynamics::ModelKind>,
    /// Rerun with 2S steps per period and report whether the class or period changes.
    #[arg(long)]
    pub check_convergence: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write CSV files (time history, phase portrait, Poincaré points, spectrum), the four
    /// plots and summary.json into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into a --out directory that already holds files: replace the files this command
    /// writes, leave every other file alone.
    #[arg(long)]
    pub force: bool,
}

/// Run `gearwear simulate`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let _out_lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d,
            "simulate",
            args.force,
            &[],
        )?),
        None => None,
    };
    let config = Config::load(g.config.as_deref())?;
    // Two flags that exclude each other are refused before the file is read; the rest (the
    // model's refusal of a Fourier file, the values) is checked once, by the library.
    if args.stiffness.is_some() && args.wear_cycles.is_some() {
        anyhow::bail!("--stiffness FILE and --wear-cycles N exclude each other (a file's stiffness has no wear model)")
    }
    let stiffness = match &args.stiffness {
        Some(file) => StiffnessInput::from_file(file)?,
        None => StiffnessInput::Gear,
    };
    let inputs = SimulateInputs {
        load: args.load,
        wear_cycles: args.wear_cycles,
        omega: args.omega,
        damping: args.damping,
        backlash: args.backlash,
        fh: args.fh,
        psi: args.psi,
        x0: args.x0,
        v0: args.v0,
        periods: args.periods,
        transient: args.transient,
        steps_per_period: args.steps_per_period,
        harmonics: args.harmonics,
        stiffness,
        model: args.model,
    };
    let spec = inputs.resolve(&config, &flag_name)?;
    let sim = gearwear::simulation::simulate(&spec, args.check_convergence)?;
    let summary = sim.summary();
    if let Some(dir) = &args.out {
        let files = sim.write(dir, "", "gearwear simulate")?;
        if !args.json {
            eprintln!("wrote {} files to {}", files.len(), dir.display());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    print!("{}", sim.text());
    Ok(())
}
