//! The TOML configuration: the study's defaults, the commented print-out parsing back, unknown
//! keys and every out-of-range value rejected with the field named.

use gearwear::config::Config;

#[test]
fn default_is_the_study_table1() {
    let c = Config::default();
    assert_eq!(c.gear.module_mm, 3.25);
    assert_eq!(c.gear.pressure_angle_deg, 20.0);
    assert_eq!(c.gear.face_width_mm, 20.0);
    assert_eq!((c.gear.driving.teeth, c.gear.driven.teeth), (32, 25));
    assert_eq!(
        (c.gear.driving.profile_shift, c.gear.driven.profile_shift),
        (-0.19, -0.14)
    );
    assert_eq!(c.gear.driving.addendum_coefficient, 1.35);
    assert_eq!(c.gear.driven.dedendum_coefficient, 1.6);
    assert_eq!(c.material.youngs_modulus_gpa, 206.0);
    assert_eq!(c.material.poisson_ratio, 0.3);
    assert_eq!(c.operating.torque_nm, 50.0);
    assert_eq!(c.operating.driven_speed_rpm, 600.0);
    c.validate().unwrap();
    assert_eq!(Config::load(None).unwrap(), c);
    assert_eq!(Config::from_toml_str("").unwrap(), c);
}

#[test]
fn commented_print_out_parses_back() {
    let c = Config::default();
    let text = c.to_commented_toml();
    assert_eq!(Config::from_toml_str(&text).unwrap(), c);
    // One comment per field: every `key = value` line is preceded by a comment line.
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if l.contains(" = ") && !l.starts_with('#') {
            assert!(lines[i - 1].starts_with('#'), "no comment for `{l}`");
        }
    }
    // A modified config round-trips too.
    let mut m = c.clone();
    m.gear.driven.teeth = 27;
    m.wear.wear_coefficient_m2_per_n = 1.234_567_890_123e-16;
    m.dynamics.load = 0.08;
    assert_eq!(Config::from_toml_str(&m.to_commented_toml()).unwrap(), m);
}

#[test]
fn partial_gear_tables_keep_each_gears_defaults() {
    let c = Config::from_toml_str("[gear.driven]\nbore_radius_mm = 15.0\n").unwrap();
    assert_eq!(c.gear.driven.teeth, 25);
    assert_eq!(c.gear.driven.profile_shift, -0.14);
    assert_eq!(c.gear.driven.bore_radius_mm, 15.0);
    assert_eq!(c.gear.driving, Config::default().gear.driving);
}

fn err(text: &str) -> String {
    Config::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn bad_values_name_the_field_and_the_range() {
    for (text, field) in [
        ("[gear]\nmodule_mm = 0.0", "gear.module_mm"),
        ("[gear]\nmodule_mm = -3.0", "gear.module_mm"),
        ("[gear]\nface_width_mm = 0.0", "gear.face_width_mm"),
        (
            "[gear]\npressure_angle_deg = 60.0",
            "gear.pressure_angle_deg",
        ),
        (
            "[gear]\npressure_angle_deg = nan",
            "gear.pressure_angle_deg",
        ),
        ("[gear]\nmodule_mm = inf", "gear.module_mm"),
        ("[gear.driving]\nteeth = 3", "gear.driving.teeth"),
        ("[gear.driven]\nteeth = -25", "gear.driven.teeth"),
        (
            "[gear.driven]\nprofile_shift = 3.0",
            "gear.driven.profile_shift",
        ),
        (
            "[gear.driving]\naddendum_coefficient = 0.1",
            "gear.driving.addendum_coefficient",
        ),
        (
            "[gear.driving]\ndedendum_coefficient = 1.0",
            "gear.driving.dedendum_coefficient",
        ),
        (
            "[gear.driven]\nbore_radius_mm = 0.0",
            "gear.driven.bore_radius_mm",
        ),
        (
            "[material]\nyoungs_modulus_gpa = 0.0",
            "material.youngs_modulus_gpa",
        ),
        ("[material]\npoisson_ratio = 0.5", "material.poisson_ratio"),
        ("[material]\npoisson_ratio = 0.0", "material.poisson_ratio"),
        ("[operating]\ntorque_nm = -50.0", "operating.torque_nm"),
        (
            "[operating]\ndriven_speed_rpm = 0.0",
            "operating.driven_speed_rpm",
        ),
        (
            "[wear]\nwear_coefficient_m2_per_n = -1e-16",
            "wear.wear_coefficient_m2_per_n",
        ),
        ("[wear]\nsteps = 0", "wear.steps"),
        ("[wear]\ncycles = -1.0", "wear.cycles"),
        (
            "[stiffness]\nsamples_per_period = 4",
            "stiffness.samples_per_period",
        ),
        (
            "[stiffness]\nquadrature_panels = 0",
            "stiffness.quadrature_panels",
        ),
    ] {
        let e = err(text);
        assert!(e.contains(field), "{text}: {e}");
        assert!(
            e.contains("allowed") || e.contains("cannot parse"),
            "{text}: {e}"
        );
    }
    // The Poisson's ratio message states the open interval.
    assert!(err("[material]\npoisson_ratio = 0.7").contains("(0, 0.5)"));
}

#[test]
fn unknown_keys_and_bad_types_are_rejected() {
    for (text, what) in [
        ("[gear]\nmodul_mm = 3.0", "modul_mm"),
        ("[gear.driving]\nteth = 30", "teth"),
        ("[geer]\nmodule_mm = 3.0", "geer"),
        ("[material]\nyoung = 1.0", "young"),
        ("[wear]\nk = 1.0", "`k`"),
        ("[dynamics]\nlod = 0.04", "lod"),
        ("[gear]\nmodule_mm = \"big\"", "module_mm"),
        ("[gear", "cannot parse"),
    ] {
        let e = err(text);
        assert!(e.contains(what), "{text}: {e}");
    }
}

#[test]
fn load_reads_a_file_and_names_missing_files() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    std::fs::write(&p, "[operating]\ntorque_nm = 80.0\n").unwrap();
    assert_eq!(Config::load(Some(&p)).unwrap().operating.torque_nm, 80.0);
    let e = Config::load(Some(&dir.path().join("missing.toml"))).unwrap_err();
    assert!(e.to_string().contains("missing.toml"));
}

/// `[dynamics]`'s defaults are numbers written in the configuration layer (which imports no
/// physics): they must stay the study's light-load case (`TrajectoryParams::study_light_load`,
/// the study's Table 1 and §5: F_m = 0.04, xi = 0.05, f_h = 0.1, w_h = 1, b = 0.5) and the
/// `simulate` integration defaults (`IntegrationSettings::default`), exactly.
#[test]
fn dynamics_defaults_equal_the_study_light_load_and_simulate_settings() {
    use gearwear::dynamics::{DynamicsConfig, IntegrationSettings, Precision, TrajectoryParams};
    let d = DynamicsConfig::default();
    let p = TrajectoryParams::study_light_load();
    let q = d.params();
    assert_eq!(
        [q.load, q.damping, q.fh, q.omega, q.backlash, q.x0, q.v0],
        [p.load, p.damping, p.fh, p.omega, p.backlash, p.x0, p.v0]
    );
    assert_eq!(q.model_params, p.model_params);
    let s = IntegrationSettings::default();
    let t = d.settings(Precision::F64);
    assert_eq!(
        (t.steps_per_period, t.periods, t.transient),
        (s.steps_per_period, s.periods, s.transient)
    );
    assert_eq!(
        d.friction_coefficient,
        gearwear::dynamics::model::friction::DEFAULT_MU
    );
}
