//! Host-side layouts of the shader's buffers (packed value by value, so one generic code path
//! serves f32 and f64 and every lane count) and the device buffers of one batch, with the
//! staging buffer that brings the compact results back.
//!
//! With `L` trajectories per invocation, invocation `g` owns slots `g L .. g L + L`, and every
//! per-trajectory record is lane-interleaved: element `r` of slot `g L + l` sits at scalar
//! index `(g R + r) L + l`, where `R` is the record length (from [`Layout`]: `Trajectory`
//! `3 + K + N`, `DevState` `2N + 2`, Poincaré `N P`, series `ssp * series_periods`). With
//! `L = 1` that is the plain trajectory-major layout. Slots are the batch's trajectories sorted by stiffness state (so
//! that whole workgroups share one table), padded to a multiple of `L` with copies of the last.

use super::context::GpuContext;
pub use super::layout::Scalar;
use super::layout::{dispatch_bytes, Layout};
use crate::dynamics::model::Model;
use crate::dynamics::{EnsembleProblem, TrajectoryParams};
use crate::error::{Error, Result};

/// Workgroup-table entry of a workgroup whose lanes use different phase tables.
pub const MIXED: u32 = u32::MAX;

fn push<T: Scalar>(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(bytemuck::bytes_of(&T::from_f64(v)));
}

/// The slot order of a batch: indices into `params` sorted by phase table (stable), padded
/// to a multiple of `lanes` by repeating the last.
pub fn slot_order(params: &[TrajectoryParams], lanes: u32) -> Vec<usize> {
    let mut order: Vec<usize> = (0..params.len()).collect();
    order.sort_by_key(|&i| params[i].stiffness_index);
    if let Some(&last) = order.last() {
        while order.len() % lanes as usize != 0 {
            order.push(last);
        }
    }
    order
}

/// The lane-interleaved `Trajectory` records of the slots `order` for model `M`
/// ([`Layout::trajectory_values`]: step sizes, constants, initial state; `starts` holds the
/// whole initial states of `params`, `dim` values each, when the problem gives them).
pub fn pack_trajectories<M: Model, T: Scalar>(
    params: &[TrajectoryParams],
    starts: Option<&[f64]>,
    order: &[usize],
    lanes: u32,
    steps_per_period: u32,
) -> Vec<u8> {
    let l = lanes as usize;
    let values: Vec<Vec<f64>> = order
        .iter()
        .map(|&i| {
            let d = M::STATE_NAMES.len();
            let start = starts.map(|v| &v[i * d..(i + 1) * d]);
            Layout::trajectory_values::<M>(&params[i], start, steps_per_period)
        })
        .collect();
    let fields = values.first().map_or(0, Vec::len);
    let mut out = Vec::with_capacity(order.len() * fields * T::SIZE);
    for group in values.chunks(l) {
        for f in 0..fields {
            for c in group {
                push::<T>(&mut out, c[f]);
            }
        }
    }
    out
}

/// Offset of each slot's node table in the `nodes` buffer (`table * S * step_vec4`, in vec4
/// records).
pub fn table_offsets(
    params: &[TrajectoryParams],
    order: &[usize],
    steps_per_period: u32,
    step_vec4: usize,
) -> Vec<u32> {
    order
        .iter()
        .map(|&i| params[i].stiffness_index * steps_per_period * step_vec4 as u32)
        .collect()
}

/// Per workgroup of `workgroup_size * lanes` slots: the common table offset, or [`MIXED`].
pub fn workgroup_tables(offsets: &[u32], workgroup_size: u32, lanes: u32) -> Vec<u32> {
    offsets
        .chunks((workgroup_size * lanes) as usize)
        .map(|c| {
            if c.iter().all(|&o| o == c[0]) {
                c[0]
            } else {
                MIXED
            }
        })
        .collect()
}

/// The fields of the `Dispatch` uniform (names and order in [`super::layout::DISPATCH_U32`] and
/// [`super::layout::DISPATCH_T`]).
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
    /// Invocations with work (`slots / lanes`).
    pub groups: u32,
    /// Series samples per trajectory.
    pub series_len: u32,
    /// 1 on a batch's first dispatch (start from the initial state).
    pub init: u32,
    /// Divergence bound on every state component.
    pub bound: f64,
    /// A tangent with every `|d_i|` below this is rescaled within the period
    /// (`crate::dynamics::rk4::tangent_scale_limits`, the CPU path's rule).
    pub tangent_tiny: f64,
    /// The rescaling factor, `1 / tangent_tiny` (a power of two).
    pub tangent_big: f64,
    /// `ln(tangent_big)`, taken out of the period's `ln n` once per rescaling.
    pub tangent_ln_big: f64,
}

impl DispatchUniform {
    /// The bytes the shader reads ([`dispatch_bytes`] of them), in the generated struct's order.
    pub fn pack<T: Scalar>(&self) -> Vec<u8> {
        let size = dispatch_bytes(T::SIZE);
        let mut out = Vec::with_capacity(size);
        let u32s: [u32; super::layout::DISPATCH_U32.len()] = [
            self.period_begin,
            self.period_end,
            self.transient,
            self.poincare_first,
            self.poincare_points,
            self.series_first,
            self.series_ssp,
            self.series_stride,
            self.steps,
            self.groups,
            self.series_len,
            self.init,
        ];
        for u in u32s {
            out.extend_from_slice(&u.to_le_bytes());
        }
        let ts: [f64; super::layout::DISPATCH_T.len()] = [
            self.bound,
            self.tangent_tiny,
            self.tangent_big,
            self.tangent_ln_big,
        ];
        for v in ts {
            push::<T>(&mut out, v);
        }
        out.resize(size, 0);
        out
    }
}

/// Bytes per trajectory slot in each per-trajectory buffer, for batch sizing.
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
    /// Table offset (and a share of the workgroup table).
    pub tables: u64,
}

impl PerTrajectoryBytes {
    /// For `problem` with `layout` in scalar `T`.
    pub fn of<T: Scalar>(problem: &EnsembleProblem, layout: &Layout) -> Self {
        let s = &problem.settings;
        let t = T::SIZE as u64;
        PerTrajectoryBytes {
            params: layout.trajectory_fields() as u64 * t,
            state: layout.state_fields() as u64 * t,
            poincare: s.poincare_points as u64 * layout.dim() as u64 * t,
            series: s.series_len() as u64 * t,
            tables: 8,
        }
    }

    /// What comes back per trajectory (state, Poincaré points, series).
    pub fn readback(&self) -> u64 {
        self.state + self.poincare + self.series
    }

    /// Everything on the device per trajectory, staging included.
    pub fn device_total(&self) -> u64 {
        self.params + self.tables + 2 * self.readback()
    }
}

/// Device memory one batch may use, bytes (inputs, outputs and staging together).
pub const BATCH_MEMORY_BYTES: u64 = 1 << 30;

/// The largest batch (trajectory slots, a multiple of `lanes`) the adapter's limits allow:
/// every binding within `max_storage_buffer_binding_size`, every buffer within
/// `max_buffer_size`, at most [`BATCH_MEMORY_BYTES`] in all, and at most
/// `max_compute_workgroups_per_dimension` workgroups.
pub fn max_batch(
    limits: &wgpu::Limits,
    per: PerTrajectoryBytes,
    workgroup_size: u32,
    lanes: u32,
) -> u64 {
    let binding = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    let mut n =
        limits.max_compute_workgroups_per_dimension as u64 * workgroup_size as u64 * lanes as u64;
    for b in [per.params, per.state, per.poincare, per.series, per.tables] {
        if let Some(m) = binding.checked_div(b) {
            n = n.min(m);
        }
    }
    n = n.min(limits.max_buffer_size / per.readback().max(1));
    n = n.min(BATCH_MEMORY_BYTES / per.device_total().max(1));
    n = n.min(u32::MAX as u64);
    n / lanes as u64 * lanes as u64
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
    /// Node tables (stiffness and forcing per step).
    pub nodes: wgpu::Buffer,
    /// `State` records.
    pub state: wgpu::Buffer,
    /// Poincaré points.
    pub poincare: wgpu::Buffer,
    /// Series.
    pub series: wgpu::Buffer,
    /// Table offset per slot.
    pub tables: wgpu::Buffer,
    /// Common table offset per workgroup, or [`MIXED`].
    pub workgroup_tables: wgpu::Buffer,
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
        // Bindings may not be empty and must hold one element of the widest type (a `State` of
        // vec4<f64> is 192 bytes): an unused output still gets a small buffer.
        size: bytes.max(256).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE | extra,
        mapped_at_creation: false,
    })
}

impl BatchBuffers {
    /// Allocate for `capacity` trajectory slots in workgroups of `group_slots` slots, and
    /// upload the node tables.
    pub fn new<T: Scalar>(
        ctx: &GpuContext,
        problem: &EnsembleProblem,
        layout: &Layout,
        capacity: u64,
        group_slots: u64,
    ) -> Result<Self> {
        let per = PerTrajectoryBytes::of::<T>(problem, layout);
        let nodes = layout.pack_nodes::<T>(problem);
        let binding = ctx.limits.max_storage_buffer_binding_size;
        if nodes.len() as u64 > binding {
            return Err(Error::invalid(
                "stiffness states",
                problem.tables.len(),
                format!(
                    "at most {} at S = {} on {} (storage binding limit {} bytes)",
                    binding / (nodes.len() as u64 / problem.tables.len() as u64),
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
                size: dispatch_bytes(T::SIZE) as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let nodes_buf = storage_buffer(ctx, "gearwear nodes", nodes.len() as u64, copy);
            ctx.queue.write_buffer(&nodes_buf, 0, &nodes);
            BatchBuffers {
                capacity,
                per,
                uniform,
                params: storage_buffer(ctx, "gearwear params", capacity * per.params, copy),
                nodes: nodes_buf,
                state: storage_buffer(ctx, "gearwear state", capacity * per.state, copy),
                poincare: storage_buffer(ctx, "gearwear poincare", capacity * per.poincare, copy),
                series: storage_buffer(ctx, "gearwear series", capacity * per.series, copy),
                tables: storage_buffer(ctx, "gearwear tables", capacity * 4, copy),
                workgroup_tables: storage_buffer(
                    ctx,
                    "gearwear workgroup tables",
                    capacity.div_ceil(group_slots) * 4,
                    copy,
                ),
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
            &self.nodes,
            &self.state,
            &self.poincare,
            &self.series,
            &self.tables,
            &self.workgroup_tables,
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
    use crate::dynamics::model::StudyModel;
    use crate::dynamics::rk4::StepSizes;

    #[test]
    fn dispatch_uniform_layout() {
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
            groups: 1,
            series_len: 0,
            init: 1,
            bound: 1e6,
            tangent_tiny: 2f64.powi(-500),
            tangent_big: 2f64.powi(500),
            tangent_ln_big: 500.0 * std::f64::consts::LN_2,
        };
        let b = u.pack::<f64>();
        assert_eq!(b.len(), 80);
        assert_eq!(b.len(), dispatch_bytes(8));
        assert_eq!(f64::from_le_bytes(b[48..56].try_into().unwrap()), 1e6);
        assert_eq!(u32::from_le_bytes(b[36..40].try_into().unwrap()), 1);
        assert_eq!(u.pack::<f32>().len(), 64);
    }

    #[test]
    fn trajectory_values_are_the_cpu_step_constants() {
        let p = TrajectoryParams::study_light_load();
        let c = Layout::trajectory_values::<StudyModel>(&p, None, 128);
        let r = StepSizes::<f64>::new(p.omega, 128);
        assert_eq!(c.len(), Layout::of::<StudyModel>().trajectory_fields());
        assert_eq!(&c[..3], &[r.h, r.h_half, r.h_sixth]);
        assert_eq!(c[3], -0.1);
        assert_eq!(c[7], -0.5);
    }

    #[test]
    fn slots_are_sorted_by_table_padded_and_interleaved() {
        let mk = |load: f64, s: u32| TrajectoryParams {
            load,
            stiffness_index: s,
            ..TrajectoryParams::study_light_load()
        };
        let params = [mk(0.01, 1), mk(0.02, 0), mk(0.03, 1)];
        let order = slot_order(&params, 4);
        assert_eq!(order, vec![1, 0, 2, 2]);
        let fields = Layout::of::<StudyModel>().trajectory_fields();
        let packed = pack_trajectories::<StudyModel, f32>(&params, None, &order, 4, 8);
        assert_eq!(packed.len(), 4 * fields * 4);
        // Field 4 (the load, after h, h/2, h/6 and -(2 xi)) of the four slots.
        let loads: Vec<f32> = bytemuck::pod_collect_to_vec(&packed[64..80]);
        assert_eq!(loads, vec![0.02, 0.01, 0.03, 0.03]);
        let offsets = table_offsets(&params, &order, 8, 1);
        assert_eq!(offsets, vec![0, 8, 8, 8]);
        assert_eq!(workgroup_tables(&offsets, 1, 2), vec![MIXED, 8]);
        assert_eq!(workgroup_tables(&offsets[1..], 1, 4), vec![8]);
    }
}
