//! `gearwear tribology`: the lubricated contact along the path of contact (film thickness,
//! lambda, friction, power loss, flash temperature, subsurface stress) with the LTCA's load
//! sharing; CSV, JSON and SVG plots with `--out DIR`. Needs `[lubricant]` in the config.

use super::Global;
use gearwear::config::Config;
use gearwear::contact::MeshContact;
use gearwear::error::{check_positive, Error};
use gearwear::io::csv::CsvTable;
use gearwear::lubrication::{analyse, Tribology};
use gearwear::plot::Plot;
use gearwear::study::contact_summary::wear_states;
use gearwear::wear::check_cycles;
use std::path::{Path, PathBuf};

/// Flags of `gearwear tribology`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Torque on the driving gear, N m (default: `operating.torque_nm` of the config).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub torque_nm: Option<f64>,
    /// Oil temperature, degC (default: `lubricant.oil_temperature_c` of the config).
    #[arg(long, value_name = "C", allow_negative_numbers = true)]
    pub oil_temperature_c: Option<f64>,
    /// Wear the profiles for N cycles first (as `gearwear contact --wear-cycles`).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub wear_cycles: f64,
    /// Mesh positions per mesh period (default: `stiffness.samples_per_period`).
    #[arg(long, value_name = "M")]
    pub samples: Option<usize>,
    /// Oil temperatures (degC, comma separated) of the comparison plot written with --out.
    #[arg(
        long,
        value_name = "C,C,..",
        value_delimiter = ',',
        default_value = "40,70,100"
    )]
    pub compare_temperatures_c: Vec<f64>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write CSV, JSON and SVG plots to this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory (other files are kept).
    #[arg(long)]
    pub force: bool,
}

/// The files `--out` writes.
const FILES: [&str; 6] = [
    "tribology.csv",
    "tribology.json",
    "film_lambda.svg",
    "friction_power.svg",
    "flash_temperature.svg",
    "lambda_oil_temperatures.svg",
];

/// Run `gearwear tribology`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    let _lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d,
            "tribology",
            args.force,
            &FILES,
        )?),
        None => None,
    };
    let mut config = Config::load(g.config.as_deref())?;
    if config.lubricant.is_none() {
        return Err(Error::invalid(
            "lubricant",
            "missing",
            "a [lubricant] section in the --config file (docs/config.md)",
        )
        .into());
    }
    if let Some(t) = args.torque_nm {
        check_positive("--torque-nm", t)?;
        config.operating.torque_nm = t;
    }
    if let Some(t) = args.oil_temperature_c {
        if let Some(l) = config.lubricant.as_mut() {
            l.oil_temperature_c = t;
        }
        config
            .validate()
            .map_err(|e| rename(e, "--oil-temperature-c"))?;
    }
    let n = check_cycles("--wear-cycles", args.wear_cycles)?;
    let m = args.samples.unwrap_or(config.stiffness.samples_per_period);
    let worn = wear_states(&config, &[n])?;
    let wr = worn[0].as_ref().map(|w| [&w[0], &w[1]]);
    let mc = MeshContact::new(&config, wr, m)?;
    let a = mc.analyse(mc.pair.normal_force_n)?;
    let out = analyse(&config, &mc, &a)?;
    if let Some(dir) = &args.out {
        let mut others = Vec::new();
        for &t in &args.compare_temperatures_c {
            let mut c = config.clone();
            if let Some(l) = c.lubricant.as_mut() {
                l.oil_temperature_c = t;
            }
            c.validate()
                .map_err(|e| rename(e, "--compare-temperatures-c"))?;
            others.push((t, analyse(&c, &mc, &a)?));
        }
        write_outputs(dir, &out, &others)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print_summary(&out, n);
    if let Some(dir) = &args.out {
        println!("  wrote CSV, JSON and SVG to {}", dir.display());
    }
    Ok(())
}

/// A config error on the oil temperature, renamed to the flag that set it.
fn rename(e: Error, flag: &str) -> Error {
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } if field.ends_with("oil_temperature_c") => Error::InvalidInput {
            field: flag.into(),
            value,
            allowed,
        },
        e => e,
    }
}

fn print_summary(t: &Tribology, n: f64) {
    let o = &t.oil;
    println!(
        "Lubricated contact, {} positions per mesh period, T = {} N m, {:.1} rpm (driving){}",
        t.samples,
        t.torque_nm,
        t.driving_speed_rpm,
        if n > 0.0 {
            format!(", worn {n:e} cycles")
        } else {
            String::new()
        }
    );
    println!(
        "  oil                {} ({}), {:.1} degC: nu = {:.2} mm^2/s, eta = {:.2} mPa s, alpha = {:.2} 1/GPa, beta = {:.4} 1/K",
        o.name, o.base, o.oil_temperature_c, o.kinematic_viscosity_mm2_s,
        o.dynamic_viscosity_mpa_s, o.pressure_viscosity_per_gpa, o.temperature_viscosity_per_k
    );
    println!(
        "  film               min h_min {:.1} nm; lambda min {:.3} (at {:.3} mm), mean {:.3}; sigma = {:.3} um",
        t.min_film_nm, t.min_lambda, t.min_lambda_position_mm, t.mean_lambda, t.composite_roughness_um
    );
    println!(
        "  friction           Schlenk {:.4}, ISO/TR 13989 {:.4}; used: {}",
        t.friction_schlenk, t.friction_iso_tr_13989, t.friction_law
    );
    println!(
        "  gear loss factor   H_V {:.4} (LTCA), Ohlendorf {:.4}{}",
        t.gear_loss_factor,
        t.gear_loss_factor_ohlendorf,
        if t.ohlendorf_applies {
            ""
        } else {
            " (not valid: eps >= 2)"
        }
    );
    println!(
        "  power loss         {:.2} W of {:.1} W in; mesh efficiency {:.5}",
        t.mesh_power_loss_w, t.input_power_w, t.mesh_efficiency
    );
    println!(
        "  temperature        max flash {:.1} K, max contact {:.1} degC (at {:.3} mm){}",
        t.max_flash_temperature_k,
        t.max_contact_temperature_c,
        t.max_contact_temperature_position_mm,
        match (t.scuffing_temperature_c, t.scuffing_margin_k) {
            (Some(s), Some(d)) => format!("; scuffing temperature {s:.1} degC, margin {d:.1} K"),
            _ => String::new(),
        }
    );
    println!(
        "  subsurface         max von Mises {:.1} MPa at {:.1} um, max shear {:.1} MPa at {:.1} um",
        t.max_von_mises_mpa, t.max_von_mises_depth_um, t.max_shear_mpa, t.max_shear_depth_um
    );
}

fn write_outputs(dir: &Path, t: &Tribology, others: &[(f64, Tribology)]) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    // One row per loaded position, the columns of the JSON's `path` records.
    let v = serde_json::to_value(&t.path)?;
    let keys: Vec<String> = v[0]
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    let mut csv = CsvTable::new(&keys);
    for p in v.as_array().into_iter().flatten() {
        csv.push_nums(
            &keys
                .iter()
                .map(|k| p[k].as_f64().unwrap_or(0.0))
                .collect::<Vec<_>>(),
        );
    }
    csv.write(&dir.join("tribology.csv"))?;
    let along = |f: fn(&gearwear::lubrication::TribologyPoint) -> f64| -> Vec<(f64, f64)> {
        t.path.iter().map(|p| (p.position_mm, f(p))).collect()
    };
    let x = "position on the line of action from the start of contact (mm)";
    Plot::new(
        "EHL film thickness along the path of contact",
        x,
        "film thickness (nm)",
    )
    .line(
        "central (Ertel-Grubin, thermal)",
        along(|p| p.central_film_nm),
    )
    .line(
        "minimum (Dowson-Higginson, thermal)",
        along(|p| p.min_film_nm),
    )
    .line("lambda x 100", along(|p| 100.0 * p.lambda))
    .save_svg(&dir.join("film_lambda.svg"))?;
    Plot::new(
        "Friction and local power loss",
        x,
        "mu x 1000; power loss (W/mm)",
    )
    .line(
        "friction coefficient x 1000",
        along(|p| 1e3 * p.friction_coefficient),
    )
    .line(
        "power loss mu w |u1 - u2| (W/mm)",
        along(|p| p.power_loss_w_per_mm),
    )
    .save_svg(&dir.join("friction_power.svg"))?;
    Plot::new(
        "Blok flash temperature along the path of contact",
        x,
        "temperature (K or degC)",
    )
    .line("flash temperature (K)", along(|p| p.flash_temperature_k))
    .line(
        "contact temperature (degC)",
        along(|p| p.contact_temperature_c),
    )
    .save_svg(&dir.join("flash_temperature.svg"))?;
    let mut plot = Plot::new(
        "Specific film thickness at several oil temperatures",
        x,
        "lambda (-)",
    );
    for (temp, o) in others {
        plot = plot.line(
            &format!("{temp} degC"),
            o.path.iter().map(|p| (p.position_mm, p.lambda)).collect(),
        );
    }
    plot.save_svg(&dir.join("lambda_oil_temperatures.svg"))?;
    gearwear::io::write_json_atomic(&dir.join("tribology.json"), t)?;
    Ok(())
}
