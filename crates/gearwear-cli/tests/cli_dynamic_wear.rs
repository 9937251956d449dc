//! `gearwear wear --dynamic` as a user runs it: the JSON keys the issue lists, the files of
//! `--out`, the convergence report, and bad input (the library's tests are in
//! the core crate's `tests/dynamic_wear.rs`).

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

/// A scenario run killed with SIGKILL after a finished block resumes (`--resume`) to the
/// uninterrupted run's `trajectories.csv` and per-block statistics, byte for byte.
#[test]
fn scenarios_resume_after_sigkill_equal_the_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("small.toml");
    std::fs::write(&cfg, "[stiffness]\nsamples_per_period = 64\n").unwrap();
    let args = |out: &std::path::Path| -> Vec<String> {
        [
            "--config",
            cfg.to_str().unwrap(),
            "wear",
            "--dynamic",
            "--cycles",
            "1e7",
            "--blocks",
            "40",
            "--periods",
            "300",
            "--transient",
            "200",
            "--steps-per-period",
            "64",
            "--scenarios",
            "24",
            "--sample",
            "wear_coefficient=lognormal:5e-17:0.8",
            "--sample",
            "omega=uniform:0.9:1.1",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let whole = dir.path().join("whole");
    let o = gearwear().args(args(&whole)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Start, wait for the first checkpoint, kill.
    let killed = dir.path().join("killed");
    let bin = assert_cmd::cargo::cargo_bin("gearwear");
    let mut child = std::process::Command::new(&bin)
        .args(args(&killed))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ck = killed.join("checkpoint.json");
    let t0 = std::time::Instant::now();
    while !ck.exists() {
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    assert!(
        !killed.join("trajectories.csv").exists(),
        "the run finished before the kill: make it longer"
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&ck).unwrap()).unwrap();
    let done = v["blocks_done"].as_u64().unwrap();
    assert!((1..41).contains(&done), "{done}");
    // Without --resume the directory is refused; with it the run goes on.
    let o = gearwear().args(args(&killed)).output().unwrap();
    assert!(!o.status.success());
    let o = gearwear()
        .args(args(&killed))
        .arg("--resume")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("resumed after block"));
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(
        read(&whole, "trajectories.csv"),
        read(&killed, "trajectories.csv")
    );
    let summary = |d: &std::path::Path| -> Value {
        serde_json::from_slice::<Value>(&read(d, "summary.json")).unwrap()["blocks"].clone()
    };
    assert_eq!(summary(&whole), summary(&killed));
    let csv = String::from_utf8(read(&whole, "trajectories.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 24 * 41);
}
