//! `gearwear wear --dynamic` as a user runs it: the JSON keys the issue lists, the files of
//! `--out`, the convergence report, and bad input (the library's tests are in
//! the core crate's `tests/suite/dynamic_wear.rs`).

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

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

    // The files hold the library's values: `gearwear::wear::dynamic::run` called here with the
    // inputs SHORT stands for (the configured defaults, 1e6 cycles in 4 blocks, 200 periods of
    // which 100 transient, exact contact every 10 blocks, 240 series periods) gives the
    // blocks and profiles of `dynamic_wear.json` value for value, and `blocks.csv` the same
    // numbers for each of the three sources.
    use gearwear::wear::dynamic::{self, DynamicWearSpec};
    let c = gearwear::config::Config::default();
    let d = &c.dynamics;
    let spec = DynamicWearSpec {
        cycles: 1e6,
        blocks: 4,
        exact_every: 10,
        params: d.params(),
        psi_rad: d.psi_rad,
        settings: gearwear::dynamics::IntegrationSettings {
            steps_per_period: d.steps_per_period,
            periods: 200,
            transient: 100,
            ..gearwear::dynamics::IntegrationSettings::default()
        },
        series_periods: 240,
        check_convergence: false,
        // `--blocks` given: the uniform loop, not the adaptive one
        adaptive: None,
    };
    let lib = dynamic::run(&c, &spec, &gearwear::backend::CpuBackend::new()).unwrap();
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("dynamic_wear.json")).unwrap())
            .unwrap();
    let want = serde_json::to_value(&lib).unwrap();
    for key in [
        "blocks",
        "quasi_static_blocks",
        "static_contact_blocks",
        "profiles",
        "wear_coefficient_m2_per_n",
    ] {
        assert_eq!(
            file[key], want[key],
            "{key}: the file differs from the library"
        );
    }
    let mut rows = csv::Reader::from_reader(blocks.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let sources = [
        ("dynamic", &lib.blocks),
        ("quasi-static", &lib.quasi_static_blocks),
        ("static-contact", &lib.static_contact_blocks),
    ];
    let records: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    for (src, want) in sources {
        let got: Vec<&csv::StringRecord> = records.iter().filter(|r| &r[0] == src).collect();
        assert_eq!(got.len(), want.len(), "{src}");
        for (r, b) in got.iter().zip(want.iter()) {
            for (name, v) in [
                ("cycles", b.cycles),
                ("ste_peak_to_peak_um", b.ste_peak_to_peak_um),
                ("stiffness_reduction_percent", b.stiffness_reduction_percent),
                ("dynamic_factor", b.dynamic_factor),
                ("contact_loss_fraction", b.contact_loss_fraction),
                ("back_contact_fraction", b.back_contact_fraction),
                ("max_wear_depth_um", b.max_wear_depth_um),
            ] {
                let x: f64 = r[col(name)].parse().unwrap();
                assert!(
                    (x - v).abs() <= 1e-12 * v.abs(),
                    "{src} {name}: csv {x} vs library {v}"
                );
            }
        }
    }
    // And one physical reading of them: the largest wear depth a block reports is the largest
    // depth of the worn profiles it ends with (the last block against the final profiles).
    let deepest = |p: &Value| {
        ["driving", "driven"]
            .iter()
            .flat_map(|g| p[g]["depth_um"].as_array().unwrap().iter())
            .map(|v| v.as_f64().unwrap())
            .fold(0.0f64, f64::max)
    };
    let last = lib.blocks.last().unwrap().max_wear_depth_um;
    let prof = deepest(&want["profiles"]["dynamic"]);
    assert!((last - prof).abs() <= 1e-9 * prof, "{last} vs {prof} um");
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
    fails_with(&with(&["--wear-tol", "0"]), "--wear-tol");
    fails_with(&with(&["--wear-tol", "1"]), "(0, 1)");
    fails_with(&with(&["--wear-tol", "-0.1"]), "--wear-tol");
    fails_with(&with(&["--regime-resolution", "0"]), "--regime-resolution");
    fails_with(&with(&["--wear-tol", "0.01", "--blocks", "4"]), "--blocks");
}

/// Without --blocks the block length is adaptive: the JSON carries the controller's figures
/// and the located transitions, and the text ends with the verdict.
#[test]
fn adaptive_by_default() {
    let args = [
        "wear",
        "--dynamic",
        "--cycles",
        "1e6",
        "--periods",
        "200",
        "--transient=100",
        "--wear-tol",
        "0.05",
    ];
    let out = gearwear().args(args).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a = &v["adaptive"];
    assert_eq!(a["wear_tol"], 0.05);
    let n = a["stats"]["accepted"].as_u64().unwrap() as usize;
    assert!(n >= 2);
    assert_eq!(v["blocks"].as_array().unwrap().len(), n + 1);
    assert!(a["transitions"].is_array() && a["verdict"].is_string());
    let last = v["blocks"].as_array().unwrap().last().unwrap()["cycles"].as_f64();
    assert_eq!(last, Some(1e6));
    let text = gearwear().args(args).output().unwrap();
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(t.contains("adaptive blocks: --wear-tol 0.05"), "{t}");
    assert!(t.contains("local error per block within"), "{t}");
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

/// The flags of a small scenario run into `out` (`cfg`: the config file).
fn scenario_args(cfg: &Path, out: &Path, scenarios: u32, blocks: u32, seed: u32) -> Vec<String> {
    let (scenarios, blocks, seed) = (scenarios.to_string(), blocks.to_string(), seed.to_string());
    [
        "--config",
        cfg.to_str().unwrap(),
        "wear",
        "--dynamic",
        "--cycles",
        "1e7",
        "--blocks",
        &blocks,
        "--periods",
        "300",
        "--transient",
        "200",
        "--steps-per-period",
        "64",
        "--scenarios",
        &scenarios,
        "--sample",
        "wear_coefficient=lognormal:5e-17:0.8",
        "--sample",
        "omega=uniform:0.9:1.1",
        "--seed",
        &seed,
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn small_config(dir: &Path) -> PathBuf {
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, "[stiffness]\nsamples_per_period = 64\n").unwrap();
    cfg
}

/// Run gearwear without the job-array variables of the environment (plus `env`), expecting
/// success; its stdout and stderr.
fn ok(args: &[String], env: &[(&str, &str)]) -> (String, String) {
    let mut c = gearwear();
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "JOB_COMPLETION_INDEX",
        "GEARWEAR_SHARD_COUNT",
    ] {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    let o = c.args(args).output().unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(o.status.success(), "{args:?}: {err}");
    (out, err)
}

fn merge_args(dirs: &[&Path], out: &Path) -> Vec<String> {
    let mut a = vec!["merge".to_string()];
    a.extend(dirs.iter().map(|d| d.to_str().unwrap().to_string()));
    a.extend(["--out".to_string(), out.to_str().unwrap().to_string()]);
    a
}

/// The three result files and the block files of both directories are equal, byte for byte.
fn same_files(a: &Path, b: &Path) {
    let list = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d.join("blocks"))
            .unwrap()
            .map(|e| format!("blocks/{}", e.unwrap().file_name().to_string_lossy()))
            .collect();
        v.sort();
        v.extend(["checkpoint.json", "trajectories.csv", "summary.json"].map(String::from));
        v
    };
    assert_eq!(list(a), list(b));
    for f in list(a) {
        let read = |d: &Path| std::fs::read(d.join(&f)).unwrap();
        assert!(
            read(a) == read(b),
            "{f} differs: {} {}",
            a.display(),
            b.display()
        );
    }
}

/// `wear --dynamic --scenarios 7 --shard I/3` (one shard from SLURM's array variables) and
/// `gearwear merge` give the unsharded run's three files byte for byte; a missing shard and a
/// shard of another seed are refused.
#[test]
fn scenario_shards_merge_to_the_unsharded_files() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path());
    let d = |n: &str| dir.path().join(n);
    ok(&scenario_args(&cfg, &d("whole"), 7, 3, 5), &[]);
    let mut a0 = scenario_args(&cfg, &d("s0"), 7, 3, 5);
    a0.extend(["--shard".into(), "0/3".into()]);
    let (text, _) = ok(&a0, &[]);
    assert!(text.contains("shard 0/3: scenarios 0..2"), "{text}");
    let (_, err) = ok(
        &scenario_args(&cfg, &d("s1"), 7, 3, 5),
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert!(err.contains("shard 1/3"), "{err}");
    let mut a2 = scenario_args(&cfg, &d("s2"), 7, 3, 5);
    a2.extend(["--shard".into(), "2/3".into()]);
    ok(&a2, &[]);
    let (text, _) = ok(
        &merge_args(&[&d("s2"), &d("s1"), &d("s0")], &d("merged")),
        &[],
    );
    assert!(text.contains("merged from 3 shards"), "{text}");
    same_files(&d("whole"), &d("merged"));
    let m = |dirs: &[&Path], needle: &str| {
        let a = merge_args(dirs, &d("refused"));
        fails_with(&a.iter().map(String::as_str).collect::<Vec<_>>(), needle);
    };
    m(&[&d("s0"), &d("s2")], "missing shard 1/3");
    let mut other = scenario_args(&cfg, &d("seed6"), 7, 3, 6);
    other.extend(["--shard".into(), "1/3".into()]);
    ok(&other, &[]);
    m(
        &[&d("s0"), &d("seed6"), &d("s2")],
        "the seeds (--seed) differ",
    );
    // More shards than scenarios: refused, naming --shard.
    let mut few = scenario_args(&cfg, &d("few"), 2, 3, 5);
    few.extend(["--shard".into(), "0/3".into()]);
    fails_with(
        &few.iter().map(String::as_str).collect::<Vec<_>>(),
        "--shard",
    );
}

/// A shard killed with SIGKILL after a finished block is refused by a merge as unfinished,
/// resumes with `--resume --shard`, and then merges into the unsharded run's files.
#[test]
fn a_killed_shard_resumes_and_merges() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path());
    let d = |n: &str| dir.path().join(n);
    ok(&scenario_args(&cfg, &d("whole"), 24, 40, 3), &[]);
    let sharded = |out: &Path, i: u32| {
        let mut a = scenario_args(&cfg, out, 24, 40, 3);
        a.extend(["--shard".into(), format!("{i}/2")]);
        a
    };
    ok(&sharded(&d("s1"), 1), &[]);
    let killed = d("s0");
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("gearwear"))
        .args(sharded(&killed, 0))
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
        "the shard finished before the kill: make it longer"
    );
    let a = merge_args(&[&killed, &d("s1")], &d("merged"));
    fails_with(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "is unfinished",
    );
    let mut resume = sharded(&killed, 0);
    resume.push("--resume".into());
    let (text, _) = ok(&resume, &[]);
    assert!(text.contains("resumed after block"), "{text}");
    ok(&a, &[]);
    same_files(&d("whole"), &d("merged"));
}

/// The flags of a small adaptive scenario run (no --blocks: adaptive is the default) into
/// `out`.
fn adaptive_args(cfg: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "--config",
        cfg.to_str().unwrap(),
        "wear",
        "--dynamic",
        "--cycles",
        "3e5",
        "--load",
        "0.04",
        "--periods",
        "120",
        "--transient",
        "80",
        "--steps-per-period",
        "64",
        "--series-periods",
        "20",
        "--wear-tol",
        "0.05",
        "--scenarios",
        "5",
        "--sample",
        "wear_coefficient=lognormal:5e-17:0.5",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

/// Every file of an adaptive scenario directory but summary.json (which counts the resumed
/// rounds), and summary.json's grid statistics and per-scenario results.
fn same_adaptive_files(a: &Path, b: &Path) {
    let list = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d.join("blocks"))
            .unwrap()
            .map(|e| format!("blocks/{}", e.unwrap().file_name().to_string_lossy()))
            .collect();
        v.sort();
        v.extend(["checkpoint.json", "trajectories.csv", "transitions.csv"].map(String::from));
        v
    };
    assert_eq!(list(a), list(b));
    for f in list(a) {
        let read = |d: &Path| std::fs::read(d.join(&f)).unwrap();
        assert!(
            read(a) == read(b),
            "{f} differs: {} {}",
            a.display(),
            b.display()
        );
    }
    let s = |d: &Path| -> Value {
        serde_json::from_slice(&std::fs::read(d.join("summary.json")).unwrap()).unwrap()
    };
    let (x, y) = (s(a), s(b));
    assert_eq!(x["blocks"], y["blocks"]);
    assert_eq!(x["scenarios"], y["scenarios"]);
}

/// The kill schedule of the adaptive scenario run: rounds finished after which it is killed
/// (rising by 2 to 5 rounds a kill, four kills) and a delay of 0-0.5 ms before the SIGKILL
/// (some kills land mid-write). Seeded by `GEARWEAR_KILL_SEED` (default 26), printed on failure.
fn round_kill_schedule(seed: u64) -> Vec<(u64, std::time::Duration)> {
    let mut target = 0;
    (0..4u64)
        .map(|k| {
            let [a, b] = gearwear::ensemble::rng::Stream::new(seed, k, 1).uniform_pair(0);
            target += 2 + ((a * 4.0) as u64).min(3);
            (target, std::time::Duration::from_micros((b * 500.0) as u64))
        })
        .collect()
}

fn rounds_done(dir: &Path) -> u64 {
    std::fs::read(dir.join("checkpoint.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .and_then(|v| v["rounds_done"].as_u64())
        .unwrap_or(0)
}

/// An adaptive scenario run (the default without --blocks) killed with SIGKILL at seeded
/// round counts and resumed each time ends with the uninterrupted run's files byte for byte;
/// without --resume the directory is refused.
#[test]
fn adaptive_scenarios_resume_after_seeded_sigkills() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path());
    let d = |n: &str| dir.path().join(n);
    let (text, _) = ok(&adaptive_args(&cfg, &d("whole"), &[]), &[]);
    assert!(text.contains("adaptive blocks: --wear-tol 0.05"), "{text}");
    assert!(text.contains("located transitions:"), "{text}");
    let total = rounds_done(&d("whole"));
    let seed = std::env::var("GEARWEAR_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(26);
    let schedule = round_kill_schedule(seed);
    assert!(
        schedule.last().unwrap().0 + 5 < total,
        "the run has {total} rounds: too few for the schedule {schedule:?}"
    );
    let killed = d("killed");
    let mut progress = Vec::new();
    for (k, &(target, delay)) in schedule.iter().enumerate() {
        let extra: &[&str] = if k == 0 { &[] } else { &["--resume"] };
        let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("gearwear"))
            .args(adaptive_args(&cfg, &killed, extra))
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .stdout(std::process::Stdio::null())
            .stderr(std::fs::File::create(d("stderr.txt")).unwrap())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while child.try_wait().unwrap().is_none()
            && rounds_done(&killed) < target
            && t0.elapsed().as_secs() < 120
        {
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
        std::thread::sleep(delay);
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();
        progress.push(rounds_done(&killed));
        assert!(
            progress[k] >= target && !killed.join("trajectories.csv").exists(),
            "kill seed {seed} (GEARWEAR_KILL_SEED), schedule {schedule:?}, rounds after each \
             kill {progress:?} of {total}; stderr: {}",
            std::fs::read_to_string(d("stderr.txt")).unwrap_or_default()
        );
    }
    let plain = adaptive_args(&cfg, &killed, &[]);
    fails_with(
        &plain.iter().map(String::as_str).collect::<Vec<_>>(),
        "--resume",
    );
    let (text, _) = ok(&adaptive_args(&cfg, &killed, &["--resume"]), &[]);
    assert!(text.contains("resumed after round"), "{text}");
    same_adaptive_files(&d("whole"), &killed);
    // Shards 0/2 and 1/2 merged: the unsharded files byte for byte (summary.json too).
    ok(&adaptive_args(&cfg, &d("s0"), &["--shard", "0/2"]), &[]);
    ok(&adaptive_args(&cfg, &d("s1"), &["--shard", "1/2"]), &[]);
    let (text, _) = ok(&merge_args(&[&d("s1"), &d("s0")], &d("merged")), &[]);
    assert!(text.contains("merged from 2 shards"), "{text}");
    same_adaptive_files(&d("whole"), &d("merged"));
    assert_eq!(
        std::fs::read(d("whole").join("summary.json")).unwrap(),
        std::fs::read(d("merged").join("summary.json")).unwrap()
    );
    // Bad controller settings are refused naming the flag; --blocks with --wear-tol too.
    let bad = |extra: &[&str], needle: &str| {
        let mut a = adaptive_args(&cfg, &d("bad"), &[]);
        let i = a.iter().position(|s| s == "--wear-tol").unwrap();
        a.drain(i..i + 2);
        a.extend(extra.iter().map(|s| s.to_string()));
        fails_with(&a.iter().map(String::as_str).collect::<Vec<_>>(), needle);
        assert!(!d("bad").join("checkpoint.json").exists());
    };
    bad(&["--wear-tol", "0"], "--wear-tol");
    bad(&["--wear-tol", "1.5"], "(0, 1)");
    bad(&["--regime-resolution", "0"], "--regime-resolution");
    bad(&["--wear-tol", "0.01", "--blocks", "4"], "--blocks");
}

/// `--sample` of the lubrication and the speed as a user gives it: with the lambda law a run
/// writes the drawn inputs as columns of `trajectories.csv`; without it, with omega, or in
/// `gearwear ensemble` the input is refused by name, without a panic.
#[test]
fn lubricated_scenario_samples_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let lub = dir.path().join("lub.toml");
    std::fs::write(
        &lub,
        "[stiffness]\nsamples_per_period = 64\n[wear]\nlaw = \"lambda\"\n\
         [lubricant]\noil = \"mineral-vg220\"\noil_temperature_c = 60.0\n",
    )
    .unwrap();
    let out = dir.path().join("run");
    let mut args = scenario_args(&lub, &out, 2, 1, 3);
    let at = args
        .iter()
        .position(|a| a == "omega=uniform:0.9:1.1")
        .unwrap();
    args[at] = "driven_speed_rpm=uniform:500:700".into();
    args.splice(
        at + 1..at + 1,
        [
            "--sample",
            "oil_temperature_c=uniform:50:90",
            "--sample",
            "viscosity_grade=choice:150:220",
        ]
        .map(String::from),
    );
    ok(&args, &[]);
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",oil_temperature_c,viscosity_grade,driven_speed_rpm"),
        "{csv}"
    );
    let plain = small_config(dir.path());
    let mut a = scenario_args(&plain, &dir.path().join("p"), 2, 1, 3);
    a.extend(["--sample", "oil_temperature_c=uniform:50:90"].map(String::from));
    let o = gearwear().args(&a).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("oil_temperature_c"),
        "{err}"
    );
    assert!(
        err.contains("law = \"lambda\"") && !err.contains("panicked"),
        "{err}"
    );
    let mut a = scenario_args(&lub, &dir.path().join("q"), 2, 1, 3);
    a.extend(["--sample", "driven_speed_rpm=uniform:500:700"].map(String::from));
    let o = gearwear().args(&a).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("not together with omega"),
        "{err}"
    );
    // A draw below the oil's pour point (-9 degC) names its scenario; nothing is created.
    let cold = dir.path().join("cold");
    let mut a = scenario_args(&lub, &cold, 2, 1, 3);
    a.extend(["--sample", "oil_temperature_c=uniform:-50:-40"].map(String::from));
    let o = gearwear().args(&a).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("oil_temperature_c (scenario 0)")
            && err.contains("pour point"),
        "{err}"
    );
    assert!(!cold.exists());
    let e = dir.path().join("e");
    fails_with(
        &[
            "ensemble",
            "--sample",
            "oil_temperature_c=uniform:40:80",
            "--trajectories",
            "4",
            "--out",
            e.to_str().unwrap(),
        ],
        "oil_temperature_c",
    );
}
