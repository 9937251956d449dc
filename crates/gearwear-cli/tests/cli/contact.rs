//! `gearwear contact` end to end: its JSON agrees with `gearwear stiffness`, worn output files
//! and bad flags (split from the core crate's tests/suite/contact.rs).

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
    assert!(!out.contains("null") && !out.contains("NaN"), "{out}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}\n{out}"))
}
#[test]
fn contact_cli_json_keys_and_the_stiffness_command_agree() {
    let v = json(&["contact", "--samples", "128", "--json"]);
    for k in [
        "ste_peak_to_peak_um",
        "ste_mean_um",
        "kinematic_te_peak_to_peak_um",
        "max_pair_share",
        "three_pair_loaded_fraction",
        "torque_nm",
        "normal_force_n",
    ] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
    assert_eq!(v["samples"].as_u64(), Some(128));
    for k in [
        "ste_um",
        "kinematic_te_um",
        "loaded_pairs",
        "pair_load_n",
        "effective_stiffness_n_per_m",
    ] {
        assert_eq!(v[k].as_array().map(|a| a.len()), Some(128), "{k}");
    }
    assert_eq!(v["ste_harmonics_um"].as_array().map(|a| a.len()), Some(5));
    assert_eq!(v["torque_nm"].as_f64(), Some(50.0));
    // STE = F_n / K(theta) of `gearwear stiffness` at every position.
    let s = json(&["stiffness", "--samples", "128", "--json"]);
    let f = v["normal_force_n"].as_f64().unwrap();
    let samples = s["samples"].as_array().unwrap();
    for (i, st) in v["ste_um"].as_array().unwrap().iter().enumerate() {
        let k = samples[i]["k_n_per_m"].as_f64().unwrap();
        let want = f / k * 1e6;
        assert!(
            (st.as_f64().unwrap() / want - 1.0).abs() < 1e-9,
            "position {i}"
        );
    }
    // Twice the torque, twice the STE (linear pair stiffness, no deviations).
    let v2 = json(&[
        "contact",
        "--samples",
        "128",
        "--torque-nm",
        "100",
        "--json",
    ]);
    let r = v2["ste_mean_um"].as_f64().unwrap() / v["ste_mean_um"].as_f64().unwrap();
    assert!((r - 2.0).abs() < 1e-12);
}
#[test]
fn contact_cli_worn_output_files_and_bad_flags() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let v = json(&[
        "contact",
        "--samples",
        "64",
        "--wear-cycles",
        "1e6",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    // Worn: the kinematic TE is the wear's, the STE grows and single pairs carry the load.
    assert!(v["kinematic_te_peak_to_peak_um"].as_f64().unwrap() > 1.0);
    assert!(v["max_pair_share"].as_f64().unwrap() > 0.99);
    for name in [
        "contact.csv",
        "contact_pressure.csv",
        "ste_wear_states.csv",
        "ste.svg",
        "ste_fluctuation.svg",
        "load_share.svg",
        "contact_pressure.svg",
        "contact.json",
    ] {
        assert!(out.join(name).exists(), "{name}");
    }
    for (args, needle) in [
        (vec!["contact", "--samples", "8"], "--samples"),
        (vec!["contact", "--torque-nm", "-1"], "--torque-nm"),
        (vec!["contact", "--wear-cycles", "-1"], "--wear-cycles"),
    ] {
        let (code, _, err) = gearwear(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
