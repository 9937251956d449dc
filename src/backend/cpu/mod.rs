//! The CPU backend: the reference integrator and the fast ensemble engine for machines without
//! a GPU, for every model ([`crate::dynamics::model`]). Both paths run the one recording driver
//! (`driver.rs`, whose docs give the recording semantics) over the one RK4 step
//! ([`crate::dynamics::rk4::rk4_step`]): [`CpuPath::Scalar`] one trajectory at a time (the
//! reference), [`CpuPath::Blocked`] blocks of trajectories in lockstep so the vector units work
//! on many lanes at once. The two agree bit for bit.

mod blocked;
mod driver;
mod pack;
mod scalar;

pub use blocked::SimdLevel;
#[cfg(feature = "gpu")]
pub(crate) use driver::start_state;

use super::{Backend, EnsembleSolution, Progress, TrajectoryStatus};
use crate::dynamics::model::{with_model, Model};
use crate::dynamics::phase::node_rows;
use crate::dynamics::rk4::Real;
use crate::dynamics::{forcing_nodes, EnsembleProblem, IntegrationSettings, Precision};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Which CPU code integrates the ensemble.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CpuPath {
    /// Lockstep blocks of trajectories (structure of arrays), vectorised; the default.
    #[default]
    Blocked,
    /// One trajectory at a time through the scalar reference step.
    Scalar,
}

/// The CPU backend (rayon over trajectories or blocks of them).
#[derive(Debug, Clone, Default)]
pub struct CpuBackend {
    /// Worker threads; `None` uses rayon's global pool (all cores).
    pub threads: Option<usize>,
    /// Scalar reference or blocked fast path.
    pub path: CpuPath,
    /// Instruction set of the blocked path; `None` picks the widest this CPU offers.
    pub simd: Option<SimdLevel>,
}

impl CpuBackend {
    /// The fast blocked path on all cores.
    pub fn new() -> Self {
        CpuBackend::default()
    }

    /// The scalar reference path on all cores.
    pub fn scalar() -> Self {
        CpuBackend {
            path: CpuPath::Scalar,
            ..CpuBackend::default()
        }
    }

    /// Use a dedicated pool of `threads` workers.
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads);
        self
    }

    /// Compile-variant of the blocked path to use (mainly for benchmarks and tests).
    pub fn with_simd(mut self, level: SimdLevel) -> Self {
        self.simd = Some(level);
        self
    }

    fn simd_level(&self) -> SimdLevel {
        self.simd.unwrap_or_else(SimdLevel::detect)
    }

    fn thread_count(&self) -> usize {
        self.threads.unwrap_or_else(rayon::current_num_threads)
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        let path = match self.path {
            CpuPath::Blocked => {
                format!("blocked x{}, {}", blocked::LANES, self.simd_level().name())
            }
            CpuPath::Scalar => "scalar".to_string(),
        };
        let n = self.thread_count();
        let unit = if n == 1 { "thread" } else { "threads" };
        format!("cpu (rayon, {n} {unit}, {path})")
    }

    fn solve(&self, problem: &EnsembleProblem, progress: Progress) -> Result<EnsembleSolution> {
        problem.validate()?;
        let level = self.simd_level();
        if !level.is_supported() {
            return Err(Error::invalid(
                "simd",
                level.name(),
                format!(
                    "an instruction set this CPU has (widest: {})",
                    SimdLevel::detect().name()
                ),
            ));
        }
        let path = self.path;
        let run = || match problem.settings.precision {
            Precision::F32 => solve_in::<f32>(path, level, problem, progress),
            Precision::F64 => solve_in::<f64>(path, level, problem, progress),
        };
        match self.threads {
            None => Ok(run()),
            Some(n) => {
                if n == 0 {
                    return Err(Error::invalid("threads", n, ">= 1"));
                }
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::invalid("threads", n, format!("startable ({e})")))?;
                Ok(pool.install(run))
            }
        }
    }
}

/// Everything the integrators need, converted once to the working precision.
pub(crate) struct Prepared<'a, R> {
    pub settings: &'a IntegrationSettings,
    /// Per phase table: the node rows (table channels then the forcing cosine, nodes
    /// `0..=2S`; [`node_rows`]).
    pub rows: Vec<Vec<R>>,
    /// State dimension of the model.
    pub dim: usize,
    /// `divergence_bound` in `R`.
    pub bound: R,
}

impl<'a, R: Real> Prepared<'a, R> {
    fn new(problem: &'a EnsembleProblem) -> Self {
        let settings = &problem.settings;
        let forcing = forcing_nodes(settings.steps_per_period, problem.psi_rad);
        Prepared {
            settings,
            rows: problem
                .tables
                .iter()
                .map(|t| node_rows::<R>(t, &forcing))
                .collect(),
            dim: problem.dim(),
            bound: R::from_f64(settings.divergence_bound),
        }
    }
}

/// The recorded data of one trajectory, in f64, before it is placed in the solution.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrajectoryRecord {
    pub poincare: Vec<f64>,
    pub series: Vec<f64>,
    pub log_sum: f64,
    pub final_state: Vec<f64>,
    pub status: TrajectoryStatus,
    /// The raw statistics ([`crate::backend::STATS`] values; zeros when diverged).
    pub stats: Vec<f64>,
}

impl TrajectoryRecord {
    fn zeroed(settings: &IntegrationSettings, dim: usize) -> Self {
        TrajectoryRecord {
            poincare: vec![0.0; dim * settings.poincare_points as usize],
            series: vec![0.0; settings.series_len()],
            log_sum: 0.0,
            final_state: vec![0.0; dim],
            status: TrajectoryStatus::Finished,
            stats: vec![0.0; crate::backend::STATS],
        }
    }

    /// Mark diverged: every recorded value becomes 0.
    fn diverge(&mut self) {
        self.poincare.iter_mut().for_each(|v| *v = 0.0);
        self.series.iter_mut().for_each(|v| *v = 0.0);
        self.log_sum = 0.0;
        self.final_state.iter_mut().for_each(|v| *v = 0.0);
        self.stats.iter_mut().for_each(|v| *v = 0.0);
        self.status = TrajectoryStatus::Diverged;
    }
}

fn solve_in<R: Real>(
    path: CpuPath,
    level: SimdLevel,
    problem: &EnsembleProblem,
    progress: Progress,
) -> EnsembleSolution {
    with_model!(problem.model, M => {
        if M::lean_applies(&problem.trajectories) {
            solve_model::<<M as Model>::Lean, R>(path, level, problem, progress)
        } else {
            solve_model::<M, R>(path, level, problem, progress)
        }
    })
}

fn solve_model<M: Model, R: Real>(
    path: CpuPath,
    level: SimdLevel,
    problem: &EnsembleProblem,
    progress: Progress,
) -> EnsembleSolution {
    let prep = Prepared::<R>::new(problem);
    let starts = |i: usize| problem.initial_state_of(i);
    let t = &problem.trajectories;
    let records = match path {
        CpuPath::Scalar => scalar::solve::<M, R>(&prep, t, &starts, level, progress),
        CpuPath::Blocked => blocked::solve::<M, R>(&prep, t, &starts, level, progress),
    };
    assemble(&problem.settings, prep.dim, records)
}

/// Flatten per-trajectory records (in the problem's order) into the solution arrays.
fn assemble(
    settings: &IntegrationSettings,
    dim: usize,
    records: Vec<TrajectoryRecord>,
) -> EnsembleSolution {
    let n = records.len();
    let k = settings.poincare_points as usize;
    let sl = settings.series_len();
    let with_stats = settings.window_samples() > 0;
    let st = crate::backend::STATS;
    // The big arrays are filled on all cores (their first touch and the copy were a serial
    // tenth of an ensemble batch's wall time at the defaults).
    let mut poincare = vec![0.0; dim * k * n];
    let mut series = vec![0.0; sl * n];
    let mut stats = vec![0.0; if with_stats { st * n } else { 0 }];
    if dim * k > 0 {
        poincare
            .par_chunks_mut(dim * k)
            .zip(&records)
            .for_each(|(d, r)| d.copy_from_slice(&r.poincare));
    }
    if sl > 0 {
        series
            .par_chunks_mut(sl)
            .zip(&records)
            .for_each(|(d, r)| d.copy_from_slice(&r.series));
    }
    if with_stats {
        for (d, r) in stats.chunks_mut(st).zip(&records) {
            d.copy_from_slice(&r.stats);
        }
    }
    let mut sol = EnsembleSolution {
        len: n,
        dim,
        poincare_points: k,
        poincare,
        series_len: sl,
        series,
        lyapunov_log_sum: Vec::with_capacity(n),
        lyapunov_periods: if settings.lyapunov {
            settings.recorded_periods()
        } else {
            0
        },
        final_state: Vec::with_capacity(n),
        status: Vec::with_capacity(n),
        window_samples: settings.window_samples(),
        stats,
    };
    for r in records {
        sol.lyapunov_log_sum.push(r.log_sum);
        sol.final_state.push(r.final_state);
        sol.status.push(r.status);
    }
    sol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{IntegrationSettings, ModelKind, StiffnessNodes, TrajectoryParams};

    /// The driver contains a trajectory that blows up to inf/NaN (a step far outside RK4's
    /// stability region, which `EnsembleProblem::validate` refuses before any public solve, so
    /// only reachable here): it is marked diverged, its records are zeros, nothing non-finite
    /// leaks, and its neighbours in the same block are untouched.
    #[test]
    fn a_trajectory_that_blows_up_is_contained_and_zeroed() {
        let good = TrajectoryParams::study_heavy_load();
        let p = EnsembleProblem {
            settings: IntegrationSettings {
                steps_per_period: 8,
                periods: 120,
                transient: 60,
                poincare_points: 40,
                series_samples_per_period: 2,
                series_periods: 20,
                lyapunov: true,
                precision: Precision::F64,
                divergence_bound: 1e6,
                keep_series: true,
            },
            psi_rad: 0.0,
            model: ModelKind::Study,
            tables: vec![
                StiffnessNodes::constant(8, 1.0).unwrap().into(),
                StiffnessNodes::constant(8, 1e4).unwrap().into(),
            ],
            trajectories: vec![
                good,
                TrajectoryParams {
                    stiffness_index: 1,
                    ..good
                },
                good,
            ],
            initial_states: None,
        };
        assert!(
            p.validate().is_err(),
            "the public solve refuses this problem"
        );
        for path in [CpuPath::Blocked, CpuPath::Scalar] {
            let level = SimdLevel::detect();
            let f64s = solve_in::<f64>(path, level, &p, &|_| {});
            let f32s = solve_in::<f32>(path, level, &p, &|_| {});
            for sol in [f64s, f32s] {
                use TrajectoryStatus::*;
                assert_eq!(sol.status, vec![Finished, Diverged, Finished], "{path:?}");
                assert!(sol.poincare_of(1).all(|q| q == [0.0, 0.0]));
                assert!(sol.series_of(1).iter().all(|x| *x == 0.0));
                assert_eq!(sol.lyapunov_log_sum[1], 0.0);
                assert_eq!(sol.final_state[1], [0.0, 0.0]);
                let finite = sol
                    .poincare
                    .iter()
                    .chain(&sol.series)
                    .chain(&sol.lyapunov_log_sum);
                assert!(finite.into_iter().all(|x| x.is_finite()));
                assert_eq!(sol.final_state[0], sol.final_state[2]);
            }
        }
    }
}
