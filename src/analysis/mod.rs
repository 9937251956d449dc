//! Analysis of integrated trajectories: Poincaré sections, spectra, Lyapunov exponents, the 0-1
//! test for chaos, Floquet multipliers, and the regime classification built on them.
//!
//! Everything here reads an [`EnsembleSolution`] (what any backend returns) and the
//! [`EnsembleProblem`] it solved, so one classifier serves `simulate`, `ensemble` and
//! `reproduce`, on CPU and GPU results alike.
//!
//! * [`poincare`]: the stroboscopic points and the detection of a period-`n` orbit.
//! * [`spectrum`]: Hann-windowed amplitude spectrum (rustfft), frequency in units of `w_h`.
//! * [`lyapunov`]: the largest exponent from the backend's tangent log sums.
//! * [`zero_one`]: Gottwald & Melbourne's 0-1 test (correlation method, median over `c`).
//! * [`floquet`]: monodromy matrix and multipliers of a detected periodic orbit.
//! * [`classify`](mod@classify): periodic(n) / quasi-periodic / chaotic / unresolved / diverged.

pub mod classify;
pub mod floquet;
pub mod lyapunov;
pub mod poincare;
pub mod spectrum;
pub mod zero_one;

pub use classify::{
    classify, classify_with, thresholds, verdict, Classification, Regime, Thresholds, Verdict,
    ZeroOne,
};
pub use floquet::{floquet_multipliers, FloquetResult};
pub use lyapunov::LyapunovEstimate;
pub use spectrum::{Peak, Spectrum};

use crate::backend::{EnsembleSolution, TrajectoryStatus};
use crate::dynamics::EnsembleProblem;
use serde::Serialize;

/// Whether every value is finite. Branch-free within chunks of 16 (the classifier checks a
/// 4096-sample series per trajectory; an early exit per element made that a chain of
/// unpredictable branches), exiting early between chunks.
pub fn all_finite(v: &[f64]) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    let bad = |x: &f64| (x.to_bits() & EXP == EXP) as u64;
    let chunks = v.chunks_exact(16);
    if chunks.remainder().iter().any(|x| bad(x) != 0) {
        return false;
    }
    chunks
        .into_iter()
        .all(|c| c.iter().fold(0, |a, x| a | bad(x)) == 0)
}

/// Everything known about one trajectory: the classification plus the data behind it
/// (Poincaré points, spectrum and its peaks, Floquet multipliers of a periodic orbit).
/// What `simulate` prints and writes; costlier than [`classify()`] alone (Floquet integration
/// and the full spectrum are kept).
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryAnalysis {
    /// The verdict and its evidence.
    pub classification: Classification,
    /// Recorded Poincaré points `[x, v]`, oldest first (empty when diverged).
    pub poincare: Vec<[f64; 2]>,
    /// Amplitude spectrum of the recorded series (`None` without a series or when diverged).
    #[serde(skip)]
    pub spectrum: Option<Spectrum>,
    /// The strongest spectral lines, strongest first (frequency in units of `w_h`).
    pub peaks: Vec<Peak>,
    /// Floquet multipliers of the detected periodic orbit (`None` unless periodic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet: Option<FloquetResult>,
}

/// Analyse trajectory `i` of `solution` completely (see [`TrajectoryAnalysis`]).
pub fn analyse(
    solution: &EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
) -> TrajectoryAnalysis {
    let classification = classify(solution, i, problem);
    if solution.status[i] == TrajectoryStatus::Diverged || classification.regime == Regime::Diverged
    {
        return TrajectoryAnalysis {
            classification,
            poincare: Vec::new(),
            spectrum: None,
            peaks: Vec::new(),
            floquet: None,
        };
    }
    let poincare: Vec<[f64; 2]> = solution.poincare_of(i).collect();
    let ssp = problem.settings.series_samples_per_period;
    let spectrum = if solution.series_len > 0 && ssp > 0 {
        Some(spectrum::spectrum(solution.series_of(i), ssp))
    } else {
        None
    };
    let peaks = spectrum
        .as_ref()
        .map(|s| s.peaks(spectrum::PEAK_RELATIVE_THRESHOLD, spectrum::MAX_PEAKS))
        .unwrap_or_default();
    let floquet = match (classification.regime, classification.period) {
        (Regime::Periodic, Some(n)) => solution
            .section_of(i)
            .last()
            .and_then(|p| floquet_multipliers(problem, i, p, n).ok()),
        _ => None,
    };
    TrajectoryAnalysis {
        classification,
        poincare,
        spectrum,
        peaks,
        floquet,
    }
}
