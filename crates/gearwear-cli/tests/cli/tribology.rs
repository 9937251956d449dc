//! `gearwear tribology` end to end: the worked example's JSON keys and values (docs), the
//! files of `--out`, and the errors without `[lubricant]` or with a bad oil temperature.

use std::process::Command;

fn gearwear(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .args(args)
        .output()
        .expect("run gearwear");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const FZG: &str = "examples/tribology/fzg_c.toml";

#[test]
fn tribology_json_has_the_documented_keys_and_sane_values() {
    let (code, out, err) = gearwear(&["--config", FZG, "tribology", "--samples", "256", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("null") && !out.contains("NaN"));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "min_lambda",
        "mean_lambda",
        "gear_loss_factor",
        "gear_loss_factor_ohlendorf",
        "mesh_power_loss_w",
        "mesh_efficiency",
        "max_flash_temperature_k",
        "max_contact_temperature_c",
        "max_von_mises_mpa",
        "max_von_mises_depth_um",
        "max_shear_mpa",
        "max_shear_depth_um",
        "friction_schlenk",
        "friction_iso_tr_13989",
        "scuffing_margin_k",
    ] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
    let path = v["path"].as_array().unwrap();
    assert!(path.len() > 256);
    for k in [
        "lambda",
        "min_film_nm",
        "central_film_nm",
        "flash_temperature_k",
        "slide_to_roll",
    ] {
        assert!(path[0][k].as_f64().is_some(), "{k}");
    }
    // An FZG C pair at K9 in VG 100 at 90 degC runs in mixed lubrication (lambda of order 1)
    // at a mesh efficiency above 98 % (FZG efficiency tests: 98.5 to 99.5 %).
    let eff = v["mesh_efficiency"].as_f64().unwrap();
    assert!((0.98..0.999).contains(&eff), "{eff}");
    let l = v["min_lambda"].as_f64().unwrap();
    assert!((0.1..3.0).contains(&l), "{l}");
}

#[test]
fn tribology_out_writes_every_file_and_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("t");
    let ds = d.to_str().unwrap();
    let (code, out, err) =
        gearwear(&["--config", FZG, "tribology", "--samples", "64", "--out", ds]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("mesh efficiency"), "{out}");
    for f in [
        "tribology.csv",
        "tribology.json",
        "film_lambda.svg",
        "friction_power.svg",
        "flash_temperature.svg",
        "lambda_oil_temperatures.svg",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
    // No [lubricant]: a clear error, nothing written.
    let (code, _, err) = gearwear(&["tribology"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("lubricant") && err.contains("missing"),
        "{err}"
    );
    // A bad oil temperature names the flag, the value and the range.
    let (code, _, err) = gearwear(&["--config", FZG, "tribology", "--oil-temperature-c", "250"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--oil-temperature-c") && err.contains("250") && err.contains("200"),
        "{err}"
    );
}
