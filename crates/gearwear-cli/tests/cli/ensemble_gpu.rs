//! Determinism on the GPU path: `gearwear ensemble --backend gpu` gives identical results across
//! reruns on the same adapter, across batch sizes, and sharded then merged. Runs on Mesa
//! lavapipe in CI; with no adapter it fails with install instructions (never skips).

use crate::ensemble_common;
use ensemble_common::*;

fn require_adapter() {
    if gearwear::backend::gpu::list_adapters().is_empty() {
        panic!(
            "GPU ensemble tests need a wgpu adapter and found none\n{}",
            gearwear::backend::gpu::NO_ADAPTER_HELP
        );
    }
}

#[test]
fn gpu_reruns_batch_sizes_and_shards_agree() {
    require_adapter();
    let t = tmp();
    let k = stiffness_file(t.path());
    let d = |n: &str| t.path().join(n).to_str().unwrap().to_string();
    let base: Vec<String> = [
        "ensemble",
        "--backend",
        "gpu",
        "--precision",
        "f32",
        "--stiffness",
        k.to_str().unwrap(),
        "--sweep",
        "load=0.02:0.1:16",
        "--sweep",
        "omega=0.8:1.2:8",
        "--periods",
        "60",
        "--steps-per-period",
        "32",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let go = |more: &[&str]| {
        let mut v = base.clone();
        v.extend(more.iter().map(|s| s.to_string()));
        run_ok(&v.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[]);
    };
    go(&["--out", &d("a")]);
    go(&["--out", &d("rerun")]);
    go(&["--out", &d("b7"), "--batch-size", "7"]);
    go(&["--out", &d("s0"), "--shard", "0/2", "--batch-size", "40"]);
    go(&["--out", &d("s1"), "--shard", "1/2"]);
    run_ok(&["merge", &d("s0"), &d("s1"), "--out", &d("merged")], &[]);
    for other in ["rerun", "b7", "merged"] {
        assert_same_result(&t.path().join("a"), &t.path().join(other));
    }
    let s = std::fs::read_to_string(t.path().join("a/summary.json")).unwrap();
    assert!(s.contains("\"backend_family\": \"gpu\""), "ran on the GPU");
    assert_no_non_finite(&t.path().join("a"));
}
