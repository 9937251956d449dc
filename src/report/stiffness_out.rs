//! The outputs of `gearwear stiffness` ([`crate::study::stiffness_summary`]): the mesh stiffness
//! and one pair's components as CSV, their plots and the Fourier fit as SVG, `fourier.json` (the
//! file `--stiffness FILE` reads back) and `stiffness.json`, and the text summary.

use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::stiffness::{pair_stiffness, PairStiffness, ToothWear};
use crate::study::stiffness_summary::StiffnessReport;
use std::fmt::Write as _;
use std::path::Path;

impl StiffnessReport {
    /// Write `mesh_stiffness.csv`, `pair_components.csv`, the four SVG plots, `fourier.json`
    /// and `stiffness.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let (pair, curve, panels, out) = (&self.pair, &self.curve, self.panels, &self.summary);
        let wear: Option<[&ToothWear; 2]> = self.wear.as_ref().map(|w| [&w[0], &w[1]]);
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let m = curve.grid.samples_per_period;
        let km0 = out.reference_mean_n_per_m;
        // Mesh stiffness samples with the Fourier reconstruction.
        let mut t = CsvTable::new(&["phase", "k_n_per_m", "kbar", "kbar_fourier", "pairs"]);
        for s in &out.samples {
            t.push(vec![
                s.phase.into(),
                s.k_n_per_m.into(),
                (s.k_n_per_m / km0).into(),
                out.fourier.eval(s.phase).into(),
                s.pairs.into(),
            ]);
        }
        t.write(&dir.join("mesh_stiffness.csv"))?;
        // Components at each contact position of one pair.
        let comps: Vec<(f64, PairStiffness)> = curve
            .grid
            .positions_m
            .iter()
            .map(|&s| (s, pair_stiffness(pair, s, wear, panels)))
            .collect();
        let mut t = CsvTable::new(&[
            "position_mm",
            "pair_phase",
            "driving_pressure_angle_rad",
            "driven_pressure_angle_rad",
            "k_pair_n_per_m",
            "k_hertz_n_per_m",
            "k_bending_driving_n_per_m",
            "k_bending_driven_n_per_m",
            "k_shear_driving_n_per_m",
            "k_shear_driven_n_per_m",
            "k_axial_driving_n_per_m",
            "k_axial_driven_n_per_m",
            "k_fillet_driving_n_per_m",
            "k_fillet_driven_n_per_m",
        ]);
        for (s, c) in &comps {
            let (r1, r2) = pair.rolls_at(*s);
            t.push(
                [
                    s * 1e3,
                    s / pair.base_pitch_m,
                    pair.driving.pressure_angle_at_roll(r1),
                    pair.driven.pressure_angle_at_roll(r2),
                    c.total_n_per_m,
                    c.hertz,
                    c.bending[0],
                    c.bending[1],
                    c.shear[0],
                    c.shear[1],
                    c.axial[0],
                    c.axial[1],
                    c.fillet[0],
                    c.fillet[1],
                ]
                .iter()
                .map(|&v| Cell::Num(v))
                .collect(),
            );
        }
        t.write(&dir.join("pair_components.csv"))?;
        // Plot: mesh stiffness over two periods with the single-pair curves.
        let mut mesh_pts = Vec::new();
        for period in 0..2 {
            for (i, k) in curve.mesh_n_per_m.iter().enumerate() {
                mesh_pts.push((period as f64 + i as f64 / m as f64, *k));
            }
        }
        let mut plot = Plot::new(
            "Mesh stiffness over two mesh periods, with the single-pair curves",
            "mesh phase Y (mesh periods)",
            "stiffness (N/m)",
        )
        .line("mesh stiffness", mesh_pts);
        // Single pairs entering at Y = -2, -1, 0, 1 (each one base pitch apart).
        for entry in -2..2 {
            let pts: Vec<(f64, f64)> = curve
                .grid
                .positions_m
                .iter()
                .zip(&curve.pair_n_per_m)
                .map(|(s, k)| (entry as f64 + s / pair.base_pitch_m, *k))
                .filter(|(y, _)| (0.0..=2.0).contains(y))
                .collect();
            if !pts.is_empty() {
                plot = plot.line(if entry == -2 { "single pair" } else { "" }, pts);
            }
        }
        plot.x_range = Some((0.0, 2.0));
        plot.save_svg(&dir.join("mesh_stiffness.svg"))?;
        // Plot: components against contact position (log scale).
        let pos = |f: &dyn Fn(&PairStiffness) -> f64| -> Vec<(f64, f64)> {
            comps.iter().map(|(s, c)| (s * 1e3, f(c))).collect()
        };
        let plot = Plot::new(
            "Stiffness components of one tooth pair along the path of contact",
            "position on the line of action from the start of contact (mm)",
            "stiffness (N/m)",
        )
        .line("pair", pos(&|c| c.total_n_per_m))
        .line("Hertz", pos(&|c| c.hertz))
        .line("bending, driving", pos(&|c| c.bending[0]))
        .line("bending, driven", pos(&|c| c.bending[1]))
        .line("shear, driving", pos(&|c| c.shear[0]))
        .line("shear, driven", pos(&|c| c.shear[1]))
        .line("fillet, driving", pos(&|c| c.fillet[0]))
        .line("fillet, driven", pos(&|c| c.fillet[1]))
        .log_y();
        plot.save_svg(&dir.join("pair_components.svg"))?;
        let plot_axial = Plot::new(
            "Axial compression stiffness of one tooth pair along the path of contact",
            "position on the line of action from the start of contact (mm)",
            "stiffness (N/m)",
        )
        .line("axial, driving", pos(&|c| c.axial[0]))
        .line("axial, driven", pos(&|c| c.axial[1]))
        .log_y();
        plot_axial.save_svg(&dir.join("pair_axial.svg"))?;
        // Plot: Fourier reconstruction against the exact curve.
        let exact: Vec<(f64, f64)> = out
            .samples
            .iter()
            .map(|s| (s.phase, s.k_n_per_m / km0))
            .collect();
        let fine = 4 * m;
        let recon: Vec<(f64, f64)> = (0..=fine)
            .map(|i| {
                let y = i as f64 / fine as f64;
                (y, out.fourier.eval(y))
            })
            .collect();
        let plot = Plot::new(
            &format!(
                "Fourier fit, {} harmonics (rms error {:.2e}, max {:.2e})",
                out.fourier.harmonics, out.fourier.rms_error, out.fourier.max_error
            ),
            "mesh phase Y (-)",
            "k / K_m0 (-)",
        )
        .line("exact (potential energy)", exact)
        .line("Fourier series", recon);
        plot.save_svg(&dir.join("fourier.svg"))?;
        out.fourier.write(&dir.join("fourier.json"))?;
        crate::io::write_json_atomic(&dir.join("stiffness.json"), out)?;
        Ok(())
    }
}

impl StiffnessReport {
    /// The text summary `gearwear stiffness` prints (`wrote`: the output directory, when the
    /// files were written).
    pub fn text(&self, wrote: Option<&Path>) -> String {
        let out = &self.summary;
        let pair = &self.pair;
        let m = self.curve.grid.samples_per_period;
        let worn = self.wear.is_some();
        let kw = out.wear_coefficient_m2_per_n;
        let (mn, mx) = (out.min_n_per_m, out.max_n_per_m);
        let iso = (out.iso6336_mesh_n_per_m, out.iso6336_single_n_per_mm_um);
        let fourier = &out.fourier;
        let mut t = String::new();
        let _ = writeln!(
            t,
            "Mesh stiffness ({} samples per mesh period{})",
            m,
            if worn {
                format!(
                    ", worn {:e} cycles at k_w = {:e} m^2/N",
                    out.wear_cycles, kw
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(t, "  mean            {:.5e} N/m", out.mean_n_per_m);
        let _ = writeln!(t, "  min / max       {:.5e} / {:.5e} N/m", mn, mx);
        let _ = writeln!(
            t,
            "  reduction       {:.4} % of the unworn mean {:.5e} N/m",
            out.reduction_percent, out.reference_mean_n_per_m
        );
        let _ = writeln!(
            t,
            "  pairs in contact: 3 for {:.4}, 2 for {:.4}, 1 for {:.4} of the period (contact ratio {:.4})",
            out.three_pair_fraction, out.two_pair_fraction, out.one_pair_fraction, pair.contact_ratio
        );
        let _ = writeln!(
            t,
            "  ISO 6336-1 c_gamma_alpha x b = {:.4e} N/m (c' = {:.3} N/(mm µm)); ratio energy/ISO {:.3}",
            iso.0,
            iso.1,
            out.mean_n_per_m / iso.0
        );
        let p = &out.pair_at_pitch_n_per_m;
        let _ = writeln!(t, "  pair at the pitch point: {:.4e} N/m", p.total);
        let _ = writeln!(t, "    hertz {:.4e}", p.hertz);
        let _ = writeln!(
            t,
            "    bending  {:.4e} / {:.4e} (driving / driven)",
            p.bending[0], p.bending[1]
        );
        let _ = writeln!(t, "    shear    {:.4e} / {:.4e}", p.shear[0], p.shear[1]);
        let _ = writeln!(t, "    axial    {:.4e} / {:.4e}", p.axial[0], p.axial[1]);
        let _ = writeln!(t, "    fillet   {:.4e} / {:.4e}", p.fillet[0], p.fillet[1]);
        let _ = writeln!(
            t,
            "  Fourier fit, {} harmonics: a0 = {:.6}, rms error {:.3e}, max error {:.3e} (k/K_m)",
            fourier.harmonics, fourier.a0, fourier.rms_error, fourier.max_error
        );
        if let Some(dir) = wrote {
            let _ = writeln!(t, "  wrote CSV, SVG and fourier.json to {}", dir.display());
        }
        t
    }
}
