//! Output directories and checkpoints under careless or unlucky use (issue 13): a user's files
//! are never overwritten or deleted without `--force` (and with it only gearwear's own files
//! go), two processes never write one directory, a tampered or foreign batch file is recomputed
//! by `--resume` (which says so) and refused by `merge` (which names it), and an edited manifest
//! is refused before anything is touched.

use crate::ensemble_common;
use ensemble_common::*;
use std::path::{Path, PathBuf};

fn ensemble_args(k: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "ensemble",
        "--backend",
        "cpu",
        "--stiffness",
        k.to_str().unwrap(),
        "--sweep",
        "load=0.02:0.1:10",
        "--periods",
        "40",
        "--steps-per-period",
        "32",
        "--batch-size",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A directory holding a user's own files under names gearwear also uses.
fn user_dir(root: &Path) -> (PathBuf, Vec<(&'static str, &'static str)>) {
    let d = root.join("mine");
    std::fs::create_dir_all(d.join("batches")).unwrap();
    let files = vec![
        ("trajectories.csv", "my own trajectories\n"),
        ("summary.json", "{\"mine\": true}\n"),
        ("batches/mydata.txt", "do not delete\n"),
        ("wear_bins.csv", "unrelated\n"),
        ("regime_map.svg", "<svg/>\n"),
        (".tmpA1b2C3", "a user's temp file\n"),
    ];
    for (n, t) in &files {
        std::fs::write(d.join(n), t).unwrap();
    }
    (d, files)
}

fn assert_intact(d: &Path, files: &[(&str, &str)]) {
    for (n, t) in files {
        assert_eq!(
            std::fs::read_to_string(d.join(n)).unwrap_or_default(),
            *t,
            "{n} must be left as the user wrote it"
        );
    }
}

#[test]
fn a_users_files_are_refused_by_every_writer_and_left_intact() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let (d, files) = user_dir(t.path());
    // ensemble, ensemble --resume: refused, the files named, nothing touched.
    for extra in [&[][..], &["--resume"][..]] {
        let r = run(&strs(&ensemble_args(&k, &d, extra)), &[]);
        let e = stderr(&r);
        assert!(!r.status.success(), "{extra:?} must refuse: {e}");
        for n in [
            "trajectories.csv",
            "summary.json",
            "mydata.txt",
            ".tmpA1b2C3",
        ] {
            assert!(e.contains(n), "{extra:?}: the error names {n}: {e}");
        }
        assert_intact(&d, &files);
        assert!(!d.join("manifest.json").exists());
    }
    // merge --out into it: refused too.
    let shard = t.path().join("whole");
    run_ok(&strs(&ensemble_args(&k, &shard, &[])), &[]);
    let r = run(
        &[
            "merge",
            shard.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        !r.status.success() && stderr(&r).contains("mydata.txt"),
        "{}",
        stderr(&r)
    );
    assert_intact(&d, &files);
    // simulate --out, stiffness --out: refused.
    for cmd in [
        vec!["simulate", "--periods", "20", "--transient", "10", "--out"],
        vec!["stiffness", "--samples", "32", "--out"],
    ] {
        let mut a = cmd.clone();
        a.push(d.to_str().unwrap());
        let r = run(&a, &[]);
        assert!(
            !r.status.success() && stderr(&r).contains("summary.json"),
            "{cmd:?}: {}",
            stderr(&r)
        );
        assert_intact(&d, &files);
    }
}

#[test]
fn force_replaces_only_gearwears_files() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let (d, _) = user_dir(t.path());
    std::fs::write(d.join("notes.txt"), "keep\n").unwrap();
    run_ok(&strs(&ensemble_args(&k, &d, &["--force"])), &[]);
    // gearwear's names are replaced by the run's own files ...
    let csv = std::fs::read_to_string(d.join("trajectories.csv")).unwrap();
    assert!(csv.starts_with("id,load,class"), "{csv}");
    // ... everything else is as the user left it.
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "keep\n"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("batches/mydata.txt")).unwrap(),
        "do not delete\n"
    );
    assert_eq!(
        std::fs::read_to_string(d.join(".tmpA1b2C3")).unwrap(),
        "a user's temp file\n"
    );
    // A finished run with a foreign file in it is not resumed over it either.
    let r = run(&strs(&ensemble_args(&k, &d, &["--resume"])), &[]);
    assert!(
        !r.status.success() && stderr(&r).contains("batches/mydata.txt"),
        "{}",
        stderr(&r)
    );
}

#[test]
fn a_second_process_on_one_directory_gets_a_clear_error() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let d = t.path().join("busy");
    // Process 1: a long single-trajectory run.
    let mut a = ensemble_args(&k, &d, &[]);
    let i = a.iter().position(|s| s == "40").unwrap();
    a[i] = "2000000".into();
    let j = a.iter().position(|s| s == "--sweep").unwrap();
    a.drain(j..j + 2);
    let mut first = bin();
    first.args(&a);
    for v in ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"] {
        first.env_remove(v);
    }
    let mut child = first.spawn().unwrap();
    let t0 = std::time::Instant::now();
    while !d.join("manifest.json").exists() {
        assert!(t0.elapsed().as_secs() < 60, "the first run did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // Process 2, with --force and with --resume: refused while the first one runs.
    for extra in [&["--force"][..], &["--resume"][..]] {
        let mut b = a.clone();
        b.extend(extra.iter().map(|s| s.to_string()));
        let r = run(&strs(&b), &[]);
        let e = stderr(&r);
        assert!(!r.status.success(), "{extra:?}: {e}");
        assert!(
            e.contains("another gearwear process is writing") && e.contains(".gearwear.lock"),
            "{extra:?}: {e}"
        );
    }
    assert!(child.try_wait().unwrap().is_none(), "the first run goes on");
    child.kill().unwrap();
    child.wait().unwrap();
    // Once it is gone the lock is free (this shorter run is refused for another reason: it is
    // another run id).
    let mut c = a.clone();
    let i = c.iter().position(|s| s == "2000000").unwrap();
    c[i] = "40".into();
    c.push("--resume".into());
    let r = run(&strs(&c), &[]);
    let e = stderr(&r);
    assert!(
        !e.contains("another gearwear process") && e.contains("holds run"),
        "{e}"
    );
}

fn batch(d: &Path, b: u64) -> PathBuf {
    d.join(format!("batches/b{b:08}.csv"))
}

#[test]
fn tampered_batches_are_recomputed_on_resume_and_refused_by_merge() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let clean = t.path().join("clean");
    run_ok(&strs(&ensemble_args(&k, &clean, &[])), &[]);
    // (a) batch 4 copied over batch 3; (b) a value edited so that it still parses;
    // (c) batch 3 taken from another run (another --fh), same ids.
    let other = t.path().join("other");
    run_ok(&strs(&ensemble_args(&k, &other, &["--fh", "0.2"])), &[]);
    type Tamper = Box<dyn Fn(&Path)>;
    let other3 = batch(&other, 3);
    let cases: Vec<(&str, Tamper)> = vec![
        (
            "copied",
            Box::new(|d: &Path| std::fs::copy(batch(d, 4), batch(d, 3)).map(|_| ()).unwrap()),
        ),
        (
            "edited",
            Box::new(|d: &Path| {
                let t = std::fs::read_to_string(batch(d, 3)).unwrap();
                std::fs::write(batch(d, 3), t.replacen("0.", "0.0", 1)).unwrap();
            }),
        ),
        (
            "foreign",
            Box::new(move |d: &Path| std::fs::copy(&other3, batch(d, 3)).map(|_| ()).unwrap()),
        ),
    ];
    for (what, tamper) in &cases {
        let d = t.path().join(format!("run-{what}"));
        run_ok(&strs(&ensemble_args(&k, &d, &[])), &[]);
        tamper(&d);
        assert_ne!(
            std::fs::read(batch(&d, 3)).unwrap(),
            std::fs::read(batch(&clean, 3)).unwrap(),
            "{what}: tampered"
        );
        // Said even with --quiet (job scripts pass it): a job log must show it.
        let a = ensemble_args(&k, &d, &["--resume"]);
        let r = run_ok(&strs(&a), &[]);
        let e = stderr(&r);
        assert!(
            e.contains("recomputing batch 3") && e.contains("b00000003.csv"),
            "{what}: resume says what it recomputes: {e}"
        );
        assert!(!e.contains("recomputing batch 4"), "{what}: {e}");
        assert_same_result(&clean, &d);
        assert_eq!(
            std::fs::read(batch(&d, 3)).unwrap(),
            std::fs::read(batch(&clean, 3)).unwrap()
        );
    }
    // merge: two shards, batch 3 of shard 1 replaced by batch 4: refused, naming that file.
    let s0 = t.path().join("s0");
    let s1 = t.path().join("s1");
    run_ok(&strs(&ensemble_args(&k, &s0, &["--shard", "0/2"])), &[]);
    run_ok(&strs(&ensemble_args(&k, &s1, &["--shard", "1/2"])), &[]);
    std::fs::copy(batch(&s1, 2), batch(&s1, 1)).unwrap();
    let merged = t.path().join("merged");
    let r = run(
        &[
            "merge",
            s0.to_str().unwrap(),
            s1.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ],
        &[],
    );
    let e = stderr(&r);
    assert!(!r.status.success(), "{e}");
    assert!(
        e.contains(batch(&s1, 1).to_str().unwrap()) && !e.contains("b00000002.csv"),
        "merge names the file that does not verify: {e}"
    );
    assert!(!merged.join("trajectories.csv").exists());
}

fn edit_manifest(d: &Path, f: impl Fn(&mut serde_json::Value)) {
    let p = d.join("manifest.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

#[test]
fn an_edited_manifest_is_refused_before_anything_is_touched() {
    let t = tmp();
    let k = stiffness_file(t.path());
    for (field, value) in [
        ("batch_size", serde_json::json!(0)),
        ("end_id", serde_json::json!(7)),
        ("first_id", serde_json::json!(2)),
        ("batches", serde_json::json!(3)),
        ("total_trajectories", serde_json::json!(11)),
    ] {
        let d = t.path().join(format!("m-{field}"));
        run_ok(&strs(&ensemble_args(&k, &d, &[])), &[]);
        let before: Vec<(PathBuf, Vec<u8>)> = (0..5)
            .map(|b| (batch(&d, b), std::fs::read(batch(&d, b)).unwrap()))
            .collect();
        let traj = std::fs::read(d.join("trajectories.csv")).unwrap();
        edit_manifest(&d, |v| v[field] = value.clone());
        let r = run(&strs(&ensemble_args(&k, &d, &["--resume"])), &[]);
        let e = stderr(&r);
        assert!(!r.status.success(), "{field}: {e}");
        assert!(
            e.contains(field) && e.contains("manifest.json"),
            "{field}: {e}"
        );
        for (p, bytes) in &before {
            assert_eq!(
                &std::fs::read(p).unwrap(),
                bytes,
                "{field}: {} intact",
                p.display()
            );
        }
        assert_eq!(std::fs::read(d.join("trajectories.csv")).unwrap(), traj);
    }
}

#[test]
fn a_run_on_another_adapter_is_not_resumed_into_the_same_directory() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let d = t.path().join("gpu");
    let mut a = ensemble_args(&k, &d, &[]);
    let i = a.iter().position(|s| s == "cpu").unwrap();
    a[i] = "gpu".into();
    let env = [("WGPU_BACKEND", "vulkan")];
    run_ok(&strs(&a), &env);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("manifest.json")).unwrap()).unwrap();
    let adapter = m["adapter"]
        .as_str()
        .expect("a GPU run records its adapter");
    assert!(adapter.contains("vulkan"), "{adapter}");
    // As if the first session had run on another adapter (GL llvmpipe, say).
    edit_manifest(&d, |v| {
        v["adapter"] = serde_json::json!("llvmpipe (LLVM 15.0.6, 256 bits) [gl, cpu] driver x");
        v["completed"].as_object_mut().unwrap().remove("4");
        v["complete"] = serde_json::json!(false);
    });
    let r = run(&strs(&[&a[..], &["--resume".to_string()]].concat()), &env);
    let e = stderr(&r);
    assert!(!r.status.success(), "{e}");
    assert!(e.contains("adapter") && e.contains("[gl, cpu]"), "{e}");
}

#[test]
fn merge_refuses_an_edited_shard_manifest() {
    let t = tmp();
    let k = stiffness_file(t.path());
    let s0 = t.path().join("s0");
    let s1 = t.path().join("s1");
    run_ok(&strs(&ensemble_args(&k, &s0, &["--shard", "0/2"])), &[]);
    run_ok(&strs(&ensemble_args(&k, &s1, &["--shard", "1/2"])), &[]);
    let merged = t.path().join("merged");
    let merge = || {
        run(
            &[
                "merge",
                s0.to_str().unwrap(),
                s1.to_str().unwrap(),
                "--out",
                merged.to_str().unwrap(),
            ],
            &[],
        )
    };
    for (field, edit) in [
        ("batches", serde_json::json!(2)),
        ("batch_size", serde_json::json!(0)),
        ("end_id", serde_json::json!(9)),
    ] {
        let p = s1.join("manifest.json");
        let original = std::fs::read(&p).unwrap();
        edit_manifest(&s1, |v| v[field] = edit.clone());
        let r = merge();
        let e = stderr(&r);
        assert!(!r.status.success(), "{field}: {e}");
        assert!(e.contains(field) && e.contains("s1"), "{field}: {e}");
        std::fs::write(&p, original).unwrap();
    }
    // The ensemble edited under the same run id: the run id no longer fits.
    edit_manifest(&s1, |v| v["spec"]["seed"] = serde_json::json!(99));
    let r = merge();
    assert!(
        !r.status.success() && stderr(&r).contains("run_id"),
        "{}",
        stderr(&r)
    );
    assert!(!merged.join("trajectories.csv").exists());
}
