//! `gearwear modes`: the linearised natural frequencies and mode shapes of the configured
//! drive train at the mean mesh stiffness, and the speeds at which mesh harmonics cross them
//! (a Campbell table and plot).

use super::Global;
use gearwear::config::Config;
use gearwear::dynamics::lumped::{system_for, ModesReport};
use gearwear::dynamics::ModelKind;
use gearwear::plot::Plot;
use std::path::PathBuf;

/// Flags of `gearwear modes`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model (default `[dynamics] model`): a model with lumped parameters (`mdof`) has the
    /// bearings, shafts and inertias of `[mdof]`; the others rigid bearings and no shafts (the
    /// single-DOF natural frequency).
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<ModelKind>,
    /// Mesh harmonics in the Campbell table (1 to 20).
    #[arg(long, default_value_t = 5)]
    pub harmonics: u32,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Write the Campbell diagram (`campbell.svg`) and `modes.json` into DIR (new or empty
    /// unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into a --out directory that already holds files: replace the files this command
    /// writes, leave every other file alone.
    #[arg(long, requires = "out")]
    pub force: bool,
}

/// The files `--out` writes.
const FILES: [&str; 2] = ["modes.json", "campbell.svg"];

/// The Campbell diagram: mesh harmonics `h z_2 n / 60` against the driven speed, the natural
/// frequencies as horizontal lines, the configured speed as a vertical one, the crossings as
/// dots.
fn campbell_plot(r: &ModesReport, harmonics: u32) -> Plot {
    let top = r
        .campbell
        .iter()
        .map(|c| c.driven_speed_rpm)
        .fold(60.0 * r.mesh_frequency_hz / r.driven_teeth as f64, f64::max)
        * 1.1;
    let mut p = Plot::new(
        &format!("Campbell diagram ({} model)", r.model),
        "driven-gear speed, rpm",
        "frequency, Hz",
    );
    for h in 1..=harmonics {
        let slope = h as f64 * r.driven_teeth as f64 / 60.0;
        p = p.line(
            &format!("mesh harmonic {h}"),
            vec![(0.0, 0.0), (top, slope * top)],
        );
    }
    for (i, f) in r.natural_frequencies_hz.iter().enumerate() {
        p = p.line(
            &format!("mode {} ({f:.0} Hz)", i + 1),
            vec![(0.0, *f), (top, *f)],
        );
    }
    let n = 60.0 * r.mesh_frequency_hz / r.driven_teeth as f64;
    let f_top = harmonics as f64 * r.driven_teeth as f64 / 60.0 * top;
    p = p.line(
        &format!("configured speed ({n:.0} rpm)"),
        vec![(n, 0.0), (n, f_top)],
    );
    let pts = r
        .campbell
        .iter()
        .map(|c| (c.driven_speed_rpm, c.frequency_hz))
        .collect();
    p.points("crossings", pts, 4)
}

/// Run `gearwear modes`.
pub fn run(a: Args, g: &Global) -> anyhow::Result<()> {
    if !(1..=20).contains(&a.harmonics) {
        return Err(
            gearwear::Error::invalid("--harmonics", a.harmonics, "integer in [1, 20]").into(),
        );
    }
    let config = Config::load(g.config.as_deref())?;
    let model = a.model.unwrap_or(config.dynamics.model);
    let sys = system_for(&config, model)?;
    let r = ModesReport::new(&sys, model, a.harmonics);
    let json = serde_json::to_string_pretty(&r)?;
    if let Some(dir) = &a.out {
        // The output-directory rule of every command (src/report/outdir.rs): a directory with
        // files this run did not create (or a path that is a file) is refused unless --force.
        let _lock = gearwear::io::outdir::OutputDir::for_files(dir, "modes", a.force, &FILES)?;
        gearwear::io::write_text_atomic(&dir.join("modes.json"), &json)?;
        campbell_plot(&r, a.harmonics).save_svg(&dir.join("campbell.svg"))?;
        if !a.json {
            eprintln!("wrote modes.json and campbell.svg to {}", dir.display());
        }
    }
    if a.json {
        println!("{json}");
        return Ok(());
    }
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.4e} {unit}"));
    println!("model: {}", r.model);
    println!(
        "mesh stiffness (mean, unworn): {:.4e} N/m; equivalent mass {:.4e} kg; omega_n/2pi {:.1} Hz",
        r.mesh_stiffness_mean_n_per_m, r.equivalent_mass_kg, r.omega_n_hz
    );
    println!(
        "gear masses: {:.4} kg, {:.4} kg; inertias: gears {}, {}, motor {}, load {}",
        r.masses_kg[0],
        r.masses_kg[1],
        opt(Some(r.inertias_kg_m2.driving), "kg m^2"),
        opt(Some(r.inertias_kg_m2.driven), "kg m^2"),
        opt(r.inertias_kg_m2.motor, "kg m^2"),
        opt(r.inertias_kg_m2.load, "kg m^2"),
    );
    println!(
        "bearings: {}, {} (- = rigid); shafts: {}, {} (- = none)",
        opt(r.bearing_stiffness_n_per_m.driving, "N/m"),
        opt(r.bearing_stiffness_n_per_m.driven, "N/m"),
        opt(r.shaft_stiffness_n_m_per_rad.driving, "N m/rad"),
        opt(r.shaft_stiffness_n_m_per_rad.driven, "N m/rad"),
    );
    if let Some(x) = &r.cross_bearing_stiffness_n_per_m {
        println!(
            "bearings across the line of action: {}, {} (- = rigid)",
            opt(x.driving, "N/m"),
            opt(x.driven, "N/m"),
        );
    }
    println!();
    println!(
        "mode  frequency_hz  w_h_ratio  shape ({})",
        r.dofs.join(", ")
    );
    for (i, f) in r.natural_frequencies_hz.iter().enumerate() {
        let shape: Vec<String> = r.mode_shapes[i]
            .iter()
            .map(|v| format!("{v:+.3}"))
            .collect();
        println!(
            "{:>4}  {:>12.1}  {:>9.4}  [{}]",
            i + 1,
            f,
            r.w_h_ratios[i],
            shape.join(", ")
        );
    }
    println!();
    println!(
        "Campbell crossings (mesh harmonic h meets mode; configured mesh frequency {:.1} Hz):",
        r.mesh_frequency_hz
    );
    println!("mode  harmonic  frequency_hz  driven_speed_rpm");
    for c in &r.campbell {
        println!(
            "{:>4}  {:>8}  {:>12.1}  {:>16.1}",
            c.mode + 1,
            c.harmonic,
            c.frequency_hz,
            c.driven_speed_rpm
        );
    }
    Ok(())
}
