//! The outputs of `gearwear wear --dynamic` over a constant load
//! ([`crate::wear::dynamic::run`]): the blocks' table with the quasi-static and static-contact
//! comparisons, the profiles, the plots, `dynamic_wear.json`, and the text summary.

use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::wear::dynamic::adaptive::AdaptiveReport;
use crate::wear::dynamic::DynamicWearResult;
use std::fmt::Write as _;
use std::path::Path;

impl DynamicWearResult {
    /// Write the loop's CSV files, SVG plots and `dynamic_wear.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let r = self;
        use crate::wear::dynamic::{class_label, PairProfiles};
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let mut t = CsvTable::new(&[
            "source",
            "cycles",
            "ste_peak_to_peak_um",
            "stiffness_reduction_percent",
            "class",
            "lyapunov_per_period",
            "dynamic_factor",
            "contact_loss_fraction",
            "back_contact_fraction",
            "max_wear_depth_um",
        ]);
        for (src, blocks) in [
            ("dynamic", &r.blocks),
            ("quasi-static", &r.quasi_static_blocks),
            ("static-contact", &r.static_contact_blocks),
        ] {
            for b in blocks {
                t.push(vec![
                    Cell::from(src),
                    Cell::Num(b.cycles),
                    Cell::Num(b.ste_peak_to_peak_um),
                    Cell::Num(b.stiffness_reduction_percent),
                    Cell::from(class_label(&b.class, b.period).as_str()),
                    b.lyapunov_per_period.map_or(Cell::from(""), Cell::Num),
                    Cell::Num(b.dynamic_factor),
                    Cell::Num(b.contact_loss_fraction),
                    Cell::Num(b.back_contact_fraction),
                    Cell::Num(b.max_wear_depth_um),
                ]);
            }
        }
        t.write(&dir.join("blocks.csv"))?;
        let mut t = CsvTable::new(&["source", "gear", "roll_angle_rad", "depth_um"]);
        let rows = |t: &mut CsvTable, src: &str, p: &PairProfiles| {
            for (gear, g) in [("driving", &p.driving), ("driven", &p.driven)] {
                for (a, d) in g.roll_angle_rad.iter().zip(&g.depth_um) {
                    t.push(vec![
                        Cell::from(src),
                        Cell::from(gear),
                        Cell::Num(*a),
                        Cell::Num(*d),
                    ]);
                }
            }
        };
        rows(&mut t, "quasi-static", &r.profiles.quasi_static);
        rows(&mut t, "dynamic", &r.profiles.dynamic);
        rows(&mut t, "static-contact", &r.profiles.static_contact);
        t.write(&dir.join("profiles.csv"))?;
        let mut plot = Plot::new(
            "Wear depth after the run: dynamic and quasi-static load",
            "roll angle of the involute (rad)",
            "wear depth (µm)",
        );
        for (src, p) in [
            ("dynamic", &r.profiles.dynamic),
            ("quasi-static", &r.profiles.quasi_static),
            ("static contact", &r.profiles.static_contact),
        ] {
            for (gear, g) in [("driving", &p.driving), ("driven", &p.driven)] {
                plot = plot.line(
                    &format!("{gear}, {src}"),
                    g.roll_angle_rad
                        .iter()
                        .copied()
                        .zip(g.depth_um.iter().copied())
                        .collect(),
                );
            }
        }
        plot.save_svg(&dir.join("profiles.svg"))?;
        type Fig = fn(&crate::wear::dynamic::BlockReport) -> f64;
        let figs: [(&str, &str, Fig); 5] = [
            ("ste", "STE peak-to-peak (µm)", |b| b.ste_peak_to_peak_um),
            ("stiffness_loss", "mean-stiffness loss (%)", |b| {
                b.stiffness_reduction_percent
            }),
            ("dynamic_factor", "dynamic factor (-)", |b| b.dynamic_factor),
            (
                "contact_loss",
                "fraction of the period without contact (-)",
                |b| b.contact_loss_fraction,
            ),
            ("max_wear", "largest wear depth (µm)", |b| {
                b.max_wear_depth_um
            }),
        ];
        for (name, label, f) in figs {
            let mut plot = Plot::new(
                &format!("Dynamic wear loop: {label} against cycles"),
                "cycles (driven-gear load cycles)",
                label,
            )
            .line(
                "dynamic",
                r.blocks.iter().map(|b| (b.cycles, f(b))).collect(),
            );
            if name == "ste" || name == "stiffness_loss" || name == "max_wear" {
                plot = plot
                    .line(
                        "quasi-static",
                        r.quasi_static_blocks
                            .iter()
                            .map(|b| (b.cycles, f(b)))
                            .collect(),
                    )
                    .line(
                        "static contact",
                        r.static_contact_blocks
                            .iter()
                            .map(|b| (b.cycles, f(b)))
                            .collect(),
                    );
            }
            if name == "contact_loss" {
                plot = plot.line(
                    "back-side contact",
                    r.blocks
                        .iter()
                        .map(|b| (b.cycles, b.back_contact_fraction))
                        .collect(),
                );
            }
            plot.save_svg(&dir.join(format!("{name}.svg")))?;
        }
        let mut plot = Plot::new(
            "Dynamic wear loop: largest Lyapunov exponent per mesh period against cycles",
            "cycles (driven-gear load cycles)",
            "Lyapunov exponent per period (-)",
        );
        plot = plot.points(
            "",
            r.blocks
                .iter()
                .filter_map(|b| b.lyapunov_per_period.map(|l| (b.cycles, l)))
                .collect(),
            3,
        );
        plot.save_svg(&dir.join("lyapunov.svg"))?;
        crate::io::write_json_atomic(&dir.join("dynamic_wear.json"), r)?;
        Ok(())
    }
}

impl DynamicWearResult {
    /// The text `gearwear wear --dynamic` prints (`calibration`: what the coefficient was
    /// calibrated to; `wrote`: the output directory, when written).
    pub fn text(&self, calibration: Option<&str>, wrote: Option<&Path>) -> String {
        let result = self;
        let mut t = String::new();
        let p = &result.parameters;
        let _ = writeln!(
            t,
            "Dynamic wear loop: k_w = {:.6e} m^2/N{}, {:e} cycles in {} blocks of {:e}",
            result.wear_coefficient_m2_per_n,
            calibration.map_or(String::new(), |c| format!(" (calibrated: {c})")),
            p.cycles,
            p.blocks,
            p.block_cycles
        );
        let _ = writeln!(
            t,
            "  pair-wise model: F_m = {} (stands for F_n = {:.2} N), w_h = {}, xi = {}, f_h = {}, b = {}; \
             S = {}, {} periods per block ({} transient), forces averaged over {} periods",
            p.load, p.normal_force_n, p.omega, p.damping, p.fh, p.backlash, p.steps_per_period,
            p.periods, p.transient, p.series_periods
        );
        let _ = writeln!(
            t,
            "  {:>11}  {:>10}  {:>9}  {:>14}  {:>9}  {:>7}  {:>7}  {:>7}  {:>10}",
            "cycles",
            "STE p-p µm",
            "k loss %",
            "class",
            "lyap/T",
            "DF",
            "loss",
            "back",
            "max wear µm"
        );
        // The comparison loops share the dynamic loop's block ends only with uniform blocks.
        let same = result.adaptive.is_none();
        for (i, b) in result.blocks.iter().enumerate() {
            let (q, c) = (
                &result.quasi_static_blocks[if same {
                    i
                } else {
                    result.quasi_static_blocks.len() - 1
                }],
                &result.static_contact_blocks[if same {
                    i
                } else {
                    result.static_contact_blocks.len() - 1
                }],
            );
            if !same && i + 1 == result.blocks.len() {
                let _ = writeln!(t, "  (the last row's comparison: quasi-static and static contact at the end of the run)");
            }
            let _ = writeln!(
            t,
                "  {:>11.4e}  {:>10.3}  {:>9.4}  {:>14}  {:>9}  {:>7.3}  {:>7.3}  {:>7.3}  {:>10.3}{}",
                b.cycles,
                b.ste_peak_to_peak_um,
                b.stiffness_reduction_percent,
                crate::wear::dynamic::class_label(&b.class, b.period),
                b.lyapunov_per_period
                    .map_or("-".into(), |l| format!("{l:.4}")),
                b.dynamic_factor,
                b.contact_loss_fraction,
                b.back_contact_fraction,
                b.max_wear_depth_um,
                if same || i + 1 == result.blocks.len() {
                    format!(
                        "  (quasi-static {:.3}, static contact {:.3})",
                        q.max_wear_depth_um, c.max_wear_depth_um
                    )
                } else {
                    String::new()
                }
            );
        }
        if let Some(c) = &result.convergence {
            let _ = writeln!(
                t,
                "  convergence in dN: K = {}: max wear {:.3} µm, {}; 2K = {}: {:.3} µm, {}; \
                 profiles differ by up to {:.3} µm ({:.2} % of the largest depth){}",
                c.at_k.blocks,
                c.at_k.max_wear_depth_um,
                c.at_k.class,
                c.at_2k.blocks,
                c.at_2k.max_wear_depth_um,
                c.at_2k.class,
                c.profile_max_difference_um,
                100.0 * c.profile_relative_difference,
                if c.profile_relative_difference > 0.05 || !c.class_unchanged {
                    ": NOT converged, use more blocks"
                } else {
                    ""
                }
            );
        }
        if let Some(ad) = &result.adaptive {
            adaptive_text(ad, &mut t);
        }
        let _ = writeln!(
            t,
            "  fast worn stiffness: largest measured relative error {:.2e} (bound {:.0e})",
            p.fast_stiffness_max_relative_error, p.fast_stiffness_bound
        );
        if let Some(dir) = wrote {
            let _ = writeln!(
                t,
                "  wrote CSV, SVG and dynamic_wear.json to {}",
                dir.display()
            );
        }
        t
    }
}

/// The adaptive controller's lines of the text output.
pub fn adaptive_text(ad: &AdaptiveReport, out: &mut String) {
    let st = &ad.stats;
    let _ = writeln!(
        out,
        "  adaptive blocks: --wear-tol {} (floor F_m l = {:.3} um): {} accepted, {} rejected, \
         {} force evaluations ({} locating transitions), block {:.3e} .. {:.3e} cycles",
        ad.wear_tol,
        ad.deflection_floor_um,
        st.accepted,
        st.rejected,
        st.evaluations,
        st.bisection_evaluations,
        st.step_cycles_range[0],
        st.step_cycles_range[1]
    );
    for t in &ad.transitions {
        let _ = writeln!(
            out,
            "  transition {} -> {}{}: between {:.4e} and {:.4e} cycles",
            t.from,
            t.to,
            if t.multistable {
                format!(" (multistable band, {} switches)", t.switches)
            } else {
                String::new()
            },
            t.cycles_low,
            t.cycles_high
        );
    }
    if let Some(c) = &ad.check {
        let _ = writeln!(
            out,
            "  check at --wear-tol {}: {} accepted, profiles differ by {:.3} um ({:.2} %), \
             regimes {}{}",
            c.wear_tol,
            c.accepted_steps,
            c.profile_max_difference_um,
            100.0 * c.profile_relative_difference,
            if c.regimes_match {
                "the same"
            } else {
                "differ"
            },
            c.transition_max_relative_shift
                .map_or(String::new(), |s| format!(
                    ", transitions within {:.1} %",
                    100.0 * s
                ))
        );
    }
    let _ = writeln!(out, "  {}", ad.verdict);
}
