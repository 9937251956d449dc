//! The SLURM example scripts work: `examples/slurm-ensemble.sh` run once per array task (with
//! the variables SLURM sets) and `examples/slurm-merge.sh` give the single-machine result.

use crate::ensemble_common;
use ensemble_common::*;
use std::process::Command;

#[test]
fn slurm_example_scripts_shard_and_merge() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let args = format!(
        "--backend cpu --stiffness {} --sweep load=0.02:0.1:9 --sweep omega=0.8:1.2:5 \
         --periods 60 --steps-per-period 32",
        k.display()
    );
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let run_dir = t.path().join("run");
    // An array --array=1-4: ids 1..4, MIN 1, MAX 4 (gearwear maps them to shards 0..3 of 4).
    for id in 1..=4 {
        let o = Command::new("bash")
            .arg(format!("{root}/examples/slurm-ensemble.sh"))
            .env("GEARWEAR", env!("CARGO_BIN_EXE_gearwear"))
            .env("RUN_DIR", &run_dir)
            .env("ENSEMBLE_ARGS", &args)
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_MAX", "4")
            .env_remove("SLURM_ARRAY_TASK_COUNT")
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "task {id}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = Command::new("bash")
        .arg(format!("{root}/examples/slurm-merge.sh"))
        .env("GEARWEAR", env!("CARGO_BIN_EXE_gearwear"))
        .env("RUN_DIR", &run_dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "merge: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let whole = t.path().join("whole");
    let mut a: Vec<String> = vec!["ensemble".into(), "--quiet".into(), "--out".into()];
    a.push(whole.to_str().unwrap().into());
    a.extend(args.split_whitespace().map(String::from));
    run_ok(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    assert_same_result(&whole, &run_dir.join("merged"));
}

/// The Kubernetes manifests' commands work: the ensemble container's command, run as every index
/// of the Indexed Job (JOB_COMPLETION_INDEX, GEARWEAR_SHARD_COUNT as in the pod spec), then the
/// merge Job's command, give the single-machine result. The workload is scaled down (fewer
/// trajectories and periods, a coarse stiffness config, 3 completions) so that it runs here;
/// the flags are otherwise the manifest's own.
#[test]
fn kubernetes_manifest_commands_shard_and_merge() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let job = std::fs::read_to_string(format!("{root}/examples/k8s-indexed-job.yaml")).unwrap();
    let merge = std::fs::read_to_string(format!("{root}/examples/k8s-merge-job.yaml")).unwrap();
    // The folded (`>-`) argument of the ensemble container, up to `resources:`.
    let start = job.find("- >-").expect("folded args") + 4;
    let end = start + job[start..].find("resources:").unwrap();
    let cmd: String = job[start..end]
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(cmd.starts_with("gearwear ensemble ") && cmd.contains("$JOB_COMPLETION_INDEX"));
    assert!(job.contains("name: GEARWEAR_SHARD_COUNT") && job.contains("completionMode: Indexed"));
    let merge_cmd = merge
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("- gearwear merge"))
        .expect("merge command")
        .trim_start_matches("- ")
        .to_string();

    let t = tmp();
    let data = t.path().join("data");
    let cfg = t.path().join("fast.toml");
    std::fs::write(
        &cfg,
        "[wear]\nsteps = 8\n[stiffness]\nsamples_per_period = 64\n",
    )
    .unwrap();
    let small = |c: &str| {
        c.replace("/data", data.to_str().unwrap())
            .replace(
                "gearwear ensemble",
                &format!("gearwear --config {} ensemble", cfg.display()),
            )
            .replace("--trajectories 1000000", "--trajectories 60")
            .replace(
                "--periods 1000 --transient 500",
                "--periods 40 --transient 20",
            )
    };
    let (cmd, merge_cmd) = (small(&cmd), small(&merge_cmd));
    assert!(
        cmd.contains("--trajectories 60") && cmd.contains("--periods 40"),
        "{cmd}"
    );
    let bin_dir = std::path::Path::new(env!("CARGO_BIN_EXE_gearwear"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let sh = |c: &str, env: &[(&str, String)]| {
        let mut p = std::process::Command::new("sh");
        p.arg("-c").arg(c).env("PATH", &path);
        for k in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
        ] {
            p.env_remove(k);
        }
        for (k, v) in env {
            p.env(k, v);
        }
        let o = p.output().unwrap();
        assert!(
            o.status.success(),
            "{c}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    for i in 0..3 {
        sh(
            &cmd,
            &[
                ("JOB_COMPLETION_INDEX", i.to_string()),
                ("GEARWEAR_SHARD_COUNT", "3".to_string()),
            ],
        );
    }
    sh(&merge_cmd, &[]);
    let whole = t.path().join("whole");
    let single = cmd.replace(
        &format!("{}/run/shard-$JOB_COMPLETION_INDEX", data.display()),
        whole.to_str().unwrap(),
    );
    sh(&single, &[]);
    assert_same_result(&whole, &data.join("run/merged"));
}
