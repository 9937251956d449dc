//! Checkpoint and resume: a run killed with SIGKILL at seeded points of its progress, resumed
//! each time, ends with exactly the output of an uninterrupted run; at every kill the directory is a valid
//! checkpoint (a readable manifest whose finished batches all exist). Also: the output-directory
//! rules (`--force`, `--resume` of another run, foreign files).

use crate::ensemble_common;
use ensemble_common::*;
use gearwear::ensemble::rng::Stream;
use std::time::{Duration, Instant};

fn args(k: &str, out: &str) -> Vec<String> {
    [
        "ensemble",
        "--backend",
        "cpu",
        "--stiffness",
        k,
        "--sweep",
        "load=0.02:0.1:40",
        "--sweep",
        "omega=0.8:1.2:8",
        "--periods",
        "60",
        "--steps-per-period",
        "32",
        "--batch-size",
        "8",
        "--quiet",
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// The manifest, if any, is valid JSON and every batch it lists is a complete file.
fn assert_consistent(dir: &std::path::Path) -> usize {
    let m = dir.join("manifest.json");
    if !m.exists() {
        return 0;
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap())
        .expect("manifest.json is always complete JSON");
    let done = v["completed"].as_object().unwrap();
    for b in done.keys() {
        let b: u64 = b.parse().unwrap();
        let rows = std::fs::read_to_string(dir.join(format!("batches/b{b:08}.csv")))
            .expect("a listed batch exists");
        assert_eq!(rows.lines().count(), 8, "batch {b} is complete");
        assert!(rows.ends_with('\n'));
    }
    done.len()
}

/// The kill schedule: for each round, the number of finished batches (of 40) after which the
/// run is killed, and a delay of 0-0.5 ms after that before the SIGKILL lands (so some kills
/// hit a batch mid-write). Seeded (`GEARWEAR_KILL_SEED`, default 26): the same schedule every
/// run, printed with every failure. The targets rise by 2 to 5 batches a round, at most 30 of
/// 40 after six rounds: each round is killed with at least 10 batches still to go.
fn kill_schedule(seed: u64) -> Vec<(usize, Duration)> {
    let mut target = 0;
    (0..6u64)
        .map(|round| {
            let [a, b] = Stream::new(seed, round, 0).uniform_pair(0);
            target += 2 + ((a * 4.0) as usize).min(3);
            (target, Duration::from_micros((b * 500.0) as u64))
        })
        .collect()
}

#[test]
fn sigkill_at_seeded_points_then_resume_equals_an_uninterrupted_run() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let k = k.to_str().unwrap();
    let reference = t.path().join("ref");
    let a = args(k, reference.to_str().unwrap());
    let started = Instant::now();
    run_ok(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    let full = started.elapsed();

    let out = t.path().join("killed");
    let a = args(k, out.to_str().unwrap());
    let mut resume = a.clone();
    resume.push("--resume".into());
    let seed = std::env::var("GEARWEAR_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(26);
    let schedule = kill_schedule(seed);
    let log = |progress: &[usize]| {
        format!(
            "kill seed {seed} (GEARWEAR_KILL_SEED), schedule (batches done, delay) {schedule:?}, \
             finished batches after each kill {progress:?}, uninterrupted run {full:?}"
        )
    };
    let mut kills = 0;
    let mut progress = Vec::new();
    for (round, &(target, delay)) in schedule.iter().enumerate() {
        let mut child = bin()
            .args(if round == 0 { &a } else { &resume })
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Wait for the scheduled progress (or the end of the run, or a minute).
        let waited = Instant::now();
        while child.try_wait().unwrap().is_none()
            && assert_consistent(&out) < target
            && waited.elapsed() < Duration::from_secs(60)
        {
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(delay);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL on Unix
            kills += 1;
        }
        child.wait().unwrap();
        progress.push(assert_consistent(&out));
        assert!(
            progress[round] >= target.min(40),
            "round {round} stopped early: {}",
            log(&progress)
        );
    }
    println!("{kills} kills: {}", log(&progress));
    // Every round is killed unless its run's last 10 or more batches finish between the poll
    // that saw the target and the kill (a stall of this process); one such stall is tolerated.
    assert!(kills >= 5, "{kills} kills: {}", log(&progress));
    let o = run_ok(&resume.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("already done"), "{text}");
    assert_same_result(&reference, &out);
    // No temp file left behind.
    for e in std::fs::read_dir(out.join("batches")).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.starts_with(".tmp"), "{n}");
    }
    // A batch file damaged by hand is noticed on resume and recomputed.
    let victim = out.join("batches/b00000007.csv");
    let text = std::fs::read_to_string(&victim).unwrap();
    std::fs::write(&victim, &text[..text.len() / 2]).unwrap();
    let o = run_ok(&resume.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("(1 batches computed, 39 already done)"));
    assert_same_result(&reference, &out);
    // Resuming a finished run computes nothing and rewrites the same result.
    let o = run_ok(&resume.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("(0 batches computed, 40 already done)"));
    assert_same_result(&reference, &out);
}

#[test]
fn output_directory_rules() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let k = k.to_str().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let base: Vec<String> = args(k, o);
    let b: Vec<&str> = base.iter().map(|s| s.as_str()).collect();
    let with = |more: &[&'static str]| -> Vec<&str> {
        let mut v = b.clone();
        v.extend_from_slice(more);
        v
    };
    // Foreign content: refused without --force; --force leaves it alone.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let r = run(&b, &[]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("notes.txt"));
    let r = run(&with(&["--resume"]), &[]);
    assert!(
        !r.status.success(),
        "--resume does not adopt a foreign directory"
    );
    run_ok(&with(&["--force"]), &[]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    // A finished run: a second plain run is refused and says how to go on.
    let r = run(&b, &[]);
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && e.contains("--resume") && e.contains("--force"),
        "{e}"
    );
    // --resume with different inputs is refused: another run id.
    let r = run(
        &with(&["--resume", "--seed", "3", "--transient", "10"]),
        &[],
    );
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && e.contains("holds run"), "{e}");
    // --resume of another shard is refused.
    let r = run(&with(&["--resume", "--shard", "1/2"]), &[]);
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && e.contains("shard"), "{e}");
    // --resume on a missing directory starts the run (idempotent job scripts).
    let fresh = t.path().join("fresh");
    let mut v = args(k, fresh.to_str().unwrap());
    v.push("--resume".into());
    run_ok(&v.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    assert_same_result(&out, &fresh);
}
