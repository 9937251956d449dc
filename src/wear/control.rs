//! The wear step's error control: one controller for every wear loop (`gearwear wear`'s
//! quasi-static run, [`super::adaptive_history`], and the wear–dynamics loops of
//! [`super::dynamic::adaptive`] and the scenario ensembles), so "a step" and "`--wear-tol`"
//! mean the same in every command.
//!
//! The loop integrates `dD/dN = k_w R(D)` (`D` the profiles' depths, `R` the depth rate of the
//! current load sharing) with the explicit Euler / Heun pair of order 1(2) (Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.4): the error estimate of a step is `|D_H - D_E|` (max norm
//! over both flanks' nodes) and the Heun solution is kept. A step is accepted when the estimate
//! is at most `tol max(max D_H, delta)` (`delta` the absolute floor, a mesh deflection); the next
//! step is `h min(GROWTH_LIMIT, max(SHRINK_LIMIT, SAFETY r^(-1/2)))`, `r` the estimate over the
//! tolerance (the estimate is `O(h^2)`).

use serde::{Deserialize, Serialize};

/// Default `--wear-tol`: the local error per step relative to the largest depth.
pub const DEFAULT_WEAR_TOL: f64 = 0.01;
/// Largest step growth per accepted step.
pub const GROWTH_LIMIT: f64 = 4.0;
/// Largest step shrink per step.
pub const SHRINK_LIMIT: f64 = 0.2;
/// Safety factor of the controller.
pub const SAFETY: f64 = 0.8;
/// The first step adds this fraction of the deflection floor at the unworn rate.
pub const FIRST_STEP_DEFLECTION_FRACTION: f64 = 0.1;
/// Smallest step, as a fraction of the run's cycles (below it a step is accepted with its
/// error recorded, and the run is reported as not converged).
pub const MIN_STEP_OF_RUN: f64 = 1e-9;

/// The controller's counts.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Force evaluations (dynamic solves with dynamics, load-sharing evaluations without),
    /// bisections included.
    pub evaluations: usize,
    /// Of those, in the transition bisections.
    pub bisection_evaluations: usize,
    /// Smallest and largest accepted step, cycles.
    pub step_cycles_range: [f64; 2],
    /// Steps accepted at the smallest step with their error above the tolerance.
    pub forced_accepts: usize,
    /// Largest accepted local error estimate over its tolerance.
    pub max_error_ratio: f64,
    /// Sum of the accepted local error estimates (an upper estimate of the global error of
    /// the Euler solution; the Heun one kept is more accurate), um.
    pub error_sum_um: f64,
}

impl StepStats {
    /// Counts before the first step (the step range empty).
    pub fn new() -> StepStats {
        StepStats {
            step_cycles_range: [f64::INFINITY, 0.0],
            ..StepStats::default()
        }
    }

    /// Record an accepted step of `h` cycles with error estimate `err_m` at ratio `ratio`.
    pub fn accept(&mut self, h: f64, err_m: f64, ratio: f64) {
        self.accepted += 1;
        self.max_error_ratio = self.max_error_ratio.max(ratio);
        self.error_sum_um += 1e6 * err_m;
        self.step_cycles_range[0] = self.step_cycles_range[0].min(h);
        self.step_cycles_range[1] = self.step_cycles_range[1].max(h);
    }
}

/// Largest depth of a state's two profiles `[driving, driven]`, m (the tolerance's scale).
pub fn max_depth_of(profiles: [&[f64]; 2]) -> f64 {
    profiles[0]
        .iter()
        .chain(profiles[1])
        .copied()
        .fold(0.0, f64::max)
}

/// Largest pointwise difference of two states' profiles `[driving, driven]`, m (the max norm
/// of the error estimate).
pub fn max_diff_of(a: [&[f64]; 2], b: [&[f64]; 2]) -> f64 {
    a[0].iter()
        .zip(b[0])
        .chain(a[1].iter().zip(b[1]))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The estimate `err_m` over its tolerance `tol max(max_depth_m, floor_m)`.
pub fn error_ratio(err_m: f64, max_depth_m: f64, floor_m: f64, tol: f64) -> f64 {
    err_m / (tol * max_depth_m.max(floor_m))
}

/// The factor of the next step after a step with error ratio `ratio` (accepted or not).
pub fn step_factor(ratio: f64) -> f64 {
    if ratio > 0.0 {
        (SAFETY * ratio.powf(-0.5)).clamp(SHRINK_LIMIT, GROWTH_LIMIT)
    } else {
        GROWTH_LIMIT
    }
}

/// The first step, cycles: `FIRST_STEP_DEFLECTION_FRACTION floor_m` of depth at the largest
/// unworn depth rate `rate_m_per_cycle`, within `[MIN_STEP_OF_RUN cycles, cycles]` (the whole
/// run where nothing wears).
pub fn first_step_cycles(rate_m_per_cycle: f64, floor_m: f64, cycles: f64) -> f64 {
    if rate_m_per_cycle > 0.0 {
        (FIRST_STEP_DEFLECTION_FRACTION * floor_m / rate_m_per_cycle)
            .clamp(MIN_STEP_OF_RUN * cycles, cycles)
    } else {
        cycles
    }
}

/// The relative error a verdict accepts (max norm over the largest depth).
pub const CONVERGED_RELATIVE: f64 = 0.01;

/// A run's verdict `(converged, percent, words)`. `forced_accepts` and `max_error_ratio` are
/// its [`StepStats`]; `check` the quarter-tolerance rerun's `(relative difference of the final
/// profiles, same regimes)`. With the check the global error is estimated as 4/3 of the
/// difference (the global error is proportional to the tolerance: order 1, measured in
/// tests/suite/adaptive_wear.rs) and must be within [`CONVERGED_RELATIVE`], the regimes the same;
/// without, every step within its tolerance. `step` names a step in the words ("block").
pub fn verdict(
    forced_accepts: usize,
    max_error_ratio: f64,
    tol: f64,
    check: Option<(f64, bool)>,
    step: &str,
) -> (bool, f64, String) {
    let mut why = Vec::new();
    if forced_accepts > 0 {
        why.push(format!(
            "{forced_accepts} steps accepted at the smallest step above the tolerance"
        ));
    }
    let Some((relative_difference, regimes_match)) = check else {
        let pct = 100.0 * tol * max_error_ratio.min(1.0);
        return if why.is_empty() {
            (
                true,
                pct,
                format!(
                    "local error per {step} within {pct:.2} % of the largest depth (--wear-tol); \
                     --check-convergence measures the global error"
                ),
            )
        } else {
            (false, pct, format!("NOT converged: {}", why.join("; ")))
        };
    };
    let pct = 100.0 * relative_difference * 4.0 / 3.0;
    if pct > 100.0 * CONVERGED_RELATIVE {
        why.push(format!(
            "the run at a quarter of the tolerance differs by {:.2} % of the largest depth \
             (lower --wear-tol)",
            100.0 * relative_difference
        ));
    }
    if !regimes_match {
        why.push(
            "the run at a quarter of the tolerance meets other regimes (lower --wear-tol)".into(),
        );
    }
    if why.is_empty() {
        (
            true,
            pct,
            format!(
                "converged to {pct:.2} % of the largest depth (against the run at a quarter of \
                 the tolerance)"
            ),
        )
    } else {
        (false, pct, format!("NOT converged: {}", why.join("; ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The controller's rule by hand: an error at the tolerance shrinks by the safety factor,
    /// a tiny one grows by the limit, a huge one shrinks by the limit; r = 1/4 gives
    /// 0.8 * 2 = 1.6 (the estimate is O(h^2)).
    #[test]
    fn step_factor_by_hand() {
        assert_eq!(step_factor(1.0), SAFETY);
        assert_eq!(step_factor(0.0), GROWTH_LIMIT);
        assert_eq!(step_factor(1e-12), GROWTH_LIMIT);
        assert_eq!(step_factor(1e6), SHRINK_LIMIT);
        assert!((step_factor(0.25) - 1.6).abs() < 1e-15);
        // The floor applies below it (to the rounding of the division).
        assert!((error_ratio(2e-6, 1e-4, 5e-5, 0.01) - 2.0).abs() < 1e-12);
        assert!((error_ratio(2e-6, 1e-5, 5e-5, 0.01) - 4.0).abs() < 1e-12);
        assert_eq!(first_step_cycles(0.0, 1e-5, 1e7), 1e7);
        assert!((first_step_cycles(1e-12, 1e-5, 1e7) - 1e6).abs() < 1e-6);
    }
}
