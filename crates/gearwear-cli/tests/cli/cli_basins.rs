//! `gearwear basins` from the command line: the JSON keys of issue 10, the basin PNG, the
//! labels file, a continuation, and clear errors that name the flag.

use std::process::Output;

fn gearwear(args: &[&str]) -> Output {
    assert_cmd::Command::cargo_bin("gearwear")
        .unwrap()
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Wilson's 95 % score interval for `k` of `n`, worked out here as the roots of its defining
/// quadratic `(k/n - p)^2 = z^2 p (1 - p) / n` (Wilson 1927), with z = 1.959964 the two-sided 95 %
/// normal quantile (the value `gearwear basins` states it uses).
fn wilson(k: u64, n: u64) -> [f64; 2] {
    let z = 1.959_963_984_540_054f64;
    let (z2, n, ph) = (z * z, n as f64, k as f64 / n as f64);
    let (a, b, c) = (1.0 + z2 / n, -(2.0 * ph + z2 / n), ph * ph);
    let r = (b * b - 4.0 * a * c).max(0.0).sqrt();
    [(-b - r) / (2.0 * a), (-b + r) / (2.0 * a)]
}

/// An attractor's (or the diverged entry's) fraction is its count over the grid, with the
/// Wilson interval of that count.
fn assert_fraction(entry: &serde_json::Value, cells: u64) {
    let k = entry["count"].as_u64().unwrap();
    let f = entry["fraction"].as_f64().unwrap();
    assert_eq!(f, k as f64 / cells as f64, "{entry}");
    // Attractors give `fraction_ci95: [low, high]`, the diverged entry `low` and `high`.
    let ci: Vec<f64> = match entry["fraction_ci95"].as_array() {
        Some(a) => a.iter().map(|v| v.as_f64().unwrap()).collect(),
        None => vec![
            entry["low"].as_f64().unwrap(),
            entry["high"].as_f64().unwrap(),
        ],
    };
    let w = wilson(k, cells);
    assert!(
        (ci[0] - w[0]).abs() < 1e-12 && (ci[1] - w[1]).abs() < 1e-12,
        "{entry}: {w:?} by hand"
    );
}

const SMALL: [&str; 10] = [
    "basins",
    "--x0",
    "-1:1:16",
    "--v0",
    "-1:1:12",
    "--periods",
    "300",
    "--transient",
    "220",
    "--points=64",
];

#[test]
fn a_small_map_writes_json_png_and_labels() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let mut args = SMALL.to_vec();
    args.extend(["--out", out.to_str().unwrap(), "--labels"]);
    let o = gearwear(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("basins.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "gearwear-basins/1");
    assert_eq!(json["grid"]["x0"]["n"], 16);
    assert_eq!(json["grid"]["v0"]["n"], 12);
    let atts = json["attractors"].as_array().unwrap();
    assert!(!atts.is_empty());
    let mut total = json["diverged"]["count"].as_u64().unwrap();
    for a in atts {
        for key in ["id", "class", "fraction", "points", "fraction_ci95"] {
            assert!(a.get(key).is_some(), "{key} missing in {a}");
        }
        if a["class"] == "periodic" {
            let n = a["period"].as_u64().unwrap() as usize;
            assert_eq!(a["points"].as_array().unwrap().len(), n);
        }
        total += a["count"].as_u64().unwrap();
    }
    assert_eq!(total, 16 * 12);
    for a in atts.iter().chain([&json["diverged"]]) {
        assert_fraction(a, 16 * 12);
    }
    let png = std::fs::read(out.join("basins.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let labels = std::fs::read(out.join("labels.u16")).unwrap();
    assert_eq!(labels.len(), 2 * 16 * 12);
    // Every label is 0 (diverged) or an attractor's id, and the labels file, counted here cell
    // by cell, gives each attractor's count.
    let ids: Vec<u64> = atts.iter().map(|a| a["id"].as_u64().unwrap()).collect();
    let mut counted = std::collections::BTreeMap::new();
    for c in labels.chunks_exact(2) {
        let l = u16::from_le_bytes([c[0], c[1]]) as u64;
        assert!(l == 0 || ids.contains(&l), "{l}");
        *counted.entry(l).or_insert(0u64) += 1;
    }
    for a in atts {
        let id = a["id"].as_u64().unwrap();
        assert_eq!(
            counted.get(&id).copied().unwrap_or(0),
            a["count"].as_u64().unwrap(),
            "{a}"
        );
    }
    assert_eq!(
        counted.get(&0).copied().unwrap_or(0),
        json["diverged"]["count"].as_u64().unwrap()
    );
}

/// A case whose basins are known without the program: at a mean load of 1 and w_h = 1.5 the
/// forcing (amplitude f_h w_h^2 = 0.225, off every resonance) moves the mesh by about 0.2 about
/// a static deflection of about 1 beyond the backlash, so the teeth never separate once in
/// contact. There the model is linear with periodic coefficients and damped: it has exactly
/// one periodic solution, of the mesh period, and it attracts every trajectory (linear Floquet
/// theory). So the whole grid is one period-1 basin: fraction 1, count 192, the Wilson
/// interval of 192 of 192, nothing diverged.
#[test]
fn a_linear_case_has_one_period_1_basin_covering_the_grid() {
    let mut args = SMALL.to_vec();
    args.extend(["--load", "1", "--omega", "1.5", "--json"]);
    let o = gearwear(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let atts = json["attractors"].as_array().unwrap();
    assert_eq!(atts.len(), 1, "{json}");
    let a = &atts[0];
    assert_eq!(a["class"], "periodic");
    assert_eq!(a["period"], 1);
    assert_eq!(a["count"], 192);
    assert_eq!(a["fraction"], 1.0);
    assert_fraction(a, 192);
    // By hand: Wilson's interval for n of n is [n / (n + z^2), 1] = [192 / 195.8415, 1].
    let low = a["fraction_ci95"][0].as_f64().unwrap();
    assert!((low - 192.0 / 195.841_459).abs() < 1e-7, "{low}");
    assert_eq!(json["diverged"]["count"], 0);
}

#[test]
fn a_continuation_against_the_load_writes_one_image_per_value_and_the_fractions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let mut args = SMALL.to_vec();
    args.extend([
        "--continue",
        "load=0.04:0.05:2",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let o = gearwear(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["parameter"], "load");
    assert_eq!(json["values"], serde_json::json!([0.04, 0.05]));
    assert_eq!(json["steps"].as_array().unwrap().len(), 2);
    for f in json["fractions"].as_array().unwrap() {
        assert_eq!(f["fraction"].as_array().unwrap().len(), 2);
    }
    for name in [
        "basins_0.png",
        "basins_1.png",
        "basin_fractions.svg",
        "basins.json",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
}

#[test]
fn bad_input_gets_an_error_naming_the_flag() {
    for (extra, flag) in [
        (vec!["--x0", "-1:1:0"], "--x0"),
        (vec!["--v0", "1:-1:10"], "--v0"),
        (vec!["--periods", "0"], "--periods"),
        (vec!["--continue", "load=0.04:0.04:1"], "--continue"),
        (vec!["--continue", "omega=1:2:3"], "--continue"),
        (vec!["--points", "5"], "--points"),
        (vec!["--tolerance", "0"], "--tolerance"),
        (vec!["--labels"], "--labels"),
    ] {
        let mut args = vec!["basins", "--x0", "-1:1:4", "--v0", "-1:1:4"];
        args.extend(extra.iter().copied());
        let o = gearwear(&args);
        assert!(!o.status.success(), "{extra:?} succeeded");
        let e = stderr(&o);
        assert!(e.contains(flag), "{extra:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

/// Dense pictures are PNG rasters: a 1-D sweep of 200 trajectories keeps 64 Poincaré points
/// each (12 800 > 10^4), so its bifurcation diagram is `bifurcation.png`; 100 trajectories
/// (6 400 points) stay `bifurcation.svg`, and the stale PNG of the earlier run is removed.
#[test]
fn a_dense_bifurcation_diagram_is_a_png_and_a_sparse_one_an_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e");
    let run = |n: usize| {
        let sweep = format!("omega=0.8:1.2:{n}");
        let o = gearwear(&[
            "ensemble",
            "--sweep",
            &sweep,
            "--periods",
            "200",
            "--transient",
            "100",
            "--out",
            out.to_str().unwrap(),
            "--force",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(200);
    let png = std::fs::read(out.join("bifurcation.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(!out.join("bifurcation.svg").exists());
    // Far smaller than the SVG of the same dots would be (about 95 bytes a dot).
    assert!(png.len() < 12_800 * 20, "{} bytes", png.len());
    run(100);
    assert!(out.join("bifurcation.svg").is_file());
    assert!(!out.join("bifurcation.png").exists());
}
