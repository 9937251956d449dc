//! The compute pipeline: one WGSL source (`shaders/ensemble.wgsl`), specialised by text
//! substitution of its lines marked `GEARWEAR-SUBST` — the scalar type alias (`f32` or `f64`),
//! fused multiply-add (f64 only, as `rk4::Real::madd`), trajectories per invocation (the
//! vector aliases and the per-lane gather), the workgroup size and the Lyapunov switch — so
//! every variant runs the very same code.

use super::context::GpuContext;
use crate::dynamics::Precision;
use crate::error::{Error, Result};

/// The shader source as written (the f32, one-lane, Lyapunov variant).
pub const ENSEMBLE_WGSL: &str = include_str!("../../../shaders/ensemble.wgsl");

/// Workgroup sizes the shader may be built with.
pub const WORKGROUP_SIZES: [u32; 4] = [32, 64, 128, 256];

/// Trajectories per invocation the shader may be built with (1 on real GPUs; 2 or 4 give a
/// CPU adapter independent dependency chains, see the shader's header).
pub const LANE_COUNTS: [u32; 3] = [1, 2, 4];

/// Which variant of the shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    /// Scalar type of state, tables and sums.
    pub precision: Precision,
    /// Integrate the tangent equation (largest Lyapunov exponent).
    pub lyapunov: bool,
    /// Invocations per workgroup.
    pub workgroup_size: u32,
    /// Trajectories per invocation.
    pub lanes: u32,
}

impl Variant {
    /// A hashable key (f64?, lyapunov?, workgroup size, lanes).
    pub fn key(&self) -> (bool, bool, u32, u32) {
        (
            self.precision == Precision::F64,
            self.lyapunov,
            self.workgroup_size,
            self.lanes,
        )
    }
}

/// The WGSL text of `variant`: every marked line of [`ENSEMBLE_WGSL`] replaced.
pub fn shader_source(variant: Variant) -> Result<String> {
    if !WORKGROUP_SIZES.contains(&variant.workgroup_size) {
        return Err(Error::invalid(
            "workgroup_size",
            variant.workgroup_size,
            format!("one of {WORKGROUP_SIZES:?}"),
        ));
    }
    if !LANE_COUNTS.contains(&variant.lanes) {
        return Err(Error::invalid(
            "lanes",
            variant.lanes,
            format!("one of {LANE_COUNTS:?}"),
        ));
    }
    let t = match variant.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    let l = variant.lanes;
    let vec = |scalar: &str| {
        if l == 1 {
            scalar.to_string()
        } else {
            format!("vec{l}<{scalar}>")
        }
    };
    let load_nodes = match l {
        1 => "let n = nodes[base + m]; return StepNodes(n.x, n.y, n.z, n.w);".to_string(),
        _ => {
            let lanes = &["x", "y", "z", "w"][..l as usize];
            let loads: Vec<String> = lanes
                .iter()
                .map(|c| format!("let n{c} = nodes[base.{c} + m];"))
                .collect();
            let field = |f: &str| {
                let parts: Vec<String> = lanes.iter().map(|c| format!("n{c}.{f}")).collect();
                format!("V({})", parts.join(", "))
            };
            format!(
                "{} return StepNodes({}, {}, {}, {});",
                loads.join(" "),
                field("x"),
                field("y"),
                field("z"),
                field("w")
            )
        }
    };
    let lines: [(&str, String); 11] = [
        ("scalar", format!("alias T = {t};")),
        (
            "fused",
            format!(
                "const FUSED: bool = {};",
                variant.precision == Precision::F64
            ),
        ),
        ("lanes", format!("const LANES: u32 = {l}u;")),
        ("vector", format!("alias V = {};", vec(t))),
        ("vector-u32", format!("alias VU = {};", vec("u32"))),
        ("vector-f32", format!("alias VF = {};", vec("f32"))),
        ("vector-i32", format!("alias VI = {};", vec("i32"))),
        ("vector-bool", format!("alias VB = {};", vec("bool"))),
        (
            "workgroup",
            format!("const WG: u32 = {}u;", variant.workgroup_size),
        ),
        (
            "lyapunov",
            format!("const LYAP: bool = {};", variant.lyapunov),
        ),
        ("load_nodes", format!("    {load_nodes}")),
    ];
    let mut out = String::with_capacity(ENSEMBLE_WGSL.len() + 256);
    let mut replaced = 0;
    for line in ENSEMBLE_WGSL.lines() {
        match line.split_once("// GEARWEAR-SUBST ") {
            Some((_, key)) => {
                let (_, text) = lines
                    .iter()
                    .find(|(k, _)| *k == key.trim())
                    .ok_or_else(|| {
                        Error::Gpu(format!(
                            "shaders/ensemble.wgsl: unknown GEARWEAR-SUBST key `{key}`"
                        ))
                    })?;
                out.push_str(text);
                replaced += 1;
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    if replaced != lines.len() {
        return Err(Error::Gpu(format!(
            "shaders/ensemble.wgsl: expected {} GEARWEAR-SUBST lines, found {replaced}",
            lines.len()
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
    /// Layout of bind group 0 (uniform, 4 read-only and 3 read-write storage buffers).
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
            let desc = wgpu::ShaderModuleDescriptor {
                label: Some("gearwear ensemble"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            };
            let module = ctx.device.create_shader_module(desc);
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
                        storage(3, false),
                        storage(4, false),
                        storage(5, false),
                        storage(6, true),
                        storage(7, true),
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
            lanes: 2,
        };
        let s = shader_source(v).unwrap();
        assert!(s.contains("alias T = f64;"));
        assert!(s.contains("alias V = vec2<f64>;"));
        assert!(s.contains("alias VB = vec2<bool>;"));
        assert!(s.contains(
            "let nx = nodes[base.x + m]; let ny = nodes[base.y + m]; \
             return StepNodes(V(nx.x, ny.x), V(nx.y, ny.y), V(nx.z, ny.z), V(nx.w, ny.w));"
        ));
        assert!(s.contains("const WG: u32 = 128u;"));
        assert!(s.contains("const LYAP: bool = false;"));
        assert!(s.contains("const FUSED: bool = true;"));
        assert!(!s.contains("alias T = f32;"));
        assert_eq!(s.lines().count(), ENSEMBLE_WGSL.lines().count());
        let one = shader_source(Variant { lanes: 1, ..v }).unwrap();
        assert!(one.contains("alias V = f64;"));
        assert!(one.contains("return StepNodes(n.x, n.y, n.z, n.w);"));
    }

    #[test]
    fn odd_sizes_are_refused() {
        let v = Variant {
            precision: Precision::F32,
            lyapunov: true,
            workgroup_size: 100,
            lanes: 1,
        };
        assert!(shader_source(v).is_err());
        assert!(shader_source(Variant {
            workgroup_size: 64,
            lanes: 3,
            ..v
        })
        .is_err());
    }
}
