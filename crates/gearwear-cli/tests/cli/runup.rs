//! `gearwear runup` from the command line (issue 22): bad speeds, durations and speed-profile
//! files are refused naming the flag or the file's row and column, the value and the allowed
//! range, never a panic; a short run writes its three files and a JSON summary with its format
//! tag and no null; a CSV profile of the same line as a linear ramp gives the same windows.

use std::path::Path;

fn gearwear(args: &[&str]) -> (i32, String, String) {
    let out = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `args` is refused (exit status 2, as every invalid value) with every one of `words` in the
/// message and no panic.
fn refused(args: &[&str], words: &[&str]) {
    let mut all = vec!["runup"];
    all.extend_from_slice(args);
    let (code, _, err) = gearwear(&all);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
    }
}

#[test]
fn bad_speeds_and_durations_are_refused_naming_the_flag() {
    let ramp = ["--stationary", "0"];
    let with = |a: &[&'static str]| [a, &ramp[..]].concat();
    refused(
        &with(&["--from-rpm", "600", "--to-rpm", "600", "--over", "1"]),
        &["--to-rpm", "600", "--from-rpm"],
    );
    refused(
        &with(&["--from-rpm", "0", "--to-rpm", "600", "--over", "1"]),
        &["--from-rpm", "0", "rpm"],
    );
    refused(
        &with(&["--from-rpm", "-100", "--to-rpm", "600", "--over", "1"]),
        &["--from-rpm", "-100", "rpm"],
    );
    refused(
        &with(&["--from-rpm", "500", "--to-rpm", "600", "--over", "0"]),
        &["--over", "0", "> 0"],
    );
    refused(
        &with(&[
            "--from-rpm",
            "500",
            "--to-rpm",
            "600",
            "--over-periods",
            "-5",
        ]),
        &["--over-periods", "-5"],
    );
    refused(
        &with(&["--from-rpm", "500", "--to-rpm", "600"]),
        &["--over", "--over-periods"],
    );
    refused(
        &with(&[
            "--from-rpm",
            "500",
            "--to-rpm",
            "600",
            "--over",
            "1",
            "--backend",
            "gpu",
        ]),
        &["--backend", "not yet", "issue 22"],
    );
    refused(
        &with(&[
            "--from-rpm",
            "500",
            "--to-rpm",
            "600",
            "--over",
            "1",
            "--direction",
            "sideways",
        ]),
        &["--direction", "sideways", "up, down or both"],
    );
    refused(
        &with(&[
            "--from-rpm",
            "500",
            "--to-rpm",
            "600",
            "--over",
            "1",
            "--hop-periods",
            "20",
        ]),
        &["--hop-periods", "20", "--window-periods"],
    );
    refused(
        &with(&["--from-rpm", "500", "--to-rpm", "600", "--over", "1e9"]),
        &["--over", "steps"],
    );
}

fn profile_file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn bad_speed_profiles_are_refused_naming_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "back.csv",
            "time_s,driven_speed_rpm\n0,500\n1,550\n0.5,600\n",
            &["row 3, time_s", "0.5", "strictly increasing"],
        ),
        (
            "gap.csv",
            "time_s,driven_speed_rpm\n0,500\n1,\n2,600\n",
            &["row 2, driven_speed_rpm", "empty", "gap"],
        ),
        (
            "nan.csv",
            "time_s,driven_speed_rpm\n0,500\nNaN,550\n2,600\n",
            &["row 2, time_s", "NaN", "finite"],
        ),
        (
            "zero.csv",
            "time_s,driven_speed_rpm\n0,500\n1,0\n",
            &["row 2, driven_speed_rpm", "0", "rpm"],
        ),
        ("cols.csv", "t,rpm\n0,500\n1,600\n", &["time_s"]),
        (
            "one.csv",
            "time_s,driven_speed_rpm\n0,500\n",
            &["at least two"],
        ),
    ];
    for (name, text, words) in cases {
        let f = profile_file(dir.path(), name, text);
        refused(&["--profile", &f, "--stationary", "0"], words);
    }
    refused(
        &["--profile", "/nonexistent/p.csv"],
        &["--profile", "/nonexistent/p.csv"],
    );
}

#[test]
fn a_short_ramp_writes_its_files_and_a_csv_profile_of_the_same_line_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.display().to_string();
    // 480 -> 612 rpm is w_h 0.8 -> 1.02 at the default 600 rpm = w_h 1.
    let base = [
        "runup",
        "--from-rpm",
        "480",
        "--to-rpm",
        "612",
        "--over",
        "0.5",
        "--settle-periods",
        "20",
        "--stationary",
        "0",
        "--direction",
        "up",
    ];
    let mut args = base.to_vec();
    args.extend(["--out", &o, "--json"]);
    let (code, stdout, err) = gearwear(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["format"], "gearwear-runup/1");
    assert_eq!(v["profile"]["kind"], "linear");
    assert!(!stdout.contains("null"), "{stdout}");
    for f in ["runup.csv", "runup.json", "runup.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // A rerun replaces its own files; a user's file of the same name is never overwritten.
    let (code, _, err) = gearwear(&args);
    assert_eq!(code, 0, "{err}");
    let user = dir.path().join("mine");
    std::fs::create_dir(&user).unwrap();
    std::fs::write(user.join("runup.csv"), "my data\n").unwrap();
    let mut args3 = base.to_vec();
    let u = user.display().to_string();
    args3.extend(["--out", &u]);
    let (code, _, err) = gearwear(&args3);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("runup.csv"), "{err}");
    assert_eq!(
        std::fs::read_to_string(user.join("runup.csv")).unwrap(),
        "my data\n"
    );
    // The same line as a two-row profile: the same windows (same knots in tau and w_h up to the
    // rounding of the conversion, 1e-9 relative).
    let f = profile_file(
        dir.path(),
        "line.csv",
        "time_s,driven_speed_rpm\n0,480\n0.5,612\n",
    );
    let out2 = dir.path().join("o2");
    let (code, _, err) = gearwear(&[
        "runup",
        "--profile",
        &f,
        "--settle-periods",
        "20",
        "--stationary",
        "0",
        "--direction",
        "up",
        "--out",
        &out2.display().to_string(),
    ]);
    assert_eq!(code, 0, "{err}");
    let a = std::fs::read_to_string(out.join("runup.csv")).unwrap();
    let b = std::fs::read_to_string(out2.join("runup.csv")).unwrap();
    let (ra, rb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(ra.len(), rb.len());
    assert!(ra.len() > 10, "{a}");
    for (x, y) in ra.iter().zip(&rb).skip(1) {
        for (p, q) in x.split(',').zip(y.split(',')).skip(2) {
            let (p, q): (f64, f64) = (p.parse().unwrap(), q.parse().unwrap());
            assert!((p - q).abs() <= 1e-9 * p.abs().max(1.0), "{x}\n{y}");
        }
    }
}
