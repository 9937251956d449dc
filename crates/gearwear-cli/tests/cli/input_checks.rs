//! Input checks of issue 13: every command validates the whole configuration (naming the key),
//! `gearwear config` always prints a file that parses back, a stiffness file must say `a0`,
//! negative and odd command-line values get the flag and its range, `nondim --json` holds no
//! `null`, a GPU-less `--quiet` run keeps stderr clean, and the worker threads follow the
//! allocation.

use crate::ensemble_common;
use ensemble_common::*;
use gearwear::config::Config;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn fails_with(args: &[&str], env: &[(&str, &str)], needles: &[&str]) -> String {
    let r = run(args, env);
    let e = stderr(&r);
    assert!(!r.status.success(), "{args:?} should fail: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{n}` not in: {e}");
    }
    e
}

#[test]
fn every_command_checks_every_section_and_names_the_key() {
    let t = tmp();
    let bad = t.path().join("bad.toml");
    let syntax = t.path().join("syntax.toml");
    std::fs::write(&bad, "[dynamics]\nload = nan\n").unwrap();
    std::fs::write(&syntax, "[dynamics\nload = 0.04\n").unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let commands: Vec<Vec<&str>> = vec![
        vec!["config"],
        vec!["geometry"],
        vec!["devices"],
        vec!["stiffness"],
        vec!["nondim", "--backlash-um", "100"],
        vec!["simulate"],
        vec!["ensemble", "--backend", "cpu", "--out", o],
        vec!["wear"],
    ];
    for c in &commands {
        let mut a = vec!["--config", bad.to_str().unwrap()];
        a.extend(c);
        let e = fails_with(&a, &[], &["dynamics.load", "NaN"]);
        assert!(
            !e.contains("--load"),
            "a config value is named by its key: {e}"
        );
        let mut a = vec!["--config", syntax.to_str().unwrap()];
        a.extend(c);
        fails_with(&a, &[], &["syntax.toml", "line 1"]);
    }
    // A config value the ensemble would check against a flag's domain names the key too.
    std::fs::write(&bad, "[dynamics]\nbacklash = -1\n").unwrap();
    let e = fails_with(
        &["--config", bad.to_str().unwrap(), "ensemble", "--out", o],
        &[],
        &["dynamics.backlash"],
    );
    assert!(!e.contains("--backlash"), "{e}");
    for (text, key) in [
        (
            "[dynamics]\nsteps_per_period = 4\n",
            "dynamics.steps_per_period",
        ),
        (
            "[dynamics]\nperiods = 10\ntransient = 10\n",
            "dynamics.transient",
        ),
        ("[dynamics]\nharmonics = 0\n", "dynamics.harmonics"),
        ("[dynamics]\nomega = inf\n", "dynamics.omega"),
        ("[operating]\ntorque_nm = 1e300\n", "operating.torque_nm"),
    ] {
        let e = Config::from_toml_str(text).unwrap_err().to_string();
        assert!(e.contains(key), "{text}: {e}");
        assert!(e.len() < 300, "no 300-digit numbers: {e}");
    }
}

#[test]
fn config_always_prints_a_file_that_parses_back() {
    let t = tmp();
    let f = t.path().join("c.toml");
    std::fs::write(
        &f,
        "[dynamics]\nload = 0.08\nomega = 1e-3\nx0 = -1e-300\n[wear]\ncycles = 1e13\n\
         [gear.driving]\nbore_radius_mm = 20.5\n",
    )
    .unwrap();
    let r = run_ok(&["--config", f.to_str().unwrap(), "config"], &[]);
    let printed = String::from_utf8(r.stdout).unwrap();
    let back = Config::from_toml_str(&printed).expect("the printed file parses back");
    assert_eq!(back, Config::load(Some(&f)).unwrap());
    assert_eq!(back.dynamics.x0, -1e-300);
}

#[test]
fn a_stiffness_file_must_give_a0_and_the_whole_stiffness_output_is_pointed_at_its_fourier() {
    let t = tmp();
    let no_a0 = t.path().join("no_a0.json");
    std::fs::write(&no_a0, r#"{"harmonics": 1, "cos": [0.1], "sin": [0.0]}"#).unwrap();
    let whole = t.path().join("whole.json");
    let r = run_ok(&["stiffness", "--samples", "64", "--json"], &[]);
    std::fs::write(&whole, &r.stdout).unwrap();
    let out = t.path().join("o");
    for cmd in ["simulate", "ensemble"] {
        let mut a = vec![cmd, "--stiffness", no_a0.to_str().unwrap()];
        if cmd == "ensemble" {
            a.extend(["--out", out.to_str().unwrap()]);
        }
        fails_with(&a, &[], &["fourier.a0", "missing", "no_a0.json"]);
        a[2] = whole.to_str().unwrap();
        fails_with(&a, &[], &["`fourier` object", "whole.json"]);
    }
}

#[test]
fn odd_and_negative_flags_get_the_flag_and_its_range() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let k = k.to_str().unwrap();
    let o = t.path().join("o");
    let o = o.to_str().unwrap();
    for (flag, value, needles) in [
        (
            "--wear-coefficient",
            "-1e-16",
            vec!["--wear-coefficient", "-1e-16", "[0, 1e-9]"],
        ),
        ("--seed", "-1", vec!["--seed", "[0, 18446744073709551615]"]),
        ("--shard", "-1/4", vec!["--shard", "0 <= I < N"]),
        ("--periods", "-5", vec!["--periods", "1..="]),
        (
            "--steps-per-period",
            "7",
            vec!["--steps-per-period", "8..=65536"],
        ),
        ("--load", "-1e300", vec!["--load", "-1e300", "[-10, 10]"]),
        (
            "--trajectories",
            "-3",
            vec!["--trajectories", "whole number"],
        ),
    ] {
        let e = fails_with(
            &["ensemble", "--stiffness", k, "--out", o, flag, value],
            &[],
            &needles,
        );
        assert!(!e.contains("unexpected argument"), "{flag} {value}: {e}");
    }
    // Any S in range works, not only multiples of 16 (the series takes a sampling dividing S).
    for s in ["8", "100", "33"] {
        let d = t.path().join(format!("s{s}"));
        run_ok(
            &[
                "ensemble",
                "--backend",
                "cpu",
                "--stiffness",
                k,
                "--periods",
                "40",
                "--steps-per-period",
                s,
                "--quiet",
                "--out",
                d.to_str().unwrap(),
            ],
            &[],
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        let ssp = v["settings"]["series_samples_per_period"].as_u64().unwrap();
        let steps: u64 = s.parse().unwrap();
        assert!(ssp >= 1 && steps % ssp == 0, "S = {s}: sampling {ssp}");
    }
}

#[test]
fn nondim_json_has_no_null_and_huge_values_are_short() {
    let r = run_ok(&["nondim", "--backlash-um", "100", "--json"], &[]);
    let text = String::from_utf8(r.stdout).unwrap();
    assert!(!text.contains("null"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        v["nondimensional"].get("fh").is_none(),
        "f_h not computed, left out"
    );
    let r = run_ok(
        &[
            "nondim",
            "--backlash-um",
            "100",
            "--error-amplitude-um",
            "5",
            "--json",
        ],
        &[],
    );
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!((v["nondimensional"]["fh"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    let e = fails_with(
        &["nondim", "--backlash-um", "1e300"],
        &[],
        &["--backlash-um", "1e300"],
    );
    assert!(e.len() < 200, "{e}");
}

#[test]
fn a_gpu_less_quiet_run_keeps_stderr_clean() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let o = t.path().join("o");
    let mut c = bin();
    c.args([
        "ensemble",
        "--backend",
        "auto",
        "--stiffness",
        k.to_str().unwrap(),
        "--periods",
        "20",
        "--quiet",
        "--out",
        o.to_str().unwrap(),
    ]);
    c.env_remove("XDG_RUNTIME_DIR")
        .env("WGPU_BACKEND", "vulkan");
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "JOB_COMPLETION_INDEX",
        "SLURM_CPUS_PER_TASK",
    ] {
        c.env_remove(v);
    }
    let r = c.output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(stderr(&r), "", "no loader noise on stderr with --quiet");
    // No adapter at all (no Vulkan driver found): the same.
    std::fs::remove_dir_all(&o).unwrap();
    c.env("VK_ICD_FILENAMES", "/nonexistent/icd.json");
    let r = c.output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        stderr(&r),
        "",
        "no adapter: still nothing on stderr with --quiet"
    );
    let mut d = bin();
    d.arg("devices")
        .env_remove("XDG_RUNTIME_DIR")
        .env("WGPU_BACKEND", "vulkan");
    let r = d.output().unwrap();
    assert!(!stderr(&r).contains("XDG_RUNTIME_DIR"), "{}", stderr(&r));
}

#[test]
fn worker_threads_follow_the_allocation_and_the_flag() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let k = k.to_str().unwrap();
    let backends = |extra: &[&str], env: &[(&str, &str)], name: &str| -> String {
        let d = t.path().join(name);
        let mut a = vec![
            "ensemble",
            "--backend",
            "cpu",
            "--stiffness",
            k,
            "--periods",
            "20",
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ];
        a.extend(extra);
        run_ok(&a, env);
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        v["timing"]["backends"][0].as_str().unwrap().to_string()
    };
    assert!(backends(&[], &[("SLURM_CPUS_PER_TASK", "1")], "a").contains("1 thread,"));
    assert!(
        backends(&["--threads", "3"], &[("SLURM_CPUS_PER_TASK", "1")], "b").contains("3 threads")
    );
    fails_with(
        &["ensemble", "--stiffness", k, "--out", "x"],
        &[("SLURM_CPUS_PER_TASK", "two")],
        &["SLURM_CPUS_PER_TASK", "[1, 4096]"],
    );
    fails_with(
        &[
            "--threads",
            "-2",
            "ensemble",
            "--stiffness",
            k,
            "--out",
            "x",
        ],
        &[],
        &["--threads", "[1, 4096]"],
    );
}

#[test]
fn negative_values_on_the_other_commands_get_the_flag_and_its_range() {
    let t = tmp();
    let o = t.path().join("r");
    for (args, needles) in [
        (
            vec!["nondim", "--backlash-um", "100", "--damping", "-1"],
            vec!["--damping", "[0, 10]"],
        ),
        (
            vec!["nondim", "--backlash-um", "-1"],
            vec!["--backlash-um", ">= 0"],
        ),
        (
            vec!["stiffness", "--samples", "-3"],
            vec!["--samples", "whole number"],
        ),
        (
            vec!["simulate", "--harmonics", "-1"],
            vec!["--harmonics", "whole number"],
        ),
        (
            vec!["simulate", "--load", "-1e300"],
            vec!["--load", "-1e300", "[-10, 10]"],
        ),
        (
            vec!["wear", "--steps", "-2"],
            vec!["--steps", "whole number"],
        ),
        (
            vec![
                "reproduce",
                "--bifurcation-values",
                "-3",
                "--out",
                o.to_str().unwrap(),
            ],
            vec!["--bifurcation-values", "whole number"],
        ),
    ] {
        let e = fails_with(&args, &[], &needles);
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
    }
}
