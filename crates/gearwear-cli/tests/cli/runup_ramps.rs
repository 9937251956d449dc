//! `gearwear runup --ramps FILE` (issue 22): an ensemble of ramps in one command. Each ramp's
//! files are those of the single `runup` with the row's values as flags, byte for byte; the
//! combined table has a row per ramp and direction; a bad ramps file is refused naming the row
//! and the column before anything is written.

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

/// A short ramp, 480 -> 612 rpm (w_h 0.8 -> 1.02), up only, no stationary response.
const BASE: [&str; 13] = [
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

fn file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn an_ensemble_of_ramps_is_each_ramp_alone() {
    let dir = tempfile::tempdir().unwrap();
    let ramps = file(
        dir.path(),
        "ramps.csv",
        "label,over_s,load,wear_cycles\nbase,,,\nfast_heavy,0.25,0.08,\n",
    );
    let out = dir.path().join("o");
    let o = out.display().to_string();
    let mut args = BASE.to_vec();
    args.extend(["--ramps", &ramps, "--out", &o, "--json"]);
    let (code, stdout, err) = gearwear(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let s = v["summary"].as_array().unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[1]["label"], "fast_heavy");
    assert_eq!(s[1]["over_s"], 0.25);
    assert_eq!(s[1]["load"], 0.08);
    assert_eq!(s[0]["over_s"], 0.5);
    let table = std::fs::read_to_string(out.join("ramps.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert!(table.starts_with("label,direction,from_rpm,"), "{table}");
    // Each ramp's files are the single run's with the row as flags, byte for byte.
    let alone = dir.path().join("alone");
    let a = alone.display().to_string();
    let mut one = BASE.to_vec();
    one[6] = "0.25";
    one.extend(["--load", "0.08", "--out", &a]);
    let (code, _, err) = gearwear(&one);
    assert_eq!(code, 0, "{err}");
    for f in ["runup.csv", "runup.json", "runup.svg"] {
        let x = std::fs::read(out.join(format!("fast_heavy.{f}"))).unwrap();
        assert_eq!(x, std::fs::read(alone.join(f)).unwrap(), "{f}");
        assert!(out.join(format!("base.{f}")).is_file(), "{f}");
    }
}

#[test]
fn bad_ramps_files_are_refused_naming_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.display().to_string();
    for (text, words) in [
        (
            "label,speed\na,1\n",
            &["unknown column `speed`", "over_s"][..],
        ),
        (
            "label,load\na,heavy\n",
            &["row 1, load", "`heavy`", "finite number"][..],
        ),
        (
            "label,load\na,0.1\na,0.2\n",
            &["row 2, label", "`a`", "no other row"][..],
        ),
        (
            "label,load\na b,0.1\n",
            &["row 1, label", "letters, digits"][..],
        ),
        (
            "label,over_s,over_periods\na,1,100\n",
            &["row 1, over_periods", "one duration"][..],
        ),
        (
            "label,over_s\nfast,-1\n",
            &["ramp `fast`: --over", "> 0"][..],
        ),
        ("label,over_s\n", &["0 ramp(s)"][..]),
    ] {
        let f = file(dir.path(), "bad.csv", text);
        let mut args = BASE.to_vec();
        args.extend(["--ramps", &f, "--out", &o]);
        let (code, _, err) = gearwear(&args);
        assert_ne!(code, 0, "{text}");
        assert!(!err.contains("panicked"), "{err}");
        for w in words {
            assert!(err.contains(w), "`{w}` not in: {err}");
        }
        assert!(!out.exists(), "--out made for a refused run");
    }
}
