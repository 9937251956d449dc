//! Where an [`EnsembleProblem`] is solved. Every backend takes the same problem and returns the
//! same [`EnsembleSolution`]; swapping CPU for GPU changes one argument.

pub mod gpu;
pub mod select;

use crate::dynamics::EnsembleProblem;
use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Outcome of one trajectory's integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrajectoryStatus {
    /// Integrated to the end with finite, bounded state.
    Finished,
    /// State became non-finite or exceeded the divergence bound; recorded data are not valid.
    Diverged,
}

/// What a backend returns for a batch of trajectories: compact results in flat arrays
/// (trajectory-major), the same layout the GPU reads back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSolution {
    /// Number of trajectories.
    pub len: usize,
    /// Poincaré points kept per trajectory (`settings.poincare_points`).
    pub poincare_points: usize,
    /// `[x, v]` of the last `poincare_points` stroboscopic points, oldest first:
    /// `poincare[(i * poincare_points + p) * 2 + {0, 1}]`.
    pub poincare: Vec<f64>,
    /// Series samples per trajectory (`settings.series_len()`).
    pub series_len: usize,
    /// `x` samples of the last `series_periods` periods: `series[i * series_len + s]`.
    pub series: Vec<f64>,
    /// Sum over the recorded periods of `ln(|d_end| / |d_start|)` of the tangent vector, per
    /// trajectory (0 when Lyapunov is off).
    pub lyapunov_log_sum: Vec<f64>,
    /// Periods that contributed to `lyapunov_log_sum`.
    pub lyapunov_periods: u32,
    /// State `[x, v]` at the end of the run, per trajectory.
    pub final_state: Vec<[f64; 2]>,
    /// Per trajectory.
    pub status: Vec<TrajectoryStatus>,
}

impl EnsembleSolution {
    /// The Poincaré points `[x, v]` of trajectory `i`, oldest first.
    pub fn poincare_of(&self, i: usize) -> impl Iterator<Item = [f64; 2]> + '_ {
        let p = &self.poincare[i * self.poincare_points * 2..(i + 1) * self.poincare_points * 2];
        p.chunks_exact(2).map(|c| [c[0], c[1]])
    }

    /// The series of trajectory `i`.
    pub fn series_of(&self, i: usize) -> &[f64] {
        &self.series[i * self.series_len..(i + 1) * self.series_len]
    }

    /// Largest Lyapunov exponent of trajectory `i`, per mesh period (`None` if not computed).
    pub fn lyapunov_per_period(&self, i: usize) -> Option<f64> {
        (self.lyapunov_periods > 0).then(|| self.lyapunov_log_sum[i] / self.lyapunov_periods as f64)
    }
}

/// Progress callback: called with the number of trajectory-periods completed so far.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// A place where ensembles are integrated.
pub trait Backend {
    /// Human-readable name, including the adapter for GPU backends (`cpu (rayon, 2 threads)`,
    /// `gpu: llvmpipe (LLVM 15.0.6, 256 bits) [Vulkan, Cpu]`).
    fn name(&self) -> String;

    /// Integrate every trajectory of `problem`. `progress` is called now and then.
    fn solve(&self, problem: &EnsembleProblem, progress: Progress) -> Result<EnsembleSolution>;
}

pub mod cpu;
pub use cpu::CpuBackend;
