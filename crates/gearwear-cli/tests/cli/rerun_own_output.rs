//! A command rerun into its own `--out` replaces its own earlier files without `--force`
//! (issue 25: "a command's own previous outputs may be replaced; only foreign files need
//! `--force`", carried into issue 24), recognised by the tagged record `.gearwear-outputs.json`
//! (`io::outdir`), never by file names alone: a user's file is still refused and left intact,
//! another command's output is refused naming that command, and a rerun with other flags leaves
//! no stale file of the earlier run.

use std::path::Path;
use std::process::Output;

fn gearwear(args: &[&str]) -> Output {
    assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) {
    let o = gearwear(args);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{args:?}: {e}");
}

fn fails(args: &[&str], needles: &[&str]) {
    let o = gearwear(args);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{e}` lacks `{n}`");
    }
}

fn files(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with(".gearwear"))
        .collect();
    v.sort();
    v
}

/// The commands' quick forms, each writing into `out`.
fn commands(out: &str) -> Vec<(&'static str, Vec<String>)> {
    let v = |a: &[&str]| -> Vec<String> {
        a.iter()
            .map(|s| s.to_string())
            .chain(["--out".to_string(), out.to_string()])
            .collect()
    };
    vec![
        (
            "simulate",
            v(&["simulate", "--periods", "40", "--transient", "20"]),
        ),
        ("stiffness", v(&["stiffness", "--samples", "64"])),
        ("wear", v(&["wear", "--steps", "4", "--cycles", "1e5"])),
        ("modes", v(&["modes"])),
    ]
}

#[test]
fn a_rerun_replaces_its_own_output_and_refuses_everything_else() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, args) in commands(tmp.path().join("x").to_str().unwrap()) {
        let d = tmp.path().join(name);
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if a.ends_with("/x") {
                    d.to_str().unwrap().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        ok(&a);
        let first = files(&d);
        assert!(!first.is_empty(), "{name} wrote nothing");
        // The same command again: its own files replaced, no --force needed.
        ok(&a);
        assert_eq!(files(&d), first, "{name}");
        // A user's file beside them: refused, named, left intact; gearwear's files intact.
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        fails(&a, &["notes.txt", "did not create", "--force"]);
        assert_eq!(
            std::fs::read_to_string(d.join("notes.txt")).unwrap(),
            "mine"
        );
        std::fs::remove_file(d.join("notes.txt")).unwrap();
        // A user's file under one of the command's own names, with no record of it: foreign.
        let e = tempfile::tempdir().unwrap();
        for f in &first {
            std::fs::write(e.path().join(f), "user data").unwrap();
        }
        let mut b = a.clone();
        let ep = e.path().to_str().unwrap().to_string();
        *b.last_mut().unwrap() = &ep;
        fails(&b, &["did not create"]);
        for f in &first {
            assert_eq!(
                std::fs::read_to_string(e.path().join(f)).unwrap(),
                "user data"
            );
        }
    }
    // Another command into simulate's directory: refused, naming the command that wrote it.
    let sim = tmp.path().join("simulate");
    fails(
        &[
            "stiffness",
            "--samples",
            "64",
            "--out",
            sim.to_str().unwrap(),
        ],
        &["`gearwear simulate`", "--force"],
    );
}

#[test]
fn a_rerun_with_other_flags_leaves_no_stale_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("w");
    let ds = d.to_str().unwrap();
    // Dynamic wear writes more files than the quasi-static run.
    ok(&[
        "wear",
        "--dynamic",
        "--cycles",
        "1e5",
        "--blocks",
        "2",
        "--periods",
        "20",
        "--transient",
        "10",
        "--series-periods",
        "8",
        "--out",
        ds,
    ]);
    let dynamic = files(&d);
    ok(&["wear", "--steps", "4", "--cycles", "1e5", "--out", ds]);
    let quasi = files(&d);
    let q = tempfile::tempdir().unwrap();
    ok(&[
        "wear",
        "--steps",
        "4",
        "--cycles",
        "1e5",
        "--out",
        q.path().to_str().unwrap(),
    ]);
    assert_eq!(quasi, files(q.path()), "only the second run's files remain");
    assert_ne!(dynamic, quasi);
}
