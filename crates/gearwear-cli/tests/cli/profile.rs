//! Profile modifications through `gearwear nondim` and `gearwear contact` (split from the core
//! crate's tests/suite/profile.rs).

use gearwear::config::Config;
use gearwear::gear::GearPair;
fn pair() -> GearPair {
    GearPair::new(&Config::default()).unwrap()
}
fn diameter_mm(g: &gearwear::gear::Gear, rho: f64) -> f64 {
    2e3 * g.radius_at_roll(rho)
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
fn nondim_prints_the_configured_reference_length() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(["nondim", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let l = v["configured_reference_length_m"].as_f64().unwrap();
    assert!((l - 135.50e-6).abs() < 0.01e-6);
    // Without --backlash-um the configuration's backlash and l: b = 0.5.
    assert!((v["nondimensional"]["reference_length_m"].as_f64().unwrap() - l).abs() < 1e-18);
    assert!((v["nondimensional"]["backlash"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(["nondim"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("of the configuration"));
    // A configured backlash <= 0 is an error naming the field.
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, "[operating]\nbacklash_um = -1.0\n").unwrap();
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(["--config", cfg.to_str().unwrap(), "nondim"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("operating.backlash_um"));
}
#[test]
fn measured_profile_through_the_config_into_contact() {
    // A measured driving flank that is the involute shifted by -3 um (plus material) is a
    // constant separation: the kinematic TE is -3 um everywhere, the STE shifts by -3 um.
    let dir = tempfile::tempdir().unwrap();
    let p = pair();
    std::fs::write(dir.path().join("m.csv"), file_text(&p.driving, 5, |_| 3.0)).unwrap();
    let cfg = dir.path().join("pair.toml");
    std::fs::write(
        &cfg,
        "[gear.driving.modification]\nmeasured_profile_csv = \"m.csv\"\n",
    )
    .unwrap();
    let run = |args: &[&str]| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gearwear"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let shifted = run(&[
        "--config",
        cfg.to_str().unwrap(),
        "contact",
        "--samples",
        "64",
        "--json",
    ]);
    let plain = run(&["contact", "--samples", "64", "--json"]);
    let a = shifted["ste_um"].as_array().unwrap();
    let b = plain["ste_um"].as_array().unwrap();
    for (x, y) in a.iter().zip(b) {
        assert!((x.as_f64().unwrap() - (y.as_f64().unwrap() - 3.0)).abs() < 1e-9);
    }
    for k in shifted["kinematic_te_um"].as_array().unwrap() {
        assert!((k.as_f64().unwrap() + 3.0).abs() < 1e-9);
    }
    // A bad file is an error of the command, naming the file and the line.
    std::fs::write(
        dir.path().join("m.csv"),
        "diameter_mm,deviation_um\n100.0,NaN\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(["--config", cfg.to_str().unwrap(), "contact"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("m.csv line 2, deviation_um"), "{err}");
}
