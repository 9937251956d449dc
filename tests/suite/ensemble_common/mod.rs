//! Helpers shared by the ensemble tests: temporary directories, a stand-in stiffness file, and
//! comparisons of output directories. The CLI crate's tests add running the binary
//! (crates/gearwear-cli/tests/ensemble_common).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A fresh temporary directory (removed when dropped).
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

/// A 2-harmonic Fourier stiffness file (kbar between 0.83 and 1.17): a stand-in for a user's
/// FEA stiffness, so these tests need no gear physics.
pub fn stiffness_file(dir: &Path) -> PathBuf {
    let p = dir.join("k.json");
    std::fs::write(
        &p,
        r#"{"harmonics": 2, "a0": 1.0, "cos": [0.1, 0.02], "sin": [0.05, 0.0]}"#,
    )
    .unwrap();
    p
}

/// `summary.json` with its `timing` object removed, as canonical text.
pub fn summary_without_timing(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        v.get("timing").is_some(),
        "summary.json has a timing object"
    );
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string_pretty(&v).unwrap()
}

/// Assert that two output directories hold the same result: every output file (except the
/// checkpoint `manifest.json` and `batches/`, and files gearwear did not write) byte for byte, and `summary.json` byte for byte
/// once `timing` is removed.
pub fn assert_same_result(a: &Path, b: &Path) {
    let files = |d: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "manifest.json" && n != "batches" && n != "summary.json")
            .filter(|n| gearwear::ensemble::checkpoint::OWNED.contains(&n.as_str()))
            .collect();
        v.sort();
        v
    };
    let (fa, fb) = (files(a), files(b));
    assert_eq!(
        fa,
        fb,
        "the same files in {} and {}",
        a.display(),
        b.display()
    );
    assert!(fa.contains(&"trajectories.csv".to_string()));
    for f in &fa {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(summary_without_timing(a), summary_without_timing(b));
}

/// No file under `dir` contains a NaN or an infinity written as text.
pub fn assert_no_non_finite(dir: &Path) {
    for e in walk(dir) {
        if e.extension().is_some_and(|x| x == "csv" || x == "json") {
            let t = std::fs::read_to_string(&e).unwrap().to_lowercase();
            for tok in t.split(|c: char| ",:[]{}\n\" ".contains(c)) {
                let tok = tok.trim_start_matches(['+', '-']);
                assert!(
                    !matches!(tok, "nan" | "inf" | "infinity" | "null"),
                    "{} contains `{tok}`",
                    e.display()
                );
            }
        }
    }
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v
}
