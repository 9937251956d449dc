//! Sharding: N shards run as separate processes (flag, SLURM and Kubernetes detection), merged,
//! equal the single-machine run byte for byte on the CPU path; merge refuses what does not fit.

use crate::ensemble_common;
use ensemble_common::*;

fn common(k: &str) -> Vec<String> {
    [
        "ensemble",
        "--backend",
        "cpu",
        "--stiffness",
        k,
        "--sweep",
        "load=0.02:0.1:12",
        "--sweep",
        "omega=0.8:1.2:10",
        "--periods",
        "60",
        "--steps-per-period",
        "32",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn with(base: &[String], more: &[&str]) -> Vec<String> {
    let mut v = base.to_vec();
    v.extend(more.iter().map(|s| s.to_string()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

#[test]
fn three_shards_as_processes_merge_to_the_single_run() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let base = common(k.to_str().unwrap());
    let d = |n: &str| t.path().join(n).to_str().unwrap().to_string();
    run_ok(
        &strs(&with(&base, &["--out", &d("whole"), "--batch-size", "32"])),
        &[],
    );

    // Three shards at once, each picked a different way, each with its own batch size.
    let s0 = with(
        &base,
        &["--out", &d("s0"), "--shard", "0/3", "--batch-size", "7"],
    );
    let s1 = with(&base, &["--out", &d("s1"), "--batch-size", "11"]);
    let s2 = with(
        &base,
        &["--out", &d("s2"), "--shard-count", "3", "--batch-size", "5"],
    );
    let spawn = |args: &[String], env: &[(&str, &str)]| {
        let mut c = bin();
        c.args(args);
        for k in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
        ] {
            c.env_remove(k);
        }
        for (k, v) in env {
            c.env(k, v);
        }
        c.stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let children = vec![
        spawn(&s0, &[]),
        spawn(
            &s1,
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        ),
        spawn(&s2, &[("JOB_COMPLETION_INDEX", "2")]),
    ];
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for (i, s) in ["s0", "s1", "s2"].iter().enumerate() {
        let m = std::fs::read_to_string(t.path().join(s).join("manifest.json")).unwrap();
        assert!(m.contains(&format!("\"index\": {i}")), "{s} is shard {i}");
    }
    // Shards given in any order.
    run_ok(
        &["merge", &d("s2"), &d("s0"), &d("s1"), "--out", &d("merged")],
        &[],
    );
    assert_same_result(&t.path().join("whole"), &t.path().join("merged"));
    let csv = std::fs::read_to_string(t.path().join("merged/trajectories.csv")).unwrap();
    assert_eq!(csv.lines().count(), 121);
    assert!(t.path().join("merged/regime_map.svg").is_file());
    assert_no_non_finite(&t.path().join("merged"));

    // Refusals, each naming the problem.
    let err = |args: &[&str]| {
        let o = run(args, &[]);
        assert!(
            !o.status.success(),
            "gearwear {} should fail",
            args.join(" ")
        );
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = err(&["merge", &d("s0"), &d("s1"), "--out", &d("m2")]);
    assert!(e.contains("missing shard 2/3"), "{e}");
    let e = err(&[
        "merge",
        &d("s0"),
        &d("s1"),
        &d("s1"),
        &d("s2"),
        "--out",
        &d("m3"),
    ]);
    assert!(e.contains("shard 1/3 given twice"), "{e}");
    run_ok(
        &strs(&with(
            &base,
            &[
                "--out",
                &d("other"),
                "--shard",
                "1/3",
                "--seed",
                "5",
                "--transient",
                "20",
            ],
        )),
        &[],
    );
    let e = err(&["merge", &d("s0"), &d("other"), &d("s2"), "--out", &d("m4")]);
    assert!(e.contains("shards of different runs"), "{e}");
    run_ok(
        &strs(&with(&base, &["--out", &d("half"), "--shard", "0/2"])),
        &[],
    );
    let e = err(&["merge", &d("s0"), &d("half"), "--out", &d("m5")]);
    assert!(e.contains("shard counts differ"), "{e}");
    let e = err(&["merge", &d("merged"), "--out", &d("m6")]);
    assert!(e.contains("merged result"), "{e}");
    let e = err(&["merge", &d("s0"), &d("s1"), &d("s2"), "--out", &d("merged")]);
    assert!(e.contains("--force"), "{e}");
}

/// Monte Carlo over wear with the gear physics (a coarse, fast stiffness config): four shards
/// merged equal the single run, wear-cycle bins and the non-periodic probability plot included.
#[test]
fn monte_carlo_wear_shards_merge_to_the_single_run() {
    let t = tmp();
    let cfg = t.path().join("fast.toml");
    std::fs::write(
        &cfg,
        "[wear]\nsteps = 8\n[stiffness]\nsamples_per_period = 64\n",
    )
    .unwrap();
    let d = |n: &str| t.path().join(n).to_str().unwrap().to_string();
    let base: Vec<String> = [
        "--config",
        cfg.to_str().unwrap(),
        "ensemble",
        "--backend",
        "cpu",
        "--sample",
        "wear_cycles=uniform:0:1e7",
        "--sample",
        "load=normal:0.06:0.015",
        "--trajectories",
        "160",
        "--seed",
        "2026",
        "--periods",
        "60",
        "--steps-per-period",
        "32",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    run_ok(&strs(&with(&base, &["--out", &d("whole")])), &[]);
    let mut dirs = Vec::new();
    for i in 0..4 {
        let shard = format!("{i}/4");
        run_ok(
            &strs(&with(
                &base,
                &[
                    "--out",
                    &d(&format!("s{i}")),
                    "--shard",
                    &shard,
                    "--batch-size",
                    "9",
                ],
            )),
            &[],
        );
        dirs.push(d(&format!("s{i}")));
    }
    let mut m = vec!["merge".to_string()];
    m.extend(dirs.iter().rev().cloned());
    m.extend(["--out".to_string(), d("merged")]);
    run_ok(&strs(&m), &[]);
    assert_same_result(&t.path().join("whole"), &t.path().join("merged"));
    for f in ["wear_bins.csv", "non_periodic_vs_wear.svg"] {
        assert!(t.path().join("merged").join(f).is_file(), "{f}");
    }
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(t.path().join("merged/summary.json")).unwrap(),
    )
    .unwrap();
    let bins = s["wear_cycle_bins"].as_array().unwrap();
    assert_eq!(bins.len(), 20);
    let total: u64 = bins
        .iter()
        .map(|b| b["trajectories"].as_u64().unwrap())
        .sum();
    assert_eq!(total, 160);
    assert!(s["wear_states"]["table_error_kbar"].as_f64().unwrap() < 1e-4);
    assert_no_non_finite(&t.path().join("merged"));
}
