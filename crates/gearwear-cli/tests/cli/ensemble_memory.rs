//! Bounded memory: results stream to disk per batch, so the peak resident memory of a Monte
//! Carlo run does not grow with the number of trajectories at a fixed batch size. A proxy for
//! the 10^6-trajectory requirement: 15x more trajectories must not add more than 8 MiB.

use crate::ensemble_common;
use ensemble_common::*;

fn peak(n: u64) -> (u64, u64) {
    let t = tmp();
    let k = stiffness_file(t.path());
    let out = t.path().join("o");
    let n = n.to_string();
    run_ok(
        &[
            "ensemble",
            "--backend",
            "cpu",
            "--stiffness",
            k.to_str().unwrap(),
            "--sample",
            "load=uniform:0.02:0.1",
            "--sample",
            "backlash=uniform:0.3:0.6",
            "--trajectories",
            &n,
            "--periods",
            "40",
            "--steps-per-period",
            "32",
            "--batch-size",
            "64",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (
        v["timing"]["peak_rss_bytes"]
            .as_u64()
            .expect("VmHWM on Linux"),
        v["timing"]["host_bytes_per_trajectory_in_batch"]
            .as_u64()
            .unwrap(),
    )
}

#[test]
fn peak_memory_does_not_grow_with_the_ensemble() {
    let (small, per) = peak(128);
    let (large, _) = peak(1920);
    println!(
        "peak RSS: {small} B at 128 trajectories, {large} B at 1920; {per} B/trajectory in a batch"
    );
    assert!(
        large < small + (8 << 20),
        "peak RSS grew from {small} to {large} bytes"
    );
    // With the defaults (S = 128, 1000 periods, 256 Poincaré points, 4096 series samples) a batch
    // in flight costs host_bytes_per_trajectory x batch; the default batch keeps that <= 512 MiB,
    // so 10^6 trajectories stay far below 2 GiB.
    let d =
        gearwear::dynamics::DynamicsConfig::default().settings(gearwear::dynamics::Precision::F64);
    let bytes = gearwear::ensemble::runner::host_bytes_per_trajectory(&d);
    let batch = gearwear::ensemble::runner::default_batch_size(&d, "cpu");
    assert!(bytes * batch <= 512 << 20, "{bytes} x {batch}");
}
