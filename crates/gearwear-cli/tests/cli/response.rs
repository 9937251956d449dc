//! `gearwear response` refuses bad sweeps and periods from the command line, naming the flag
//! (split from the core crate's tests/suite/response.rs, which checks the library's refusals).

#[test]
fn bad_response_flags_are_refused() {
    let out = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(["response", "--sweep", "omega=1:1:1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--sweep"), "{err}");
    let out = assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(["response", "--periods", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
