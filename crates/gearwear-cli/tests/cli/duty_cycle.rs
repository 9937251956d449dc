//! `gearwear wear` over a `[duty_cycle]` (issue 22): the JSON's `duty_cycle` with each bin's
//! load, cycles and share of the wear, a time series from a CSV file, and what is refused for
//! now (`--steps`, the calibrations), not ignored.

use std::process::Command;

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("gearwear-cli-duty-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn gearwear(config: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .arg("--config")
        .arg(config)
        .arg("wear")
        .args(args)
        .output()
        .unwrap()
}

const HEAD: &str = "[stiffness]\nsamples_per_period = 64\n";

#[test]
fn wear_over_a_duty_cycle() {
    let d = dir("bins");
    let cfg = d.join("bins.toml");
    std::fs::write(
        &cfg,
        format!(
            "{HEAD}[duty_cycle]\nmode = \"sequence\"\nrepeat = 2\n\
             [[duty_cycle.bin]]\ntorque_nm = 30.0\ndriven_speed_rpm = 900.0\nshare = 0.5\n\
             [[duty_cycle.bin]]\ntorque_nm = 80.0\ndriven_speed_rpm = 300.0\nshare = 0.5\n"
        ),
    )
    .unwrap();
    let out = gearwear(&cfg, &["--cycles", "1e7", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let dc = &v["duty_cycle"];
    assert_eq!(dc["mode"], "sequence");
    assert_eq!(dc["repeat"], 2);
    let bins = dc["bins"].as_array().unwrap();
    assert_eq!(bins.len(), 2);
    assert_eq!(bins[1]["torque_nm"], 80.0);
    assert_eq!(bins[1]["cycles"], 5e6);
    let w: f64 = bins.iter().map(|b| b["wear_share"].as_f64().unwrap()).sum();
    assert!((w - 1.0).abs() < 1e-12, "{w}");
    assert!(v["control"]["stats"]["accepted"].as_u64().unwrap() >= 4);
    // The text names the bins.
    let text = gearwear(&cfg, &[]);
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(
        t.contains("duty cycle: sequence") && t.contains("share of wear"),
        "{t}"
    );
    // --out writes the run's files (the JSON with the duty cycle).
    let o = gearwear(&cfg, &["--out", d.join("out").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("out/wear.json")).unwrap()).unwrap();
    assert_eq!(j["duty_cycle"]["bins"][0]["torque_nm"], 30.0);
    // Refused for now, each naming what is not yet done.
    for (args, needle) in [
        (&["--steps", "10"][..], "--steps"),
        (
            &["--calibrate-reduction", "1", "--at", "1e6"][..],
            "--calibrate",
        ),
    ] {
        let o = gearwear(&cfg, args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && e.contains("not yet") && e.contains(needle),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn wear_over_a_binned_time_series() {
    let d = dir("series");
    std::fs::write(
        d.join("record.csv"),
        "time_s,torque_nm,driven_speed_rpm\n0,10,600\n1,10,600\n2,30,1200\n3,50,600\n\
         4,25,600\n5,55,600\n",
    )
    .unwrap();
    let cfg = d.join("series.toml");
    std::fs::write(
        &cfg,
        format!(
            "{HEAD}[duty_cycle]\ncsv = \"record.csv\"\ntorque_edges_nm = [0.0, 20.0, 40.0, \
             60.0]\n"
        ),
    )
    .unwrap();
    let out = gearwear(&cfg, &["--cycles", "1e6", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let classes = v["duty_cycle"]["classes"].as_array().unwrap();
    assert_eq!(classes.len(), 3);
    assert_eq!(classes[0]["time_s"], 2.0);
    assert_eq!(classes[1]["cycles"], 30.0);
    let share = v["duty_cycle"]["bins"][1]["share"].as_f64().unwrap();
    assert!((share - 0.5).abs() < 1e-15);
    // A non-monotone record is refused, naming the row.
    std::fs::write(
        d.join("record.csv"),
        "time_s,torque_nm,driven_speed_rpm\n0,10,600\n2,10,600\n1,10,600\n",
    )
    .unwrap();
    let o = gearwear(&cfg, &[]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("row 3, time_s"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

/// The flags of a small dynamic run (M = 64 from HEAD, S = 64, 120 periods, 2e4 cycles of the
/// light-load run-in, coarse tolerances).
const DYNAMIC: [&str; 16] = [
    "--dynamic",
    "--cycles",
    "2e4",
    "--steps-per-period",
    "64",
    "--periods",
    "120",
    "--transient",
    "80",
    "--series-periods",
    "20",
    "--wear-tol",
    "0.05",
    "--regime-resolution",
    "0.2",
    "--json",
];

/// `wear --dynamic` over a single bin at the `[operating]` load prints the constant-load
/// `wear --dynamic` run's figures bit for bit (every accepted profile, the transitions, the
/// final profiles, the step counts); a two-bin spectrum writes its files (per bin and step
/// CSV, transitions, the regime map as SVG and PNG, the JSON) and a bad share is refused.
#[test]
fn dynamic_wear_over_a_duty_cycle() {
    let d = dir("dynamic");
    let (one, plain, two) = (d.join("one.toml"), d.join("plain.toml"), d.join("two.toml"));
    std::fs::write(
        &one,
        format!(
            "{HEAD}[duty_cycle]\n[[duty_cycle.bin]]\ntorque_nm = 50.0\n\
             driven_speed_rpm = 600.0\nshare = 1.0\n"
        ),
    )
    .unwrap();
    std::fs::write(&plain, HEAD).unwrap();
    let json = |cfg: &std::path::Path, extra: &[&str]| {
        let mut a: Vec<&str> = DYNAMIC.to_vec();
        a.extend_from_slice(extra);
        let o = gearwear(cfg, &a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let (a, b) = (json(&one, &[]), json(&plain, &[]));
    assert_eq!(a["bins"][0]["steps"], b["blocks"]);
    assert_eq!(a["bins"][0]["transitions"], b["adaptive"]["transitions"]);
    assert_eq!(a["profiles"], b["profiles"]["dynamic"]);
    for k in [
        "accepted",
        "rejected",
        "evaluations",
        "bisection_evaluations",
    ] {
        assert_eq!(a["adaptive"]["stats"][k], b["adaptive"]["stats"][k], "{k}");
    }
    assert!(!b["adaptive"]["transitions"].as_array().unwrap().is_empty());
    std::fs::write(
        &two,
        format!(
            "{HEAD}[duty_cycle]\nmode = \"sequence\"\n\
             [[duty_cycle.bin]]\ntorque_nm = 50.0\ndriven_speed_rpm = 600.0\nshare = 0.5\n\
             [[duty_cycle.bin]]\ntorque_nm = 100.0\ndriven_speed_rpm = 600.0\nshare = 0.5\n"
        ),
    )
    .unwrap();
    let out = d.join("out");
    let v = json(&two, &["--out", out.to_str().unwrap()]);
    assert_eq!(v["bins"][1]["load"], 0.08);
    assert_eq!(v["mode"], "sequence");
    let steps = std::fs::read_to_string(out.join("duty_cycle_steps.csv")).unwrap();
    assert!(
        steps.starts_with("bin,torque_nm,driven_speed_rpm,step,cycles,class"),
        "{steps}"
    );
    assert!(steps.lines().any(|l| l.starts_with("2,100,")), "{steps}");
    let png = std::fs::read(out.join("regime_map.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(std::fs::read_to_string(out.join("regime_map.svg"))
        .unwrap()
        .contains("<svg"));
    assert!(out.join("duty_cycle_transitions.csv").exists());
    assert!(out.join("dynamic_wear.json").exists());
    // A bad share is refused, the field and the sum named.
    std::fs::write(
        &two,
        format!(
            "{HEAD}[duty_cycle]\n\
             [[duty_cycle.bin]]\ntorque_nm = 50.0\ndriven_speed_rpm = 600.0\nshare = 0.5\n\
             [[duty_cycle.bin]]\ntorque_nm = 100.0\ndriven_speed_rpm = 600.0\nshare = 0.4\n"
        ),
    )
    .unwrap();
    let o = gearwear(&two, &DYNAMIC);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("share"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

/// `wear --dynamic --scenarios` over a duty cycle: a zero spread gives every scenario the
/// plain duty-cycle run's final classes and largest depth, the files are written, and a
/// bad sample or a flag the spectrum ensemble does not take is refused before --out is made.
#[test]
fn spectrum_scenarios_over_a_duty_cycle() {
    let d = dir("spectrum");
    let cfg = d.join("two.toml");
    std::fs::write(
        &cfg,
        format!(
            "{HEAD}[duty_cycle]\n\
             [[duty_cycle.bin]]\ntorque_nm = 50.0\ndriven_speed_rpm = 600.0\nshare = 0.7\n\
             [[duty_cycle.bin]]\ntorque_nm = 100.0\ndriven_speed_rpm = 600.0\nshare = 0.3\n"
        ),
    )
    .unwrap();
    let o = gearwear(&cfg, &DYNAMIC);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plain: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let out = d.join("out");
    let mut a: Vec<&str> = DYNAMIC.to_vec();
    a.extend_from_slice(&[
        "--scenarios",
        "2",
        "--seed",
        "3",
        "--sample",
        "duty_torque_scale=uniform:1:1",
        "--sample",
        "duty_share_scale=lognormal:1:0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = gearwear(&cfg, &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let depth = plain["bins"][0]["steps"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()["max_wear_depth_um"]
        .as_f64()
        .unwrap();
    for s in v["scenarios"].as_array().unwrap() {
        for b in 0..2 {
            assert_eq!(s["final_classes"][b], plain["bins"][b]["final_class"]);
            assert_eq!(s["transitions"][b], plain["bins"][b]["transitions"]);
        }
        let got = s["largest_depth_um"].as_f64().unwrap();
        // The record's depth is the same maximum over the nodes.
        assert_eq!(got, depth);
    }
    for f in [
        "summary.json",
        "scenarios.csv",
        "trajectories.csv",
        "transitions.csv",
        "probabilities.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let p = std::fs::read_to_string(out.join("probabilities.csv")).unwrap();
    assert!(p.starts_with("bin,cycles,non_periodic,"), "{p}");
    // Refused, naming the field and the range, and nothing written.
    let bad = d.join("bad");
    for (extra, needle) in [
        (
            &["--sample", "duty_speed_scale=normal:1:0.1"][..],
            "no normal",
        ),
        (
            &["--sample", "omega=uniform:0.9:1.1"][..],
            "duty_torque_scale",
        ),
        (&["--backend", "gpu"][..], "--backend"),
        (&["--equivalent-torque"][..], "--equivalent-torque"),
    ] {
        let mut a: Vec<&str> = DYNAMIC.to_vec();
        a.extend_from_slice(&["--scenarios", "2", "--out", bad.to_str().unwrap()]);
        a.extend_from_slice(extra);
        let o = gearwear(&cfg, &a);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(needle), "{e}");
        assert!(!bad.exists(), "--out made for a refused run");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `wear --dynamic --blocks K` over a duty cycle runs K uniform blocks (every bin solved at
/// every block start); with --scenarios it is refused by name.
#[test]
fn uniform_blocks_over_a_duty_cycle() {
    let d = dir("uniform");
    let cfg = d.join("two.toml");
    std::fs::write(
        &cfg,
        format!(
            "{HEAD}[duty_cycle]\nmode = \"sequence\"\n\
             [[duty_cycle.bin]]\ntorque_nm = 50.0\ndriven_speed_rpm = 600.0\nshare = 0.5\n\
             [[duty_cycle.bin]]\ntorque_nm = 100.0\ndriven_speed_rpm = 600.0\nshare = 0.5\n"
        ),
    )
    .unwrap();
    let mut a: Vec<&str> = DYNAMIC[..11].to_vec();
    a.extend_from_slice(&["--blocks", "5", "--json"]);
    let o = gearwear(&cfg, &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["uniform_blocks"], 5);
    assert!(v.get("adaptive").is_none());
    for b in 0..2 {
        assert_eq!(v["bins"][b]["steps"].as_array().unwrap().len(), 6);
    }
    let out = d.join("out");
    a.extend_from_slice(&["--scenarios", "2", "--out", out.to_str().unwrap()]);
    let o = gearwear(&cfg, &a);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("--blocks"), "{e}");
    assert!(!out.exists(), "--out made for a refused run");
    std::fs::remove_dir_all(&d).ok();
}
