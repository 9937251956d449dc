//! `gearwear runup --check-convergence` from the command line (issue 22): every ramp's step
//! check (the ramp at twice the steps per period) is in the JSON with its measured difference,
//! tolerances and verdict, and in the text; without the flag there is none.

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

const RAMP: [&str; 9] = [
    "runup",
    "--from-rpm",
    "480",
    "--to-rpm",
    "612",
    "--over-periods",
    "100",
    "--stationary",
    "0",
];

#[test]
fn the_step_check_is_in_the_json_and_the_text() {
    let mut args = RAMP.to_vec();
    args.extend(["--check-convergence", "--json"]);
    let (code, out, err) = gearwear(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ramps = v["ramps"].as_array().unwrap();
    assert_eq!(ramps.len(), 2);
    for r in ramps {
        let c = &r["convergence"];
        assert_eq!(
            c["steps_per_period_doubled"],
            2 * c["steps_per_period"].as_u64().unwrap()
        );
        let rel = c["envelope_relative_difference"].as_f64().unwrap();
        let tol = c["envelope_tolerance"].as_f64().unwrap();
        assert!(rel.is_finite() && rel >= 0.0 && tol == 0.02, "{c}");
        let converged = c["converged"].as_bool().unwrap();
        let verdict = c["verdict"].as_str().unwrap();
        assert_eq!(verdict.starts_with("converged"), converged, "{c}");
        assert_eq!(verdict.starts_with("NOT converged"), !converged, "{c}");
        if rel > tol {
            assert!(!converged, "{c}");
        }
    }
    assert!(!out.contains("null"), "{out}");
    let mut args = RAMP.to_vec();
    args.push("--check-convergence");
    let (code, text, err) = gearwear(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(text.matches("converged in the step").count(), 2, "{text}");
    let (code, plain, err) = gearwear(&[&RAMP[..], &["--json"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(!plain.contains("convergence"), "{plain}");
}
