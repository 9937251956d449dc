//! Geometry of the study's pair (physics.md §1 figures) and the design checks.

use gearwear::config::Config;
use gearwear::error::Error;
use gearwear::gear::{inverse_involute, involute, undercut_roll, GearPair};

fn study() -> GearPair {
    GearPair::new(&Config::default()).unwrap()
}

#[test]
fn study_pair_contact_ratio_working_angle_centre_distance() {
    // physics.md §1 / issue 2: contact ratio 2.233, alpha_w 17.962 deg, a_w 91.498 mm
    // (quoted to the last digit, so the tolerance is half a unit of it).
    let p = study();
    assert!(
        (p.contact_ratio - 2.233).abs() < 5e-4,
        "{}",
        p.contact_ratio
    );
    let aw = p.working_pressure_angle_rad.to_degrees();
    assert!((aw - 17.962).abs() < 5e-4, "{aw}");
    assert!((p.center_distance_m * 1e3 - 91.498).abs() < 5e-4);
    // At the standard centre distance the contact ratio would be about 1.87 (physics.md).
    assert!(p.standard_center_distance_m > p.center_distance_m);
}

#[test]
fn inverse_involute_round_trips() {
    for deg in [5.0_f64, 14.5, 17.962, 20.0, 25.0, 35.0, 50.0] {
        let a = deg.to_radians();
        let b = inverse_involute(involute(a)).unwrap();
        assert!((a - b).abs() < 1e-12, "{deg}: {b}");
    }
    assert!(inverse_involute(-1.0).is_err());
    assert!(inverse_involute(f64::NAN).is_err());
}

#[test]
fn radii_and_active_profile() {
    let p = study();
    let r = p.report();
    // r_b = m z cos(20 deg) / 2.
    assert!((r.base_radius_mm[0] - 3.25 * 32.0 * 20f64.to_radians().cos() / 2.0).abs() < 1e-9);
    assert!((r.base_radius_mm[1] - 3.25 * 25.0 * 20f64.to_radians().cos() / 2.0).abs() < 1e-9);
    // Tip shortening dy = (x1 + x2) - (a_w - a)/m; tip radius m (z/2 + ha + x - dy).
    let dy = -0.33 - (p.center_distance_m * 1e3 - 92.625) / 3.25;
    assert!((p.tip_shortening - dy).abs() < 1e-12);
    assert!((r.tip_radius_mm[0] - 3.25 * (16.0 + 1.35 - 0.19 - dy)).abs() < 1e-9);
    assert!((r.root_radius_mm[1] - 3.25 * (12.5 - 1.6 - 0.14)).abs() < 1e-9);
    // Both roots below the base circle for the study's pair (physics.md §2).
    assert_eq!(r.root_below_base_circle, [true, true]);
    // The path of contact: the start of one gear's active profile is where the other's tip
    // meets the line of action, and g = eps p_b.
    assert!((p.contact_length_m - p.contact_ratio * p.base_pitch_m).abs() < 1e-15);
    let (s1, e1) = (p.driving.active_start_roll_m, p.driving.active_end_roll_m);
    assert!((e1 - s1 - p.contact_length_m).abs() < 1e-12);
    // The pitch point's profile pressure angle is alpha_w on both gears: 0.3135 rad, not the
    // study's "around 0.25 rad".
    assert!((r.pitch_point_pressure_angle_rad - 0.31349).abs() < 1e-5);
    let sp = p.pitch_point_position_m();
    let (r1, r2) = p.rolls_at(sp);
    assert!((p.driving.pressure_angle_at_roll(r1) - p.working_pressure_angle_rad).abs() < 1e-12);
    assert!((p.driven.pressure_angle_at_roll(r2) - p.working_pressure_angle_rad).abs() < 1e-12);
    // Active profiles in pressure angle (rad): driving 0.109..0.501, driven 0.038..0.540.
    assert!((r.active_profile_start_rad[0] - 0.1089).abs() < 1e-3);
    assert!((r.active_profile_end_rad[1] - 0.5398).abs() < 1e-3);
}

#[test]
fn undercut_by_trochoid_matches_classic_limit() {
    // Standard 20 deg, ha* = 1: no undercut at z >= 17.1 (x_min = 1 - z sin^2/2), undercut
    // growing as z falls; the study's driven gear is just past the classic limit (-0.14 <
    // -0.112) but its undercut (about 0.13 mm of roll) stays far below its active profile.
    let a0 = 20f64.to_radians();
    let u = |z: f64, x: f64, ha: f64| undercut_roll(z, z / 2.0 * a0.cos(), a0, ha, x, 1.0);
    assert_eq!(u(18.0, 0.0, 1.0), 0.0);
    assert_eq!(u(17.0, 0.1, 1.0), 0.0);
    let (a, b, c) = (u(16.0, 0.0, 1.0), u(14.0, 0.0, 1.0), u(12.0, 0.0, 1.0));
    assert!(a > 0.0 && b > a && c > b, "{a} {b} {c}");
    let p = study();
    assert!(p.driven.profile_shift < p.driven.undercut_limit_shift);
    assert!(p.driven.undercut_roll_m > 0.0);
    assert!(p.driven.undercut_roll_m < 0.2 * p.driven.active_start_roll_m);
    assert_eq!(p.driving.undercut_roll_m, 0.0);
}

fn design_error(text: &str) -> String {
    let c = Config::from_toml_str(text).unwrap();
    match GearPair::new(&c) {
        Err(Error::Design(m)) => m,
        other => panic!("expected a design error, got {other:?}"),
    }
}

#[test]
fn design_checks() {
    let m = design_error(
        "[gear.driven]\nteeth = 14\nprofile_shift = -0.4\naddendum_coefficient = 1.0\n\
         dedendum_coefficient = 1.25\nbore_radius_mm = 5.0\n\
         [gear.driving]\naddendum_coefficient = 1.0\ndedendum_coefficient = 1.25\n",
    );
    assert!(m.contains("undercut"), "{m}");
    let m = design_error("[gear.driving]\naddendum_coefficient = 1.9\nprofile_shift = 0.8\ndedendum_coefficient = 2.0\n");
    assert!(m.contains("pointed"), "{m}");
    let m = design_error(
        "[gear.driving]\nteeth = 200\naddendum_coefficient = 2.0\ndedendum_coefficient = 2.3\n\
         bore_radius_mm = 30.0\n[gear.driven]\nteeth = 18\nprofile_shift = 0.3\n\
         addendum_coefficient = 1.0\ndedendum_coefficient = 1.25\nbore_radius_mm = 5.0\n",
    );
    assert!(m.contains("interference"), "{m}");
    let m = design_error(
        "[gear]\npressure_angle_deg = 30.0\n[gear.driving]\naddendum_coefficient = 0.5\n\
         dedendum_coefficient = 0.75\n[gear.driven]\naddendum_coefficient = 0.5\n\
         dedendum_coefficient = 0.75\n",
    );
    assert!(m.contains("contact ratio"), "{m}");
    let m = design_error("[gear.driven]\nbore_radius_mm = 40.0\n");
    assert!(m.contains("bore"), "{m}");
}
