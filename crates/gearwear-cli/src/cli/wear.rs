//! `gearwear wear`: Archard wear of both profiles over cycles and the worn mesh stiffness,
//! optionally calibrating the wear coefficient to a target stiffness reduction first.

use super::Global;
use gearwear::config::Config;
use gearwear::error::Error;
use gearwear::gear::GearPair;
use gearwear::report::csv::{Cell, CsvTable};
use gearwear::report::plot::Plot;
use gearwear::wear::depth::{implications, Implication};
use gearwear::wear::{
    calibrate, calibrate_depth, check_cycles, run_history, study_tables, tooth_wear,
    DepthCalibration, DepthMeasure, Table2, Table3Row, WearHistory, STUDY_TABLE2_CYCLES,
    STUDY_TABLE3,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Flags of `gearwear wear`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Cycles to run (driven-gear load cycles; default `wear.cycles` of the config, 1e7).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub cycles: Option<f64>,
    /// Profile updates over the run (default `wear.steps` of the config).
    #[arg(long, value_name = "K", allow_hyphen_values = true, value_parser = super::whole_usize)]
    pub steps: Option<usize>,
    /// Comma-separated cycle counts to report (default: the study's 2e6, 6e6, 1e7 that do not
    /// exceed --cycles; --cycles itself is always reported).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub report_at: Option<Vec<f64>>,
    /// Calibrate the wear coefficient so that the mean mesh stiffness drops by PERCENT at
    /// --at cycles, then run with it.
    #[arg(
        long,
        value_name = "PERCENT",
        requires = "at",
        conflicts_with = "calibrate_depth",
        allow_hyphen_values = true
    )]
    pub calibrate_reduction: Option<f64>,
    /// Calibrate the wear coefficient so that the wear depth (--where: the largest, or the mean
    /// over the active profile of both flanks) reaches UM micrometres at --at cycles, then run
    /// with it.
    #[arg(long, value_name = "UM", requires = "at", allow_hyphen_values = true)]
    pub calibrate_depth: Option<f64>,
    /// Which depth --calibrate-depth targets: `max` or `mean`.
    #[arg(
        long = "where",
        value_name = "max|mean",
        default_value = "max",
        requires = "calibrate_depth"
    )]
    pub depth_measure: DepthMeasure,
    /// Cycles at which --calibrate-reduction or --calibrate-depth applies.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub at: Option<f64>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write CSV files and SVG plots to this directory (new or empty unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into a --out directory that already holds files: replace the files this command
    /// writes, leave every other file alone.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, Serialize)]
struct ProfilePoint {
    pressure_angle_rad: f64,
    radius_mm: f64,
    depth_um: f64,
}

#[derive(Debug, Serialize)]
struct Profile {
    cycles: f64,
    driving: Vec<ProfilePoint>,
    driven: Vec<ProfilePoint>,
    driving_max_um: f64,
    driven_max_um: f64,
    driving_tip_um: f64,
    driven_tip_um: f64,
    driving_root_um: f64,
    driven_root_um: f64,
}

#[derive(Debug, Serialize)]
struct Reduction {
    cycles: f64,
    percent: f64,
}

#[derive(Debug, Serialize)]
struct Output {
    wear_coefficient_m2_per_n: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    calibration: Option<gearwear::wear::Calibration>,
    #[serde(skip_serializing_if = "Option::is_none")]
    depth_calibration: Option<DepthCalibration>,
    /// What the coefficient used implies at 1e6, 1e7 (and the calibration's) cycles.
    implied: Vec<Implication>,
    /// What the default coefficient (the stiffness calibration of the study's pair, 1.26 % at
    /// 1e7 cycles) implies for the configured pair.
    stiffness_calibration_implies: Vec<Implication>,
    cycles: f64,
    steps: usize,
    pitch_point_pressure_angle_rad: f64,
    profiles: Vec<Profile>,
    stiffness_reduction: Vec<Reduction>,
    stiffness_reduction_history: Vec<Reduction>,
    #[serde(skip_serializing_if = "Option::is_none")]
    study_table3: Option<Vec<Table3Row>>,
    study_table2_cycles: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    study_table2: Option<Table2>,
    #[serde(skip_serializing_if = "Option::is_none")]
    study_table2_implied_reduction_percent: Option<f64>,
    /// Why the study's tables are missing (the coefficient wears a tooth through by 1e7).
    #[serde(skip_serializing_if = "Option::is_none")]
    study_tables_note: Option<String>,
}

/// Run `gearwear wear`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    let _out_lock = match &args.out {
        Some(d) => Some(gearwear::report::outdir::OutputDir::for_files(
            d,
            args.force,
            &[],
        )?),
        None => None,
    };
    let mut config = Config::load(g.config.as_deref())?;
    let cycles = check_cycles("--cycles", args.cycles.unwrap_or(config.wear.cycles))?;
    let steps = args.steps.unwrap_or(config.wear.steps);
    if !(1..=100_000).contains(&steps) {
        return Err(Error::invalid("--steps", steps, "integer in [1, 100000]").into());
    }
    config.wear.steps = steps;
    let pair = GearPair::new(&config)?;
    if args.at.is_some() && args.calibrate_reduction.is_none() && args.calibrate_depth.is_none() {
        return Err(Error::invalid(
            "--at",
            args.at.unwrap_or(0.0),
            "only with --calibrate-reduction or --calibrate-depth",
        )
        .into());
    }
    let calibration = match (args.calibrate_reduction, args.at) {
        (Some(pct), Some(at)) => {
            let c = calibrate(&config, pct, at)?;
            config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
            Some(c)
        }
        _ => None,
    };
    let depth_calibration = match (args.calibrate_depth, args.at) {
        (Some(um), Some(at)) => {
            let c = calibrate_depth(&config, um, at, args.depth_measure)?;
            config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
            Some(c)
        }
        _ => None,
    };
    let report_at: Vec<f64> = match &args.report_at {
        Some(v) => v.clone(),
        None => STUDY_TABLE3
            .iter()
            .map(|r| r.0)
            .filter(|&n| n > 0.0 && n <= cycles)
            .collect(),
    };
    let hist = run_history(&config, cycles, steps, &report_at)?;
    let profiles: Vec<Profile> = hist
        .snapshots
        .iter()
        .filter(|s| s.cycles == cycles || report_at.contains(&s.cycles))
        .map(|s| profile(&pair, s))
        .collect();
    let mut stiffness_reduction = vec![Reduction {
        cycles: 0.0,
        percent: 0.0,
    }];
    for s in &hist.snapshots {
        if s.cycles > 0.0 && (s.cycles == cycles || report_at.contains(&s.cycles)) {
            stiffness_reduction.push(Reduction {
                cycles: s.cycles,
                percent: s.stiffness.reduction_percent,
            });
        }
    }
    // The study's Tables 2 and 3 (one library computation, shared with `reproduce`), and what
    // the coefficient used, and the study's stiffness calibration, imply in depth and stiffness.
    let mut points = vec![STUDY_TABLE2_CYCLES, STUDY_TABLE3[STUDY_TABLE3.len() - 1].0];
    if let Some(at) = args.at {
        if !points.contains(&at) {
            points.push(at);
        }
    }
    let study_config = Config {
        wear: gearwear::config::WearConfig {
            wear_coefficient_m2_per_n: gearwear::config::CALIBRATED_WEAR_COEFFICIENT_M2_PER_N,
            ..config.wear.clone()
        },
        ..config.clone()
    };
    let ((tables, implied), study_implies) = rayon::join(
        || rayon::join(|| study_tables(&config), || implications(&config, &points)),
        || implications(&study_config, &points[..2]),
    );
    // The comparison needs wear up to 1e7 cycles; a coefficient that wears a tooth through
    // before that leaves it out (with the reason) rather than failing the run.
    let (tables, tables_note) = match tables {
        Ok(t) => (Some(t), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let out = Output {
        wear_coefficient_m2_per_n: config.wear.wear_coefficient_m2_per_n,
        calibration,
        depth_calibration,
        implied,
        stiffness_calibration_implies: study_implies,
        cycles,
        steps,
        pitch_point_pressure_angle_rad: pair.working_pressure_angle_rad,
        profiles,
        stiffness_reduction,
        stiffness_reduction_history: hist
            .reduction_history
            .iter()
            .map(|&(c, p)| Reduction {
                cycles: c,
                percent: p,
            })
            .collect(),
        study_table3: tables.as_ref().map(|t| t.table3.clone()),
        study_table2_cycles: STUDY_TABLE2_CYCLES,
        study_table2: tables.as_ref().map(|t| t.table2.clone()),
        study_table2_implied_reduction_percent: tables
            .as_ref()
            .map(|t| t.table2_implied_reduction_percent),
        study_tables_note: tables_note,
    };
    if let Some(dir) = &args.out {
        write_outputs(dir, &config, &pair, &hist, &out)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    if let Some(c) = &out.depth_calibration {
        println!(
            "Calibrated wear coefficient: {:.6e} m^2/N ({} wear runs; {} depth {:.6} um at {:e} cycles)",
            c.wear_coefficient_m2_per_n, c.iterations, c.measure, c.depth_um, c.cycles
        );
    }
    if let Some(c) = &out.calibration {
        println!(
            "Calibrated wear coefficient: {:.6e} m^2/N ({} wear runs; reduction {:.6} % at {:e} cycles)",
            c.wear_coefficient_m2_per_n,
            c.iterations,
            c.reduction_percent,
            args.at.unwrap_or(0.0)
        );
    }
    println!(
        "Archard wear, k_w = {:.6e} m^2/N, {:e} driven-gear cycles, {} profile updates",
        out.wear_coefficient_m2_per_n, cycles, steps
    );
    println!("  cycles        reduction of mean mesh stiffness");
    for r in &out.stiffness_reduction {
        println!("  {:<12.4e}  {:.4} %", r.cycles, r.percent);
    }
    println!("  study's Table 3 (cycles: study / ours):");
    for r in out.study_table3.iter().flatten() {
        println!(
            "    {:<10.1e}  {:.2} % / {:.4} %",
            r.cycles, r.study_percent, r.percent
        );
    }
    for p in &out.profiles {
        println!(
            "  wear depth at {:e} cycles: driving max {:.2} um (root {:.2}, tip {:.2}); \
             driven max {:.2} um (root {:.2}, tip {:.2}); 0 at the pitch point ({:.4} rad)",
            p.cycles,
            p.driving_max_um,
            p.driving_root_um,
            p.driving_tip_um,
            p.driven_max_um,
            p.driven_root_um,
            p.driven_tip_um,
            out.pitch_point_pressure_angle_rad
        );
    }
    println!(
        "  study's Table 2 at {:e} cycles (pressure angle: study driving/driven vs ours, um):",
        STUDY_TABLE2_CYCLES
    );
    let f = |v: Option<f64>| v.map_or("outside".to_string(), |x| format!("{x:.2}"));
    for r in out.study_table2.iter().flat_map(|t| &t.rows) {
        println!(
            "    {:.2} rad: {:.1} / {:.1}  vs  {} / {}",
            r.pressure_angle_rad,
            r.study_driving_um,
            r.study_driven_um,
            f(r.driving_um),
            f(r.driven_um)
        );
    }
    print_implications("this coefficient implies", &out.implied);
    print_implications(
        "the default coefficient (the stiffness calibration of the study's pair, 1.26 % at 1e7 \
         cycles) implies",
        &out.stiffness_calibration_implies,
    );
    match out.study_table2_implied_reduction_percent {
        Some(p) => println!(
            "  the study's Table 2 profiles, put into this stiffness model, reduce the mean mesh \
             stiffness by {p:.4} % (its Table 3: 0.23 % at 2e6 cycles, 1.26 % at 1e7)"
        ),
        None => println!(
            "  the study's Tables 2 and 3 are not compared: {}",
            out.study_tables_note.clone().unwrap_or_default()
        ),
    }
    if let Some(dir) = &args.out {
        println!("  wrote CSV and SVG to {}", dir.display());
    }
    Ok(())
}

fn print_implications(what: &str, v: &[Implication]) {
    println!("  {what}:");
    for i in v {
        match (&i.max_depth_um, &i.mean_depth_um, i.reduction_percent) {
            (Some(mx), Some(mn), Some(r)) => println!(
                "    at {:e} cycles: max depth {:.2} / {:.2} um, mean {:.2} / {:.2} um \
                 (driving / driven); stiffness reduction {:.4} %",
                i.cycles, mx[0], mx[1], mn[0], mn[1], r
            ),
            _ => println!(
                "    at {:e} cycles: {}",
                i.cycles,
                i.note.clone().unwrap_or_default()
            ),
        }
    }
}

fn profile(pair: &GearPair, snap: &gearwear::wear::WearSnapshot) -> Profile {
    let w = tooth_wear(pair, &snap.state);
    let pts = |gear: &gearwear::gear::Gear, tw: &gearwear::stiffness::ToothWear| {
        let n = tw.roll_m.len();
        let stride = n.div_ceil(200).max(1);
        let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        // Keep the pitch point node (zero depth) in the decimated profile.
        if let Some(pp) = tw.breaks_roll_m.first() {
            if let Some(k) = tw.roll_m.iter().position(|r| (r - pp).abs() < 1e-12) {
                if !idx.contains(&k) {
                    idx.push(k);
                    idx.sort_unstable();
                }
            }
        }
        idx.iter()
            .map(|&k| ProfilePoint {
                pressure_angle_rad: gear.pressure_angle_at_roll(tw.roll_m[k]),
                radius_mm: gear.radius_at_roll(tw.roll_m[k]) * 1e3,
                depth_um: tw.depth_m[k] * 1e6,
            })
            .collect::<Vec<_>>()
    };
    let ends = |tw: &gearwear::stiffness::ToothWear| {
        (
            tw.depth_m.first().copied().unwrap_or(0.0) * 1e6,
            tw.depth_m.last().copied().unwrap_or(0.0) * 1e6,
        )
    };
    let (r1, t1) = ends(&w[0]);
    let (r2, t2) = ends(&w[1]);
    Profile {
        cycles: snap.cycles,
        driving: pts(&pair.driving, &w[0]),
        driven: pts(&pair.driven, &w[1]),
        driving_max_um: w[0].max_depth_m() * 1e6,
        driven_max_um: w[1].max_depth_m() * 1e6,
        driving_tip_um: t1,
        driven_tip_um: t2,
        driving_root_um: r1,
        driven_root_um: r2,
    }
}

fn write_outputs(
    dir: &Path,
    config: &Config,
    pair: &GearPair,
    hist: &WearHistory,
    out: &Output,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut t = CsvTable::new(&[
        "cycles",
        "gear",
        "pressure_angle_rad",
        "radius_mm",
        "depth_um",
    ]);
    for s in &hist.snapshots {
        let w = tooth_wear(pair, &s.state);
        for (name, gear, tw) in [
            ("driving", &pair.driving, &w[0]),
            ("driven", &pair.driven, &w[1]),
        ] {
            for (r, d) in tw.roll_m.iter().zip(&tw.depth_m) {
                t.push(vec![
                    Cell::Num(s.cycles),
                    Cell::from(name),
                    Cell::Num(gear.pressure_angle_at_roll(*r)),
                    Cell::Num(gear.radius_at_roll(*r) * 1e3),
                    Cell::Num(d * 1e6),
                ]);
            }
        }
    }
    t.write(&dir.join("wear_profiles.csv"))?;
    // Contact conditions along the path in the final state (load sharing of the worn pair).
    if let Some(last) = hist.snapshots.last() {
        let w = tooth_wear(pair, &last.state);
        let curve = gearwear::stiffness::mesh_curve(
            pair,
            config.stiffness.samples_per_period,
            config.stiffness.quadrature_panels,
            Some([&w[0], &w[1]]),
        );
        let mut t = CsvTable::new(&[
            "position_mm",
            "driving_pressure_angle_rad",
            "driven_pressure_angle_rad",
            "load_share",
            "load_n",
            "hertz_half_width_um",
            "mean_pressure_mpa",
            "sliding_speed_m_per_s",
            "driving_sliding_um_per_pass",
            "driven_sliding_um_per_pass",
        ]);
        for (k, &s) in curve.grid.positions_m.iter().enumerate() {
            let share = curve.load_share(k);
            let c = gearwear::wear::contact_point(pair, s, share);
            let (r1, r2) = pair.rolls_at(s);
            t.push_nums(&[
                s * 1e3,
                pair.driving.pressure_angle_at_roll(r1),
                pair.driven.pressure_angle_at_roll(r2),
                share,
                c.load_n,
                c.half_width_m * 1e6,
                c.mean_pressure_pa * 1e-6,
                c.sliding_speed_m_s,
                c.driving_sliding_m * 1e6,
                c.driven_sliding_m * 1e6,
            ]);
        }
        t.write(&dir.join("contact.csv"))?;
    }
    let mut t = CsvTable::new(&["cycles", "reduction_percent"]);
    for r in &out.stiffness_reduction_history {
        t.push_nums(&[r.cycles, r.percent]);
    }
    t.write(&dir.join("stiffness_reduction.csv"))?;
    let mut t = CsvTable::new(&["cycles", "study_percent", "ours_percent"]);
    for r in out.study_table3.iter().flatten() {
        t.push_nums(&[r.cycles, r.study_percent, r.percent]);
    }
    t.write(&dir.join("table3_comparison.csv"))?;
    let mut t = CsvTable::new(&[
        "pressure_angle_rad",
        "study_driving_um",
        "study_driven_um",
        "ours_driving_um",
        "ours_driven_um",
    ]);
    let cell = |v: Option<f64>| v.map_or(Cell::from("outside active profile"), Cell::Num);
    for r in out.study_table2.iter().flat_map(|t| &t.rows) {
        t.push(vec![
            Cell::Num(r.pressure_angle_rad),
            Cell::Num(r.study_driving_um),
            Cell::Num(r.study_driven_um),
            cell(r.driving_um),
            cell(r.driven_um),
        ]);
    }
    t.write(&dir.join("table2_comparison.csv"))?;
    // Wear depth against pressure angle, both gears, each reported cycle count.
    let mut plot = Plot::new(
        "Wear depth along the active profiles (Archard, single-point observation)",
        "profile pressure angle (rad)",
        "wear depth (um)",
    );
    for p in &out.profiles {
        plot = plot.line(
            &format!("driving, {:.1e} cycles", p.cycles),
            p.driving
                .iter()
                .map(|q| (q.pressure_angle_rad, q.depth_um))
                .collect(),
        );
        plot = plot.line(
            &format!("driven, {:.1e} cycles", p.cycles),
            p.driven
                .iter()
                .map(|q| (q.pressure_angle_rad, q.depth_um))
                .collect(),
        );
    }
    plot.save_svg(&dir.join("wear_depth.svg"))?;
    // Stiffness reduction against cycles, with the study's Table 3.
    let plot = Plot::new(
        "Reduction of the mean mesh stiffness by wear",
        "cycles (driven-gear load cycles)",
        "reduction of the mean mesh stiffness (%)",
    )
    .line(
        "this model",
        out.stiffness_reduction_history
            .iter()
            .map(|r| (r.cycles, r.percent))
            .collect(),
    )
    .points(
        "study, Table 3",
        STUDY_TABLE3.iter().map(|&(n, p)| (n, p)).collect(),
        4,
    );
    plot.save_svg(&dir.join("stiffness_reduction.svg"))?;
    gearwear::report::write_json_atomic(&dir.join("wear.json"), out)?;
    Ok(())
}
