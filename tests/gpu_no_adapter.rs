//! Without any adapter (here: wgpu restricted to a backend this machine lacks) the GPU backend
//! is an error that says how to get a software adapter, not a panic, a hang or a silent skip.
//! Alone in its test binary because it sets WGPU_BACKEND for the whole process.

use gearwear::backend::gpu::{GpuBackend, GpuOptions};

#[test]
fn no_adapter_says_how_to_install_one() {
    // Metal and DX12 do not exist on Linux; on macOS/Windows use the other one.
    let absent = if cfg!(target_os = "linux") {
        "metal"
    } else if cfg!(target_os = "macos") {
        "dx12"
    } else {
        "metal"
    };
    std::env::set_var("WGPU_BACKEND", absent);
    match GpuBackend::new(GpuOptions::default(), false) {
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
                "{m}"
            );
            assert!(m.contains("--backend cpu"), "{m}");
        }
        Ok(b) => panic!(
            "expected no adapter with WGPU_BACKEND={absent}, got {}",
            gearwear::backend::Backend::name(&b)
        ),
    }
    assert!(gearwear::backend::gpu::list_adapters().is_empty());
}
