//! `gearwear devices [--json]`: the wgpu adapters on this machine, best first, with what
//! matters for ensembles (backend, device type, f64 support, binding and dispatch limits) and
//! the adapter `--backend auto` would use.

use gearwear::backend::gpu::{list_adapters, AdapterSummary, NO_ADAPTER_HELP};
use serde::Serialize;

/// Flags of `gearwear devices`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Listing<'a> {
    /// wgpu backends searched (from WGPU_BACKEND or the default).
    backends: String,
    adapters: &'a [AdapterSummary],
    /// What `--backend auto` does with these adapters.
    auto: String,
}

fn auto_choice(adapters: &[AdapterSummary]) -> String {
    match adapters.iter().find(|a| a.hardware) {
        Some(a) if a.shader_f64 => format!("gpu: {}", a.name),
        Some(a) => format!(
            "gpu: {} for f32; cpu for f64 (the adapter has no SHADER_F64)",
            a.name
        ),
        None => "cpu (no hardware GPU; the CPU path is faster than a software adapter)".into(),
    }
}

fn mib(bytes: u64) -> String {
    format!("{} MiB", bytes >> 20)
}

/// Run `gearwear devices`.
pub fn run(args: Args, _g: &super::Global) -> anyhow::Result<()> {
    let adapters = list_adapters();
    let backends = gearwear::backend::gpu::context::backend_names();
    if args.json {
        let listing = Listing {
            backends,
            adapters: &adapters,
            auto: auto_choice(&adapters),
        };
        println!("{}", serde_json::to_string_pretty(&listing)?);
        return Ok(());
    }
    if adapters.is_empty() {
        println!("No GPU adapters (backends searched: {backends}).");
        println!("{NO_ADAPTER_HELP}");
        println!("--backend auto uses the CPU path.");
        return Ok(());
    }
    println!("GPU adapters (backends searched: {backends}), best first:");
    for (i, a) in adapters.iter().enumerate() {
        println!("{}. {}", i + 1, a.name);
        println!(
            "   backend {}, type {}, driver {}",
            a.backend, a.device_type, a.driver
        );
        println!(
            "   f64 shaders: {}; max storage binding {}; max buffer {}; \
             {} workgroups per dimension; {} invocations per workgroup",
            if a.shader_f64 { "yes" } else { "no" },
            mib(a.max_storage_buffer_binding_bytes),
            mib(a.max_buffer_bytes),
            a.max_workgroups_per_dimension,
            a.max_invocations_per_workgroup
        );
    }
    println!("--backend auto uses: {}", auto_choice(&adapters));
    Ok(())
}
