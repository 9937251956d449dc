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
    /// Samples in each trajectory's statistics window (`settings.window_samples()`).
    pub window_samples: usize,
    /// The statistics the integrator accumulated over the series window, [`STATS`] values
    /// per trajectory in the working precision's arithmetic (see [`stat`]); empty when
    /// there is no window. Read them through [`EnsembleSolution::summary_of`].
    pub stats: Vec<f64>,
}

/// Raw per-trajectory statistics accumulated by the integrators (CPU driver and WGSL driver,
/// the same operations) at every series sample `x_k` of the window, with the mesh forces
/// `[drive, back]` of the model's `contact_forces` at the same state and node.
pub mod stat {
    /// `x` at the first sample (the shift of the sums, against cancellation in f32).
    pub const X_REF: usize = 0;
    /// Smallest `x`.
    pub const X_MIN: usize = 1;
    /// Largest `x`.
    pub const X_MAX: usize = 2;
    /// `sum_k (x_k - x_ref)`.
    pub const SUM: usize = 3;
    /// `sum_k (x_k - x_ref)^2` (accumulated as `madd(d, d, acc)`).
    pub const SUM_SQ: usize = 4;
    /// Largest drive-side mesh force (units of `K_m l`; 0 if never loaded).
    pub const FORCE_MAX: usize = 5;
    /// Samples with no flank loaded (drive and back force both 0): contact loss.
    pub const LOSS: usize = 6;
    /// Samples with the back flanks in contact (back force < 0).
    pub const BACK: usize = 7;
}

/// Number of raw statistics per trajectory ([`stat`]).
pub const STATS: usize = 8;

/// The statistics of one trajectory over its series window, from the integrator's
/// reduction ([`EnsembleSolution::summary_of`]); nondimensional (`x` in units of `l`, forces
/// in units of `K_m l`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Samples in the window.
    pub samples: usize,
    /// Mean of `x`.
    pub mean: f64,
    /// RMS of `x` about its mean.
    pub rms: f64,
    /// Smallest `x`.
    pub min: f64,
    /// Largest `x`.
    pub max: f64,
    /// Largest drive-side mesh force.
    pub force_max: f64,
    /// Fraction of the samples with contact loss (no flank loaded).
    pub contact_loss_fraction: f64,
    /// Fraction of the samples with the back flanks in contact.
    pub back_contact_fraction: f64,
}

impl Summary {
    /// Peak-to-peak of `x`.
    pub fn peak_to_peak(&self) -> f64 {
        self.max - self.min
    }

    /// The summary of raw statistics `st` over `samples` samples.
    pub fn from_raw(st: &[f64], samples: usize) -> Self {
        let n = samples as f64;
        let m = st[stat::SUM] / n;
        Summary {
            samples,
            mean: st[stat::X_REF] + m,
            rms: (st[stat::SUM_SQ] / n - m * m).max(0.0).sqrt(),
            min: st[stat::X_MIN],
            max: st[stat::X_MAX],
            force_max: st[stat::FORCE_MAX],
            contact_loss_fraction: st[stat::LOSS] / n,
            back_contact_fraction: st[stat::BACK] / n,
        }
    }
}

impl EnsembleSolution {
    /// The headline pair `[x, x']` of the Poincaré points of trajectory `i`, oldest first.
    pub fn poincare_of(&self, i: usize) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.section_of(i).map(|c| [c[0], c[1]])
    }

    /// The whole-state Poincaré points of trajectory `i` (`dim` components each), oldest first.
    pub fn section_of(&self, i: usize) -> impl Iterator<Item = &[f64]> + '_ {
        self.section_values_of(i).chunks_exact(self.dim)
    }

    /// The whole-state Poincaré points of trajectory `i` as one slice (`dim` values per point,
    /// oldest first).
    pub fn section_values_of(&self, i: usize) -> &[f64] {
        let w = self.poincare_points * self.dim;
        &self.poincare[i * w..(i + 1) * w]
    }

    /// The series of trajectory `i`.
    pub fn series_of(&self, i: usize) -> &[f64] {
        &self.series[i * self.series_len..(i + 1) * self.series_len]
    }

    /// The integrator's statistics of trajectory `i` over its series window, or `None` when
    /// there was no window (no series samples) or the trajectory diverged.
    pub fn summary_of(&self, i: usize) -> Option<Summary> {
        if self.window_samples == 0
            || self.stats.is_empty()
            || self.status[i] == TrajectoryStatus::Diverged
        {
            return None;
        }
        Some(Summary::from_raw(
            &self.stats[i * STATS..(i + 1) * STATS],
            self.window_samples,
        ))
    }

    /// Largest Lyapunov exponent of trajectory `i`, per mesh period (`None` if not computed).
    pub fn lyapunov_per_period(&self, i: usize) -> Option<f64> {
        (self.lyapunov_periods > 0).then(|| self.lyapunov_log_sum[i] / self.lyapunov_periods as f64)
    }
}

/// Progress callback: called with the number of trajectory-periods completed so far.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// A place where ensembles are integrated. `Sync`: the ensemble runner may solve one batch on a
/// thread of its own while it writes the previous one ([`Backend::leaves_host_idle`]).
pub trait Backend: Sync {
    /// Human-readable name, including the adapter for GPU backends (`cpu (rayon, 2 threads)`,
    /// `gpu: llvmpipe (LLVM 15.0.6, 256 bits) [Vulkan, Cpu]`).
    fn name(&self) -> String;

    /// Integrate every trajectory of `problem`. `progress` is called now and then.
    fn solve(&self, problem: &EnsembleProblem, progress: Progress) -> Result<EnsembleSolution>;

    /// Whether a solve leaves the host's cores idle (a hardware GPU: the host waits on the
    /// device), so that the ensemble runner does the previous batch's host work beside it.
    /// `false` for the CPU backend and software GPU adapters (lavapipe), whose solves occupy
    /// every core already.
    fn leaves_host_idle(&self) -> bool {
        false
    }
}

pub mod cpu;
pub use cpu::CpuBackend;
