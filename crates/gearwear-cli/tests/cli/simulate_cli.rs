//! `gearwear simulate` as a user runs it: the study's cases, JSON keys, files, bad input and
//! a diverging trajectory.

use assert_cmd::Command;
use serde_json::Value;
use std::path::Path;

fn gearwear() -> Command {
    Command::cargo_bin("gearwear").unwrap()
}

fn json_of(args: &[&str]) -> Value {
    let out = gearwear()
        .arg("simulate")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails_with(args: &[&str], needle: &str) {
    let out = gearwear().arg("simulate").args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr `{err}` lacks `{needle}`"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn heavy_load_unworn_is_period_one() {
    // The study: "under heavy loads, the dynamics are predominantly periodic". F_m = 0.08
    // keeps the teeth in contact (x > b throughout), so the orbit is the linear periodic
    // response: period 1 at the mesh frequency, both Floquet multipliers of modulus
    // exp(-xi T) = exp(-0.1 pi) = 0.73040 (Liouville: their product is exp(-2 xi T)).
    let v = json_of(&["--load", "0.08"]);
    assert_eq!(v["class"], "periodic", "{v}");
    assert_eq!(v["period"], 1);
    assert!((v["dominant_frequency_ratio"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    let moduli = v["floquet_moduli"].as_array().unwrap();
    for m in moduli {
        assert!((m.as_f64().unwrap() - (-0.1 * std::f64::consts::PI).exp()).abs() < 1e-5);
    }
    assert!(v["lyapunov_per_period"].as_f64().unwrap() < -0.2);
}

#[test]
fn default_is_the_light_load_case_with_every_key() {
    let v = json_of(&[]);
    for key in [
        "class",
        "lyapunov_per_period",
        "zero_one_k",
        "dominant_frequency_ratio",
        "poincare",
        "parameters",
        "reason",
    ] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    let p = &v["parameters"];
    assert_eq!(p["load"], 0.04);
    assert_eq!(p["damping"], 0.05);
    assert_eq!(p["fh"], 0.1);
    assert_eq!(p["omega"], 1.0);
    assert_eq!(p["backlash"], 0.5);
    assert_eq!(v["poincare"].as_array().unwrap().len(), 500);
    if v["class"] == "periodic" {
        assert!(v.get("period").is_some() && v.get("floquet_multipliers").is_some());
    }
}

#[test]
fn out_dir_has_csvs_and_plots_and_convergence() {
    let dir = tempfile::tempdir().unwrap();
    let out = gearwear()
        .args(["simulate", "--load", "0.08", "--check-convergence", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("class: periodic-1"), "{text}");
    assert!(text.contains("unchanged"), "{text}");
    for f in [
        "time_history.csv",
        "phase_portrait.csv",
        "poincare.csv",
        "spectrum.csv",
        "time_history.svg",
        "phase_portrait.svg",
        "poincare_map.svg",
        "spectrum.svg",
        "summary.json",
    ] {
        let p = dir.path().join(f);
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.len() > 100, "{f} too short");
        assert!(
            !s.contains("NaN") && !s.contains("inf"),
            "{f} has a non-finite number"
        );
    }
    // Time history: 240 periods x 16 samples, header + rows.
    let th = std::fs::read_to_string(dir.path().join("time_history.csv")).unwrap();
    assert_eq!(th.lines().count(), 1 + 240 * 16);
}

fn write_fourier(dir: &Path, text: &str) -> std::path::PathBuf {
    let p = dir.join("k.json");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn diverging_trajectory_is_reported_as_diverged_without_nan() {
    // Undamped principal parametric resonance (w_h = 2, kbar = 1 + 0.9 cos(2 pi Y), no
    // backlash): the Mathieu instability grows without bound and passes the divergence bound.
    let dir = tempfile::tempdir().unwrap();
    let k = write_fourier(
        dir.path(),
        r#"{"harmonics": 1, "a0": 1.0, "cos": [0.9], "sin": [0.0]}"#,
    );
    let outdir = dir.path().join("out");
    let out = gearwear()
        .args([
            "simulate",
            "--omega",
            "2",
            "--damping",
            "0",
            "--backlash",
            "0",
            "--json",
        ])
        .arg("--stiffness")
        .arg(&k)
        .arg("--out")
        .arg(&outdir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("NaN") && !text.contains("null"), "{text}");
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["class"], "diverged");
    assert!(v.get("lyapunov_per_period").is_none());
    for e in std::fs::read_dir(&outdir).unwrap() {
        let p = e.unwrap().path();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(!s.contains("NaN") && !s.contains("inf"), "{}", p.display());
    }
}

#[test]
fn bad_input_is_refused_with_the_field_named() {
    fails_with(&["--damping", "-0.1"], "damping");
    fails_with(&["--steps-per-period", "0"], "--steps-per-period");
    fails_with(&["--periods", "1000", "--transient", "1000"], "--transient");
    fails_with(&["--periods", "0"], "--periods");
    fails_with(&["--load", "NaN"], "load");
    fails_with(&["--omega", "inf"], "omega");
    fails_with(&["--psi", "NaN"], "--psi");
    fails_with(&["--wear-cycles", "-5"], "cycles");
    fails_with(
        &["--stiffness", "/nonexistent/k.json"],
        "/nonexistent/k.json",
    );
    let dir = tempfile::tempdir().unwrap();
    let k = write_fourier(
        dir.path(),
        r#"{"harmonics": 2, "cos": [0.1], "sin": [0.0, 0.0]}"#,
    );
    fails_with(&["--stiffness", k.to_str().unwrap()], "cos");
    fails_with(
        &["--stiffness", k.to_str().unwrap(), "--wear-cycles", "1e6"],
        "exclude",
    );
}
