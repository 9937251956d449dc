//! `gearwear wear --dynamic` as a user runs it: the JSON keys the issue lists, the files of
//! `--out`, the convergence report, and bad input (the library's tests are in
//! `tests/dynamic_wear.rs`).

use assert_cmd::Command;
use serde_json::Value;

fn gearwear() -> Command {
    Command::cargo_bin("gearwear").unwrap()
}

/// A short run: 1e6 cycles in 4 blocks, 200 periods per block.
const SHORT: [&str; 9] = [
    "wear",
    "--dynamic",
    "--cycles",
    "1e6",
    "--blocks",
    "4",
    "--periods",
    "200",
    "--transient=100",
];

fn fails_with(args: &[&str], needle: &str) {
    let out = gearwear().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr `{err}` lacks `{needle}`"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn json_has_the_issue_keys() {
    let out = gearwear()
        .args(SHORT)
        .args(["--check-convergence", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("NaN"));
    let v: Value = serde_json::from_str(&text).unwrap();
    let blocks = v["blocks"].as_array().unwrap();
    assert_eq!(
        blocks.len(),
        5,
        "K + 1 entries: the profile at each block start and the end"
    );
    for b in blocks {
        for key in [
            "cycles",
            "ste_peak_to_peak_um",
            "stiffness_reduction_percent",
            "class",
            "dynamic_factor",
            "contact_loss_fraction",
            "back_contact_fraction",
            "max_wear_depth_um",
        ] {
            assert!(b.get(key).is_some(), "block lacks {key}: {b}");
        }
        assert!(b["class"].is_string());
        // Period (periodic blocks) and Lyapunov exponent are present where they exist.
        assert!(b["lyapunov_per_period"].is_f64(), "{b}");
        if b["class"] == "periodic" {
            assert!(b["period"].as_u64().unwrap() >= 1);
        } else {
            assert!(b.get("period").is_none());
        }
    }
    assert_eq!(blocks[0]["cycles"], 0.0);
    assert_eq!(blocks[4]["cycles"], 1e6);
    assert_eq!(blocks[0]["max_wear_depth_um"], 0.0);
    assert!(blocks[4]["max_wear_depth_um"].as_f64().unwrap() > 1.0);
    for src in ["quasi_static", "dynamic"] {
        for gear in ["driving", "driven"] {
            let g = &v["profiles"][src][gear];
            let a = g["roll_angle_rad"].as_array().unwrap();
            let d = g["depth_um"].as_array().unwrap();
            assert_eq!(a.len(), d.len());
            assert!(a.len() > 100);
            // Ascending roll angles, non-negative depths.
            assert!(a.windows(2).all(|w| w[0].as_f64() < w[1].as_f64()));
            assert!(d.iter().all(|x| x.as_f64().unwrap() >= 0.0));
        }
    }
    let c = &v["convergence"];
    for key in ["at_k", "at_2k"] {
        for f in [
            "blocks",
            "max_wear_depth_um",
            "ste_peak_to_peak_um",
            "class",
        ] {
            assert!(c[key].get(f).is_some(), "{key} lacks {f}");
        }
    }
    assert_eq!(c["at_k"]["blocks"], 4);
    assert_eq!(c["at_2k"]["blocks"], 8);
    assert!(v["wear_coefficient_m2_per_n"].as_f64().unwrap() > 0.0);
    let p = &v["parameters"];
    assert_eq!(p["blocks"], 4);
    assert_eq!(p["block_cycles"], 2.5e5);
    assert_eq!(p["load"], 0.04);
    assert_eq!(p["periods"], 200);
    assert!(p["fast_stiffness_max_relative_error"].as_f64().unwrap() <= 1e-11);
}

#[test]
fn out_writes_tables_plots_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dyn");
    let o = gearwear()
        .args(SHORT)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("Dynamic wear loop") && text.contains("periodic"),
        "{text}"
    );
    for f in [
        "blocks.csv",
        "profiles.csv",
        "profiles.svg",
        "ste.svg",
        "stiffness_loss.svg",
        "dynamic_factor.svg",
        "contact_loss.svg",
        "max_wear.svg",
        "lyapunov.svg",
        "dynamic_wear.json",
    ] {
        let p = out.join(f);
        let body = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(!body.contains("NaN"), "{f} holds a NaN");
    }
    let blocks = std::fs::read_to_string(out.join("blocks.csv")).unwrap();
    // Header plus 5 entries for each of the three sources.
    assert_eq!(blocks.lines().count(), 1 + 3 * 5, "{blocks}");
}

#[test]
fn bad_input_is_named() {
    let base = ["wear", "--dynamic", "--cycles", "1e7"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        base.iter().chain(extra.iter()).copied().collect()
    };
    fails_with(&with(&["--blocks", "0"]), "--blocks");
    fails_with(&with(&["--block-cycles", "2e7"]), "no longer than the run");
    fails_with(&with(&["--block-cycles", "3e6"]), "divisor");
    fails_with(&with(&["--block-cycles", "-5"]), "--block-cycles");
    fails_with(
        &with(&["--blocks", "5", "--block-cycles", "2e6"]),
        "--block-cycles",
    );
    fails_with(&with(&["--load", "0"]), "--load");
    fails_with(
        &with(&["--periods", "100", "--transient", "100"]),
        "--transient",
    );
    fails_with(&with(&["--steps-per-period", "3"]), "--steps-per-period");
    fails_with(&with(&["--blocks", "-2"]), "--blocks");
    fails_with(&["wear", "--dynamic", "--cycles", "0"], "--cycles");
    fails_with(&["wear", "--blocks", "4"], "--dynamic");
    fails_with(&["wear", "--dynamic", "--steps", "4"], "--steps");
}
