//! The physics subcommands end to end: JSON keys scripts depend on, output files, and every
//! bad input as a non-zero exit with a message naming the field.

use std::process::Command;

fn gearwear(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args(args)
        .output()
        .expect("run gearwear");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = gearwear(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}\n{out}"))
}

#[test]
fn geometry_json_has_the_documented_keys() {
    let v = json(&["geometry", "--json"]);
    assert!((v["contact_ratio"].as_f64().unwrap() - 2.233).abs() < 5e-4);
    assert!((v["working_pressure_angle_deg"].as_f64().unwrap() - 17.962).abs() < 5e-4);
    assert!((v["center_distance_mm"].as_f64().unwrap() - 91.498).abs() < 5e-4);
    for k in [
        "base_radius_mm",
        "tip_radius_mm",
        "root_radius_mm",
        "active_profile_start_rad",
        "active_profile_end_rad",
    ] {
        assert_eq!(v[k].as_array().map(|a| a.len()), Some(2), "{k}");
    }
    assert!(v["pitch_point_pressure_angle_rad"].as_f64().is_some());
    let (code, text, _) = gearwear(&["geometry"]);
    assert_eq!(code, 0);
    assert!(text.contains("contact ratio"));
}

#[test]
fn stiffness_json_and_output_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("st");
    let v = json(&[
        "stiffness",
        "--samples",
        "128",
        "--harmonics",
        "12",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    for k in [
        "mean_n_per_m",
        "min_n_per_m",
        "max_n_per_m",
        "three_pair_fraction",
    ] {
        assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
    }
    let s = v["samples"].as_array().unwrap();
    assert_eq!(s.len(), 128);
    assert!(s[0]["phase"].is_number() && s[0]["k_n_per_m"].is_number() && s[0]["pairs"].is_u64());
    let p = &v["pair_at_pitch_n_per_m"];
    assert!(p["hertz"].is_number());
    for k in ["bending", "shear", "axial", "fillet"] {
        assert_eq!(p[k].as_array().unwrap().len(), 2, "{k}");
    }
    let f = &v["fourier"];
    assert_eq!(f["harmonics"], 12);
    for k in ["cos", "sin"] {
        assert_eq!(f[k].as_array().unwrap().len(), 12);
    }
    assert!(f["rms_error"].is_number() && f["max_error"].is_number());
    for name in [
        "mesh_stiffness.csv",
        "mesh_stiffness.svg",
        "pair_components.csv",
        "pair_components.svg",
        "fourier.svg",
        "fourier.json",
        "stiffness.json",
    ] {
        let meta = std::fs::metadata(out.join(name)).unwrap_or_else(|_| panic!("{name}"));
        assert!(meta.len() > 100, "{name}");
    }
    // The saved series is a valid stiffness file.
    gearwear::fourier::FourierSeries::read(&out.join("fourier.json")).unwrap();
    // Worn: lower mean, positive reduction.
    let w = json(&[
        "stiffness",
        "--samples",
        "128",
        "--wear-cycles",
        "1e7",
        "--json",
    ]);
    let red = w["reduction_percent"].as_f64().unwrap();
    assert!((red - 1.26).abs() < 0.02, "{red}");
}

#[test]
fn wear_json_and_output_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w");
    let v = json(&[
        "wear",
        "--steps",
        "5",
        "--report-at",
        "2e6,6e6",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(v["wear_coefficient_m2_per_n"].as_f64().unwrap() > 1e-17);
    let profiles = v["profiles"].as_array().unwrap();
    assert_eq!(profiles.len(), 3);
    assert_eq!(profiles[2]["cycles"].as_f64(), Some(1e7));
    let d = profiles[0]["driving"].as_array().unwrap();
    assert!(d[0]["pressure_angle_rad"].is_number() && d[0]["depth_um"].is_number());
    assert!(!profiles[0]["driven"].as_array().unwrap().is_empty());
    let r = v["stiffness_reduction"].as_array().unwrap();
    assert_eq!(r.len(), 4);
    assert_eq!(r[0]["percent"].as_f64(), Some(0.0));
    assert!((r[3]["percent"].as_f64().unwrap() - 1.26).abs() < 5e-3);
    for name in [
        "wear_profiles.csv",
        "contact.csv",
        "stiffness_reduction.csv",
        "table2_comparison.csv",
        "table3_comparison.csv",
        "wear_depth.svg",
        "stiffness_reduction.svg",
        "wear.json",
    ] {
        assert!(out.join(name).exists(), "{name}");
    }
}

/// The default `gearwear wear`: adaptive steps (the controller of `wear --dynamic`), landing on
/// the report points, with the verdict in the JSON and the text; `--check-convergence` adds the
/// quarter-tolerance rerun. The study pair's stiffness loss at 1e7 cycles stays 1.26 % (the
/// 50-update figure 1.26000, the adaptive one within 1e-4 percentage points of it).
#[test]
fn wear_adaptive_by_default() {
    let v = json(&[
        "wear",
        "--report-at",
        "2e6",
        "--check-convergence",
        "--json",
    ]);
    let c = &v["control"];
    let steps = v["steps"].as_u64().unwrap();
    assert_eq!(c["stats"]["accepted"].as_u64(), Some(steps));
    assert!((2..50).contains(&steps), "{steps}");
    assert_eq!(c["wear_tol"].as_f64(), Some(0.01));
    assert_eq!(c["check"]["wear_tol"].as_f64(), Some(0.0025));
    assert!(c["check"]["profile_relative_difference"].as_f64().unwrap() < 1e-3);
    assert!(c["verdict"].as_str().unwrap().starts_with("converged to"));
    let r = v["stiffness_reduction"].as_array().unwrap();
    assert_eq!(r[1]["cycles"].as_f64(), Some(2e6));
    let last = r.last().unwrap()["percent"].as_f64().unwrap();
    assert!((last - 1.26).abs() < 1e-4, "{last}");
    let (code, text, err) = gearwear(&["wear", "--cycles", "1e6"]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("profile updates (adaptive)"), "{text}");
    assert!(text.contains("adaptive steps: --wear-tol 0.01"), "{text}");
    let (code, text, err) = gearwear(&["wear", "--cycles", "1e6", "--steps", "4"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("4 profile updates (uniform, --steps)"),
        "{text}"
    );
}

#[test]
fn wear_calibration_from_the_command_line() {
    let v = json(&[
        "wear",
        "--steps",
        "5",
        "--calibrate-reduction",
        "0.5",
        "--at",
        "4e6",
        "--cycles",
        "4e6",
        "--json",
    ]);
    let r = v["stiffness_reduction"].as_array().unwrap();
    let last = r.last().unwrap();
    assert_eq!(last["cycles"].as_f64(), Some(4e6));
    assert!((last["percent"].as_f64().unwrap() - 0.5).abs() < 1e-6);
    assert!(v["calibration"]["wear_coefficient_m2_per_n"]
        .as_f64()
        .is_some());
}

#[test]
fn config_prints_a_default_that_parses_back() {
    let (code, text, err) = gearwear(&["config"]);
    assert_eq!(code, 0, "{err}");
    let c = gearwear::config::Config::from_toml_str(&text).unwrap();
    assert_eq!(c, gearwear::config::Config::default());
    // Round trip through a file and --config.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    std::fs::write(&p, &text).unwrap();
    let (code, text2, _) = gearwear(&["--config", p.to_str().unwrap(), "config"]);
    assert_eq!(code, 0);
    assert_eq!(text, text2);
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let unknown = write("unknown.toml", "[gear]\nteeth = 30\n");
    let small = write("small.toml", "[gear.driving]\nteeth = 4\n");
    let poisson = write("poisson.toml", "[material]\npoisson_ratio = 0.6\n");
    let undercut = write(
        "undercut.toml",
        "[gear.driven]\nteeth = 14\nprofile_shift = -0.4\naddendum_coefficient = 1.0\n\
         dedendum_coefficient = 1.25\nbore_radius_mm = 5.0\n",
    );
    let pointed = write(
        "pointed.toml",
        "[gear.driving]\naddendum_coefficient = 1.9\nprofile_shift = 0.8\ndedendum_coefficient = 2.0\n",
    );
    let low_eps = write(
        "eps.toml",
        "[gear]\npressure_angle_deg = 30.0\n[gear.driving]\naddendum_coefficient = 0.5\n\
         dedendum_coefficient = 0.75\n[gear.driven]\naddendum_coefficient = 0.5\n\
         dedendum_coefficient = 0.75\n",
    );
    let missing = dir.path().join("none.toml");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--config", &unknown, "geometry"],
            "unknown field `teeth`",
        ),
        (vec!["--config", &small, "geometry"], "gear.driving.teeth"),
        (
            vec!["--config", &poisson, "stiffness"],
            "material.poisson_ratio",
        ),
        (vec!["--config", &undercut, "geometry"], "undercut"),
        (vec!["--config", &pointed, "geometry"], "pointed"),
        (vec!["--config", &low_eps, "geometry"], "contact ratio"),
        (
            vec!["--config", missing.to_str().unwrap(), "geometry"],
            "none.toml",
        ),
        (vec!["stiffness", "--wear-cycles", "-1"], "--wear-cycles"),
        (vec!["stiffness", "--wear-cycles", "nan"], "--wear-cycles"),
        (vec!["stiffness", "--samples", "4"], "--samples"),
        (vec!["stiffness", "--harmonics", "0"], "--harmonics"),
        (
            vec!["stiffness", "--samples", "64", "--harmonics", "40"],
            "--harmonics",
        ),
        (vec!["wear", "--cycles", "-5"], "--cycles"),
        (vec!["wear", "--cycles", "inf"], "--cycles"),
        (vec!["wear", "--steps", "0"], "--steps"),
        (
            vec!["wear", "--cycles", "1e6", "--report-at", "2e6"],
            "--report-at",
        ),
        (vec!["wear", "--calibrate-reduction", "1.0"], "--at"),
        (
            vec!["wear", "--calibrate-reduction", "-2", "--at", "1e7"],
            "--calibrate-reduction",
        ),
        (
            vec!["wear", "--calibrate-reduction", "1.0", "--at", "0"],
            "--at",
        ),
        (vec!["wear", "--steps", "abc"], "--steps"),
        (vec!["wear", "--wear-tol", "0"], "--wear-tol"),
        (vec!["wear", "--wear-tol", "1"], "(0, 1)"),
        (vec!["wear", "--wear-tol", "nan"], "--wear-tol"),
        (
            vec!["wear", "--wear-tol", "0.01", "--steps", "5"],
            "--steps",
        ),
        (
            vec!["wear", "--check-convergence", "--steps", "5"],
            "--steps",
        ),
    ];
    for (args, what) in cases {
        let (code, _, err) = gearwear(&args);
        assert_ne!(code, 0, "{args:?} succeeded");
        assert!(err.contains(what), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn version_names_the_gpu_backend_and_every_output_format() {
    let (code, out, err) = gearwear(&["--version"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with(&format!("gearwear {}\n", env!("CARGO_PKG_VERSION"))));
    assert!(
        out.contains("GPU backend (WGSL via wgpu): compiled in"),
        "{out}"
    );
    for f in gearwear::version::FORMAT_VERSIONS {
        assert!(out.contains(f.tag), "--version lacks {}: {out}", f.tag);
    }
    let (code, short, _) = gearwear(&["-V"]);
    assert_eq!(code, 0);
    assert_eq!(
        short.trim(),
        format!("gearwear {}", env!("CARGO_PKG_VERSION"))
    );
}
