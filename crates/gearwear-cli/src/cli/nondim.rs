//! `gearwear nondim`: physical gear-pair data to the model's nondimensional parameters.

use super::Global;
use gearwear::config::Config;
use gearwear::dynamics::nondim::{InertiaModel, STEEL_DENSITY_KG_PER_M3};
use gearwear::study::nondim_command::NondimInputs;

/// Flags of `gearwear nondim`. The gear pair, torque (on the driving gear) and driven speed
/// come from the configuration (`--config`; default the study's Table 1), overridable here.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Total backlash along the line of action, um (the dead zone is +- half of it). Default:
    /// the configuration's (`operating.backlash_um`, or the ISO/TR 10064-2 minimum for the
    /// pair), with the configuration's reference length l = (backlash / 2) / b
    /// (`dynamics.backlash`) unless --reference-length-um is given.
    #[arg(long, value_name = "UM", allow_hyphen_values = true)]
    pub backlash_um: Option<f64>,
    /// Damping ratio xi.
    #[arg(
        long,
        default_value_t = 0.05,
        value_name = "XI",
        allow_hyphen_values = true
    )]
    pub damping: f64,
    /// Reference length l, um. Default with --backlash-um: half the backlash, so that b = 1;
    /// without it: the configuration's l (b = `dynamics.backlash`, the study's 0.5).
    #[arg(long, value_name = "UM")]
    pub reference_length_um: Option<f64>,
    /// Amplitude of the static transmission error, um (gives f_h = e_h / l).
    #[arg(long, value_name = "UM", allow_hyphen_values = true)]
    pub error_amplitude_um: Option<f64>,
    /// Torque on the driving gear, N m (default: the configuration's `operating.torque_nm`).
    #[arg(long, value_name = "NM", allow_hyphen_values = true)]
    pub torque_nm: Option<f64>,
    /// Driven-gear speed, rpm (default: the configuration's `operating.driven_speed_rpm`).
    #[arg(long, value_name = "RPM", allow_hyphen_values = true)]
    pub driven_speed_rpm: Option<f64>,
    /// Density of both gears, kg/m^3 (the configuration has none; steel by default).
    #[arg(long, default_value_t = STEEL_DENSITY_KG_PER_M3, value_name = "KG_M3", allow_hyphen_values = true)]
    pub density_kg_m3: f64,
    /// Body model for the inertias: `ring` (bore to pitch circle) or `disc` (solid, pitch radius).
    #[arg(long, default_value_t = InertiaModel::Ring, value_name = "MODEL")]
    pub inertia: InertiaModel,
    /// Mean mesh stiffness K_m, N/m (default: computed for the unworn pair).
    #[arg(long, value_name = "N_PER_M", allow_hyphen_values = true)]
    pub mean_stiffness_n_per_m: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `gearwear nondim`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    let inputs = NondimInputs {
        backlash_um: args.backlash_um,
        damping: args.damping,
        reference_length_um: args.reference_length_um,
        error_amplitude_um: args.error_amplitude_um,
        torque_nm: args.torque_nm,
        driven_speed_rpm: args.driven_speed_rpm,
        density_kg_m3: args.density_kg_m3,
        inertia: args.inertia,
        mean_stiffness_n_per_m: args.mean_stiffness_n_per_m,
    };
    // The flags are checked before the configuration is read, so their errors come first.
    inputs.check()?;
    let run = inputs.run(Config::load(g.config.as_deref())?)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&run.json()?)?);
    } else {
        print!("{}", run.text());
    }
    Ok(())
}
