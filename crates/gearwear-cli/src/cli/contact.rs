//! `gearwear contact`: loaded tooth contact analysis over one mesh period (static transmission
//! error, load sharing, effective stiffness, Hertz pressure), with the configured profile
//! modifications and optional wear; CSV and SVG plots with `--out DIR`.

use super::Global;
use gearwear::config::Config;
use gearwear::contact::{ContactAnalysis, MeshContact};
use gearwear::error::Error;
use gearwear::io::csv::{Cell, CsvTable};
use gearwear::plot::Plot;
use gearwear::study::contact_summary::{summary, wear_states, ContactSummary};
use gearwear::wear::{check_cycles, STUDY_TABLE3};
use std::path::{Path, PathBuf};

/// Flags of `gearwear contact`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Torque on the driving gear, N m, in [1e-6, 1e7] (default: `operating.torque_nm` of the
    /// config).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub torque_nm: Option<f64>,
    /// Wear the profiles for N cycles (driven-gear load cycles) at the configured wear
    /// coefficient first; the wear depth adds to the flank deviations and thins the teeth.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub wear_cycles: f64,
    /// Mesh positions per mesh period (default: `stiffness.samples_per_period` of the config).
    #[arg(long, value_name = "M")]
    pub samples: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write CSV files and SVG plots to this directory (with the STE of several wear states).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory (other files are kept).
    #[arg(long)]
    pub force: bool,
}

/// The files `--out` writes.
const FILES: [&str; 8] = [
    "contact.csv",
    "contact_pressure.csv",
    "ste_wear_states.csv",
    "ste.svg",
    "ste_fluctuation.svg",
    "load_share.svg",
    "contact_pressure.svg",
    "contact.json",
];

/// Run `gearwear contact`.
pub fn run(args: Args, g: &Global) -> anyhow::Result<()> {
    // The one rule for output directories (a lock; nobody else's files overwritten).
    let _lock = match &args.out {
        Some(d) => Some(gearwear::io::outdir::OutputDir::for_files(
            d, "contact", args.force, &FILES,
        )?),
        None => None,
    };
    let mut config = Config::load(g.config.as_deref())?;
    if let Some(t) = args.torque_nm {
        // The range of `operating.torque_nm`, checked here so that the error names the flag.
        gearwear::error::check_range("--torque-nm", t, 1e-6, 1e7)?;
        config.operating.torque_nm = t;
    }
    let n = check_cycles("--wear-cycles", args.wear_cycles)?;
    let m = args.samples.unwrap_or(config.stiffness.samples_per_period);
    if !(16..=16384).contains(&m) {
        return Err(Error::invalid("--samples", m, "integer in [16, 16384]").into());
    }
    // The requested state, and (for the plots) a few on the way to it.
    let states: Vec<f64> = if args.out.is_some() {
        if n > 0.0 {
            vec![0.0, 0.25 * n, 0.5 * n, n]
        } else {
            STUDY_TABLE3.iter().map(|r| r.0).collect()
        }
    } else {
        vec![n]
    };
    let worn = wear_states(&config, &states)?;
    let pick = states.iter().position(|&c| c == n).unwrap_or(0);
    let analyses: Vec<(f64, MeshContact, ContactAnalysis)> = states
        .iter()
        .zip(&worn)
        .map(|(&c, w)| -> anyhow::Result<_> {
            let wr = w.as_ref().map(|w| [&w[0], &w[1]]);
            let mc = MeshContact::new(&config, wr, m)?;
            let a = mc.analyse(mc.pair.normal_force_n)?;
            Ok((c, mc, a))
        })
        .collect::<anyhow::Result<_>>()?;
    let (_, mc, a) = &analyses[pick];
    let out = summary(mc, a, &config, n)?;
    if let Some(dir) = &args.out {
        write_outputs(dir, &analyses, pick, &out)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "Loaded tooth contact, {} positions per mesh period, T = {} N m (F_n = {:.2} N){}",
        m,
        out.torque_nm,
        out.normal_force_n,
        if n > 0.0 {
            format!(
                ", worn {n:e} cycles (max depth {:.2} / {:.2} µm)",
                out.max_wear_depth_um[0], out.max_wear_depth_um[1]
            )
        } else {
            String::new()
        }
    );
    println!(
        "  loaded STE         mean {:.4} µm, peak-to-peak {:.4} µm ({:.4} urad at the driving gear)",
        out.ste_mean_um, out.ste_peak_to_peak_um, out.ste_peak_to_peak_urad
    );
    println!(
        "  kinematic TE       peak-to-peak {:.4} µm",
        out.kinematic_te_peak_to_peak_um
    );
    println!(
        "  STE harmonics      {} µm",
        out.ste_harmonics_um
            .iter()
            .map(|h| format!("{h:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  loaded pairs       3 for {:.4}, 2 for {:.4}, 1 for {:.4} of the period; largest share {:.4}",
        out.three_pair_loaded_fraction,
        out.two_pair_loaded_fraction,
        out.one_pair_loaded_fraction,
        out.max_pair_share
    );
    println!(
        "  effective stiffness mean {:.5e} N/m",
        out.mean_effective_stiffness_n_per_m
    );
    println!(
        "  max Hertz pressure {:.1} MPa",
        out.max_contact_pressure_mpa
    );
    println!(
        "  backlash {:.2} µm, reference length l = {:.2} µm",
        out.backlash_um, out.reference_length_um
    );
    if let Some(dir) = &args.out {
        println!("  wrote CSV and SVG to {}", dir.display());
    }
    Ok(())
}

fn write_outputs(
    dir: &Path,
    analyses: &[(f64, MeshContact, ContactAnalysis)],
    pick: usize,
    out: &ContactSummary,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let m = out.samples;
    let phase = |i: usize| i as f64 / m as f64;
    let (_, mc, a) = &analyses[pick];
    let slots = mc.pair.max_pairs();
    // Per position.
    let mut header = vec![
        "phase".to_string(),
        "ste_um".into(),
        "ste_urad".into(),
        "kinematic_te_um".into(),
        "loaded_pairs".into(),
        "effective_stiffness_n_per_m".into(),
    ];
    for j in 0..slots {
        header.push(format!("pair{j}_load_n"));
        header.push(format!("pair{j}_share"));
    }
    let mut t = CsvTable::new(&header);
    for i in 0..m {
        let mut row = vec![
            Cell::Num(phase(i)),
            Cell::Num(out.ste_um[i]),
            Cell::Num(out.ste_urad[i]),
            Cell::Num(out.kinematic_te_um[i]),
            Cell::from(out.loaded_pairs[i]),
            Cell::Num(out.effective_stiffness_n_per_m[i]),
        ];
        for j in 0..slots {
            let l = a.pair_load_n[i].get(j).copied().unwrap_or(0.0);
            row.push(Cell::Num(l));
            row.push(Cell::Num(l / a.force_n));
        }
        t.push(row);
    }
    t.write(&dir.join("contact.csv"))?;
    // Pressure along the path.
    let mut t = CsvTable::new(&[
        "position_mm",
        "driving_diameter_mm",
        "driven_diameter_mm",
        "load_n",
        "max_pressure_mpa",
    ]);
    for p in &out.contact_pressure {
        t.push_nums(&[
            p.position_mm,
            p.driving_diameter_mm,
            p.driven_diameter_mm,
            p.load_n,
            p.max_pressure_mpa,
        ]);
    }
    t.write(&dir.join("contact_pressure.csv"))?;
    // STE of every wear state.
    let mut header = vec!["phase".to_string()];
    for (c, _, _) in analyses {
        header.push(format!("ste_um_at_{c:e}_cycles"));
    }
    let mut t = CsvTable::new(&header);
    for i in 0..m {
        let mut row = vec![Cell::Num(phase(i))];
        for (_, _, an) in analyses {
            row.push(Cell::Num(an.ste_m[i] * 1e6));
        }
        t.push(row);
    }
    t.write(&dir.join("ste_wear_states.csv"))?;
    // Plots: STE per wear state (absolute and about its mean), load share, pressure.
    let mut abs = Plot::new(
        "Loaded static transmission error over one mesh period",
        "mesh phase Y (mesh periods)",
        "STE along the line of action (µm)",
    );
    let mut fluct = Plot::new(
        "Loaded static transmission error about its mean",
        "mesh phase Y (mesh periods)",
        "STE - mean STE (µm)",
    );
    for (c, _, an) in analyses {
        let label = if *c == 0.0 {
            "unworn".to_string()
        } else {
            format!("{c:.1e} cycles")
        };
        let mean = an.ste_mean_m();
        abs = abs.line(
            &label,
            (0..=m).map(|i| (phase(i), an.ste_m[i % m] * 1e6)).collect(),
        );
        fluct = fluct.line(
            &label,
            (0..=m)
                .map(|i| (phase(i), (an.ste_m[i % m] - mean) * 1e6))
                .collect(),
        );
    }
    abs.x_range = Some((0.0, 1.0));
    fluct.x_range = Some((0.0, 1.0));
    abs.save_svg(&dir.join("ste.svg"))?;
    fluct.save_svg(&dir.join("ste_fluctuation.svg"))?;
    // Load share of one pair along its whole path of contact.
    let pb = mc.pair.base_pitch_m;
    let share: Vec<(f64, f64)> = out
        .contact_pressure
        .iter()
        .map(|p| (p.position_mm * 1e-3 / pb, p.load_n / a.force_n))
        .collect();
    let mut plot = Plot::new(
        &format!(
            "Load share of one tooth pair along its path of contact ({:.1e} cycles)",
            analyses[pick].0
        ),
        "position on the line of action (base pitches from the start of contact)",
        "load share (-)",
    )
    .line("pair load / F_n", share);
    plot.y_range = Some((0.0, 1.05));
    plot.save_svg(&dir.join("load_share.svg"))?;
    let plot = Plot::new(
        "Maximum Hertz pressure along the profiles",
        "diameter of the contact point (mm)",
        "maximum Hertz pressure (MPa)",
    )
    .line(
        "driving gear",
        out.contact_pressure
            .iter()
            .map(|p| (p.driving_diameter_mm, p.max_pressure_mpa))
            .collect(),
    )
    .line(
        "driven gear",
        out.contact_pressure
            .iter()
            .map(|p| (p.driven_diameter_mm, p.max_pressure_mpa))
            .collect(),
    );
    plot.save_svg(&dir.join("contact_pressure.svg"))?;
    gearwear::io::write_json_atomic(&dir.join("contact.json"), out)?;
    Ok(())
}
