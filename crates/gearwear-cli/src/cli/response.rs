//! `gearwear response`: frequency-response curves with up and down sweeps (state carried from
//! one value to the next), jumps and the hysteresis band; chains over loads and wear states run
//! side by side on the chosen backend.

use gearwear::backend::select::{select_backend, BackendKind};
use gearwear::config::Config;
use gearwear::dynamics::recording_settings;
use gearwear::dynamics::{ModelKind, Precision, TrajectoryParams};
use gearwear::ensemble::sweep::Sweep;
use gearwear::error::Error;
use gearwear::io::csv::{Cell, CsvTable};
use gearwear::report::response_out;
use gearwear::response::{response, ResponseResult, ResponseSpec, SweptParam};
use std::path::{Path, PathBuf};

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

/// Periods of `--transient` when it is not given.
const DEFAULT_TRANSIENT: u32 = 120;

/// Files written by `--out`.
const FILES: [&str; 3] = ["response.csv", "response.json", "response.svg"];

/// Run `gearwear response`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    let d = &config.dynamics;
    let sweep = Sweep::parse(&args.sweep)?;
    let param = SweptParam::parse(sweep.param.name())?;
    gearwear::response::check_size(
        sweep.n,
        args.loads.len().max(1) * args.wear_cycles.len().max(1),
    )?;
    if param == SweptParam::Load && !args.loads.is_empty() {
        return Err(Error::invalid(
            "--load",
            format!("{:?}", args.loads),
            "not given with --sweep load=... (the sweep sets the load of every chain; leave \
             out --load)",
        )
        .into());
    }
    let values: Vec<f64> = (0..sweep.n).map(|k| sweep.value(k)).collect();
    let model = args.model.unwrap_or(d.model);
    let loads = if args.loads.is_empty() {
        vec![d.load]
    } else {
        args.loads.clone()
    };
    let cycles = if args.wear_cycles.is_empty() {
        vec![0.0]
    } else {
        args.wear_cycles.clone()
    };
    let s = d.steps_per_period;
    if args.samples_per_period == 0 || s % args.samples_per_period != 0 {
        return Err(Error::invalid(
            "--samples-per-period",
            args.samples_per_period,
            format!("a divisor of the steps per period ({s})"),
        )
        .into());
    }
    let transient = args.transient.unwrap_or(DEFAULT_TRANSIENT);
    if args.periods == 0 {
        return Err(Error::invalid("--periods", 0, "an integer >= 1").into());
    }
    if transient >= args.periods {
        return Err(match args.transient {
            Some(t) => Error::invalid("--transient", t, format!("< --periods ({})", args.periods)),
            None => Error::invalid(
                "--periods",
                args.periods,
                format!(
                    "> the default --transient ({DEFAULT_TRANSIENT}); pass a --transient below \
                     {} too",
                    args.periods
                ),
            ),
        }
        .into());
    }
    let mut tables = Vec::new();
    for &n in &cycles {
        // The multi-DOF model reads the pair-wise tables; its chains carry the whole state
        // (gear rotations, bearing translations, shafts) from value to value.
        let curve = gearwear::dynamics::curve::model_stiffness(&config, model, n)?;
        tables.push(curve.table(s)?);
    }
    let model_params = model.setup(&config)?.model_params;
    let mut chains = Vec::new();
    for &load in &loads {
        for k in 0..cycles.len() {
            let p = TrajectoryParams {
                load,
                stiffness_index: k as u32,
                model_params,
                ..d.params()
            };
            p.validate(tables.len())?;
            chains.push(p);
        }
    }
    let mut settings = recording_settings(s, args.periods, transient);
    settings.series_samples_per_period = args.samples_per_period;
    settings.series_periods = settings.recorded_periods();
    settings.precision = args.precision;
    let spec = ResponseSpec {
        model,
        tables,
        psi_rad: d.psi_rad,
        param,
        values,
        chains,
        settings,
    };
    spec.validate()?;
    let kind: BackendKind = args.backend.parse()?;
    // Claimed once every flag is checked: a refused run leaves no trace in --out.
    let _lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d, "response", args.force, &FILES,
        )?),
        None => None,
    };
    let (backend, warning) = select_backend(kind, None, args.precision)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let r = response(&spec, backend.as_ref())?;
    let chain_names: Vec<String> = loads
        .iter()
        .flat_map(|l| cycles.iter().map(move |n| format!("F_m = {l}, N = {n:e}")))
        .collect();
    let labels: Vec<String> = loads
        .iter()
        .flat_map(|&l| cycles.iter().map(move |&n| response_out::chain_label(l, n)))
        .collect();
    let json = to_json(&r, &spec, &chain_names, model)?;
    if let Some(dir) = &args.out {
        write(dir, &r, &json, &labels)?;
        if !args.json {
            eprintln!("wrote {} to {}", FILES.join(", "), dir.display());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
        return Ok(());
    }
    print!(
        "{}",
        response_out::response_text(&r, &labels, &model.to_string(), &backend.name())
    );
    Ok(())
}

/// The JSON of the keys: `steps` (with the swept name as the value's key), `jumps`,
/// `hysteresis`, the parameters.
fn to_json(
    r: &ResponseResult,
    spec: &ResponseSpec,
    chains: &[String],
    model: ModelKind,
) -> anyhow::Result<serde_json::Value> {
    let name = spec.param.name();
    let mut steps = Vec::new();
    for s in &r.steps {
        let mut v = serde_json::to_value(s)?;
        if let Some(o) = v.as_object_mut() {
            if let Some(x) = o.remove("value") {
                o.insert(name.to_string(), x);
            }
        }
        steps.push(v);
    }
    let p = &spec.chains[0];
    Ok(serde_json::json!({
        "format": gearwear::version::RESPONSE_FORMAT,
        "parameter": name,
        "model": model.to_string(),
        "chains": chains,
        "steps": steps,
        "jumps": serde_json::to_value(&r.jumps)?,
        "hysteresis": serde_json::to_value(&r.hysteresis)?,
        "periods_per_value": spec.settings.periods,
        "transient_per_value": spec.settings.transient,
        "series_samples_per_period": spec.settings.series_samples_per_period,
        "steps_per_period": spec.settings.steps_per_period,
        "damping": p.damping,
        "fh": p.fh,
        "backlash": p.backlash,
        "omega": p.omega,
    }))
}

fn write(
    dir: &Path,
    r: &ResponseResult,
    json: &serde_json::Value,
    chains: &[String],
) -> anyhow::Result<()> {
    let name = r.parameter.name();
    let mut csv = CsvTable::new(&[
        name,
        "direction",
        "chain",
        "mean",
        "rms",
        "peak_to_peak",
        "dynamic_factor",
        "contact_loss_fraction",
        "back_contact_fraction",
        "class",
        "period",
    ]);
    for s in &r.steps {
        csv.push(vec![
            Cell::Num(s.value),
            Cell::Text(format!("{:?}", s.direction).to_lowercase()),
            Cell::Int(s.chain as i64),
            Cell::Num(s.mean),
            Cell::Num(s.rms),
            Cell::Num(s.peak_to_peak),
            Cell::Num(s.dynamic_factor),
            Cell::Num(s.contact_loss_fraction),
            Cell::Num(s.back_contact_fraction),
            Cell::Text(s.class.clone()),
            s.period
                .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
        ]);
    }
    csv.write(&dir.join("response.csv"))?;
    gearwear::io::write_json_atomic(&dir.join("response.json"), json)?;
    let plot = response_out::response_plot(r, chains);
    plot.save_svg(&dir.join("response.svg"))?;
    Ok(())
}
