//! Table 1 of the study (the gear pair) from the configuration and the geometry.

use super::*;

pub(super) fn table1(config: &Config, pair: &GearPair) -> Table1 {
    let g = &config.gear;
    let row = |p: &str, a: String, b: String| Table1Row {
        parameter: p.into(),
        driving: a,
        driven: b,
    };
    let rows = vec![
        row(
            "Number of teeth z",
            g.driving.teeth.to_string(),
            g.driven.teeth.to_string(),
        ),
        row("Module m (mm)", num(g.module_mm, 2), num(g.module_mm, 2)),
        row(
            "Pressure angle alpha0 (deg)",
            num(g.pressure_angle_deg, 1),
            num(g.pressure_angle_deg, 1),
        ),
        row(
            "Addendum coefficient",
            num(g.driving.addendum_coefficient, 2),
            num(g.driven.addendum_coefficient, 2),
        ),
        row(
            "Profile shift coefficient",
            num(g.driving.profile_shift, 2),
            num(g.driven.profile_shift, 2),
        ),
        row(
            "Young's modulus E (GPa)",
            num(config.material.youngs_modulus_gpa, 0),
            String::new(),
        ),
        row(
            "Poisson's ratio",
            num(config.material.poisson_ratio, 2),
            String::new(),
        ),
        row("Face width L (mm)", num(g.face_width_mm, 1), String::new()),
        row(
            "Driven gear speed (rpm)",
            num(config.operating.driven_speed_rpm, 0),
            String::new(),
        ),
        row(
            "Torque (N m)",
            num(config.operating.torque_nm, 1),
            String::new(),
        ),
    ];
    Table1 {
        rows,
        contact_ratio: pair.contact_ratio,
        contact_ratio_study: STUDY_CONTACT_RATIO,
        working_pressure_angle_deg: pair.working_pressure_angle_rad.to_degrees(),
        center_distance_mm: pair.center_distance_m * 1e3,
    }
}
