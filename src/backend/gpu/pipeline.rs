//! The compute pipeline: one WGSL source (`shaders/ensemble.wgsl`), specialised by text
//! substitution of four marked lines — the scalar type alias (`f32` or `f64`), fused
//! multiply-add (f64 only, as `rk4::Real::madd`), the workgroup size and the Lyapunov switch — so both precisions run the very same code.

use super::context::GpuContext;
use crate::dynamics::Precision;
use crate::error::{Error, Result};

/// The shader source as written, with the `f32` alias.
pub const ENSEMBLE_WGSL: &str = include_str!("../../../shaders/ensemble.wgsl");

/// Workgroup sizes the shader may be built with (powers of two; lavapipe and real GPUs both
/// run these well; see `benches/gpu_ensemble.rs` for the measured choice).
pub const WORKGROUP_SIZES: [u32; 4] = [32, 64, 128, 256];

/// Which variant of the shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    /// Scalar type of state, tables and sums.
    pub precision: Precision,
    /// Integrate the tangent equation (largest Lyapunov exponent).
    pub lyapunov: bool,
    /// Invocations per workgroup.
    pub workgroup_size: u32,
}

impl Variant {
    /// A hashable key (f64?, lyapunov?, workgroup size).
    pub fn key(&self) -> (bool, bool, u32) {
        (
            self.precision == Precision::F64,
            self.lyapunov,
            self.workgroup_size,
        )
    }
}

/// The WGSL text of `variant`: the marked lines of [`ENSEMBLE_WGSL`] replaced.
pub fn shader_source(variant: Variant) -> Result<String> {
    if !WORKGROUP_SIZES.contains(&variant.workgroup_size) {
        return Err(Error::invalid(
            "workgroup_size",
            variant.workgroup_size,
            format!("one of {WORKGROUP_SIZES:?}"),
        ));
    }
    let scalar = match variant.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    let mut out = String::with_capacity(ENSEMBLE_WGSL.len() + 64);
    let mut replaced = 0;
    for line in ENSEMBLE_WGSL.lines() {
        if line.ends_with("// GEARWEAR-SUBST scalar") {
            out.push_str(&format!("alias T = {scalar};"));
            replaced += 1;
        } else if line.ends_with("// GEARWEAR-SUBST workgroup") {
            out.push_str(&format!("const WG: u32 = {}u;", variant.workgroup_size));
            replaced += 1;
        } else if line.ends_with("// GEARWEAR-SUBST fused") {
            out.push_str(&format!(
                "const FUSED: bool = {};",
                variant.precision == Precision::F64
            ));
            replaced += 1;
        } else if line.ends_with("// GEARWEAR-SUBST lyapunov") {
            out.push_str(&format!("const LYAP: bool = {};", variant.lyapunov));
            replaced += 1;
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    if replaced != 4 {
        return Err(Error::Gpu(format!(
            "shaders/ensemble.wgsl: expected 4 GEARWEAR-SUBST lines, found {replaced}"
        )));
    }
    Ok(out)
}

/// A built pipeline and the layout of its single bind group.
pub struct EnsemblePipeline {
    /// What it was built for.
    pub variant: Variant,
    /// The compute pipeline (entry point `main`).
    pub pipeline: wgpu::ComputePipeline,
    /// Layout of bind group 0 (uniform, 3 read-only and 3 read-write storage buffers).
    pub layout: wgpu::BindGroupLayout,
}

fn storage(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl EnsemblePipeline {
    /// Compile `variant` on `ctx`. A shader that fails to build, or f64 on a device without
    /// `SHADER_F64`, is an [`Error::Gpu`].
    pub fn new(ctx: &GpuContext, variant: Variant) -> Result<Self> {
        if variant.precision == Precision::F64 && !ctx.has_f64() {
            return Err(Error::Gpu(format!(
                "{} does not offer SHADER_F64; use --precision f32 or --backend cpu",
                ctx.adapter.label()
            )));
        }
        let source = shader_source(variant)?;
        ctx.scoped("building shaders/ensemble.wgsl", || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("gearwear ensemble"),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                });
            let uniform = wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            };
            let layout = ctx
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("gearwear ensemble bindings"),
                    entries: &[
                        uniform,
                        storage(1, true),
                        storage(2, true),
                        storage(3, true),
                        storage(4, false),
                        storage(5, false),
                        storage(6, false),
                    ],
                });
            let pipeline_layout =
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("gearwear ensemble layout"),
                        bind_group_layouts: &[Some(&layout)],
                        immediate_size: 0,
                    });
            let pipeline = ctx
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("gearwear ensemble"),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some("main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    cache: None,
                });
            EnsemblePipeline {
                variant,
                pipeline,
                layout,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitution_changes_exactly_the_marked_lines() {
        let v = Variant {
            precision: Precision::F64,
            lyapunov: false,
            workgroup_size: 128,
        };
        let s = shader_source(v).unwrap();
        assert!(s.contains("alias T = f64;"));
        assert!(s.contains("const WG: u32 = 128u;"));
        assert!(s.contains("const LYAP: bool = false;"));
        assert!(s.contains("const FUSED: bool = true;"));
        assert!(!s.contains("alias T = f32;"));
        assert_eq!(s.lines().count(), ENSEMBLE_WGSL.lines().count());
    }

    #[test]
    fn odd_workgroup_size_is_refused() {
        let v = Variant {
            precision: Precision::F32,
            lyapunov: true,
            workgroup_size: 100,
        };
        assert!(shader_source(v).is_err());
    }
}
