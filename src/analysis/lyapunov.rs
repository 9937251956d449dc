//! The largest Lyapunov exponent from the tangent log sums a backend returns.
//!
//! The backends integrate the tangent equation `d'' + 2 xi d' + kbar(tau) f'(x) d = 0` beside
//! the state and renormalise it every mesh period, adding `ln |d|` for each period after the
//! transient (physics.md §5). The exponent per mesh period is the mean of those logs; per unit
//! `tau` it is that divided by `T = 2 pi / w_h`.
//!
//! The two exponents of this 2-D non-autonomous system sum to `-2 xi` per unit `tau` (the
//! trace of the Jacobian is `-2 xi` everywhere), so a bounded attractor has `lambda_1 >= -xi`
//! with equality for a linear oscillator; `lambda_1 > 0` is chaos, `lambda_1 = 0` a torus.

use crate::backend::{EnsembleSolution, TrajectoryStatus};
use crate::dynamics::EnsembleProblem;
use serde::Serialize;

/// Largest Lyapunov exponent of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovEstimate {
    /// Per mesh period (`ln` growth of the tangent per period).
    pub per_period: f64,
    /// Per unit nondimensional time `tau`.
    pub per_tau: f64,
    /// Periods averaged.
    pub periods: u32,
}

/// The exponent of trajectory `i`, or `None` when it was not computed, the trajectory
/// diverged, or the sum is not finite.
pub fn estimate(
    solution: &EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
) -> Option<LyapunovEstimate> {
    if solution.status[i] == TrajectoryStatus::Diverged || solution.lyapunov_periods == 0 {
        return None;
    }
    let per_period = solution.lyapunov_per_period(i)?;
    let omega = problem.trajectories[i].omega;
    let per_tau = per_period * omega / std::f64::consts::TAU;
    (per_period.is_finite() && per_tau.is_finite()).then_some(LyapunovEstimate {
        per_period,
        per_tau,
        periods: solution.lyapunov_periods,
    })
}

/// The band `|lambda| <= tolerance` (per mesh period) within which a finite-time estimate over
/// `periods` periods cannot be told from zero.
///
/// For a regular orbit `ln |d_N|` stays within a bounded distance `C` of `N lambda` (the
/// tangent's oscillation about its mean growth, the log of how far the tangent map of a torus
/// stretches and folds a vector before it returns), so the estimate's error is about `C / N`.
/// `C` is a few units unless the torus is strongly sheared; we take `C = 5`, and never less
/// than 0.005 per period (1.6 % of the damping's own scale `xi T = 0.31` at the study's
/// values), so `N = 500` periods give a band of `+-0.01` per period. The test suite's linear
/// case shows the other side: a periodic orbit's estimate is within `3e-5` per unit `tau` of
/// its exact exponent, far inside the band.
pub fn zero_tolerance_per_period(periods: u32) -> f64 {
    if periods == 0 {
        return f64::INFINITY;
    }
    (5.0 / periods as f64).max(0.005)
}
