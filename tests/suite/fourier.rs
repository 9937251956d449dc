//! Fourier fit of the normalised mesh stiffness (rustfft) and the stiffness file format.

use gearwear::config::Config;
use gearwear::fourier::FourierSeries;
use gearwear::stiffness::unworn;

#[test]
fn fit_recovers_a_trigonometric_polynomial_exactly() {
    let n = 256;
    let f = |y: f64| {
        let t = std::f64::consts::TAU * y;
        1.0 + 0.1 * t.cos() - 0.05 * t.sin() + 0.02 * (3.0 * t).cos() + 0.01 * (7.0 * t).sin()
    };
    let samples: Vec<f64> = (0..n).map(|i| f(i as f64 / n as f64)).collect();
    let s = FourierSeries::fit(&samples, 8);
    assert!((s.a0 - 1.0).abs() < 1e-14);
    assert!((s.cos[0] - 0.1).abs() < 1e-14 && (s.sin[0] + 0.05).abs() < 1e-14);
    assert!((s.cos[2] - 0.02).abs() < 1e-14 && (s.sin[6] - 0.01).abs() < 1e-14);
    assert!(s.max_error < 1e-13 && s.rms_error < 1e-13);
    assert!((s.eval(0.123) - f(0.123)).abs() < 1e-13);
    // Harmonics capped at n/2 - 1.
    assert_eq!(FourierSeries::fit(&samples, 1000).harmonics, n / 2 - 1);
}

#[test]
fn error_falls_with_the_number_of_harmonics() {
    let k = unworn(&Config::default()).unwrap();
    let mut prev = f64::MAX;
    for h in [1usize, 2, 5, 10, 20, 40, 80] {
        let s = k.fourier(h);
        assert!(s.rms_error < prev, "H = {h}: {} !< {prev}", s.rms_error);
        prev = s.rms_error;
        assert!((s.a0 - 1.0).abs() < 1e-12);
        assert_eq!(s.mean_n_per_m, Some(k.reference_mean_n_per_m));
        assert_eq!(s.cos.len(), h);
    }
    // The mesh stiffness jumps where the pair count changes, so the max error falls slowly
    // (Gibbs); the rms error falls roughly as H^-1/2.
    let s10 = k.fourier(10);
    let s80 = k.fourier(80);
    assert!(s80.rms_error < 0.5 * s10.rms_error);
    assert!(s10.rms_error < 0.05);
}

#[test]
fn file_round_trip_and_validation() {
    let k = unworn(&Config::default()).unwrap();
    let s = k.fourier(10);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fourier.json");
    s.write(&path).unwrap();
    let back = FourierSeries::read(&path).unwrap();
    // The writer prints each number in the shortest form that reads back to the same f64
    // (ryu), and `Cargo.toml` enables serde_json's exact `float_roundtrip` parser: the file
    // gives back every coefficient bit for bit, so the tolerance is zero.
    let close = |a: f64, b: f64| a.to_bits() == b.to_bits();
    assert_eq!(back.harmonics, s.harmonics);
    assert!(close(back.a0, s.a0) && close(back.max_error, s.max_error));
    for (a, b) in back
        .cos
        .iter()
        .zip(&s.cos)
        .chain(back.sin.iter().zip(&s.sin))
    {
        assert!(close(*a, *b), "{a} {b}");
    }
    assert!(close(back.mean_n_per_m.unwrap(), s.mean_n_per_m.unwrap()));
    // A minimal user file: the errors may be omitted, a0 may not (issue 13: it used to be taken
    // as 1 silently).
    let user =
        FourierSeries::from_json_str(r#"{"harmonics": 1, "a0": 0.98, "cos": [0.1], "sin": [0.0]}"#)
            .unwrap();
    assert_eq!(user.a0, 0.98);
    let e = FourierSeries::from_json_str(r#"{"harmonics": 1, "cos": [0.1], "sin": [0.0]}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("fourier.a0") && e.contains("missing"), "{e}");
    // The whole `stiffness --json` output: told to pass its `fourier` object.
    let whole = format!(
        r#"{{"mean_n_per_m": 2.9e8, "fourier": {}}}"#,
        serde_json::to_string(&s).unwrap()
    );
    let e = FourierSeries::from_json_str(&whole)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`fourier` object"), "{e}");
    for (text, what) in [
        (
            r#"{"harmonics": 2, "cos": [0.1], "sin": [0.0, 0.0]}"#,
            "fourier.cos",
        ),
        (
            r#"{"harmonics": 1, "cos": [0.1], "sin": []}"#,
            "fourier.sin",
        ),
        (
            r#"{"harmonics": 1, "a0": -1.0, "cos": [0.1], "sin": [0.0]}"#,
            "fourier.a0",
        ),
        (
            r#"{"harmonics": 1, "a0": 1.0, "cos": [1.5], "sin": [0.0]}"#,
            "positive",
        ),
        (
            r#"{"harmonics": 1, "cos": [0.1], "sin": [0.0], "extra": 1}"#,
            "unknown field",
        ),
        (
            r#"{"harmonics": 1, "a0": 1.0, "cos": [0.1], "sin": [0.0], "rms_error": -1}"#,
            "rms_error",
        ),
        ("not json", "expected"),
    ] {
        let e = FourierSeries::from_json_str(text).unwrap_err().to_string();
        assert!(e.contains(what), "{text}: {e}");
    }
    let missing = FourierSeries::read(&dir.path().join("nope.json")).unwrap_err();
    assert!(missing.to_string().contains("nope.json"));
}
