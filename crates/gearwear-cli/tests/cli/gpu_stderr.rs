//! A GPU run of the CLI on lavapipe prints no "error: XDG_RUNTIME_DIR is invalid or not set"
//! on stderr (Mesa's device-select layer asks libwayland for a display; see
//! `gearwear::backend::gpu::context::quiet_loader_env`), with the variable unset as on a
//! headless machine, and the run still takes the GPU.

use std::process::Command;

#[test]
fn a_gpu_ensemble_on_lavapipe_keeps_stderr_free_of_the_runtime_dir_error() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("e");
    let r = Command::new(env!("CARGO_BIN_EXE_gearwear"))
        .args([
            "ensemble",
            "--sweep",
            "omega=0.5:1.5:8",
            "--periods",
            "20",
            "--backend",
            "gpu",
            "--precision",
            "f32",
            "--out",
        ])
        .arg(&out)
        .env_remove("XDG_RUNTIME_DIR")
        .env("TMPDIR", tmp.path())
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
    // It ran on the GPU (the summary's backend family), 8 trajectories.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["backend_family"], "gpu", "{s}");
    assert_eq!(s["trajectories"].as_u64(), Some(8), "{s}");
}
