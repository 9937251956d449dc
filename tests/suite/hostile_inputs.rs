//! Hostile configuration and profile input (issue 24 items 5, 6, 10, 11, 14): arrays of the
//! wrong length, stiffnesses and inertias beyond what the eigen-solver and the integrator
//! resolve, a backlash that would make `F_m` infinite, ambiguous measured-profile headers and a
//! relief start off the profile are refused, naming the key, the value and the range; numbers in
//! messages are short.
//!
//! The expected ranges are the documented ones (docs/config.md, `gearwear::dynamics::lumped`'s
//! constants); the good cases next to each bad one (a 2-element array, `inf`, 1e12 N/m, the
//! default backlash) pass, so each refusal is the bound and not a broken parser.

use gearwear::config::Config;
use gearwear::dynamics::lumped::{LumpedSystem, ModesReport};
use gearwear::dynamics::ModelKind;
use gearwear::gear::GearPair;
use gearwear::profile::MeasuredProfile;
use std::path::Path;

fn refused(toml: &str, needles: &[&str]) -> String {
    let e = match Config::from_toml_str(toml) {
        Err(e) => e.to_string(),
        Ok(c) => LumpedSystem::from_config(&c)
            .map(|_| String::from("(accepted)"))
            .unwrap_or_else(|e| e.to_string()),
    };
    for n in needles {
        assert!(e.contains(n), "{toml}: `{e}` lacks `{n}`");
    }
    e
}

/// Item 5: every `[mdof]` pair takes exactly two values.
#[test]
fn mdof_arrays_take_exactly_two_values() {
    for key in [
        "bearing_stiffness_n_per_m",
        "bearing_damping_ratio",
        "bearing_clearance_um",
        "shaft_damping_ratio",
    ] {
        refused(
            &format!("[mdof]\n{key} = [1e8, 2e8, 3e8]\n"),
            &[key, "3 values given, expected 2"],
        );
        refused(&format!("[mdof]\n{key} = [0.01]\n"), &[key, "expected 2"]);
    }
    refused(
        "[mdof]\nbearing_stiffness_n_per_m = [1e8, 2e8, \"foo\", [1, 2]]\n",
        &["bearing_stiffness_n_per_m"],
    );
    // Two values (one of them a rigid bearing) are fine.
    let c = Config::from_toml_str("[mdof]\nbearing_stiffness_n_per_m = [inf, 5e8]\n").unwrap();
    assert_eq!(c.mdof.bearing_stiffness_n_per_m[1], 5e8);
}

/// Item 6: a bearing stiffer than 1e13 N/m (use inf), an inertia of 1e-300 and a stiff shaft
/// on a tiny inertia beside soft bearings (a 1e6 span of frequencies) are refused with the key and a short number; 1e12 N/m keeps all its modes.
#[test]
fn mdof_values_beyond_resolution_are_refused() {
    for k in ["1e16", "1e20"] {
        let e = refused(
            &format!("[mdof]\nbearing_stiffness_n_per_m = [{k}, 5e8]\n"),
            &["mdof.bearing_stiffness_n_per_m[0]", k, "inf"],
        );
        assert!(e.len() < 400, "{e}");
    }
    let e = refused(
        "[mdof]\nmotor_inertia_kg_m2 = 1e-300\nshaft_stiffness_n_m_per_rad = [1e4, 0]\n",
        &["mdof.motor_inertia_kg_m2", "1e-300", "kg m^2"],
    );
    assert!(!e.contains("0000000000"), "long number: {e}");
    refused(
        "[mdof]\nmotor_inertia_kg_m2 = 1e-6\nshaft_stiffness_n_m_per_rad = [1e10, 0]\n\
         bearing_stiffness_n_per_m = [1e3, 1e3]\n",
        &["natural frequencies", "span"],
    );
    // 1e12 N/m: one more mode per finite bearing than with rigid ones (2 + the mesh mode),
    // none lost to the eigen-solver (independent count: the degrees of freedom).
    let c = Config::from_toml_str("[mdof]\nbearing_stiffness_n_per_m = [1e12, 1e12]\n").unwrap();
    let sys = LumpedSystem::from_config(&c).unwrap();
    let r = ModesReport::new(&sys, ModelKind::Mdof, 3);
    assert_eq!(
        r.natural_frequencies_hz.len(),
        3,
        "{:?}",
        r.natural_frequencies_hz
    );
}

/// Item 10: a backlash of 1e-310 um is refused (it would make `F_m = inf`); 0.001 um is the
/// documented bottom.
#[test]
fn a_vanishing_backlash_is_refused() {
    refused(
        "[operating]\nbacklash_um = 1e-310\n",
        &["operating.backlash_um", "[0.001, 10000] um"],
    );
    Config::from_toml_str("[operating]\nbacklash_um = 0.001\n").unwrap();
}

fn profile(text: &str) -> String {
    let p = GearPair::new(&Config::default()).unwrap();
    MeasuredProfile::parse(text, Path::new("m.csv"), &p.driving)
        .map(|_| String::from("(accepted)"))
        .unwrap_or_else(|e| e.to_string())
}

/// Item 11: a duplicated column, or both abscissae, is ambiguous and refused; item 11 (relief):
/// a tip relief start off the profile is refused even without an amount; item 14: a deviation
/// of 1e300 is printed as 1e300.
#[test]
fn ambiguous_profiles_are_refused_and_numbers_are_short() {
    let e = profile("diameter_mm,deviation_um,deviation_um\n100,1,2\n104,1,2\n");
    assert!(
        e.contains("`deviation_um`") && e.contains("more than once"),
        "{e}"
    );
    let e = profile("roll_angle_deg,diameter_mm,deviation_um\n10,100,1\n20,104,1\n");
    assert!(e.contains("both `diameter_mm` and `roll_angle_deg`"), "{e}");
    let p = GearPair::new(&Config::default()).unwrap();
    let d0 = 2e3 * p.driving.radius_at_roll(p.driving.active_start_roll_m);
    let e = profile(&format!("diameter_mm,deviation_um\n{d0},1e300\n104,1\n"));
    assert!(e.contains("1e300") && !e.contains("00000000"), "{e}");

    let toml = "[gear.driving.modification]\ntip_relief_um = 0.0\n\
                tip_relief_start_diameter_mm = 50.0\n";
    let e = match Config::from_toml_str(toml) {
        Err(e) => e.to_string(),
        Ok(c) => GearPair::new(&c)
            .and_then(|pair| gearwear::profile::flank_deviations(&c, &pair, None))
            .map(|_| String::from("(accepted)"))
            .unwrap_or_else(|e| e.to_string()),
    };
    assert!(
        e.contains("gear.driving.modification.tip_relief_start_diameter_mm") && e.contains("50"),
        "{e}"
    );
}
