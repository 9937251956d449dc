//! Hostile use of the newer surfaces from the command line (issue 24): a user's files are never
//! replaced (`wear --dynamic --scenarios --resume`, `modes --out`), a finished result is never
//! thrown away (`basins` with aperiodic attractors), a flag that would be ignored is refused,
//! a refused run leaves no trace in `--out`, an extreme input is refused before it turns into
//! `inf`, memory is bounded up front (a `/dev/zero` profile, a 1e8-value response sweep), and
//! the messages name the field, the value and the range.
//!
//! The expected values are the user's bytes (compared before and after) and the documented
//! ranges (docs/errors.md, docs/config.md).

use std::path::{Path, PathBuf};
use std::process::Output;

fn gearwear(args: &[&str]) -> Output {
    let mut c = assert_cmd::Command::cargo_bin("gearwear").unwrap();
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
    c.args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The command fails, without a panic, and its stderr holds every needle.
fn fails(args: &[&str], needles: &[&str]) -> String {
    let o = gearwear(args);
    let e = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded: {e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{e}` lacks `{n}`");
    }
    e
}

fn small_config(dir: &Path) -> PathBuf {
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, "[stiffness]\nsamples_per_period = 64\n").unwrap();
    cfg
}

/// The small scenario run into `out`.
fn scenario_args(cfg: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "--config",
        cfg.to_str().unwrap(),
        "wear",
        "--dynamic",
        "--cycles",
        "1e6",
        "--blocks",
        "3",
        "--periods",
        "20",
        "--transient",
        "10",
        "--series-periods",
        "8",
        "--steps-per-period",
        "64",
        "--backend",
        "cpu",
        "--scenarios",
        "4",
        "--seed",
        "1",
        "--sample",
        "wear_coefficient=lognormal:5e-17:0.8",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Every file under `d` with its bytes (sorted; the lock file left out).
fn snapshot(d: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    for e in walk(d) {
        let rel = e.strip_prefix(d).unwrap().to_string_lossy().into_owned();
        if rel != ".gearwear.lock" {
            v.push((rel, std::fs::read(&e).unwrap()));
        }
    }
    v.sort();
    v
}

fn walk(d: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v
}

/// Item 1: `--resume` into a directory it did not create (a user's files; a finished
/// `ensemble` output) is refused, the files named, nothing touched.
#[test]
fn resume_refuses_a_directory_it_did_not_create() {
    let t = tempfile::tempdir().unwrap();
    let cfg = small_config(t.path());
    let ud = t.path().join("ud");
    std::fs::create_dir_all(&ud).unwrap();
    std::fs::write(ud.join("summary.json"), "mine\n").unwrap();
    std::fs::write(ud.join("trajectories.csv"), "a,b\n").unwrap();
    let before = snapshot(&ud);
    fails(
        &strs(&scenario_args(&cfg, &ud, &["--resume"])),
        &["summary.json", "trajectories.csv", "--force"],
    );
    assert_eq!(snapshot(&ud), before, "the user's files changed");
    assert!(
        !ud.join(".gearwear.lock").exists(),
        "a refused run left its lock file"
    );

    let ens = t.path().join("ens");
    let o = gearwear(&[
        "--config",
        cfg.to_str().unwrap(),
        "ensemble",
        "--backend",
        "cpu",
        "--sweep",
        "load=0.02:0.1:2",
        "--periods",
        "20",
        "--steps-per-period",
        "32",
        "--quiet",
        "--out",
        ens.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&ens);
    fails(
        &strs(&scenario_args(&cfg, &ens, &["--resume"])),
        &["summary.json", "did not create"],
    );
    assert_eq!(snapshot(&ens), before, "the ensemble output changed");
}

/// Issue 25's rule, items 20 and 22: a finished scenario run is replaced by a rerun into its
/// own --out (no --force, the same bytes); its own files are never listed as foreign; an
/// unfinished one is refused with "pass --resume ... (N of M blocks done)"; a foreign file
/// beside them is the only one listed, and left alone by --force.
#[test]
fn a_rerun_replaces_its_own_finished_output_and_points_to_resume() {
    let t = tempfile::tempdir().unwrap();
    let cfg = small_config(t.path());
    let out = t.path().join("run");
    let args = scenario_args(&cfg, &out, &[]);
    let o = gearwear(&strs(&args));
    assert!(o.status.success(), "{}", stderr(&o));
    let first = snapshot(&out);
    let o = gearwear(&strs(&args));
    assert!(o.status.success(), "rerun refused: {}", stderr(&o));
    assert_eq!(snapshot(&out), first, "a rerun changed the result");

    // Unfinished: the checkpoint counts 2 of the 4 blocks.
    let ck = out.join("checkpoint.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&ck).unwrap()).unwrap();
    v["blocks_done"] = 2.into();
    std::fs::write(&ck, serde_json::to_vec(&v).unwrap()).unwrap();
    std::fs::remove_file(out.join("summary.json")).unwrap();
    let e = fails(
        &strs(&args),
        &[
            "pass --resume to continue it",
            "2 of 4 blocks done",
            "--force",
        ],
    );
    assert!(!e.contains("did not create"), "{e}");

    // A foreign file: it alone is listed; --force replaces the run and leaves it.
    std::fs::write(out.join("notes.txt"), "mine\n").unwrap();
    let e = fails(&strs(&args), &["notes.txt", "did not create"]);
    assert!(
        !e.contains("checkpoint.json") && !e.contains("b00000"),
        "{e}"
    );
    let mut forced = args.clone();
    forced.push("--force".into());
    let o = gearwear(&strs(&forced));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine\n"
    );
    assert_eq!(
        std::fs::read(out.join("trajectories.csv")).unwrap(),
        first
            .iter()
            .find(|(n, _)| n == "trajectories.csv")
            .unwrap()
            .1
    );
}

/// Item 23: a run refused for its flags or its environment (a one-task array) leaves no
/// `--out` behind, not even the lock file; item 24: its hint names the wear job script.
#[test]
fn a_refused_scenario_run_leaves_no_trace() {
    let t = tempfile::tempdir().unwrap();
    let cfg = small_config(t.path());
    let out = t.path().join("never");
    let o = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(scenario_args(&cfg, &out, &[]))
        .env("SLURM_ARRAY_TASK_ID", "3")
        .env("SLURM_ARRAY_TASK_COUNT", "1")
        .env("SLURM_ARRAY_TASK_MIN", "3")
        .env("SLURM_ARRAY_TASK_MAX", "3")
        .env_remove("GEARWEAR_SHARD_COUNT")
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("one-task array") && e.contains("wear-scenarios.sh"),
        "{e}"
    );
    assert!(!e.contains("slurm-ensemble.sh"), "{e}");
    assert!(!out.exists(), "a refused run created {}", out.display());
    // Item 9: a flag the draws would override.
    fails(
        &strs(&scenario_args(
            &cfg,
            &out,
            &["--sample", "omega=uniform:0.9:1.1", "--omega", "1.0"],
        )),
        &["--omega", "--sample omega"],
    );
    assert!(!out.exists(), "a refused run created {}", out.display());
}

/// Item 2: `modes --out` refuses a directory with a user's files (and one reached through a
/// symlink), names a path that is a file, and with --force replaces only its own files.
#[test]
fn modes_out_never_overwrites_a_users_files() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path().join("m");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("modes.json"), "mine\n").unwrap();
    std::fs::write(d.join("campbell.svg"), "<svg/>\n").unwrap();
    std::fs::write(d.join("notes.txt"), "mine too\n").unwrap();
    let before = snapshot(&d);
    fails(
        &["modes", "--out", d.to_str().unwrap()],
        &["modes.json", "--force"],
    );
    assert_eq!(snapshot(&d), before);
    assert!(
        !d.join(".gearwear.lock").exists(),
        "a refused run left its lock file"
    );
    #[cfg(unix)]
    {
        let link = t.path().join("link");
        std::os::unix::fs::symlink(&d, &link).unwrap();
        fails(&["modes", "--out", link.to_str().unwrap()], &["modes.json"]);
        assert_eq!(snapshot(&d), before);
    }
    let file = t.path().join("file");
    std::fs::write(&file, "x").unwrap();
    fails(
        &["modes", "--out", file.to_str().unwrap()],
        &["--out", "this path is a file"],
    );
    let o = gearwear(&["modes", "--out", d.to_str().unwrap(), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "mine too\n"
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("modes.json")).unwrap()).unwrap();
    assert!(m.is_object());
}

/// Item 3: a basin map with aperiodic attractors is written (and printed) without `null`: an
/// aperiodic attractor has no `period` key, a periodic one has its period.
#[test]
fn basins_with_aperiodic_attractors_are_written() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("small");
    let args = [
        "basins",
        "--x0",
        "-1:1:8",
        "--v0",
        "-1:1:8",
        "--periods",
        "40",
        "--transient",
        "20",
        "--points",
        "12",
        "--backend",
        "cpu",
    ];
    let mut with_out = args.to_vec();
    with_out.extend(["--out", out.to_str().unwrap()]);
    let o = gearwear(&with_out);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("basins.json")).unwrap();
    assert!(!text.contains("null"), "basins.json holds a null");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let atts = v["attractors"].as_array().unwrap();
    assert!(
        atts.iter().any(|a| a.get("period").is_none()),
        "this case has an aperiodic attractor (the issue's reproduction): {atts:?}"
    );
    for a in atts {
        assert_eq!(a["class"] == "periodic", a.get("period").is_some(), "{a}");
    }
    let mut json = args.to_vec();
    json.push("--json");
    let o = gearwear(&json);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("null"));
}

/// Items 7, 8, 13, 15, 19: flags that would be ignored are refused, a response sweep beyond
/// its cap is refused at once, and the messages say what the user passed.
#[test]
fn ignored_flags_and_oversized_sweeps_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("e");
    let o = out.to_str().unwrap();
    fails(
        &[
            "ensemble",
            "--sweep",
            "torque_nm=10:100:3",
            "--load",
            "0.05",
            "--out",
            o,
        ],
        &["--load", "0.05", "torque_nm"],
    );
    assert!(!out.join("summary.json").exists());
    fails(
        &[
            "ensemble",
            "--model",
            "mdof",
            "--sweep",
            "tip_relief_um=0:10:2",
            "--out",
            o,
        ],
        &["tip_relief_um", "--model mdof"],
    );
    fails(
        &[
            "response",
            "--sweep",
            "load=0.03:0.05:3",
            "--loads",
            "0.04,0.08",
        ],
        &["--load", "--sweep load"],
    );
    // `--load` is the flag's name, as in every other command; the old `--loads` still parses.
    fails(
        &["response", "--sweep", "load=0.03:0.05:3", "--load", "0.04"],
        &["--load", "--sweep load"],
    );
    let t0 = std::time::Instant::now();
    fails(
        &["response", "--sweep", "omega=0.5:1.5:100000000"],
        &["--sweep N", "100000000", "10000"],
    );
    // Refused before anything is allocated or integrated (a generous bound for a loaded VM:
    // the refusal itself takes milliseconds; the run it replaces took minutes and 1.6 GB).
    assert!(t0.elapsed().as_secs_f64() < 20.0);
    let e = fails(
        &["response", "--periods", "20"],
        &["--periods", "20", "default"],
    );
    assert!(e.contains("--transient"), "{e}");
}

/// Items 10, 17: a backlash so small that F_m would be infinite is refused in the config;
/// `contact --torque-nm` names its flag and the range of its help text.
#[test]
fn extreme_values_are_refused_with_field_and_range() {
    let t = tempfile::tempdir().unwrap();
    let cfg = t.path().join("b.toml");
    std::fs::write(&cfg, "[operating]\nbacklash_um = 1e-310\n").unwrap();
    let e = fails(
        &["--config", cfg.to_str().unwrap(), "nondim"],
        &["operating.backlash_um", "[0.001, 10000] um"],
    );
    assert!(!e.contains("inf"), "{e}");
    fails(
        &["contact", "--torque-nm", "1e9"],
        &["--torque-nm", "1000000000", "10000000]"],
    );
    let o = gearwear(&["contact", "--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("[1e-6, 1e7]"));
}

/// Items 12, 18, 21: a measured-profile path that is empty, missing, a device (`/dev/zero`)
/// or a file of the wrong shape is refused at once, naming the configuration key, never
/// quoting the file's content.
#[test]
fn profile_paths_are_bounded_and_named() {
    let t = tempfile::tempdir().unwrap();
    let key = "gear.driving.modification.measured_profile_csv";
    let with = |path: &str| -> PathBuf {
        let cfg = t.path().join(format!("c{}.toml", path.len()));
        std::fs::write(
            &cfg,
            format!("[gear.driving.modification]\nmeasured_profile_csv = \"{path}\"\n"),
        )
        .unwrap();
        cfg
    };
    let t0 = std::time::Instant::now();
    fails(
        &["--config", with("/dev/zero").to_str().unwrap(), "contact"],
        &[key, "/dev/zero", "not a regular file"],
    );
    assert!(t0.elapsed().as_secs_f64() < 20.0);
    fails(&["--config", with("").to_str().unwrap(), "contact"], &[key]);
    fails(
        &[
            "--config",
            with("/no/such.csv").to_str().unwrap(),
            "contact",
        ],
        &[key, "/no/such.csv"],
    );
    let secret = t.path().join("secret.txt");
    std::fs::write(&secret, "root:$6$SECRETHASH:19000:0:99999:7:::\n").unwrap();
    let e = fails(
        &[
            "--config",
            with(secret.to_str().unwrap()).to_str().unwrap(),
            "contact",
        ],
        &["secret.txt", "deviation_um"],
    );
    assert!(
        !e.contains("SECRETHASH"),
        "the message quotes the file: {e}"
    );
}

/// Item 4 from the command line: a block file of a run with another --seed swapped into a
/// finished run is refused by `--resume` and by `merge`, the file named; an edited
/// `checkpoint.json` likewise; the untampered run resumes (nothing to do) and merges.
#[test]
fn tampered_scenario_files_are_refused_from_the_command_line() {
    let t = tempfile::tempdir().unwrap();
    let cfg = small_config(t.path());
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let run = |out: &Path, seed: &str, extra: &[&str]| {
        let mut v = scenario_args(&cfg, out, extra);
        let i = v.iter().position(|s| s == "--seed").unwrap();
        v[i + 1] = seed.into();
        v
    };
    for (d, seed) in [(&a, "1"), (&b, "2")] {
        let o = gearwear(&strs(&run(d, seed, &[])));
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merged = t.path().join("merged");
    let merge = |dir: &Path| -> Vec<String> {
        vec![
            "merge".into(),
            dir.display().to_string(),
            "--out".into(),
            merged.display().to_string(),
        ]
    };
    let o = gearwear(&strs(&run(&a, "1", &["--resume"])));
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::copy(b.join("blocks/b00001.json"), a.join("blocks/b00001.json")).unwrap();
    fails(
        &strs(&run(&a, "1", &["--resume"])),
        &["b00001.json", "SHA-256"],
    );
    fails(&strs(&merge(&a)), &["b00001.json", "SHA-256"]);
    assert!(!merged.join("summary.json").exists());
    // The checkpoint edited (one depth doubled), its blocks intact.
    let c = t.path().join("c");
    let o = gearwear(&strs(&run(&c, "1", &[])));
    assert!(o.status.success(), "{}", stderr(&o));
    let ck = c.join("checkpoint.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&ck).unwrap()).unwrap();
    let x = &mut v["states"][0]["driving_depth_m"][5];
    *x = (2.0 * x.as_f64().unwrap() + 1e-9).into();
    std::fs::write(&ck, serde_json::to_vec(&v).unwrap()).unwrap();
    fails(&strs(&merge(&c)), &["checkpoint.json", "SHA-256 seal"]);
    fails(
        &strs(&run(&c, "1", &["--resume"])),
        &["checkpoint.json", "SHA-256 seal"],
    );
}
