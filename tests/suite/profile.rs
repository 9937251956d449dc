//! Profile deviations: relief values by hand, relief errors, the measured-profile file (its
//! sign, its interpolation, and every bad file), the configuration fields (parse back, errors)
//! and the physical backlash.

use gearwear::config::{Config, ModificationConfig, ReliefShape};
use gearwear::gear::backlash::{minimum_backlash_m, reference_length_m};
use gearwear::gear::GearPair;
use gearwear::profile::{flank_deviations, separation_m, FlankDeviation, MeasuredProfile};
use std::path::Path;

fn pair() -> GearPair {
    GearPair::new(&Config::default()).unwrap()
}

fn diameter_mm(g: &gearwear::gear::Gear, rho: f64) -> f64 {
    2e3 * g.radius_at_roll(rho)
}

#[test]
fn tip_and_root_relief_values_by_hand() {
    let p = pair();
    let g = &p.driving;
    let (r0, r1) = (g.active_start_roll_m, g.active_end_roll_m);
    let len = r1 - r0;
    let m = ModificationConfig {
        tip_relief_um: 12.0,
        tip_relief_start_diameter_mm: Some(diameter_mm(g, r0 + 0.6 * len)),
        root_relief_um: 8.0,
        root_relief_start_diameter_mm: Some(diameter_mm(g, r0 + 0.25 * len)),
        shape: ReliefShape::Linear,
        measured_profile_csv: None,
    };
    let d = FlankDeviation::from_config("driving", g, &m).unwrap();
    let at = |f: f64| d.at(r0 + f * len);
    // Tip: 0 at 60 % of the active roll length, 12 um at the tip, linear between.
    assert!(at(0.6).abs() < 1e-12);
    assert!((at(1.0) - 12e-6).abs() < 1e-12);
    assert!((at(0.8) - 6e-6).abs() < 1e-12);
    // Root: 8 um at the start of the active profile, 0 at 25 %, linear between.
    assert!((at(0.0) - 8e-6).abs() < 1e-12);
    assert!((at(0.125) - 4e-6).abs() < 1e-12);
    assert!(at(0.25).abs() < 1e-15);
    // Unmodified middle.
    assert_eq!(at(0.4), 0.0);
    // Parabolic: a quarter of the amount at half the relief length.
    let dp = FlankDeviation::from_config(
        "driving",
        g,
        &ModificationConfig {
            shape: ReliefShape::Parabolic,
            ..m.clone()
        },
    )
    .unwrap();
    let atp = |f: f64| dp.at(r0 + f * len);
    assert!((atp(0.8) - 3e-6).abs() < 1e-12);
    assert!((atp(0.125) - 2e-6).abs() < 1e-12);
    assert!((atp(1.0) - 12e-6).abs() < 1e-12);
    // A pair's separation adds both flanks at their contact points.
    let mut c = Config::default();
    c.gear.driving.modification = m;
    let devs = flank_deviations(&c, &p, None).unwrap();
    let s = p.contact_length_m; // driving tip, driven start of active profile
    assert!((separation_m(&p, &devs, s) - 12e-6).abs() < 1e-12);
    assert!(devs[1].is_involute());
}

#[test]
fn relief_start_outside_the_active_profile_is_an_error() {
    let p = pair();
    let g = &p.driving;
    let d_start = diameter_mm(g, g.active_start_roll_m);
    let d_tip = 2e3 * g.tip_radius_m;
    for (m, key) in [
        (
            ModificationConfig {
                tip_relief_um: 10.0,
                tip_relief_start_diameter_mm: Some(d_tip + 0.1),
                ..Default::default()
            },
            "tip_relief_start_diameter_mm",
        ),
        (
            ModificationConfig {
                tip_relief_um: 10.0,
                tip_relief_start_diameter_mm: Some(d_tip),
                ..Default::default()
            },
            "tip_relief_start_diameter_mm",
        ),
        (
            ModificationConfig {
                root_relief_um: 10.0,
                root_relief_start_diameter_mm: Some(d_start - 0.1),
                ..Default::default()
            },
            "root_relief_start_diameter_mm",
        ),
        (
            ModificationConfig {
                root_relief_um: 10.0,
                root_relief_start_diameter_mm: Some(d_start),
                ..Default::default()
            },
            "root_relief_start_diameter_mm",
        ),
    ] {
        let e = FlankDeviation::from_config("driving", g, &m)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("gear.driving.modification.{key}")),
            "{e}"
        );
        assert!(
            e.contains(&format!("{d_start:.4}")) && e.contains(&format!("{d_tip:.4}")),
            "{e}"
        );
    }
    // At the limits that are allowed: a tip relief from the start of the active profile, a
    // root relief up to the tip.
    for m in [
        ModificationConfig {
            tip_relief_um: 10.0,
            tip_relief_start_diameter_mm: Some(d_start),
            ..Default::default()
        },
        ModificationConfig {
            root_relief_um: 10.0,
            root_relief_start_diameter_mm: Some(d_tip),
            ..Default::default()
        },
    ] {
        FlankDeviation::from_config("driving", g, &m).unwrap();
    }
}

#[test]
fn modification_fields_are_validated_by_the_config() {
    for (text, key) in [
        (
            "[gear.driving.modification]\ntip_relief_um = -1.0\ntip_relief_start_diameter_mm = 100.0\n",
            "gear.driving.modification.tip_relief_um",
        ),
        (
            "[gear.driven.modification]\nroot_relief_um = nan\n",
            "gear.driven.modification.root_relief_um",
        ),
        (
            "[gear.driven.modification]\nroot_relief_um = 5.0\n",
            "gear.driven.modification.root_relief_start_diameter_mm",
        ),
        (
            "[gear.driving.modification]\ntip_relief_start_diameter_mm = -3.0\n",
            "gear.driving.modification.tip_relief_start_diameter_mm",
        ),
        ("[operating]\nbacklash_um = 0.0\n", "operating.backlash_um"),
        ("[operating]\nbacklash_um = -5.0\n", "operating.backlash_um"),
    ] {
        let e = Config::from_toml_str(text).unwrap_err().to_string();
        assert!(e.contains(key), "{text}: {e}");
    }
    let e = Config::from_toml_str("[gear.driving.modification]\nshape = \"round\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("shape") || e.contains("round"), "{e}");
    let e = Config::from_toml_str("[gear.driving.modification]\ntip = 1.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field"), "{e}");
}

#[test]
fn modifications_and_backlash_print_and_parse_back() {
    let mut c = Config::default();
    assert_eq!(
        Config::from_toml_str(&c.to_commented_toml()).unwrap(),
        c,
        "default"
    );
    c.gear.driving.modification = ModificationConfig {
        tip_relief_um: 15.5,
        tip_relief_start_diameter_mm: Some(105.25),
        root_relief_um: 4.0,
        root_relief_start_diameter_mm: Some(96.0),
        shape: ReliefShape::Parabolic,
        measured_profile_csv: Some("/data/driving \"profile\".csv".into()),
    };
    c.operating.backlash_um = Some(120.0);
    let text = c.to_commented_toml();
    assert!(text.contains("[gear.driving.modification]"));
    assert!(text.contains("[gear.driven.modification]"));
    assert_eq!(Config::from_toml_str(&text).unwrap(), c);
    // The default prints the optional fields commented out, with the backlash rule's value.
    let d = Config::default().to_commented_toml();
    assert!(d.contains("# backlash_um"), "{d}");
    assert!(d.contains("135.50 um for this pair"), "{d}");
    assert!(d.contains("# tip_relief_start_diameter_mm"));
}

#[test]
fn measured_profile_path_is_relative_to_the_config_file() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("pair.toml");
    std::fs::write(
        &cfg,
        "[gear.driving.modification]\nmeasured_profile_csv = \"m.csv\"\n",
    )
    .unwrap();
    let c = Config::load(Some(&cfg)).unwrap();
    assert_eq!(
        c.gear.driving.modification.measured_profile_csv.as_deref(),
        Some(dir.path().join("m.csv").as_path())
    );
}

/// A measured file over the driving gear's active profile: `n` points by diameter, deviation
/// from `f(roll fraction)`.
fn file_text(g: &gearwear::gear::Gear, n: usize, f: impl Fn(f64) -> f64) -> String {
    let (r0, r1) = (g.active_start_roll_m, g.active_end_roll_m);
    let mut s = String::from("# measured on a profile tester\ndiameter_mm,deviation_um\n");
    for i in 0..n {
        let t = i as f64 / (n - 1) as f64;
        s.push_str(&format!(
            "{},{}\n",
            diameter_mm(g, r0 + t * (r1 - r0)),
            f(t)
        ));
    }
    s
}

#[test]
fn measured_profile_sign_and_interpolation() {
    let p = pair();
    let g = &p.driving;
    // ISO 1328 sign: plus material positive. A linear "tip relief" read as -10 t um.
    let text = file_text(g, 11, |t| -10.0 * t);
    let m = MeasuredProfile::parse(&text, Path::new("m.csv"), g).unwrap();
    let (r0, r1) = (g.active_start_roll_m, g.active_end_roll_m);
    for t in [0.0, 0.05, 0.5, 0.77, 1.0] {
        let got = m.at(r0 + t * (r1 - r0));
        assert!((got - 10e-6 * t).abs() < 1e-11, "t = {t}: {got}");
    }
    // By roll angle (degrees), the same profile.
    let mut s = String::from("roll_angle_deg,deviation_um\n");
    for i in 0..11 {
        let t = i as f64 / 10.0;
        let rho = r0 + t * (r1 - r0);
        s.push_str(&format!(
            "{},{}\n",
            (rho / g.base_radius_m).to_degrees(),
            -10.0 * t
        ));
    }
    let m2 = MeasuredProfile::parse(&s, Path::new("r.csv"), g).unwrap();
    assert!((m2.at(r0 + 0.35 * (r1 - r0)) - 3.5e-6).abs() < 1e-11);
}

#[test]
fn measured_profile_file_errors() {
    let p = pair();
    let g = &p.driving;
    let good = file_text(g, 6, |_| 1.0);
    let lines: Vec<&str> = good.lines().collect();
    // line numbers: 1 comment, 2 header, data from line 3.
    let with = |i: usize, new: &str| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[i] = new.to_string();
        l.join("\n")
    };
    let d = |line: &str| line.split(',').next().unwrap().to_string();
    let cases: Vec<(String, &str)> = vec![
        (
            with(4, &format!("{},NaN", d(lines[4]))),
            "m.csv line 5, deviation_um",
        ),
        (
            with(3, &format!("NaN,{}", 1.0)),
            "m.csv line 4, diameter_mm",
        ),
        (
            with(3, &format!("{},1.0", d(lines[5]))),
            "m.csv line 5, diameter_mm`: 101.6",
        ),
        (with(4, "1.0,1.0"), "m.csv line 5, diameter_mm"),
        (
            with(7, &format!("{},1.0", 2e3 * g.tip_radius_m + 1.0)),
            "m.csv line 8, diameter_mm",
        ),
        (with(1, "d,dev"), "line 1"),
        (with(4, &format!("{},abc", d(lines[4]))), "line 5"),
        (
            with(4, &format!("{},5000", d(lines[4]))),
            "m.csv line 5, deviation_um",
        ),
        (
            "diameter_mm,deviation_um\n100.0,1.0\n".to_string(),
            "at least 2",
        ),
    ];
    for (text, needle) in &cases {
        let e = MeasuredProfile::parse(text, Path::new("m.csv"), g)
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{needle}: {e}\n{text}");
    }
    // Not covering the active profile (the first point above its start).
    let mut short: Vec<&str> = lines.clone();
    short.remove(2);
    let e = MeasuredProfile::parse(&short.join("\n"), Path::new("m.csv"), g)
        .unwrap_err()
        .to_string();
    assert!(e.contains("covering the active profile"), "{e}");
    // A missing file names it.
    let e = MeasuredProfile::read(Path::new("/nonexistent/m.csv"), g)
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/m.csv"), "{e}");
}

#[test]
fn study_pair_backlash_and_reference_length() {
    // ISO/TR 10064-2 (AGMA 2002-B88): (2/3)(0.06 + 0.0005 * 91.498 + 0.03 * 3.25) mm.
    let p = pair();
    let want = 2.0 / 3.0 * (0.06 + 0.0005 * 91.498 + 0.03 * 3.25) * 1e-3;
    assert!((minimum_backlash_m(&p) - want).abs() < 1e-9);
    assert!((minimum_backlash_m(&p) - 135.50e-6).abs() < 0.005e-6);
    let c = Config::default();
    // b = 0.5: l = (j / 2) / 0.5 = j.
    assert!((reference_length_m(&c).unwrap() - minimum_backlash_m(&p)).abs() < 1e-18);
    let mut c2 = c.clone();
    c2.operating.backlash_um = Some(100.0);
    c2.dynamics.backlash = 0.25;
    assert!((reference_length_m(&c2).unwrap() - 200e-6).abs() < 1e-15);
}
