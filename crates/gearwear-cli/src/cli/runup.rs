//! `gearwear runup`: run-up and coast-down through the resonances (issue 22). The speed
//! ramps linearly (`--from-rpm`, `--to-rpm`, `--over` seconds or `--over-periods` mesh
//! periods) or follows a CSV profile (`--profile`, columns `time_s, driven_speed_rpm`); the
//! library checks the inputs, integrates the model with the phase the integral of the mesh
//! frequency ([`gearwear::response::runup`]) and, beside it, the stationary response of the
//! same range, and writes the files ([`gearwear::report::runup_inputs`]).

use gearwear::config::Config;
use gearwear::dynamics::ModelKind;
use gearwear::error::Error;
use gearwear::report::runup_inputs::{self, RunupInputs};
use std::path::PathBuf;

/// Flags of `gearwear runup`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Driven-gear speed at one end of a linear ramp, rpm.
    #[arg(long, allow_negative_numbers = true, value_name = "RPM")]
    pub from_rpm: Option<f64>,
    /// Driven-gear speed at the other end, rpm.
    #[arg(long, allow_negative_numbers = true, value_name = "RPM")]
    pub to_rpm: Option<f64>,
    /// Duration of the linear ramp, s.
    #[arg(long, allow_negative_numbers = true, value_name = "SECONDS")]
    pub over: Option<f64>,
    /// Duration of the linear ramp in mesh periods (the phase it advances over 2 pi).
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N",
        conflicts_with = "over"
    )]
    pub over_periods: Option<f64>,
    /// A speed profile instead of the linear ramp: CSV with columns time_s, driven_speed_rpm.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["from_rpm", "to_rpm", "over", "over_periods"])]
    pub profile: Option<PathBuf>,
    /// `up` (increasing speed; a profile as given), `down` (decreasing; a profile reversed in
    /// time) or `both`.
    #[arg(long, default_value = "both")]
    pub direction: String,
    /// Dynamic model (default `[dynamics] model`).
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<ModelKind>,
    /// Mean load F_m (default `dynamics.load`).
    #[arg(long, allow_negative_numbers = true)]
    pub load: Option<f64>,
    /// Wear cycles of the stiffness state (0: unworn).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wear_cycles: f64,
    /// Mesh periods at the start speed before the ramp (not recorded).
    #[arg(long, default_value_t = 200)]
    pub settle_periods: u32,
    /// Mesh periods of one statistics window.
    #[arg(long, default_value_t = 10)]
    pub window_periods: u32,
    /// Mesh periods from one window's start to the next's (sliding windows).
    #[arg(long, default_value_t = 2)]
    pub hop_periods: u32,
    /// A tabulated curve (exact, pair-wise) is tabulated at this many times the 2S nodes and
    /// interpolated linearly.
    #[arg(long, default_value_t = 8)]
    pub table_oversample: u32,
    /// Values of the stationary response computed beside the ramps (0: none).
    #[arg(long, default_value_t = 41)]
    pub stationary: u32,
    /// Where to integrate: cpu (gpu: not yet).
    #[arg(long, default_value = "cpu")]
    pub backend: String,
    /// Rerun every ramp at twice the steps per period and compare the envelopes and the jump
    /// speeds (the measured difference in runup.json and the text; a difference beyond the
    /// stated tolerance is reported as not converged).
    #[arg(long)]
    pub check_convergence: bool,
    /// An ensemble of ramps: a CSV file, one ramp per row, whose columns (label, from_rpm,
    /// to_rpm, over_s, over_periods, load, wear_cycles; empty: this command's value) replace
    /// the flags; the ramps run in parallel, --out gets LABEL.runup.* per ramp and ramps.csv.
    #[arg(long, value_name = "FILE", conflicts_with = "profile")]
    pub ramps: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write `runup.csv`, `runup.json` and `runup.svg` into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory.
    #[arg(long)]
    pub force: bool,
}

/// The library's inputs of the flags.
fn inputs(a: &Args) -> RunupInputs {
    RunupInputs {
        from_rpm: a.from_rpm,
        to_rpm: a.to_rpm,
        over_s: a.over,
        over_periods: a.over_periods,
        profile: a.profile.clone(),
        direction: a.direction.clone(),
        model: a.model,
        load: a.load,
        wear_cycles: a.wear_cycles,
        settle_periods: a.settle_periods,
        window_periods: a.window_periods,
        hop_periods: a.hop_periods,
        table_oversample: a.table_oversample,
        stationary: a.stationary,
        check_convergence: a.check_convergence,
    }
}

/// Run `gearwear runup`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    check_backend(&args.backend)?;
    if let Some(file) = &args.ramps {
        let e = gearwear::report::runup_ensemble::run_file(
            &config,
            &inputs(&args),
            file,
            args.out.as_deref(),
            args.force,
        )?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&e.json())?);
        } else {
            print!("{}", e.text());
        }
        return Ok(());
    }
    let prepared = runup_inputs::prepare(&config, &inputs(&args))?;
    // Claimed once every flag is checked: a refused run leaves no trace in --out.
    let _lock = match &args.out {
        Some(dir) => Some(gearwear::io::outdir::OutputDir::for_files(
            dir,
            "runup",
            args.force,
            &runup_inputs::FILES,
        )?),
        None => None,
    };
    let r = prepared.run()?;
    if let Some(dir) = &args.out {
        runup_inputs::write(dir, &r)?;
        if !args.json {
            eprintln!(
                "wrote {} to {}",
                runup_inputs::FILES.join(", "),
                dir.display()
            );
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r.json)?);
    } else {
        print!("{}", r.text());
    }
    Ok(())
}

/// Only the CPU path exists so far.
fn check_backend(backend: &str) -> anyhow::Result<()> {
    match backend {
        "cpu" | "auto" => Ok(()),
        "gpu" => Err(Error::invalid(
            "--backend",
            "gpu",
            "cpu (auto runs on the CPU): the GPU path of runup is not yet built (issue 22)",
        )
        .into()),
        other => Err(Error::invalid("--backend", format!("`{other}`"), "cpu, gpu or auto").into()),
    }
}
