//! `gearwear geometry`: the gear pair's geometry and design checks.

use super::Global;
use gearwear::config::Config;
use gearwear::gear::GearPair;

/// Flags of `gearwear geometry`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `gearwear geometry`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    let config = Config::load(g.config.as_deref())?;
    let pair = GearPair::new(&config)?;
    let r = pair.report();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!("Gear pair geometry (zero-backlash working centre distance)");
    println!("  contact ratio                 {:.4}", r.contact_ratio);
    println!(
        "  working pressure angle        {:.4} deg ({:.5} rad, the profile angle at the pitch point)",
        r.working_pressure_angle_deg, r.pitch_point_pressure_angle_rad
    );
    println!(
        "  centre distance               {:.4} mm (standard {:.4} mm)",
        r.center_distance_mm, r.standard_center_distance_mm
    );
    println!("  tip shortening coefficient    {:.5}", r.tip_shortening);
    println!("  base pitch                    {:.4} mm", r.base_pitch_mm);
    println!(
        "  path of contact               {:.4} mm",
        r.contact_length_mm
    );
    println!("  normal force                  {:.2} N", r.normal_force_n);
    println!("                                driving      driven");
    let row = |name: &str, v: [f64; 2], unit: &str| {
        println!("  {name:<28}  {:>9.4}   {:>9.4}  {unit}", v[0], v[1]);
    };
    row("pitch radius", r.pitch_radius_mm, "mm");
    row("working pitch radius", r.working_pitch_radius_mm, "mm");
    row("base radius", r.base_radius_mm, "mm");
    row("tip radius", r.tip_radius_mm, "mm");
    row("root radius", r.root_radius_mm, "mm");
    row("active profile start", r.active_profile_start_mm, "mm");
    row("active profile end", r.active_profile_end_mm, "mm");
    row(
        "active profile start angle",
        r.active_profile_start_rad,
        "rad",
    );
    row("active profile end angle", r.active_profile_end_rad, "rad");
    row("tip thickness", r.tip_thickness_mm, "mm");
    row("undercut limit shift", r.undercut_limit_shift, "-");
    row("undercut up to roll", r.undercut_roll_mm, "mm");
    println!(
        "  root circle below base circle   {:>9}   {:>9}",
        r.root_below_base_circle[0], r.root_below_base_circle[1]
    );
    Ok(())
}
