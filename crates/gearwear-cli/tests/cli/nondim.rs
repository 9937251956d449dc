//! `gearwear nondim`: its JSON and table (split from the core crate's tests/suite/nondim.rs, whose
//! hand-worked reference values these use).

use approx::assert_relative_eq;
#[test]
fn cli_json_and_table() {
    let out = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args([
            "nondim",
            "--backlash-um",
            "85",
            "--mean-stiffness-n-per-m",
            "3e8",
            "--reference-length-um",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let nd = &v["nondimensional"];
    assert_relative_eq!(nd["backlash"].as_f64().unwrap(), 42.5, max_relative = 1e-12);
    assert_relative_eq!(
        nd["reference_length_m"].as_f64().unwrap(),
        1e-6,
        max_relative = 1e-12
    );
    assert!(nd["w_h"].as_f64().unwrap() > 0.0);
    assert_eq!(v["options"]["inertia"], "ring");
    // Table output, and a clear error for a negative backlash.
    let ok = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args([
            "nondim",
            "--backlash-um",
            "85",
            "--mean-stiffness-n-per-m",
            "3e8",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&ok.stdout);
    assert!(text.contains("omega_n") && text.contains("F_m") && text.contains("steel, assumed"));
    let bad = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args([
            "nondim",
            "--backlash-um",
            "-5",
            "--mean-stiffness-n-per-m",
            "3e8",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--backlash-um"));
}
