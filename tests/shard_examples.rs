//! The SLURM example scripts work: `examples/slurm-ensemble.sh` run once per array task (with
//! the variables SLURM sets) and `examples/slurm-merge.sh` give the single-machine result.

mod ensemble_common;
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
    let root = env!("CARGO_MANIFEST_DIR");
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
