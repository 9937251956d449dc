//! Faults: diverging trajectories are marked `diverged`, the others are unaffected, and no NaN
//! reaches any output file. Bad flags fail with errors naming what is wrong.

use crate::ensemble_common;
use ensemble_common::*;

/// kbar = 1 + 0.6 cos(2 pi Y), no damping, no backlash: a Mathieu equation whose principal
/// parametric resonance (w_h near 2) grows without bound (Nayfeh & Mook, Nonlinear
/// Oscillations, §5.2): those trajectories cross the divergence bound 1e6 within 60 periods.
fn mathieu(dir: &std::path::Path) -> std::path::PathBuf {
    let p = dir.join("mathieu.json");
    std::fs::write(
        &p,
        r#"{"harmonics": 1, "a0": 1.0, "cos": [0.6], "sin": [0.0]}"#,
    )
    .unwrap();
    p
}

fn base(k: &str) -> Vec<String> {
    [
        "ensemble",
        "--backend",
        "cpu",
        "--stiffness",
        k,
        "--damping",
        "0",
        "--backlash",
        "0",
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

#[test]
fn diverged_trajectories_are_marked_and_isolated() {
    let t = tmp();
    let k = mathieu(t.path());
    let k = k.to_str().unwrap();
    let out = t.path().join("sweep");
    let mut a = base(k);
    a.extend(["--sweep", "omega=0.5:2.5:9", "--out", out.to_str().unwrap()].map(String::from));
    run_ok(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let diverged: Vec<&str> = rows
        .iter()
        .filter(|r| r[2] == "diverged")
        .map(|r| r[1])
        .collect();
    assert_eq!(diverged, vec!["1.75", "2"], "the resonant band diverges");
    for r in rows.iter().filter(|r| r[2] == "diverged") {
        assert_eq!(
            &r[3..],
            &["", "", ""],
            "nothing is claimed for a diverged trajectory"
        );
    }
    assert_no_non_finite(&out);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"diverged\": 2"));
    // A non-diverged neighbour gives the same row alone as beside the diverging ones.
    for (id, omega) in [(4usize, "1.5"), (7, "2.25")] {
        let single = t.path().join(format!("single{id}"));
        let mut a = base(k);
        a.extend(["--omega", omega, "--out", single.to_str().unwrap()].map(String::from));
        run_ok(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
        let one = std::fs::read_to_string(single.join("trajectories.csv")).unwrap();
        let row: Vec<&str> = one.lines().nth(1).unwrap().split(',').collect();
        // Columns: id,class,... alone (omega fixed) vs id,omega,class,... in the sweep.
        assert_eq!(&row[1..], &rows[id][2..], "omega = {omega}");
    }
}

#[test]
fn bad_flags_are_errors_that_name_the_problem() {
    let t = tmp();
    let k = mathieu(t.path());
    let k = k.to_str().unwrap();
    let o = t.path().join("o");
    let o = o.to_str().unwrap();
    for (extra, needle) in [
        (vec!["--sweep", "load=0:1"], "--sweep"),
        (vec!["--sweep", "speed=0:1:3"], "one of load"),
        (
            vec!["--sample", "load=beta:0:1", "--trajectories", "3"],
            "unknown distribution",
        ),
        (vec!["--sample", "load=uniform:0:1"], "--trajectories"),
        (vec!["--sweep", "load=0:0.1:3", "--load", "0.05"], "--load"),
        (
            vec![
                "--sweep",
                "load=0:0.1:3",
                "--sample",
                "load=uniform:0:1",
                "--trajectories",
                "2",
            ],
            "at most one",
        ),
        (vec!["--sweep", "wear_cycles=0:1e7:3"], "stiffness"),
        (vec!["--load", "-20"], "--load"),
        (vec!["--x0", "nan"], "--x0"),
        (vec!["--periods", "60", "--transient", "60"], "transient"),
        (vec!["--steps-per-period", "0"], "--steps-per-period"),
        (vec!["--shard", "3/3"], "0-based"),
        (vec!["--batch-size", "0"], "--batch-size"),
        (vec!["--trajectories", "5"], "without --sample"),
        (
            vec!["--backend", "gpu", "--adapter", "no-such-adapter-xyz"],
            "--adapter",
        ),
        (vec!["--shard", "1/2", "--resume", "--force"], "--force"),
    ] {
        // Every case fails before any integration, so the defaults (1000 periods) cost nothing.
        let mut a: Vec<String> = ["ensemble", "--stiffness", k, "--quiet"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a.extend(["--out".to_string(), o.to_string()]);
        let r = run(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{extra:?} should fail");
        assert!(e.contains(needle), "{extra:?}: `{needle}` not in: {e}");
        assert!(!e.contains("panicked"), "{extra:?}: {e}");
    }
    let r = run(
        &["ensemble", "--stiffness", "/no/such/file.json", "--out", o],
        &[],
    );
    assert!(String::from_utf8_lossy(&r.stderr).contains("/no/such/file.json"));
}
