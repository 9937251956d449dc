//! The sections beyond the study that `reproduce` runs through helpers here: the dynamic wear
//! loop's stage and the lubricated section's plots.

use super::*;

/// The plots of the lubricated section: lambda along the path at each oil temperature with
/// the law's lambda_1 and lambda_2, and each flank's wear under both laws. Returns the files.
pub(super) fn lubricated_plots(
    s: &crate::study::lubricated_study::LubricatedStudy,
    out: &Path,
) -> Result<Vec<String>> {
    let mut plot = Plot::new(
        &format!(
            "Specific film thickness along the path: {}, Ra = {} µm, {} rpm (driven)",
            s.oil, s.roughness_ra_um, s.driven_speed_rpm
        ),
        "line-of-action position from the start of contact (mm)",
        "lambda = h_min / sigma (-)",
    );
    let mut g_mm: f64 = 0.0;
    for t in &s.temperatures {
        g_mm = g_mm.max(t.path_length_mm);
        plot = plot.line(
            &format!("{} degC", t.oil_temperature_c),
            t.lambda_along_path.iter().map(|p| (p[0], p[1])).collect(),
        );
    }
    for (name, l) in [
        ("boundary below", s.boundary_lambda),
        ("full film above", s.full_film_lambda),
    ] {
        plot = plot.line(&format!("lambda = {l} ({name})"), vec![(0.0, l), (g_mm, l)]);
    }
    let mut files = vec!["lubricated_lambda.svg".to_string()];
    plot.save_svg(&out.join(&files[0]))?;
    let arch = s.profiles.iter().find(|p| p.name == "archard");
    for gear in ["driving", "driven"] {
        let mut plot = Plot::new(
            &format!(
                "Wear of the {gear} flank after {:e} cycles: Archard and the lambda law ({}, Ra = {} µm)",
                s.cycles, s.oil, s.roughness_ra_um
            ),
            "roll angle of the involute (rad)",
            "wear depth (µm)",
        );
        for p in s.profiles.iter().filter(|p| p.name != "unworn") {
            let Some(pp) = &p.profiles else { continue };
            let g = if gear == "driving" {
                &pp.driving
            } else {
                &pp.driven
            };
            // A lambda profile equal to Archard's (boundary everywhere) hides under it.
            let same = p.name != "archard" && arch.is_some_and(|a| a.profiles == p.profiles);
            plot = plot.line(
                &format!("{}{}", p.name, if same { " (= archard)" } else { "" }),
                g.roll_angle_rad
                    .iter()
                    .copied()
                    .zip(g.depth_um.iter().copied())
                    .collect(),
            );
        }
        let name = format!("lubricated_wear_{gear}.svg");
        plot.save_svg(&out.join(&name))?;
        files.push(name);
    }
    Ok(files)
}

/// The dynamic wear loop at both loads with the depth calibration's coefficient (the
/// `depth` entry of `calibrations`), on the CPU reference path in f64 like the eight cases.
pub(super) fn dynamic_wear_stage(
    config: &Config,
    calibrations: &[(String, f64)],
    out: &Path,
) -> Result<crate::study::dynamic_wear_study::DynamicWearStudy> {
    let k_w = calibrations
        .iter()
        .find(|c| c.0 == "depth")
        .map(|c| c.1)
        .ok_or_else(|| Error::Inconsistent("reproduce: no depth calibration".into()))?;
    crate::study::dynamic_wear_study::dynamic_wear_study(config, k_w, &CpuBackend::new(), out)
}
