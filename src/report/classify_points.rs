//! The classifier on a user's own data: Poincaré points `[x, v]` (and optionally the `x` series
//! sampled evenly over whole mesh periods, and a Lyapunov exponent) from a measurement or
//! another integrator, classified by exactly the rules `simulate` and `ensemble` use
//! ([`crate::analysis::classify()`]). The Python package's `classify()` calls this.

use crate::analysis::{classify, Classification};
use crate::backend::{EnsembleSolution, TrajectoryStatus};
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::{IntegrationSettings, ModelKind, Precision, TrajectoryParams};
use crate::error::{Error, Result};

/// A user's recorded trajectory, as the classifier reads it.
#[derive(Debug, Clone)]
pub struct UserPoints {
    /// Poincaré points `[x, v]` (dimensionless, one per mesh period), oldest first.
    pub poincare: Vec<[f64; 2]>,
    /// `x` sampled `samples_per_period` times per mesh period over whole periods (may be
    /// empty: then no spectrum, no dominant frequency).
    pub series: Vec<f64>,
    /// Samples per mesh period of `series`.
    pub samples_per_period: u32,
    /// Largest Lyapunov exponent per mesh period with the periods it was averaged over, when
    /// known (then the zero band of the estimate applies).
    pub lyapunov_per_period: Option<(f64, u32)>,
    /// Mesh frequency ratio `w_h` (converts the Lyapunov exponent to per unit `tau`).
    pub omega: f64,
    /// The precision the points carry (sets the return tolerance of the period detection).
    pub precision: Precision,
}

/// Classify `u` (its values checked first: finite, a series of whole periods).
pub fn classify_points(u: &UserPoints) -> Result<Classification> {
    if u.poincare.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "points",
            "a non-finite value",
            "finite numbers",
        ));
    }
    if u.series.iter().any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "series",
            "a non-finite value",
            "finite numbers",
        ));
    }
    if !u.series.is_empty()
        && (u.samples_per_period == 0 || u.series.len() % u.samples_per_period as usize != 0)
    {
        return Err(Error::invalid(
            "samples_per_period",
            u.samples_per_period,
            format!(
                ">= 1 and dividing the series length {} (whole mesh periods)",
                u.series.len()
            ),
        ));
    }
    crate::error::check_range("omega", u.omega, 1e-3, 100.0)?;
    let (lyap, lyap_periods) = match u.lyapunov_per_period {
        Some((l, p)) if !l.is_finite() || p == 0 => {
            return Err(Error::invalid(
                "lyapunov_per_period",
                crate::error::fmt_num(l),
                "finite, averaged over >= 1 periods",
            ))
        }
        Some((l, p)) => (l * p as f64, p),
        None => (0.0, 0),
    };
    let n = u.poincare.len() as u32;
    let ssp = if u.series.is_empty() {
        0
    } else {
        u.samples_per_period
    };
    let settings = IntegrationSettings {
        periods: n.max(1),
        transient: 0,
        poincare_points: n,
        series_samples_per_period: ssp,
        series_periods: (u.series.len() as u32).checked_div(ssp).unwrap_or(0),
        precision: u.precision,
        lyapunov: lyap_periods > 0,
        ..IntegrationSettings::default()
    };
    let params = TrajectoryParams {
        omega: u.omega,
        ..TrajectoryParams::study_light_load()
    };
    // The classifier reads the settings and the trajectory's `w_h`; the table is a stand-in.
    let table = StiffnessCurve::from_fn("constant", |_| 1.0).table(settings.steps_per_period)?;
    let problem =
        crate::dynamics::EnsembleProblem::single_of(ModelKind::Study, settings, 0.0, table, params);
    let solution = EnsembleSolution {
        len: 1,
        dim: 2,
        poincare_points: u.poincare.len(),
        poincare: u.poincare.iter().flatten().copied().collect(),
        series_len: u.series.len(),
        series: u.series.clone(),
        lyapunov_log_sum: vec![lyap],
        lyapunov_periods: lyap_periods,
        final_state: vec![u.poincare.last().map_or(vec![0.0, 0.0], |p| p.to_vec())],
        status: vec![TrajectoryStatus::Finished],
        // A user's own points carry no integrator statistics.
        window_samples: 0,
        stats: vec![],
    };
    Ok(classify(&solution, 0, &problem))
}
