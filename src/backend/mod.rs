//! Where an [`EnsembleProblem`] is solved. Every backend takes the same problem and returns the
//! same [`EnsembleSolution`]; swapping CPU for GPU changes one argument.

#[cfg(feature = "gpu")]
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
    /// State dimension `N` of the model (components 0 and 1 are the headline `x`, `x'`).
    pub dim: usize,
    /// Poincaré points kept per trajectory (`settings.poincare_points`).
    pub poincare_points: usize,
    /// The whole state at the last `poincare_points` stroboscopic points, oldest first:
    /// component `c` of point `p` of trajectory `i` at `poincare[(i * poincare_points + p) * dim + c]`.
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
    /// The state (`dim` components) at the end of the run, per trajectory.
    pub final_state: Vec<Vec<f64>>,
    /// Per trajectory.
    pub status: Vec<TrajectoryStatus>,
}

impl EnsembleSolution {
    /// The headline pair `[x, x']` of the Poincaré points of trajectory `i`, oldest first.
    pub fn poincare_of(&self, i: usize) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.section_of(i).map(|c| [c[0], c[1]])
    }

    /// The whole-state Poincaré points of trajectory `i` (`dim` components each), oldest first.
    pub fn section_of(&self, i: usize) -> impl Iterator<Item = &[f64]> + '_ {
        let w = self.poincare_points * self.dim;
        self.poincare[i * w..(i + 1) * w].chunks_exact(self.dim)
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
