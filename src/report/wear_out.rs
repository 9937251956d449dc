//! The outputs of the quasi-static `gearwear wear` ([`crate::study::wear_command`]): the
//! profiles at every update, the worn pair's contact along the path, the stiffness reduction
//! and the study comparisons as CSV, two SVG plots, `wear.json`, and the text summary.

use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::io::text::sig;
use crate::plot::Plot;
use crate::study::wear_command::{DutyCycleOut, WearRun};
use crate::wear::depth::Implication;
use crate::wear::{tooth_wear, STUDY_TABLE2_CYCLES, STUDY_TABLE3};
use std::fmt::Write as _;
use std::path::Path;

impl WearRun {
    /// Write `wear_profiles.csv`, `contact.csv` (the worn pair's contact along the path),
    /// `stiffness_reduction.csv`, the study comparisons, two SVG plots and `wear.json` into
    /// `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let (config, pair, hist, out) = (&self.config, &self.pair, &self.history, &self.output);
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
            let curve = crate::stiffness::mesh_curve(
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
                let c = crate::wear::contact_point(pair, s, share);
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
            "wear depth (µm)",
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
        crate::io::write_json_atomic(&dir.join("wear.json"), out)?;
        Ok(())
    }
}

impl WearRun {
    /// The text `gearwear wear` prints (`wrote`: the output directory, when written).
    pub fn text(&self, wrote: Option<&Path>) -> String {
        let out = &self.output;
        let (cycles, steps) = (out.cycles, out.steps);
        let mut t = String::new();
        if let Some(c) = &out.depth_calibration {
            let _ = writeln!(
            t,
                "Calibrated wear coefficient: {:.6e} m^2/N ({} wear runs; {} depth {:.6} µm at {:e} cycles)",
                c.wear_coefficient_m2_per_n, c.iterations, c.measure, c.depth_um, c.cycles
            );
        }
        if let Some(c) = &out.calibration {
            let _ = writeln!(
            t,
                "Calibrated wear coefficient: {:.6e} m^2/N ({} wear runs; reduction {:.6} % at {:e} cycles)",
                c.wear_coefficient_m2_per_n,
                c.iterations,
                c.reduction_percent,
                self.at.unwrap_or(0.0)
            );
        }
        let _ = writeln!(
            t,
            "Archard wear, k_w = {:.6e} m^2/N, {:e} driven-gear cycles, {} profile updates{}",
            out.wear_coefficient_m2_per_n,
            cycles,
            steps,
            if out.control.is_some() {
                " (adaptive)"
            } else {
                " (uniform, --steps)"
            }
        );
        if let Some(d) = &out.duty_cycle {
            duty_cycle_text(d, &mut t);
        }
        if let Some(c) = &out.control {
            let _ = writeln!(
                t,
                "  adaptive steps: --wear-tol {} (floor F_n/K_m0 = {:.3} um): {} accepted, {} \
                 rejected, step {} .. {} cycles; {}",
                c.wear_tol,
                c.deflection_floor_um,
                c.stats.accepted,
                c.stats.rejected,
                sig(c.stats.step_cycles_range[0], 3),
                sig(c.stats.step_cycles_range[1], 3),
                c.verdict
            );
            if let Some(k) = &c.check {
                let _ = writeln!(
            t,
                    "  check at --wear-tol {}: {} steps, final profiles differ by {:.3e} um ({:.2e} \
                     of the largest depth)",
                    k.wear_tol,
                    k.accepted_steps,
                    k.profile_max_difference_um,
                    k.profile_relative_difference
                );
            }
        }
        let _ = writeln!(t, "  cycles        reduction of mean mesh stiffness");
        for r in &out.stiffness_reduction {
            let _ = writeln!(t, "  {:<12}  {:.4} %", sig(r.cycles, 4), r.percent);
        }
        let _ = writeln!(t, "  study's Table 3 (cycles: study / ours):");
        for r in out.study_table3.iter().flatten() {
            let _ = writeln!(
                t,
                "    {:<10}  {:.2} % / {:.4} %",
                sig(r.cycles, 4),
                r.study_percent,
                r.percent
            );
        }
        for p in &out.profiles {
            let _ = writeln!(
                t,
                "  wear depth at {:e} cycles: driving max {:.2} µm (root {:.2}, tip {:.2}); \
                 driven max {:.2} µm (root {:.2}, tip {:.2}); 0 at the pitch point ({:.4} rad)",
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
        let _ = writeln!(
            t,
            "  study's Table 2 at {:e} cycles (pressure angle: study driving/driven vs ours, µm):",
            STUDY_TABLE2_CYCLES
        );
        let f = |v: Option<f64>| v.map_or("outside".to_string(), |x| format!("{x:.2}"));
        for r in out.study_table2.iter().flat_map(|t| &t.rows) {
            let _ = writeln!(
                t,
                "    {:.2} rad: {:.1} / {:.1}  vs  {} / {}",
                r.pressure_angle_rad,
                r.study_driving_um,
                r.study_driven_um,
                f(r.driving_um),
                f(r.driven_um)
            );
        }
        implications_text(&mut t, "this coefficient implies", &out.implied);
        implications_text(
            &mut t,
            "the default coefficient (the stiffness calibration of the study's pair, 1.26 % at 1e7 \
             cycles) implies",
            &out.stiffness_calibration_implies,
        );
        let _ = match out.study_table2_implied_reduction_percent {
            Some(p) => writeln!(
            t,
                "  the study's Table 2 profiles, put into this stiffness model, reduce the mean mesh \
                 stiffness by {p:.4} % (its Table 3: 0.23 % at 2e6 cycles, 1.26 % at 1e7)"
            ),
            None => writeln!(
            t,
                "  the study's Tables 2 and 3 are not compared: {}",
                out.study_tables_note.clone().unwrap_or_default()
            ),
        };
        if let Some(dir) = wrote {
            let _ = writeln!(t, "  wrote CSV and SVG to {}", dir.display());
        }
        t
    }
}

fn implications_text(t: &mut String, what: &str, v: &[Implication]) {
    let _ = writeln!(t, "  {what}:");
    for i in v {
        let _ = match (&i.max_depth_um, &i.mean_depth_um, i.reduction_percent) {
            (Some(mx), Some(mn), Some(r)) => writeln!(
                t,
                "    at {:e} cycles: max depth {:.2} / {:.2} µm, mean {:.2} / {:.2} µm \
                 (driving / driven); stiffness reduction {:.4} %",
                i.cycles, mx[0], mx[1], mn[0], mn[1], r
            ),
            _ => writeln!(
                t,
                "    at {:e} cycles: {}",
                i.cycles,
                i.note.clone().unwrap_or_default()
            ),
        };
    }
}

/// The duty cycle's bins as text.
fn duty_cycle_text(d: &DutyCycleOut, t: &mut String) {
    let mode = match d.mode {
        crate::config::DutyCycleMode::Mixed => "mixed (bins interleaved finely)".to_string(),
        crate::config::DutyCycleMode::Sequence => {
            format!("sequence (bins in order, repeated {} times)", d.repeat)
        }
    };
    let _ = writeln!(
        t,
        "  duty cycle: {mode}; the study's tables below are of the [operating] load"
    );
    let _ = writeln!(
        t,
        "    bin  torque N m  speed rpm  share of cycles  cycles      share of wear"
    );
    for (i, b) in d.bins.iter().enumerate() {
        let _ = writeln!(
            t,
            "    {:<3}  {:<10}  {:<9}  {:<15.6}  {:<10}  {:.4}",
            i + 1,
            sig(b.torque_nm, 6),
            sig(b.driven_speed_rpm, 6),
            b.share,
            sig(b.cycles, 4),
            b.wear_share
        );
    }
    if let Some(e) = &d.equivalent_torque {
        let _ = writeln!(
            t,
            "    equivalent single torque {} N m at {} rpm ({}: {:.3} um, matched to {:.1e}; \
             cycle-weighted mean torque {} N m; {} runs)",
            sig(e.torque_nm, 7),
            sig(e.driven_speed_rpm, 6),
            e.measure,
            e.largest_depth_um,
            e.relative_mismatch.abs(),
            sig(e.mean_torque_nm, 7),
            e.evaluations
        );
    }
}
