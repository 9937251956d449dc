//! `gearwear runup`'s inputs as a user gives them (issue 22), checked and resolved into the
//! ramps' [`RunupSpec`]s and the stationary response beside them ([`prepare`]), then run
//! ([`Prepared::run`]: the ramps each on a thread, the JSON summary) and written ([`write()`]).
//! The command line (fields are flags, `--from-rpm`) and the Python package (keyword
//! arguments, `from_rpm`; a field named as a flag is renamed there) both go through here, so
//! that both accept and refuse the same values with the same messages and give the same JSON.

use crate::backend::cpu::CpuBackend;
use crate::config::Config;
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::recording_settings;
use crate::dynamics::{ModelKind, StiffnessRepresentation, TrajectoryParams};
use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::response::runup::{
    interpolation_error, runup_checked, InterpolationError, PhaseCurve, RunupRun, RunupSpec,
};
use crate::response::runup_profile::{self as prof, SpeedProfile, SpeedScale};
use crate::response::{response, ResponseResult, ResponseSpec, SweptParam};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Files [`write()`] writes.
pub const FILES: [&str; 3] = ["runup.csv", "runup.json", "runup.svg"];

/// Largest `table_oversample`.
pub const MAX_OVERSAMPLE: u32 = 64;

/// The inputs of one `gearwear runup` (the flags' defaults in [`Default`]).
#[derive(Debug, Clone)]
pub struct RunupInputs {
    /// Driven-gear speed at one end of a linear ramp, rpm.
    pub from_rpm: Option<f64>,
    /// At the other end, rpm.
    pub to_rpm: Option<f64>,
    /// The linear ramp's duration, s (`--over`).
    pub over_s: Option<f64>,
    /// Or in mesh periods.
    pub over_periods: Option<f64>,
    /// A CSV speed profile instead (`time_s, driven_speed_rpm`).
    pub profile: Option<PathBuf>,
    /// `up`, `down` or `both`.
    pub direction: String,
    /// The model (default `[dynamics] model`).
    pub model: Option<ModelKind>,
    /// Mean load F_m (default `dynamics.load`).
    pub load: Option<f64>,
    /// Wear cycles of the stiffness state.
    pub wear_cycles: f64,
    /// Mesh periods at the start speed before the ramp.
    pub settle_periods: u32,
    /// Mesh periods of one window.
    pub window_periods: u32,
    /// Mesh periods from one window's start to the next's.
    pub hop_periods: u32,
    /// A tabulated curve at this many times the 2S nodes.
    pub table_oversample: u32,
    /// Values of the stationary response beside the ramps (0: none).
    pub stationary: u32,
    /// Every ramp also at `2S`, compared ([`crate::response::runup::check_convergence`]).
    pub check_convergence: bool,
}

impl Default for RunupInputs {
    fn default() -> Self {
        RunupInputs {
            from_rpm: None,
            to_rpm: None,
            over_s: None,
            over_periods: None,
            profile: None,
            direction: "both".into(),
            model: None,
            load: None,
            wear_cycles: 0.0,
            settle_periods: 200,
            window_periods: 10,
            hop_periods: 2,
            table_oversample: 8,
            stationary: 41,
            check_convergence: false,
        }
    }
}

/// The ramps to run: labels and profiles.
struct Ramps {
    runs: Vec<(String, SpeedProfile)>,
    inputs: serde_json::Value,
}

/// A checked run, ready to go.
pub struct Prepared {
    ramps: Ramps,
    specs: Vec<(String, RunupSpec)>,
    stationary: Option<ResponseSpec>,
    interp: Option<InterpolationError>,
    scale: SpeedScale,
    model: ModelKind,
    check: bool,
}

/// What a run gives: the ramps, the stationary response, the JSON summary.
pub struct RunupResult {
    /// Per ramp its label (`up`, `down`) and run.
    pub runs: Vec<(String, RunupRun)>,
    /// The stationary response beside them.
    pub stationary: Option<ResponseResult>,
    /// The summary (`runup.json`, `--json`).
    pub json: serde_json::Value,
    /// Seconds and rpm of the run.
    pub scale: SpeedScale,
}

impl RunupResult {
    /// The runs as `(label, run)` references.
    pub fn labelled(&self) -> Vec<(String, &RunupRun)> {
        self.runs.iter().map(|(l, r)| (l.clone(), r)).collect()
    }

    /// The text `gearwear runup` prints.
    pub fn text(&self) -> String {
        super::runup_out::runup_text(&self.labelled(), self.stationary.as_ref(), &self.scale)
    }
}

/// Check every input against `config` and build the ramps' specs.
pub fn prepare(config: &Config, args: &RunupInputs) -> Result<Prepared> {
    let d = &config.dynamics;
    let model = args.model.unwrap_or(d.model);
    let scale = SpeedScale::from_config(config)?;
    let ramps = ramps(args, &scale)?;
    let params = TrajectoryParams {
        load: args.load.unwrap_or(d.load),
        model_params: model.setup(config)?.model_params,
        ..d.params()
    };
    params.validate(1)?;
    let (curve, interp) = phase_curve(config, model, args)?;
    let specs = specs_of(&ramps, args, config, model, &curve, params)?;
    let stationary = stationary_spec(config, model, args, params, &specs)?;
    Ok(Prepared {
        ramps,
        specs,
        stationary,
        interp,
        scale,
        model,
        check: args.check_convergence,
    })
}

impl Prepared {
    /// Run the ramps (each on a thread of its own) and the stationary response.
    pub fn run(self) -> Result<RunupResult> {
        let check = self.check;
        let results = std::thread::scope(|s| {
            let handles: Vec<_> = self
                .specs
                .iter()
                .map(|(_, sp)| s.spawn(move || runup_checked(sp, check)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a ramp thread panicked"))
                .collect::<Result<Vec<RunupRun>>>()
        })?;
        let stationary = match &self.stationary {
            Some(sp) => Some(response(sp, &CpuBackend::new())?),
            None => None,
        };
        let runs: Vec<(String, RunupRun)> = self
            .specs
            .iter()
            .zip(results)
            .map(|((l, _), r)| (l.clone(), r))
            .collect();
        let labelled: Vec<(String, &RunupRun)> = runs.iter().map(|(l, r)| (l.clone(), r)).collect();
        let json = to_json(
            &labelled,
            &self.specs,
            &self.ramps,
            &self.scale,
            self.interp.as_ref(),
            stationary.as_ref(),
            self.model,
        )?;
        Ok(RunupResult {
            runs,
            stationary,
            json,
            scale: self.scale,
        })
    }
}

fn to_value(v: &impl serde::Serialize) -> Result<serde_json::Value> {
    serde_json::to_value(v)
        .map_err(|e| Error::Inconsistent(format!("runup: cannot serialise a result: {e}")))
}

/// One spec per ramp, each checked.
fn specs_of(
    ramps: &Ramps,
    args: &RunupInputs,
    config: &Config,
    model: ModelKind,
    curve: &PhaseCurve,
    params: TrajectoryParams,
) -> Result<Vec<(String, RunupSpec)>> {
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

/// The ramps of the inputs: a linear ramp or a CSV profile, in the asked directions.
fn ramps(args: &RunupInputs, scale: &SpeedScale) -> Result<Ramps> {
    let (up, down) = match args.direction.as_str() {
        "up" => (true, false),
        "down" => (false, true),
        "both" => (true, true),
        other => {
            return Err(Error::invalid(
                "--direction",
                format!("`{other}`"),
                "up, down or both",
            ))
        }
    };
    let (forward, inputs) = match &args.profile {
        Some(path) => {
            // The command line's parser refuses these together; the library's other callers
            // (Python) get the same refusal here.
            let linear = [
                ("--from-rpm", args.from_rpm),
                ("--to-rpm", args.to_rpm),
                ("--over", args.over_s),
                ("--over-periods", args.over_periods),
            ];
            if let Some((flag, Some(v))) = linear.iter().find(|(_, v)| v.is_some()) {
                return Err(Error::invalid(
                    *flag,
                    crate::error::fmt_num(*v),
                    format!("not together with --profile {}", path.display()),
                ));
            }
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
fn linear(args: &RunupInputs, scale: &SpeedScale) -> Result<(SpeedProfile, serde_json::Value)> {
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
        ));
    }
    let (lo, hi) = (from.min(to), from.max(to));
    let (w0, w1) = (scale.omega_of_rpm(lo), scale.omega_of_rpm(hi));
    let positive = |flag: &str, v: f64, unit: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(Error::invalid(
                flag,
                crate::error::fmt_num(v),
                format!("> 0 and finite ({unit})"),
            ))
        }
    };
    let (tau, over_s) = match (args.over_s, args.over_periods) {
        (Some(s), None) => {
            let s = positive("--over", s, "seconds")?;
            (scale.tau_of_s(s), s)
        }
        (None, Some(n)) => {
            let n = positive("--over-periods", n, "mesh periods")?;
            let tau = 2.0 * n * std::f64::consts::TAU / (w0 + w1);
            (tau, scale.s_of_tau(tau))
        }
        (Some(_), Some(n)) => {
            return Err(Error::invalid(
                "--over-periods",
                crate::error::fmt_num(n),
                "not together with --over (one duration: seconds or mesh periods)",
            ))
        }
        (None, None) => {
            return Err(Error::invalid(
                "--over",
                "absent",
                "the ramp's duration: --over SECONDS or --over-periods N",
            ))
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
    args: &RunupInputs,
) -> Result<(PhaseCurve, Option<InterpolationError>)> {
    let d = &config.dynamics;
    let ov = args.table_oversample;
    if !(1..=MAX_OVERSAMPLE).contains(&ov) {
        return Err(Error::invalid(
            "--table-oversample",
            ov,
            format!("an integer in [1, {MAX_OVERSAMPLE}]"),
        ));
    }
    let curve: StiffnessCurve =
        crate::dynamics::curve::model_stiffness(config, model, args.wear_cycles)?;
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
        ));
    };
    let table = curve.table(s_tab)?;
    let err = interpolation_error(&table, &curve.table(2 * s_tab)?)?;
    Ok((PhaseCurve::Table(table), Some(err)))
}

/// The stationary response over the ramps' range (`--stationary` values), or none.
fn stationary_spec(
    config: &Config,
    model: ModelKind,
    args: &RunupInputs,
    params: TrajectoryParams,
    specs: &[(String, RunupSpec)],
) -> Result<Option<ResponseSpec>> {
    let n = args.stationary;
    if n == 0 {
        return Ok(None);
    }
    if n == 1 || n as u64 > crate::response::MAX_VALUES {
        return Err(Error::invalid(
            "--stationary",
            n,
            format!(
                "0 (none) or an integer in [2, {}]",
                crate::response::MAX_VALUES
            ),
        ));
    }
    let (lo, hi) = specs
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), (_, s)| {
            let (l, h) = s.profile.omega_range();
            (a.min(l), b.max(h))
        });
    let d = &config.dynamics;
    let curve = crate::dynamics::curve::model_stiffness(config, model, args.wear_cycles)?;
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
) -> Result<serde_json::Value> {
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
            let mut v = json!({
                "direction": label,
                "steps": r.steps,
                "step_tau": r.step_tau,
                "omega_ref": r.omega_ref,
                "slowest_steps_per_period": r.slowest_steps_per_period,
                "windows": r.windows.len(),
                "jumps": r.jumps.iter().map(|j| jump(j.tau, j.omega, j.peak_to_peak_before, j.peak_to_peak_after)).collect::<Vec<_>>(),
            });
            if let Some(c) = &r.convergence {
                v["convergence"] = to_value(c)?;
            }
            Ok(v)
        })
        .collect::<Result<_>>()?;
    let mut v = json!({
        "format": crate::version::RUNUP_FORMAT,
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
        v["interpolation_error"] = to_value(e)?;
    }
    if let Some(st) = stationary {
        v["stationary_jumps"] = to_value(
            &st.jumps
                .iter()
                .filter(|j| j.quantity == "peak_to_peak")
                .collect::<Vec<_>>(),
        )?;
    }
    Ok(v)
}

/// Write [`FILES`] of `res` into `dir` (atomic writes; the caller claims the directory).
pub fn write(dir: &Path, res: &RunupResult) -> Result<()> {
    write_prefixed(dir, "", res)
}

/// [`write()`] with every file name prefixed by `prefix` (`LABEL.` for a ramp of an ensemble,
/// [`super::runup_ensemble`]).
pub fn write_prefixed(dir: &Path, prefix: &str, res: &RunupResult) -> Result<()> {
    let labelled = res.labelled();
    let runs = &labelled[..];
    let (json, scale, stationary) = (&res.json, &res.scale, res.stationary.as_ref());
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
    csv.write(&dir.join(format!("{prefix}runup.csv")))?;
    crate::io::write_json_atomic(&dir.join(format!("{prefix}runup.json")), json)?;
    super::runup_out::runup_plot(runs, stationary)
        .save_svg(&dir.join(format!("{prefix}runup.svg")))?;
    Ok(())
}
