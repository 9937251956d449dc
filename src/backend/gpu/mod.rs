//! The WGSL/wgpu ensemble backend: one shader invocation per trajectory, the state in
//! registers, node tables in storage buffers, bounded dispatches of a few periods each with the
//! state kept on the device between them, batches sized to the adapter's limits, and only the
//! compact results (Poincaré points, series, Lyapunov sums, final state, status) read back.
//!
//! The result is the same [`EnsembleSolution`] the CPU backend returns, with the same recording
//! semantics (listed in [`crate::backend::cpu`]): Poincaré points at the end of each of the last
//! `poincare_points` periods, series samples before the step that starts at each sample,
//! Lyapunov log sums from the renormalised tangent after the transient, diverged trajectories
//! zeroed.

pub mod buffers;
pub mod context;
pub mod layout;
pub mod pipeline;

use self::buffers::{max_batch, BatchBuffers, DispatchUniform, PerTrajectoryBytes, Scalar};
use self::context::GpuContext;
use self::layout::Layout;
use self::pipeline::{EnsemblePipeline, Variant};
use super::{Backend, EnsembleSolution, Progress, TrajectoryStatus};
use crate::dynamics::model::with_model;
use crate::dynamics::{EnsembleProblem, ModelKind, Precision};
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Duration;

pub use context::{list_adapters, AdapterSummary, NO_ADAPTER_HELP};

/// Trajectory-steps one dispatch aims at on a CPU adapter when the periods per dispatch are
/// chosen automatically: about 0.2-0.5 s on lavapipe, short enough for progress reports.
pub const DISPATCH_TRAJECTORY_STEPS: u64 = 1 << 27;

/// The same on a hardware GPU: about 5-50 ms at 1e10-1e11 trajectory-steps/s, far below any
/// watchdog (Windows TDR: 2 s) while keeping submission overhead (tens of microseconds) under
/// 1 %.
pub const DISPATCH_TRAJECTORY_STEPS_HARDWARE: u64 = 1 << 30;

/// Trajectories per invocation on a real GPU: one (thousands of invocations in flight hide
/// latency there; more lanes would only raise register pressure).
pub const DEFAULT_LANES_HARDWARE: u32 = 1;

/// Trajectories per invocation on a CPU adapter such as lavapipe, where an invocation is one
/// SIMD lane and an RK4 step is a long dependency chain: several independent chains per lane
/// let the out-of-order core overlap them (measured in `benches/gpu_ensemble.rs`).
pub const DEFAULT_LANES_SOFTWARE: u32 = 4;

/// Loop iterations one invocation may run per dispatch (all loops together). llvmpipe
/// (lavapipe) silently stops every loop of a shader after 65535 iterations in total
/// (`LP_MAX_TGSI_LOOP_ITERATIONS`), which would skip steps; a dispatch runs at most this many,
/// about `2S + 1` per period. The shader also counts its steps and reports a cut loop, which
/// [`GpuBackend`] turns into an error.
pub const LOOP_ITERATIONS_PER_DISPATCH: u64 = 60_000;

/// Periods one dispatch may cover within [`LOOP_ITERATIONS_PER_DISPATCH`] (at least 1).
pub fn max_periods_per_dispatch(steps_per_period: u32) -> u32 {
    (LOOP_ITERATIONS_PER_DISPATCH / (2 * steps_per_period as u64 + 1)).max(1) as u32
}

/// Tuning of the GPU backend; the defaults are what the benchmarks chose.
#[derive(Debug, Clone, PartialEq)]
pub struct GpuOptions {
    /// Case-insensitive substring of the adapter name (`--adapter`).
    pub adapter: Option<String>,
    /// Invocations per workgroup (one of [`pipeline::WORKGROUP_SIZES`]).
    pub workgroup_size: u32,
    /// Trajectories per invocation (one of [`pipeline::LANE_COUNTS`]); `None` picks
    /// [`DEFAULT_LANES_HARDWARE`] on a real GPU and [`DEFAULT_LANES_SOFTWARE`] on a CPU adapter.
    pub lanes: Option<u32>,
    /// Mesh periods per dispatch; `None` = about [`DISPATCH_TRAJECTORY_STEPS`] (CPU adapter)
    /// or [`DISPATCH_TRAJECTORY_STEPS_HARDWARE`] (real GPU) trajectory-steps per dispatch.
    /// Either way at most [`max_periods_per_dispatch`].
    pub periods_per_dispatch: Option<u32>,
    /// Upper bound on trajectories per batch below what the adapter allows (`None`: limits only).
    pub max_batch: Option<u64>,
    /// Longest wait for one dispatch before the device is declared hung.
    pub dispatch_timeout: Duration,
}

impl Default for GpuOptions {
    fn default() -> Self {
        GpuOptions {
            adapter: None,
            workgroup_size: 64,
            lanes: None,
            periods_per_dispatch: None,
            max_batch: None,
            dispatch_timeout: Duration::from_secs(120),
        }
    }
}

/// Built pipelines by variant.
type PipelineCache = HashMap<Variant, std::sync::Arc<EnsemblePipeline>>;

/// The GPU backend on one adapter.
pub struct GpuBackend {
    ctx: GpuContext,
    options: GpuOptions,
    pipelines: Mutex<PipelineCache>,
}

impl GpuBackend {
    /// Open the adapter chosen by `options.adapter` (best first when `None`). With
    /// `require_f64`, only adapters offering `SHADER_F64` qualify.
    pub fn new(options: GpuOptions, require_f64: bool) -> Result<Self> {
        if !pipeline::WORKGROUP_SIZES.contains(&options.workgroup_size) {
            return Err(Error::invalid(
                "workgroup_size",
                options.workgroup_size,
                format!("one of {:?}", pipeline::WORKGROUP_SIZES),
            ));
        }
        if let Some(l) = options.lanes {
            if !pipeline::LANE_COUNTS.contains(&l) {
                return Err(Error::invalid(
                    "lanes",
                    l,
                    format!("one of {:?}", pipeline::LANE_COUNTS),
                ));
            }
        }
        if options.periods_per_dispatch == Some(0) || options.max_batch == Some(0) {
            return Err(Error::invalid(
                "periods_per_dispatch / max_batch",
                0,
                ">= 1",
            ));
        }
        let ctx = GpuContext::open(options.adapter.as_deref(), require_f64)?;
        Ok(GpuBackend {
            ctx,
            options,
            pipelines: Mutex::new(HashMap::new()),
        })
    }

    /// The adapter this backend runs on.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.ctx.adapter
    }

    /// Destroy the device, as a driver reset or a removed GPU would: every later
    /// [`Backend::solve`] fails with [`Error::Gpu`]. For fault-injection tests of the callers.
    pub fn destroy_device(&self) {
        self.ctx.device.destroy();
    }

    /// Trajectories per invocation this backend uses.
    pub fn lanes(&self) -> u32 {
        self.options.lanes.unwrap_or(if self.ctx.adapter.hardware {
            DEFAULT_LANES_HARDWARE
        } else {
            DEFAULT_LANES_SOFTWARE
        })
    }

    /// The options in use.
    pub fn options(&self) -> &GpuOptions {
        &self.options
    }

    /// True when f64 integration is available here.
    pub fn supports_f64(&self) -> bool {
        self.ctx.has_f64()
    }

    /// Build (or reuse) the pipeline for `variant`.
    fn pipeline(&self, variant: Variant) -> Result<std::sync::Arc<EnsemblePipeline>> {
        let mut map = self.pipelines.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(p) = map.get(&variant) {
            return Ok(p.clone());
        }
        let p = std::sync::Arc::new(EnsemblePipeline::new(&self.ctx, variant)?);
        map.insert(variant, p.clone());
        Ok(p)
    }

    /// Compile the shader variant a problem with these settings needs, so that shader errors
    /// show up before any work (used by backend selection).
    pub fn prepare(&self, model: ModelKind, precision: Precision, lyapunov: bool) -> Result<()> {
        self.pipeline(Variant {
            model,
            precision,
            lyapunov,
            workgroup_size: self.options.workgroup_size,
            lanes: self.lanes(),
        })
        .map(|_| ())
    }

    fn solve_typed<T: Scalar>(
        &self,
        problem: &EnsembleProblem,
        progress: Progress,
    ) -> Result<EnsembleSolution> {
        let s = &problem.settings;
        let n_total = problem.len();
        let pp = s.poincare_points as usize;
        let sl = s.series_len();
        let dim = problem.dim();
        let mut sol = EnsembleSolution {
            len: n_total,
            dim,
            poincare_points: pp,
            poincare: vec![0.0; n_total * pp * dim],
            series_len: sl,
            series: vec![0.0; n_total * sl],
            lyapunov_log_sum: vec![0.0; n_total],
            lyapunov_periods: if s.lyapunov { s.recorded_periods() } else { 0 },
            final_state: vec![vec![0.0; dim]; n_total],
            status: vec![TrajectoryStatus::Finished; n_total],
            window_samples: s.window_samples(),
            stats: if s.window_samples() > 0 {
                vec![0.0; n_total * crate::backend::STATS]
            } else {
                Vec::new()
            },
        };
        if n_total == 0 {
            return Ok(sol);
        }
        let wg = self.options.workgroup_size;
        let lanes = self.lanes();
        let variant = Variant {
            model: problem.model,
            precision: s.precision,
            lyapunov: s.lyapunov,
            workgroup_size: wg,
            lanes,
        };
        let pipe = self.pipeline(variant)?;
        let layout = variant.layout();
        let per = PerTrajectoryBytes::of::<T>(problem, &layout);
        let mut cap = max_batch(&self.ctx.limits, per, wg, lanes);
        if let Some(m) = self.options.max_batch {
            cap = cap.min(m.div_ceil(lanes as u64) * lanes as u64);
        }
        if cap == 0 {
            return Err(Error::invalid(
                "poincare_points / series",
                format!("{} bytes per trajectory", per.readback()),
                format!(
                    "a single trajectory within the limits of {}",
                    self.ctx.adapter.label()
                ),
            ));
        }
        let cap = cap.min((n_total as u64).div_ceil(lanes as u64) * lanes as u64);
        if 2 * s.steps_per_period as u64 + 1 > LOOP_ITERATIONS_PER_DISPATCH
            && !self.ctx.adapter.hardware
        {
            return Err(Error::invalid(
                "steps_per_period",
                s.steps_per_period,
                format!(
                    "<= {} on the software adapter {} (it stops shader loops after 65535 \
                     iterations); use --backend cpu",
                    (LOOP_ITERATIONS_PER_DISPATCH - 1) / 2,
                    self.ctx.adapter.name
                ),
            ));
        }
        let group_slots = (wg * lanes) as u64;
        let bufs = BatchBuffers::new::<T>(&self.ctx, problem, &layout, cap, group_slots)?;
        let bind = self.ctx.scoped("binding batch buffers", || {
            bufs.bind_group(&self.ctx, &pipe.layout)
        })?;

        let steps = s.steps_per_period;
        let dispatch_steps = if self.ctx.adapter.hardware {
            DISPATCH_TRAJECTORY_STEPS_HARDWARE
        } else {
            DISPATCH_TRAJECTORY_STEPS
        };
        let mut done: u64 = 0;
        // Whole multiples of `lanes` per batch, so every batch's slots fill its buffers exactly.
        let batch = cap as usize;
        for start in (0..n_total).step_by(batch) {
            let end = (start + batch).min(n_total);
            let params = &problem.trajectories[start..end];
            let order = buffers::slot_order(params, lanes);
            let slots = order.len() as u64;
            let dim = problem.dim();
            let starts = problem
                .initial_states
                .as_deref()
                .map(|v| &v[start * dim..end * dim]);
            let packed = with_model!(problem.model, M => {
                buffers::pack_trajectories::<M, T>(params, starts, &order, lanes, steps)
            });
            let offsets = buffers::table_offsets(params, &order, steps, layout.step_vec4());
            let wg_tables = buffers::workgroup_tables(&offsets, wg, lanes);
            self.ctx.queue.write_buffer(&bufs.params, 0, &packed);
            self.ctx
                .queue
                .write_buffer(&bufs.tables, 0, bytemuck::cast_slice(&offsets));
            self.ctx.queue.write_buffer(
                &bufs.workgroup_tables,
                0,
                bytemuck::cast_slice(&wg_tables),
            );
            let ppd = match self.options.periods_per_dispatch {
                Some(p) => p,
                None => (dispatch_steps / (slots * steps as u64)).clamp(1, s.periods as u64) as u32,
            }
            .min(max_periods_per_dispatch(steps));
            let n = (end - start) as u64;
            let batch_run = BatchRun {
                pipe: &pipe,
                bufs: &bufs,
                bind: &bind,
                groups: (slots / lanes as u64) as u32,
                periods_per_dispatch: ppd,
            };
            self.run_batch::<T>(problem, &batch_run, n, done, progress)?;
            self.read_batch::<T>(problem, &layout, &bufs, lanes, start, &order[..], &mut sol)?;
            done += n * s.periods as u64;
        }
        Ok(sol)
    }

    /// Integrate one batch (`n` trajectories) through all periods, a few periods per
    /// dispatch, keeping at most two submissions in flight; `progress` after each.
    fn run_batch<T: Scalar>(
        &self,
        problem: &EnsembleProblem,
        run: &BatchRun,
        n: u64,
        done_before: u64,
        progress: Progress,
    ) -> Result<()> {
        let s = &problem.settings;
        let ssp = s.series_samples_per_period;
        let (pipe, bufs, bind, ppd) = (run.pipe, run.bufs, run.bind, run.periods_per_dispatch);
        // The CPU path's tangent rescaling rule with f32's limits (2^-60) in both precisions:
        // the shader's `ln_t` reads the norm's exponent through an f32 conversion, so the
        // tangent must stay inside f32's range in the f64 shader too. The scaling is by a power
        // of two, so the state and tangent bits equal the CPU's; only the log sum of a
        // rescaled period can differ by rounding.
        let (tiny, big, ln_big) = {
            let (t, b, l) = crate::dynamics::rk4::tangent_scale_limits::<f32>();
            (t as f64, b as f64, l)
        };
        let workgroups = run.groups.div_ceil(pipe.variant.workgroup_size);
        let mut pending: Option<(wgpu::SubmissionIndex, u32)> = None;
        let mut begin = 0u32;
        while begin < s.periods {
            let end = begin.saturating_add(ppd).min(s.periods);
            let u = DispatchUniform {
                period_begin: begin,
                period_end: end,
                transient: s.transient,
                poincare_first: s.periods - s.poincare_points,
                poincare_points: s.poincare_points,
                series_first: s.periods - s.series_periods,
                series_ssp: if s.series_periods > 0 { ssp } else { 0 },
                series_stride: if ssp > 0 && s.series_periods > 0 {
                    s.steps_per_period / ssp
                } else {
                    s.steps_per_period
                },
                steps: s.steps_per_period,
                groups: run.groups,
                series_len: s.series_len() as u32,
                init: (begin == 0) as u32,
                bound: s.divergence_bound,
                tangent_tiny: tiny,
                tangent_big: big,
                tangent_ln_big: ln_big,
            };
            self.ctx
                .queue
                .write_buffer(&bufs.uniform, 0, &u.pack::<T>());
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("gearwear periods"),
                });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("gearwear rk4"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipe.pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(workgroups, 1, 1);
            }
            let idx = self.ctx.queue.submit([enc.finish()]);
            if let Some((prev, prev_end)) = pending.take() {
                self.ctx.wait(prev, self.options.dispatch_timeout)?;
                progress(done_before + n * prev_end as u64);
            }
            pending = Some((idx, end));
            begin = end;
        }
        if let Some((prev, prev_end)) = pending {
            self.ctx.wait(prev, self.options.dispatch_timeout)?;
            progress(done_before + n * prev_end as u64);
        }
        Ok(())
    }

    /// Copy a finished batch's results into the staging buffer, map it and convert into `sol`:
    /// slot `q` holds trajectory `start + order[q]`.
    #[allow(clippy::too_many_arguments)]
    fn read_batch<T: Scalar>(
        &self,
        problem: &EnsembleProblem,
        layout: &Layout,
        bufs: &BatchBuffers,
        lanes: u32,
        start: usize,
        order: &[usize],
        sol: &mut EnsembleSolution,
    ) -> Result<()> {
        let per = bufs.per;
        let n = order.len() as u64;
        let (state_b, poin_b, ser_b) = (n * per.state, n * per.poincare, n * per.series);
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gearwear readback"),
            });
        enc.copy_buffer_to_buffer(&bufs.state, 0, &bufs.staging, 0, state_b);
        if poin_b > 0 {
            enc.copy_buffer_to_buffer(&bufs.poincare, 0, &bufs.staging, state_b, poin_b);
        }
        if ser_b > 0 {
            enc.copy_buffer_to_buffer(&bufs.series, 0, &bufs.staging, state_b + poin_b, ser_b);
        }
        let idx = self.ctx.queue.submit([enc.finish()]);
        let total = state_b + poin_b + ser_b;
        let slice = bufs.staging.slice(0..total);
        let mapped: std::sync::Arc<Mutex<Option<std::result::Result<(), wgpu::BufferAsyncError>>>> =
            Default::default();
        let m2 = mapped.clone();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            *m2.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
        });
        self.ctx.wait(idx, self.options.dispatch_timeout)?;
        // The map callback runs during a poll after the copy; poll until it has.
        let deadline = std::time::Instant::now() + self.options.dispatch_timeout;
        loop {
            if let Some(r) = mapped.lock().unwrap_or_else(|p| p.into_inner()).take() {
                r.map_err(|e| Error::Gpu(format!("mapping the results failed: {e}")))?;
                break;
            }
            if std::time::Instant::now() > deadline {
                return Err(Error::Gpu("mapping the results timed out".into()));
            }
            self.ctx
                .device
                .poll(wgpu::PollType::Wait {
                    submission_index: None,
                    timeout: Some(Duration::from_millis(100)),
                })
                .map_err(|e| Error::Gpu(format!("polling for the results failed: {e}")))?;
            self.ctx.check()?;
        }
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("reading the results failed: {e}")))?;
            let bytes: &[u8] = &view;
            convert::<T>(problem, layout, bytes, lanes as usize, start, order, sol)?;
        }
        bufs.staging.unmap();
        Ok(())
    }
}

/// One batch's pipeline, buffers and dispatch shape.
struct BatchRun<'a> {
    pipe: &'a EnsemblePipeline,
    bufs: &'a BatchBuffers,
    bind: &'a wgpu::BindGroup,
    /// Invocations with work.
    groups: u32,
    periods_per_dispatch: u32,
}

/// Lane-interleaved reader of one staged region (record length `r` scalars per slot).
struct Region<'a, T> {
    bytes: &'a [u8],
    record: usize,
    lanes: usize,
    _t: std::marker::PhantomData<T>,
}

impl<T: Scalar> Region<'_, T> {
    /// Element `e` of slot `q`.
    fn get(&self, q: usize, e: usize) -> f64 {
        let (g, l) = (q / self.lanes, q % self.lanes);
        let k = ((g * self.record + e) * self.lanes + l) * T::SIZE;
        let v: T = bytemuck::pod_read_unaligned(&self.bytes[k..k + T::SIZE]);
        v.to_f64()
    }
}

/// Fill `sol` from the staging bytes (state, Poincaré points, series of `order.len()` slots).
/// A trajectory the shader marked diverged, or one with any non-finite value left in its
/// results, is `Diverged` with every entry zero (nothing non-finite is returned). Padding
/// slots (repeats of an earlier index) are skipped.
fn convert<T: Scalar>(
    problem: &EnsembleProblem,
    layout: &Layout,
    bytes: &[u8],
    lanes: usize,
    start: usize,
    order: &[usize],
    sol: &mut EnsembleSolution,
) -> Result<()> {
    let s = &problem.settings;
    let pp = s.poincare_points as usize;
    let sl = s.series_len();
    let n = order.len();
    let region = |offset: usize, record: usize| Region::<T> {
        bytes: &bytes[offset..],
        record,
        lanes,
        _t: std::marker::PhantomData,
    };
    let dim = layout.dim();
    let state = region(0, layout.state_fields());
    let poin_off = n * layout.state_fields() * T::SIZE;
    let poincare = region(poin_off, dim * pp);
    let series = region(poin_off + n * dim * pp * T::SIZE, sl);
    let mut seen = vec![false; n];
    for (q, &k) in order.iter().enumerate() {
        if std::mem::replace(&mut seen[k], true) {
            continue;
        }
        let i = start + k;
        // DevState: y (dim), d (dim), log_sum, status, the raw statistics.
        let y: Vec<f64> = (0..dim).map(|k| state.get(q, k)).collect();
        let log_sum = state.get(q, 2 * dim);
        let status = state.get(q, 2 * dim + 1);
        let stats: Vec<f64> = (0..crate::backend::STATS)
            .map(|k| state.get(q, 2 * dim + 2 + k))
            .collect();
        if status == 2.0 {
            return Err(Error::Gpu(
                "the adapter cut a shader loop short (steps were skipped); rerun with \
                 --backend cpu"
                    .into(),
            ));
        }
        let ok = status == 0.0;
        let p_dst = &mut sol.poincare[i * pp * dim..(i + 1) * pp * dim];
        for (e, d) in p_dst.iter_mut().enumerate() {
            *d = poincare.get(q, e);
        }
        let s_dst = &mut sol.series[i * sl..(i + 1) * sl];
        for (e, d) in s_dst.iter_mut().enumerate() {
            *d = series.get(q, e);
        }
        let finite = y.iter().all(|a| a.is_finite())
            && log_sum.is_finite()
            && p_dst.iter().all(|a| a.is_finite())
            && s_dst.iter().all(|a| a.is_finite())
            && stats.iter().all(|a| a.is_finite());
        let st = crate::backend::STATS;
        let with_stats = !sol.stats.is_empty();
        if ok && finite {
            if with_stats {
                sol.stats[i * st..(i + 1) * st].copy_from_slice(&stats);
            }
            sol.final_state[i] = y;
            sol.lyapunov_log_sum[i] = if s.lyapunov { log_sum } else { 0.0 };
            sol.status[i] = TrajectoryStatus::Finished;
        } else {
            p_dst.fill(0.0);
            s_dst.fill(0.0);
            if with_stats {
                sol.stats[i * st..(i + 1) * st].fill(0.0);
            }
            sol.final_state[i] = vec![0.0; dim];
            sol.lyapunov_log_sum[i] = 0.0;
            sol.status[i] = TrajectoryStatus::Diverged;
        }
    }
    Ok(())
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.adapter.label())
    }

    fn solve(&self, problem: &EnsembleProblem, progress: Progress) -> Result<EnsembleSolution> {
        problem.validate()?;
        if problem.len() > u32::MAX as usize {
            return Err(Error::invalid(
                "trajectories",
                problem.len(),
                format!("at most {} per solve", u32::MAX),
            ));
        }
        self.ctx.check()?;
        match problem.settings.precision {
            Precision::F32 => self.solve_typed::<f32>(problem, progress),
            Precision::F64 => {
                if !self.ctx.has_f64() {
                    return Err(Error::Gpu(format!(
                        "{} does not offer SHADER_F64; use --precision f32 or --backend cpu",
                        self.ctx.adapter.label()
                    )));
                }
                self.solve_typed::<f64>(problem, progress)
            }
        }
    }

    fn leaves_host_idle(&self) -> bool {
        // A hardware adapter; lavapipe's "device" is the host's own cores.
        self.ctx.adapter.hardware
    }
}
