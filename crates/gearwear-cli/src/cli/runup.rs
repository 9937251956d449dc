//! `gearwear runup`: run-up and coast-down through the resonances (issue 22). The speed
//! ramps linearly (`--from-rpm`, `--to-rpm`, `--over` seconds or `--over-periods` mesh
//! periods) or follows a CSV profile (`--profile`, columns `time_s, driven_speed_rpm`); the
//! library integrates the model with the phase the integral of the mesh frequency
//! ([`gearwear::response::runup`]) and, beside it, the stationary response of the same range.

use gearwear::backend::cpu::CpuBackend;
use gearwear::config::Config;
use gearwear::dynamics::{ModelKind, StiffnessRepresentation, TrajectoryParams};
use gearwear::error::Error;
use gearwear::io::csv::{Cell, CsvTable};
use gearwear::report::runup_out;
use gearwear::report::trajectory::{self, recording_settings, StiffnessCurve};
use gearwear::response::runup::{
    interpolation_error, runup, InterpolationError, PhaseCurve, RunupRun, RunupSpec,
};
use gearwear::response::runup_profile::{self as prof, SpeedProfile, SpeedScale};
use gearwear::response::{response, ResponseResult, ResponseSpec, SweptParam};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

/// Files written by `--out`.
const FILES: [&str; 3] = ["runup.csv", "runup.json", "runup.svg"];

/// Largest `--table-oversample`.
const MAX_OVERSAMPLE: u32 = 64;

/// The ramps to run: labels and profiles.
struct Ramps {
    runs: Vec<(String, SpeedProfile)>,
    inputs: serde_json::Value,
}

/// Run `gearwear runup`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    let d = &config.dynamics;
    check_backend(&args.backend)?;
    let model = args.model.unwrap_or(d.model);
    let scale = SpeedScale::from_config(&config)?;
    let ramps = ramps(&args, &scale)?;
    let params = TrajectoryParams {
        load: args.load.unwrap_or(d.load),
        model_params: model.setup(&config)?.model_params,
        ..d.params()
    };
    params.validate(1)?;
    let (curve, interp) = phase_curve(&config, model, &args)?;
    let specs = specs_of(&ramps, &args, &config, model, &curve, params)?;
    let st_spec = stationary_spec(&config, model, &args, params, &specs)?;
    // Claimed once every flag is checked: a refused run leaves no trace in --out.
    let _lock = match &args.out {
        Some(dir) => Some(gearwear::io::outdir::OutputDir::for_files(
            dir, "runup", args.force, &FILES,
        )?),
        None => None,
    };
    let results = run_ramps(&specs)?;
    let stationary = match &st_spec {
        Some(sp) => Some(response(sp, &CpuBackend::new())?),
        None => None,
    };
    let labelled: Vec<(String, &RunupRun)> = specs
        .iter()
        .zip(&results)
        .map(|((l, _), r)| (l.clone(), r))
        .collect();
    let json = to_json(
        &labelled,
        &specs,
        &ramps,
        &scale,
        interp.as_ref(),
        stationary.as_ref(),
        model,
    )?;
    if let Some(dir) = &args.out {
        write(dir, &labelled, &json, &scale, stationary.as_ref())?;
        if !args.json {
            eprintln!("wrote {} to {}", FILES.join(", "), dir.display());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print!(
            "{}",
            runup_out::runup_text(&labelled, stationary.as_ref(), &scale)
        );
    }
    Ok(())
}

/// One spec per ramp, each checked.
fn specs_of(
    ramps: &Ramps,
    args: &Args,
    config: &Config,
    model: ModelKind,
    curve: &PhaseCurve,
    params: TrajectoryParams,
) -> anyhow::Result<Vec<(String, RunupSpec)>> {
    let d = &config.dynamics;
    let mut out = Vec::new();
    for (label, p) in &ramps.runs {
        let spec = RunupSpec {
            model,
            curve: curve.clone(),
            params,
            psi_rad: d.psi_rad,
            steps_per_period: d.steps_per_period,
            profile: p.clone(),
            settle_periods: args.settle_periods,
            window_periods: args.window_periods,
            hop_periods: args.hop_periods,
            divergence_bound: 1e6,
            initial_state: None,
        };
        spec.validate()?;
        out.push((label.clone(), spec));
    }
    Ok(out)
}

/// The ramps, each on a thread of its own.
fn run_ramps(specs: &[(String, RunupSpec)]) -> anyhow::Result<Vec<RunupRun>> {
    let results = std::thread::scope(|s| {
        let handles: Vec<_> = specs
            .iter()
            .map(|(_, sp)| s.spawn(move || runup(sp)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a ramp thread panicked"))
            .collect::<Result<Vec<RunupRun>, _>>()
    })?;
    Ok(results)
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

/// The ramps of the flags: a linear ramp or a CSV profile, in the asked directions.
fn ramps(args: &Args, scale: &SpeedScale) -> anyhow::Result<Ramps> {
    let (up, down) = match args.direction.as_str() {
        "up" => (true, false),
        "down" => (false, true),
        "both" => (true, true),
        other => {
            return Err(
                Error::invalid("--direction", format!("`{other}`"), "up, down or both").into(),
            )
        }
    };
    let (forward, inputs) = match &args.profile {
        Some(path) => {
            let points = prof::read_profile_csv(path)?;
            let p = scale.profile(&points)?;
            let inputs = json!({
                "kind": "csv",
                "file": path.display().to_string(),
                "points": points.len(),
                "duration_s": points[points.len() - 1][0] - points[0][0],
            });
            (p, inputs)
        }
        None => linear(args, scale)?,
    };
    let mut runs = Vec::new();
    if up {
        runs.push(("up".to_string(), forward.clone()));
    }
    if down {
        runs.push(("down".to_string(), forward.reversed()));
    }
    Ok(Ramps { runs, inputs })
}

/// The linear ramp from the lower to the higher of `--from-rpm`, `--to-rpm`.
fn linear(args: &Args, scale: &SpeedScale) -> anyhow::Result<(SpeedProfile, serde_json::Value)> {
    let need = |v: Option<f64>, flag: &str| {
        v.ok_or_else(|| {
            Error::invalid(
                flag,
                "absent",
                "a driven speed, rpm (or give --profile FILE)",
            )
        })
    };
    let (from, to) = (
        need(args.from_rpm, "--from-rpm")?,
        need(args.to_rpm, "--to-rpm")?,
    );
    prof::check_speed_rpm("--from-rpm", from)?;
    prof::check_speed_rpm("--to-rpm", to)?;
    if from == to {
        return Err(Error::invalid(
            "--to-rpm",
            to,
            format!(
                "a speed other than --from-rpm ({from}): a constant speed is `gearwear simulate`"
            ),
        )
        .into());
    }
    let (lo, hi) = (from.min(to), from.max(to));
    let (w0, w1) = (scale.omega_of_rpm(lo), scale.omega_of_rpm(hi));
    let positive = |flag: &str, v: f64, unit: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(Error::invalid(
                flag,
                gearwear::error::fmt_num(v),
                format!("> 0 and finite ({unit})"),
            ))
        }
    };
    let (tau, over_s) = match (args.over, args.over_periods) {
        (Some(s), None) => {
            let s = positive("--over", s, "seconds")?;
            (scale.tau_of_s(s), s)
        }
        (None, Some(n)) => {
            let n = positive("--over-periods", n, "mesh periods")?;
            let tau = 2.0 * n * std::f64::consts::TAU / (w0 + w1);
            (tau, scale.s_of_tau(tau))
        }
        _ => {
            return Err(Error::invalid(
                "--over",
                "absent",
                "the ramp's duration: --over SECONDS or --over-periods N",
            )
            .into())
        }
    };
    let inputs = json!({
        "kind": "linear",
        "from_rpm": lo,
        "to_rpm": hi,
        "duration_s": over_s,
        "duration_periods": 0.5 * (w0 + w1) * tau / std::f64::consts::TAU,
    });
    Ok((SpeedProfile::linear(w0, w1, tau)?, inputs))
}

/// The model's phase channels at any phase: a Fourier series exactly; a tabulated curve at
/// `--table-oversample` x 2S nodes, with its measured interpolation error.
fn phase_curve(
    config: &Config,
    model: ModelKind,
    args: &Args,
) -> anyhow::Result<(PhaseCurve, Option<InterpolationError>)> {
    let d = &config.dynamics;
    let ov = args.table_oversample;
    if !(1..=MAX_OVERSAMPLE).contains(&ov) {
        return Err(Error::invalid(
            "--table-oversample",
            ov,
            format!("an integer in [1, {MAX_OVERSAMPLE}]"),
        )
        .into());
    }
    let curve: StiffnessCurve = trajectory::model_stiffness(config, model, args.wear_cycles)?;
    // One mesh stiffness as a Fourier series: evaluated exactly at every phase.
    if !model.per_pair() && d.stiffness == StiffnessRepresentation::Fourier {
        return Ok((
            PhaseCurve::Exact(Arc::new(move |y| vec![curve.eval(y)])),
            None,
        ));
    }
    let s = d.steps_per_period;
    let s_tab = s
        .checked_mul(ov)
        .filter(|v| v.checked_mul(2).is_some_and(|v2| v2 <= 65536));
    let Some(s_tab) = s_tab else {
        return Err(Error::invalid(
            "--table-oversample",
            ov,
            format!(
                "at most {} with {s} steps per period (65536 / (2S))",
                65536 / (2 * s)
            ),
        )
        .into());
    };
    let table = curve.table(s_tab)?;
    let err = interpolation_error(&table, &curve.table(2 * s_tab)?)?;
    Ok((PhaseCurve::Table(table), Some(err)))
}

/// The stationary response over the ramps' range (`--stationary` values), or none.
fn stationary_spec(
    config: &Config,
    model: ModelKind,
    args: &Args,
    params: TrajectoryParams,
    specs: &[(String, RunupSpec)],
) -> anyhow::Result<Option<ResponseSpec>> {
    let n = args.stationary;
    if n == 0 {
        return Ok(None);
    }
    if n == 1 || n as u64 > gearwear::response::MAX_VALUES {
        return Err(Error::invalid(
            "--stationary",
            n,
            format!(
                "0 (none) or an integer in [2, {}]",
                gearwear::response::MAX_VALUES
            ),
        )
        .into());
    }
    let (lo, hi) = specs
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), (_, s)| {
            let (l, h) = s.profile.omega_range();
            (a.min(l), b.max(h))
        });
    let d = &config.dynamics;
    let curve = trajectory::model_stiffness(config, model, args.wear_cycles)?;
    let s = d.steps_per_period;
    let mut settings = recording_settings(s, 200, 120);
    settings.series_samples_per_period = if s % 64 == 0 { 64 } else { s };
    settings.series_periods = settings.recorded_periods();
    let values = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    Ok(Some(ResponseSpec {
        model,
        tables: vec![curve.table(s)?],
        psi_rad: d.psi_rad,
        param: SweptParam::Omega,
        values,
        chains: vec![params],
        settings,
    }))
}

/// The JSON summary: inputs, per ramp its numbers and jumps, the stationary jumps.
fn to_json(
    runs: &[(String, &RunupRun)],
    specs: &[(String, RunupSpec)],
    ramps: &Ramps,
    scale: &SpeedScale,
    interp: Option<&InterpolationError>,
    stationary: Option<&ResponseResult>,
    model: ModelKind,
) -> anyhow::Result<serde_json::Value> {
    let sp = &specs[0].1;
    let jump = |tau: f64, omega: f64, before: f64, after: f64| {
        json!({
            "time_s": scale.s_of_tau(tau),
            "omega": omega,
            "driven_speed_rpm": scale.rpm_of_omega(omega),
            "peak_to_peak_before": before,
            "peak_to_peak_after": after,
        })
    };
    let ramps_json: Vec<serde_json::Value> = runs
        .iter()
        .map(|(label, r)| {
            json!({
                "direction": label,
                "steps": r.steps,
                "step_tau": r.step_tau,
                "omega_ref": r.omega_ref,
                "slowest_steps_per_period": r.slowest_steps_per_period,
                "windows": r.windows.len(),
                "jumps": r.jumps.iter().map(|j| jump(j.tau, j.omega, j.peak_to_peak_before, j.peak_to_peak_after)).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut v = json!({
        "format": gearwear::version::RUNUP_FORMAT,
        "model": model.to_string(),
        "profile": ramps.inputs,
        "load": sp.params.load,
        "damping": sp.params.damping,
        "fh": sp.params.fh,
        "backlash": sp.params.backlash,
        "psi_rad": sp.psi_rad,
        "omega_per_rpm": scale.omega_per_rpm,
        "natural_frequency_rad_s": scale.natural_frequency_rad_s,
        "steps_per_period_at_fastest": sp.steps_per_period,
        "settle_periods": sp.settle_periods,
        "window_periods": sp.window_periods,
        "hop_periods": sp.hop_periods,
        "stiffness_evaluation": match &sp.curve {
            PhaseCurve::Exact(_) => "exact (Fourier series at every phase)".to_string(),
            PhaseCurve::Table(t) => format!("table of {} nodes per period, linear interpolation", t.nodes()),
        },
        "ramps": ramps_json,
    });
    if let Some(e) = interp {
        v["interpolation_error"] = serde_json::to_value(e)?;
    }
    if let Some(st) = stationary {
        v["stationary_jumps"] = serde_json::to_value(
            st.jumps
                .iter()
                .filter(|j| j.quantity == "peak_to_peak")
                .collect::<Vec<_>>(),
        )?;
    }
    Ok(v)
}

fn write(
    dir: &Path,
    runs: &[(String, &RunupRun)],
    json: &serde_json::Value,
    scale: &SpeedScale,
    stationary: Option<&ResponseResult>,
) -> anyhow::Result<()> {
    let mut csv = CsvTable::new(&[
        "direction",
        "first_period",
        "time_s",
        "omega",
        "driven_speed_rpm",
        "x_min",
        "x_max",
        "peak_to_peak",
        "mean",
        "rms",
        "dynamic_factor",
        "contact_loss_fraction",
        "back_contact_fraction",
    ]);
    for (label, r) in runs {
        for w in &r.windows {
            csv.push(vec![
                Cell::Text(label.clone()),
                Cell::Int(w.first_period as i64),
                Cell::Num(scale.s_of_tau(w.tau)),
                Cell::Num(w.omega),
                Cell::Num(scale.rpm_of_omega(w.omega)),
                Cell::Num(w.x_min),
                Cell::Num(w.x_max),
                Cell::Num(w.peak_to_peak()),
                Cell::Num(w.mean),
                Cell::Num(w.rms),
                Cell::Num(w.dynamic_factor),
                Cell::Num(w.contact_loss_fraction),
                Cell::Num(w.back_contact_fraction),
            ]);
        }
    }
    csv.write(&dir.join("runup.csv"))?;
    gearwear::io::write_json_atomic(&dir.join("runup.json"), json)?;
    runup_out::runup_plot(runs, stationary).save_svg(&dir.join("runup.svg"))?;
    Ok(())
}
