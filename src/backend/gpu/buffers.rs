//! Host-side layouts of the shader's buffers (packed byte by byte, so one generic code path
//! serves f32 and f64) and the device buffers of one batch, with the staging buffer that
//! brings the compact results back.
//!
//! Layouts mirror `shaders/ensemble.wgsl` (WGSL struct layout rules: scalars aligned to their
//! size, struct size rounded up to the largest alignment):
//! - `Trajectory`: 9 scalars + 4 u32 (f32: 52 bytes, f64: 88 bytes);
//! - `State`: 5 scalars + 1 u32 (f32: 24 bytes, f64: 48 bytes);
//! - `Dispatch` (uniform): 12 u32 + 1 scalar, written into 64 bytes.

use super::context::GpuContext;
use crate::dynamics::rk4::StepParams;
use crate::dynamics::{forcing_nodes, EnsembleProblem, TrajectoryParams};
use crate::error::{Error, Result};

/// A shader scalar: `f32` or `f64`.
pub trait Scalar: bytemuck::Pod {
    /// Bytes per value.
    const SIZE: usize;
    /// Round an f64 to this type (round to nearest).
    fn from_f64(v: f64) -> Self;
    /// Widen to f64 (exact).
    fn to_f64(self) -> f64;
}

impl Scalar for f32 {
    const SIZE: usize = 4;
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
}

impl Scalar for f64 {
    const SIZE: usize = 8;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn to_f64(self) -> f64 {
        self
    }
}

/// Bytes of one `Trajectory` record.
pub fn trajectory_stride<T: Scalar>() -> usize {
    9 * T::SIZE + 16
}

/// Bytes of one `State` record.
pub fn state_stride<T: Scalar>() -> usize {
    (5 * T::SIZE + 4).div_ceil(T::SIZE.max(4)) * T::SIZE.max(4)
}

/// Bytes of the `Dispatch` uniform.
pub const DISPATCH_BYTES: usize = 64;

/// Per-trajectory constants in the order of the shader's `Trajectory` record: `load`,
/// `-(2 xi)`, `f_h w^2`, `b`, `h`, `h/2`, `h/6`, `x0`, `v0` — the f64 values of
/// [`StepParams::from_trajectory`] (THE step constants), rounded once to the shader's type.
pub fn trajectory_constants(p: &TrajectoryParams, steps_per_period: u32) -> [f64; 9] {
    let c = StepParams::<f64>::from_trajectory(p, steps_per_period);
    [
        c.load,
        c.neg_two_xi,
        c.fh_w2,
        c.backlash,
        c.h,
        c.h_half,
        c.h_sixth,
        p.x0,
        p.v0,
    ]
}

fn push<T: Scalar>(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(bytemuck::bytes_of(&T::from_f64(v)));
}

/// Pack the `Trajectory` records of `params` (table offsets `stiffness_index * (2S + 1)`).
pub fn pack_trajectories<T: Scalar>(params: &[TrajectoryParams], steps_per_period: u32) -> Vec<u8> {
    let nodes = 2 * steps_per_period + 1;
    let mut out = Vec::with_capacity(params.len() * trajectory_stride::<T>());
    for p in params {
        for c in trajectory_constants(p, steps_per_period) {
            push::<T>(&mut out, c);
        }
        let table = p.stiffness_index * nodes;
        for u in [table, 0, 0, 0] {
            out.extend_from_slice(&u.to_le_bytes());
        }
    }
    out
}

/// The stiffness tables of every wear state, `2S + 1` nodes each (node `2S` repeats node 0,
/// so the shader never wraps an index).
pub fn pack_stiffness<T: Scalar>(problem: &EnsembleProblem) -> Vec<u8> {
    let mut out = Vec::new();
    for s in &problem.stiffness {
        for &k in s.kbar.iter().chain(std::iter::once(&s.kbar[0])) {
            push::<T>(&mut out, k);
        }
    }
    out
}

/// The forcing table `cos(2 pi j / (2S) + psi)`, `2S + 1` nodes.
pub fn pack_forcing<T: Scalar>(problem: &EnsembleProblem) -> Vec<u8> {
    let c = forcing_nodes(problem.settings.steps_per_period, problem.psi_rad);
    let mut out = Vec::new();
    for &v in c.iter().chain(std::iter::once(&c[0])) {
        push::<T>(&mut out, v);
    }
    out
}

/// The fields of the `Dispatch` uniform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DispatchUniform {
    /// First global period integrated by this dispatch.
    pub period_begin: u32,
    /// One past the last.
    pub period_end: u32,
    /// Transient periods (no Lyapunov sum before).
    pub transient: u32,
    /// First recorded Poincaré period (`periods - poincare_points`).
    pub poincare_first: u32,
    /// Poincaré points per trajectory.
    pub poincare_points: u32,
    /// First period of the series.
    pub series_first: u32,
    /// Series samples per period (0: none).
    pub series_ssp: u32,
    /// Steps between series samples (`S` when no series).
    pub series_stride: u32,
    /// `S`.
    pub steps: u32,
    /// Trajectories in the batch.
    pub n: u32,
    /// Series samples per trajectory.
    pub series_len: u32,
    /// 1 on a batch's first dispatch (start from the initial state).
    pub init: u32,
    /// Divergence bound on `|x|`, `|v|`.
    pub bound: f64,
}

impl DispatchUniform {
    /// The 64 bytes the shader reads.
    pub fn pack<T: Scalar>(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(DISPATCH_BYTES);
        for u in [
            self.period_begin,
            self.period_end,
            self.transient,
            self.poincare_first,
            self.poincare_points,
            self.series_first,
            self.series_ssp,
            self.series_stride,
            self.steps,
            self.n,
            self.series_len,
            self.init,
        ] {
            out.extend_from_slice(&u.to_le_bytes());
        }
        push::<T>(&mut out, self.bound);
        out.resize(DISPATCH_BYTES, 0);
        out
    }
}

/// Bytes per trajectory in each per-trajectory buffer, for batch sizing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PerTrajectoryBytes {
    /// `Trajectory` record.
    pub params: u64,
    /// `State` record.
    pub state: u64,
    /// Poincaré points.
    pub poincare: u64,
    /// Series.
    pub series: u64,
}

impl PerTrajectoryBytes {
    /// For `problem` in scalar `T`.
    pub fn of<T: Scalar>(problem: &EnsembleProblem) -> Self {
        let s = &problem.settings;
        PerTrajectoryBytes {
            params: trajectory_stride::<T>() as u64,
            state: state_stride::<T>() as u64,
            poincare: s.poincare_points as u64 * 2 * T::SIZE as u64,
            series: s.series_len() as u64 * T::SIZE as u64,
        }
    }

    /// What comes back per trajectory (state, Poincaré points, series).
    pub fn readback(&self) -> u64 {
        self.state + self.poincare + self.series
    }

    /// Everything on the device per trajectory, staging included.
    pub fn device_total(&self) -> u64 {
        self.params + 2 * self.readback()
    }
}

/// Device memory one batch may use, bytes (inputs, outputs and staging together).
pub const BATCH_MEMORY_BYTES: u64 = 1 << 30;

/// The largest batch the adapter's limits allow: every binding within
/// `max_storage_buffer_binding_size`, every buffer within `max_buffer_size`, at most
/// [`BATCH_MEMORY_BYTES`] in all, and at most `max_compute_workgroups_per_dimension`
/// workgroups of `workgroup_size`.
pub fn max_batch(limits: &wgpu::Limits, per: PerTrajectoryBytes, workgroup_size: u32) -> u64 {
    let binding = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    let mut n = limits.max_compute_workgroups_per_dimension as u64 * workgroup_size as u64;
    for b in [per.params, per.state, per.poincare, per.series] {
        if let Some(m) = binding.checked_div(b) {
            n = n.min(m);
        }
    }
    n = n.min(limits.max_buffer_size / per.readback().max(1));
    n = n.min(BATCH_MEMORY_BYTES / per.device_total().max(1));
    n.min(u32::MAX as u64)
}

/// Device buffers for batches of up to `capacity` trajectories, reused batch after batch.
pub struct BatchBuffers {
    /// Trajectories this set was sized for.
    pub capacity: u64,
    /// Per-trajectory byte counts.
    pub per: PerTrajectoryBytes,
    /// The `Dispatch` uniform.
    pub uniform: wgpu::Buffer,
    /// `Trajectory` records.
    pub params: wgpu::Buffer,
    /// Stiffness tables.
    pub kbar: wgpu::Buffer,
    /// Forcing table.
    pub forcing: wgpu::Buffer,
    /// `State` records.
    pub state: wgpu::Buffer,
    /// Poincaré points.
    pub poincare: wgpu::Buffer,
    /// Series.
    pub series: wgpu::Buffer,
    /// Mappable copy of state, Poincaré points and series (in that order).
    pub staging: wgpu::Buffer,
}

fn storage_buffer(
    ctx: &GpuContext,
    label: &str,
    bytes: u64,
    extra: wgpu::BufferUsages,
) -> wgpu::Buffer {
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        // Bindings may not be empty: an unused output still gets a small buffer.
        size: bytes.max(16).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE | extra,
        mapped_at_creation: false,
    })
}

impl BatchBuffers {
    /// Allocate for `capacity` trajectories and upload the node tables.
    pub fn new<T: Scalar>(
        ctx: &GpuContext,
        problem: &EnsembleProblem,
        capacity: u64,
    ) -> Result<Self> {
        let per = PerTrajectoryBytes::of::<T>(problem);
        let kbar = pack_stiffness::<T>(problem);
        let forcing = pack_forcing::<T>(problem);
        let binding = ctx.limits.max_storage_buffer_binding_size;
        if kbar.len() as u64 > binding {
            return Err(Error::invalid(
                "stiffness states",
                problem.stiffness.len(),
                format!(
                    "at most {} at S = {} on {} (storage binding limit {} bytes)",
                    binding / (kbar.len() as u64 / problem.stiffness.len() as u64),
                    problem.settings.steps_per_period,
                    ctx.adapter.name,
                    binding
                ),
            ));
        }
        let copy = wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
        ctx.scoped("allocating batch buffers", || {
            let uniform = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gearwear dispatch"),
                size: DISPATCH_BYTES as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let kbar_buf = storage_buffer(ctx, "gearwear kbar", kbar.len() as u64, copy);
            ctx.queue.write_buffer(&kbar_buf, 0, &kbar);
            let forcing_buf = storage_buffer(ctx, "gearwear forcing", forcing.len() as u64, copy);
            ctx.queue.write_buffer(&forcing_buf, 0, &forcing);
            BatchBuffers {
                capacity,
                per,
                uniform,
                params: storage_buffer(ctx, "gearwear params", capacity * per.params, copy),
                kbar: kbar_buf,
                forcing: forcing_buf,
                state: storage_buffer(ctx, "gearwear state", capacity * per.state, copy),
                poincare: storage_buffer(ctx, "gearwear poincare", capacity * per.poincare, copy),
                series: storage_buffer(ctx, "gearwear series", capacity * per.series, copy),
                staging: ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("gearwear staging"),
                    size: (capacity * per.readback()).max(16).next_multiple_of(4),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
            }
        })
    }

    /// The bind group of `layout` over these buffers.
    pub fn bind_group(&self, ctx: &GpuContext, layout: &wgpu::BindGroupLayout) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = [
            &self.uniform,
            &self.params,
            &self.kbar,
            &self.forcing,
            &self.state,
            &self.poincare,
            &self.series,
        ]
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gearwear ensemble"),
            layout,
            entries: &entries,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_follow_wgsl_layout_rules() {
        assert_eq!(trajectory_stride::<f32>(), 52);
        assert_eq!(trajectory_stride::<f64>(), 88);
        assert_eq!(state_stride::<f32>(), 24);
        assert_eq!(state_stride::<f64>(), 48);
        let u = DispatchUniform {
            period_begin: 1,
            period_end: 2,
            transient: 0,
            poincare_first: 0,
            poincare_points: 0,
            series_first: 0,
            series_ssp: 0,
            series_stride: 8,
            steps: 8,
            n: 1,
            series_len: 0,
            init: 1,
            bound: 1e6,
        };
        let b = u.pack::<f64>();
        assert_eq!(b.len(), DISPATCH_BYTES);
        assert_eq!(f64::from_le_bytes(b[48..56].try_into().unwrap()), 1e6);
    }

    #[test]
    fn constants_are_derived_in_f64() {
        let p = TrajectoryParams::study_light_load();
        let c = trajectory_constants(&p, 128);
        assert_eq!(c[1], -0.1);
        assert!((c[4] - std::f64::consts::TAU / 128.0).abs() < 1e-16);
        assert_eq!(c[5], c[4] / 2.0);
        let packed = pack_trajectories::<f32>(&[p], 128);
        assert_eq!(packed.len(), 52);
    }
}
