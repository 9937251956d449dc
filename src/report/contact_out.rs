//! The outputs of `gearwear contact` ([`crate::study::contact_summary`]): the transmission
//! error, load sharing and stiffness per position and the pressure along the path as CSV, the
//! STE of every wear state, five SVG plots, `contact.json`, and the text summary.

use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::study::contact_summary::ContactRun;
use std::fmt::Write as _;
use std::path::Path;

impl ContactRun {
    /// Write `contact.csv`, `contact_pressure.csv`, `ste_wear_states.csv`, the five SVG plots
    /// and `contact.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let (analyses, pick, out) = (&self.analyses, self.pick, &self.summary);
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
        crate::io::write_json_atomic(&dir.join("contact.json"), out)?;
        Ok(())
    }
}

impl ContactRun {
    /// The text summary `gearwear contact` prints (`wrote`: the output directory, when the
    /// files were written).
    pub fn text(&self, wrote: Option<&Path>) -> String {
        let out = &self.summary;
        let m = out.samples;
        let n = out.wear_cycles;
        let mut t = String::new();
        let _ = writeln!(
            t,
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
        let _ = writeln!(
            t,
            "  loaded STE         mean {:.4} µm, peak-to-peak {:.4} µm ({:.4} urad at the driving gear)",
            out.ste_mean_um, out.ste_peak_to_peak_um, out.ste_peak_to_peak_urad
        );
        let _ = writeln!(
            t,
            "  kinematic TE       peak-to-peak {:.4} µm",
            out.kinematic_te_peak_to_peak_um
        );
        let _ = writeln!(
            t,
            "  STE harmonics      {} µm",
            out.ste_harmonics_um
                .iter()
                .map(|h| format!("{h:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            t,
            "  loaded pairs       3 for {:.4}, 2 for {:.4}, 1 for {:.4} of the period; largest share {:.4}",
            out.three_pair_loaded_fraction,
            out.two_pair_loaded_fraction,
            out.one_pair_loaded_fraction,
            out.max_pair_share
        );
        let _ = writeln!(
            t,
            "  effective stiffness mean {:.5e} N/m",
            out.mean_effective_stiffness_n_per_m
        );
        let _ = writeln!(
            t,
            "  max Hertz pressure {:.1} MPa",
            out.max_contact_pressure_mpa
        );
        let _ = writeln!(
            t,
            "  backlash {:.2} µm, reference length l = {:.2} µm",
            out.backlash_um, out.reference_length_um
        );
        if let Some(dir) = wrote {
            let _ = writeln!(t, "  wrote CSV and SVG to {}", dir.display());
        }
        t
    }
}
