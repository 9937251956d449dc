//! The SLURM pitfalls found on a real cluster (issue 13), reproduced with the variables SLURM
//! sets for each situation and the example scripts themselves: a resubmitted single task
//! (`sbatch --array=3`) is refused with how to resubmit one shard, and works given `SHARD`; a
//! task that failed and was requeued leaves a merge that refuses the incomplete set, naming the
//! shard, and succeeds after the requeue (so `afterany` is the dependency to use); the merged
//! timing says how long and where each shard ran.

use crate::ensemble_common;
use ensemble_common::*;
use std::path::Path;
use std::process::{Command, Output};

const ARGS: &str = "--backend cpu --sweep load=0.02:0.1:8 --periods 40 --steps-per-period 32";

fn task(root: &Path, run_dir: &Path, k: &Path, vars: &[(&str, &str)]) -> Output {
    let mut c = Command::new("bash");
    c.arg(format!(
        "{}/examples/slurm-ensemble.sh",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
    ))
    .env("GEARWEAR", env!("CARGO_BIN_EXE_gearwear"))
    .env("RUN_DIR", run_dir)
    .env(
        "ENSEMBLE_ARGS",
        format!("{ARGS} --stiffness {}", k.display()),
    )
    .current_dir(root);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "JOB_COMPLETION_INDEX",
        "SHARD",
        "SLURM_CPUS_PER_TASK",
    ] {
        c.env_remove(v);
    }
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn array_task(id: u32, n: u32) -> Vec<(&'static str, String)> {
    vec![
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_COUNT", n.to_string()),
        ("SLURM_ARRAY_TASK_MIN", "0".into()),
        ("SLURM_ARRAY_TASK_MAX", (n - 1).to_string()),
        ("SLURM_CPUS_PER_TASK", "1".into()),
    ]
}

fn merge(run_dir: &Path) -> Output {
    Command::new("bash")
        .arg(format!(
            "{}/examples/slurm-merge.sh",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
        ))
        .env("GEARWEAR", env!("CARGO_BIN_EXE_gearwear"))
        .env("RUN_DIR", run_dir)
        .output()
        .unwrap()
}

fn vars<'a>(v: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    v.iter().map(|(a, b)| (*a, b.as_str())).collect()
}

#[test]
fn a_resubmitted_single_task_is_refused_and_works_with_its_shard() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let run_dir = t.path().join("run");
    // `sbatch --array=3 examples/slurm-ensemble.sh`: a one-task array, MIN = MAX = 3.
    let one = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
        ("SLURM_ARRAY_TASK_MIN", "3"),
        ("SLURM_ARRAY_TASK_MAX", "3"),
    ];
    let o = task(t.path(), &run_dir, &k, &one);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("one-task array") && e.contains("SHARD=3/N"),
        "{e}"
    );
    assert!(
        !run_dir.join("shard-3/trajectories.csv").exists(),
        "nothing computed"
    );
    // Resubmitted with its shard: shard 3 of 4 in shard-3.
    let mut with = one.to_vec();
    with.push(("SHARD", "3/4"));
    let o = task(t.path(), &run_dir, &k, &with);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir.join("shard-3/manifest.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["shard"], serde_json::json!({"index": 3, "count": 4}));
    assert_eq!(
        (m["first_id"].as_u64(), m["end_id"].as_u64()),
        (Some(6), Some(8))
    );
}

#[test]
fn a_requeued_task_completes_the_merge_that_refused_the_incomplete_set() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let run_dir = t.path().join("run");
    for id in [0, 1, 3] {
        let o = task(t.path(), &run_dir, &k, &vars(&array_task(id, 4)));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // Task 2 was cancelled (or its node failed) after its first batch: what a kill leaves is a
    // manifest listing the batches finished so far, `complete: false`.
    let o = task(t.path(), &run_dir, &k, &vars(&array_task(2, 4)));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mp = run_dir.join("shard-2/manifest.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&mp).unwrap()).unwrap();
    m["completed"] = serde_json::json!({});
    m["complete"] = serde_json::json!(false);
    std::fs::write(&mp, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    std::fs::remove_file(run_dir.join("shard-2/trajectories.csv")).unwrap();
    // The merge (run with afterany once the array ended) refuses, naming the shard.
    let o = merge(&run_dir);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        (e.contains("shard 2/4") && e.contains("--resume")) || e.contains("missing shard 2/4"),
        "{e}"
    );
    // The requeued task (same variables) resumes; the merge then succeeds.
    let o = task(t.path(), &run_dir, &k, &vars(&array_task(2, 4)));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = merge(&run_dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = t.path().join("whole");
    let mut a: Vec<String> = ARGS.split(' ').map(String::from).collect();
    a.insert(0, "ensemble".into());
    a.extend(["--stiffness".into(), k.display().to_string()]);
    a.extend([
        "--quiet".into(),
        "--out".into(),
        whole.display().to_string(),
    ]);
    run_ok(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    assert_same_result(&whole, &run_dir.join("merged"));
    // timing.shards: real wall times, the host, and the thread count SLURM allocated.
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir.join("merged/summary.json")).unwrap(),
    )
    .unwrap();
    let shards = s["timing"]["shards"].as_array().unwrap();
    assert_eq!(shards.len(), 4);
    for sh in shards {
        assert!(sh["wall_time_s"].as_f64().unwrap() > 0.0, "{sh}");
        assert!(!sh["hosts"][0].as_str().unwrap_or("").is_empty(), "{sh}");
    }
    assert!(
        shards[0]["backends"][0]
            .as_str()
            .unwrap()
            .contains("1 thread,"),
        "SLURM_CPUS_PER_TASK=1 honoured: {}",
        shards[0]["backends"]
    );
    assert!(!s["timing"]["hosts"].as_array().unwrap().is_empty());
}

#[test]
fn the_example_scripts_use_a_dependency_that_survives_requeues() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for f in [
        "examples/slurm-ensemble.sh",
        "examples/slurm-merge.sh",
        "docs/cluster.md",
    ] {
        let text = std::fs::read_to_string(format!("{root}/{f}")).unwrap();
        assert!(text.contains("--dependency=afterany:"), "{f}");
        assert!(!text.contains("--dependency=afterok:"), "{f}");
    }
    let script = std::fs::read_to_string(format!("{root}/examples/slurm-ensemble.sh")).unwrap();
    assert!(script.contains("#SBATCH --open-mode=append") && script.contains("#SBATCH --requeue"));
    assert!(
        script.contains("--cpus-per-task=4 --mem=2G"),
        "how to override the resources"
    );
}
