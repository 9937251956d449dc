//! `gearwear wear --calibrate-depth` from the command line (split from the core crate's
//! tests/suite/wear_depth.rs).

use std::process::Command;
#[test]
fn wear_cli_calibrate_depth() {
    let out = Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args([
            "wear",
            "--steps",
            "5",
            "--calibrate-depth",
            "30",
            "--at",
            "1e6",
            "--where",
            "max",
            "--cycles",
            "1e6",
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
    let d = &v["depth_calibration"];
    assert!((d["depth_um"].as_f64().unwrap() - 30.0).abs() < 1e-5);
    assert_eq!(d["measure"].as_str(), Some("max"));
    let imp = v["implied"].as_array().unwrap();
    assert!(imp.iter().any(|i| i["cycles"].as_f64() == Some(1e6)));
    let first = &imp[0];
    let mx = first["max_depth_um"].as_array().unwrap();
    let m = mx[0].as_f64().unwrap().max(mx[1].as_f64().unwrap());
    assert!((m - 30.0).abs() < 1e-5, "{m}");
    assert!(v["stiffness_calibration_implies"].as_array().unwrap().len() == 2);
    for (args, needle) in [
        (vec!["wear", "--calibrate-depth", "10"], "--at"),
        (
            vec![
                "wear",
                "--calibrate-depth",
                "10",
                "--at",
                "1e6",
                "--where",
                "top",
            ],
            "--where",
        ),
        (vec!["wear", "--at", "1e6"], "--at"),
        (
            vec!["wear", "--calibrate-depth", "-3", "--at", "1e6"],
            "--calibrate-depth",
        ),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_gearwear"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
