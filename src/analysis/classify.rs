//! Regime classification of one trajectory from three independent pieces of evidence:
//! the Poincaré points (does the section repeat with a period `n`?), the largest Lyapunov
//! exponent (negative, zero or positive?) and the 0-1 test (`K` near 0 or 1?). The dominant
//! frequency of the spectrum is reported beside them.
//!
//! | Poincaré      | Lyapunov `lambda` (per period) | 0-1 `K`   | verdict          |
//! |---------------|--------------------------------|-----------|------------------|
//! | period `n`    | `<= +band`                     | any       | periodic(`n`)    |
//! | period `n`    | `> +band`                      | any       | unresolved       |
//! | no period     | `> +band`                      | `> 0.5`   | chaotic          |
//! | no period     | `> +band`                      | `<= 0.5`  | unresolved       |
//! | converging    | within `+-band`                | any       | unresolved       |
//! | no period     | within `+-band`                | `<= 0.5`  | quasi-periodic   |
//! | no period     | within `+-band`                | `> 0.5`   | unresolved       |
//! | no period     | `< -band`                      | any       | unresolved       |
//!
//! Why these thresholds:
//! * The period test uses the return tolerance of [`super::poincare`] (1e-6 relative in f64,
//!   1e-4 in f32): far below any visible spread of a torus or a chaotic band, far above the
//!   round-off of a converged orbit.
//! * `band` = [`super::lyapunov::zero_tolerance_per_period`]: the finite-time error `~C/N` of
//!   the exponent of a regular orbit (`+-0.01` per period for 500 periods).
//! * `K` splits at 0.5: GM's `K` tends to 0 or 1; with a few hundred section points regular
//!   motion gives `K` below about 0.3 and chaos above about 0.7, so 0.5 is the midpoint of the
//!   gap. With the Lyapunov exponent missing (`lyapunov = false`), `K` decides alone but only
//!   outside `[0.2, 0.8]`.
//! * A negative exponent without a repeating section means the orbit is still converging (a
//!   multiplier close to the unit circle) or has a period above [`super::poincare::MAX_PERIOD`]:
//!   the run is too short to tell, so it is unresolved rather than guessed.
//! * A periodic orbit next to a bifurcation has a multiplier close to the unit circle, so its
//!   exponent is close to zero and its section may not have closed yet: when the best return
//!   distance of the section falls by more than [`CONVERGING_RATIO`] between the earlier and
//!   the later half of the record, or stays below [`NEAR_CLOSURE`] of the section's spread, it
//!   is converging to a periodic orbit, and the verdict is unresolved (run too short) rather
//!   than quasi-periodic.
//! * Fewer than [`MIN_POINTS`] section points: unresolved (run too short).
//!
//! [`classify`] keeps no state and plans no FFT per call (the planner is cached per thread), so
//! it can be run under rayon for every trajectory of a large ensemble.

use super::{lyapunov, poincare, spectrum, zero_one};
use crate::backend::{EnsembleSolution, TrajectoryStatus};
use crate::dynamics::EnsembleProblem;
use serde::{Deserialize, Serialize};

/// Fewest Poincaré points that allow a verdict (three repetitions of a period-10 orbit).
pub const MIN_POINTS: usize = 30;

/// Dynamical regime of a trajectory: the one vocabulary of `simulate`, `reproduce` and the
/// ensemble's `trajectories.csv` / `summary.json` (ordered as reports list them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// The Poincaré section repeats with a period `n` (a period-`n` orbit).
    Periodic,
    /// No period, zero largest exponent, regular 0-1 test: motion on a torus.
    QuasiPeriodic,
    /// Positive largest exponent confirmed by the 0-1 test.
    Chaotic,
    /// The evidence disagrees or the run is too short to tell.
    Unresolved,
    /// The state left the divergence bound or became non-finite.
    Diverged,
}

impl Regime {
    /// The kebab-case name used in files (`quasi-periodic`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Regime::Periodic => "periodic",
            Regime::QuasiPeriodic => "quasi-periodic",
            Regime::Chaotic => "chaotic",
            Regime::Unresolved => "unresolved",
            Regime::Diverged => "diverged",
        }
    }

    /// All regimes, in the order reports list them.
    pub const ALL: [Regime; 5] = [
        Regime::Periodic,
        Regime::QuasiPeriodic,
        Regime::Chaotic,
        Regime::Unresolved,
        Regime::Diverged,
    ];

    /// The kebab-case name (as [`Regime::as_str`]).
    pub fn name(self) -> &'static str {
        self.as_str()
    }

    /// Parse a kebab-case name.
    pub fn parse(s: &str) -> Option<Regime> {
        Regime::ALL.into_iter().find(|c| c.as_str() == s)
    }

    /// Quasi-periodic or chaotic: what "non-periodic motion" counts.
    pub fn is_non_periodic(self) -> bool {
        matches!(self, Regime::QuasiPeriodic | Regime::Chaotic)
    }
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The verdict on one trajectory and the numbers behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// The regime.
    pub regime: Regime,
    /// Period in mesh periods when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Largest Lyapunov exponent per mesh period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// Largest Lyapunov exponent per unit nondimensional time `tau`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_tau: Option<f64>,
    /// 0-1 test `K` on the Poincaré `x` sequence.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
    /// Frequency of the strongest spectral line of `x`, in units of `w_h`: for a periodic
    /// orbit of period `n`, exactly `j / n` for its strongest harmonic `j` (from the series'
    /// last `n` periods, [`spectrum::dominant_harmonic_ratio`]); otherwise the strongest line
    /// of the Hann-windowed spectrum of the whole series, parabolically interpolated
    /// ([`spectrum::dominant_frequency_ratio`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_frequency_ratio: Option<f64>,
    /// One line: the evidence for the verdict.
    pub reason: String,
}

impl Classification {
    /// `periodic-3`, `quasi-periodic`, `chaotic`, ...: regime with the period where known.
    pub fn label(&self) -> String {
        match (self.regime, self.period) {
            (Regime::Periodic, Some(n)) => format!("periodic-{n}"),
            (r, _) => r.to_string(),
        }
    }
}

/// The thresholds in force for a problem (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Relative Poincaré return tolerance.
    pub return_tolerance_relative: f64,
    /// Largest period searched.
    pub max_period: usize,
    /// `|lambda|` per period below which the exponent counts as zero.
    pub lyapunov_zero_band_per_period: f64,
    /// `K` above which the 0-1 test indicates chaos.
    pub zero_one_split: f64,
    /// Fewest Poincaré points for a verdict.
    pub min_points: usize,
}

/// A section whose best return distance fell by more than this factor from the earlier to the
/// later half of the record is a periodic orbit still converging (a multiplier near the unit
/// circle, next to a bifurcation), not a torus, even with an exponent inside the zero band.
pub const CONVERGING_RATIO: f64 = 0.1;

/// A section whose every point returns, after some `n <= MAX_PERIOD`, to within this fraction
/// of the section's spread nearly closes: on a torus the `n`-th returns are of the order of the
/// spread times the distance of `n` times the rotation number from an integer, far larger for
/// any torus that can be seen; a value this small means a periodic orbit that has not
/// converged to the return tolerance yet (or a torus thinner than a thousandth of the section).
pub const NEAR_CLOSURE: f64 = 1e-3;

/// ... or to within this fraction of the state's scale (`max(1, |x|, |v|)`): catches a
/// whole section that is itself tiny (a period-1 orbit converging through a decaying
/// period-2 wobble at a period doubling).
pub const NEAR_CLOSURE_STATE: f64 = 1e-5;

/// `K` above which the 0-1 test counts as indicating chaos (with a Lyapunov exponent).
pub const ZERO_ONE_SPLIT: f64 = 0.5;
/// Without a Lyapunov exponent, `K` must be below this for quasi-periodic ...
pub const ZERO_ONE_REGULAR_ALONE: f64 = 0.2;
/// ... or above this for chaotic.
pub const ZERO_ONE_CHAOTIC_ALONE: f64 = 0.8;

/// The thresholds [`classify`] applies to `problem`'s trajectories.
pub fn thresholds(problem: &EnsembleProblem) -> Thresholds {
    let s = &problem.settings;
    let lyap_periods = if s.lyapunov { s.recorded_periods() } else { 0 };
    Thresholds {
        return_tolerance_relative: match s.precision {
            crate::dynamics::Precision::F64 => poincare::RETURN_TOLERANCE_F64,
            crate::dynamics::Precision::F32 => poincare::RETURN_TOLERANCE_F32,
        },
        max_period: poincare::MAX_PERIOD,
        lyapunov_zero_band_per_period: lyapunov::zero_tolerance_per_period(lyap_periods),
        zero_one_split: ZERO_ONE_SPLIT,
        min_points: MIN_POINTS,
    }
}

/// When the classifier runs the 0-1 test (its costliest part: ~100 µs on a 500-point
/// section, against a few µs for everything else but the spectrum).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZeroOne {
    /// Always, so that `zero_one_k` is reported for every trajectory (`simulate`).
    Always,
    /// Only where it can change the class: when the section has no period. A periodic
    /// section decides the class without it (the same class, period and exponent as with
    /// [`ZeroOne::Always`]; `zero_one_k` is then `None`). The ensemble runner's choice.
    WhenNeeded,
}

/// Classify trajectory `i` of `solution` (which solved `problem`). Never returns a NaN:
/// a diverged trajectory gives [`Regime::Diverged`] with every number `None`.
pub fn classify(
    solution: &EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
) -> Classification {
    classify_with(solution, i, problem, ZeroOne::Always)
}

/// [`classify`] with the 0-1 test run as `zero_one` says.
pub fn classify_with(
    solution: &EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
    zero_one: ZeroOne,
) -> Classification {
    verdict(solution, i, problem, zero_one).into_classification()
}

/// Which row of the table in the module documentation decided a [`Verdict`], with the numbers
/// its reason quotes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Why {
    DivergedBound(f64),
    NonFinite,
    TooShort(usize),
    PeriodicButUnstable(u32),
    Periodic(u32),
    Chaotic(f64),
    ChaosButRegularK,
    Closing(poincare::NearestReturn, f64),
    QuasiPeriodic(f64),
    QuasiButChaoticK,
    Attracting,
    RegularKAlone,
    ChaoticKAlone,
    UndecidedKAlone,
}

/// The classifier's verdict on one trajectory before its one-line reason is written: the
/// regime and the numbers of a [`Classification`]. The ensemble keeps only these (formatting a
/// reason costs about as much as the rest of the verdict for a periodic orbit);
/// [`Verdict::into_classification`] writes the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The regime.
    pub regime: Regime,
    /// Period in mesh periods when periodic.
    pub period: Option<u32>,
    /// Largest Lyapunov exponent.
    pub lyapunov: Option<lyapunov::LyapunovEstimate>,
    /// 0-1 test `K` on the Poincaré `x` sequence (when run).
    pub zero_one_k: Option<f64>,
    /// See [`Classification::dominant_frequency_ratio`].
    pub dominant_frequency_ratio: Option<f64>,
    why: Why,
    /// Absolute Poincaré return tolerance.
    tol: f64,
    /// Lyapunov zero band, per period.
    band: f64,
    zero_one: ZeroOne,
}

impl Verdict {
    /// The classification with its reason.
    pub fn into_classification(self) -> Classification {
        let reason = self.reason();
        Classification {
            regime: self.regime,
            period: self.period,
            lyapunov_per_period: self.lyapunov.map(|l| l.per_period),
            lyapunov_per_tau: self.lyapunov.map(|l| l.per_tau),
            zero_one_k: self.zero_one_k,
            dominant_frequency_ratio: self.dominant_frequency_ratio,
            reason,
        }
    }

    /// One line: the evidence for the verdict.
    pub fn reason(&self) -> String {
        let (tol, band) = (self.tol, self.band);
        let lam_txt = self
            .lyapunov
            .map(|l| {
                format!(
                    "lambda = {:+.4}/period (zero band +-{band:.4})",
                    l.per_period
                )
            })
            .unwrap_or_else(|| "no Lyapunov exponent".into());
        let k_txt = match self.zero_one_k {
            Some(k) => format!("0-1 K = {k:.3}"),
            None if matches!(self.why, Why::Periodic(_) | Why::PeriodicButUnstable(_))
                && self.zero_one == ZeroOne::WhenNeeded =>
            {
                "no 0-1 test (not needed: the section is periodic)".to_string()
            }
            None => format!("no 0-1 test (< {} points)", zero_one::MIN_SAMPLES),
        };
        let max_p = poincare::MAX_PERIOD;
        match self.why {
            Why::DivergedBound(bound) => {
                format!("|x| or |v| exceeded the divergence bound {bound} (or became non-finite)")
            }
            Why::NonFinite => "non-finite values in the recorded points or series".into(),
            Why::TooShort(n) => {
                format!("run too short: {n} Poincaré points (need >= {MIN_POINTS}); {lam_txt}")
            }
            Why::PeriodicButUnstable(n) => format!(
                "evidence disagrees: section repeats with period {n} (tol {tol:.1e}) but {lam_txt}"
            ),
            Why::Periodic(n) => {
                format!("section repeats every {n} period(s) to {tol:.1e}; {lam_txt}; {k_txt}")
            }
            Why::Chaotic(extent) => {
                format!("no period <= {max_p}; {lam_txt} > 0; {k_txt}; section spread {extent:.3}")
            }
            Why::ChaosButRegularK => {
                format!("evidence disagrees: {lam_txt} > 0 but {k_txt} (regular)")
            }
            Why::Closing(r, extent) => format!(
                "run too short: the section nearly closes with period {} (returns \
                 {:.1e} -> {:.1e} over the record, section spread {extent:.2e}, \
                 tolerance {tol:.1e}): a periodic orbit still converging next to a \
                 bifurcation, or a torus too thin to tell; {lam_txt}",
                r.period, r.early, r.late
            ),
            Why::QuasiPeriodic(extent) => {
                format!("no period <= {max_p}; {lam_txt} ~ 0; {k_txt}; section spread {extent:.3}")
            }
            Why::QuasiButChaoticK => {
                format!("evidence disagrees: {lam_txt} ~ 0 but {k_txt} (chaotic)")
            }
            Why::Attracting => format!(
                "run too short: {lam_txt} < 0 (attracting) but the section does not repeat \
                 within {max_p} periods to {tol:.1e} (still converging, or period > {max_p})"
            ),
            Why::RegularKAlone => format!("no period; {k_txt} (regular, no Lyapunov exponent)"),
            Why::ChaoticKAlone => format!("no period; {k_txt} (chaotic, no Lyapunov exponent)"),
            Why::UndecidedKAlone => {
                format!("no period and {k_txt}: not decisive without an exponent")
            }
        }
    }
}

/// The verdict of [`classify_with`] on trajectory `i`, without writing its reason.
pub fn verdict(
    solution: &EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
    zero_one: ZeroOne,
) -> Verdict {
    let mut v = Verdict {
        regime: Regime::Diverged,
        period: None,
        lyapunov: None,
        zero_one_k: None,
        dominant_frequency_ratio: None,
        why: Why::DivergedBound(problem.settings.divergence_bound),
        tol: 0.0,
        band: f64::INFINITY,
        zero_one,
    };
    if solution.status[i] == TrajectoryStatus::Diverged {
        return v;
    }
    // The section of the whole state (any dimension; `[x, v]` for the 1-DOF models).
    let series = if solution.series_len > 0 {
        solution.series_of(i)
    } else {
        &[][..]
    };
    if !super::all_finite(solution.section_values_of(i)) || !super::all_finite(series) {
        v.why = Why::NonFinite;
        return v;
    }
    let points: Vec<&[f64]> = solution.section_of(i).collect();
    let lyap = lyapunov::estimate(solution, i, problem);
    let tol = poincare::return_tolerance(&points, problem.settings.precision);
    let period = poincare::detect_period(&points, tol);
    let ssp = problem.settings.series_samples_per_period;
    let dominant = match period {
        // A periodic section: the strongest harmonic of the orbit's last period, exactly.
        Some(n) if ssp > 0 && series.len() >= n as usize * ssp as usize => {
            let len = n as usize * ssp as usize;
            spectrum::dominant_harmonic_ratio(&series[series.len() - len..], ssp, n)
        }
        _ if !series.is_empty() && ssp > 0 => spectrum::dominant_frequency_ratio(series, ssp),
        _ => None,
    };
    let k = if period.is_none() || zero_one == ZeroOne::Always {
        zero_one::zero_one_k(&poincare::xs(&points), tol)
    } else {
        None
    };
    let band = lyap
        .map(|l| lyapunov::zero_tolerance_per_period(l.periods))
        .unwrap_or(f64::INFINITY);
    v = Verdict {
        regime: Regime::Unresolved,
        period: None,
        lyapunov: lyap,
        zero_one_k: k,
        dominant_frequency_ratio: dominant,
        why: Why::TooShort(points.len()),
        tol,
        band,
        zero_one,
    };
    if points.len() < MIN_POINTS {
        return v;
    }
    let extent = || poincare::extent(&points);
    let (regime, why) = match (period, lyap) {
        (Some(n), Some(l)) if l.per_period > band => {
            (Regime::Unresolved, Why::PeriodicButUnstable(n))
        }
        (Some(n), _) => (Regime::Periodic, Why::Periodic(n)),
        (None, Some(l)) => {
            let chaos_k = k.map(|k| k > ZERO_ONE_SPLIT);
            if l.per_period > band {
                if chaos_k != Some(false) {
                    (Regime::Chaotic, Why::Chaotic(extent()))
                } else {
                    (Regime::Unresolved, Why::ChaosButRegularK)
                }
            } else if l.per_period >= -band {
                let extent = extent();
                let state_scale = points
                    .iter()
                    .map(|p| p.iter().map(|v| v.abs()).fold(0.0, f64::max))
                    .fold(1.0_f64, f64::max);
                let closing = poincare::first_return(&points, |r| {
                    r.late < CONVERGING_RATIO * r.early
                        || r.late <= NEAR_CLOSURE * extent
                        || r.late <= NEAR_CLOSURE_STATE * state_scale
                });
                if let Some(r) = closing {
                    (Regime::Unresolved, Why::Closing(r, extent))
                } else if chaos_k != Some(true) {
                    (Regime::QuasiPeriodic, Why::QuasiPeriodic(extent))
                } else {
                    (Regime::Unresolved, Why::QuasiButChaoticK)
                }
            } else {
                (Regime::Unresolved, Why::Attracting)
            }
        }
        (None, None) => match k {
            Some(kv) if kv < ZERO_ONE_REGULAR_ALONE => (Regime::QuasiPeriodic, Why::RegularKAlone),
            Some(kv) if kv > ZERO_ONE_CHAOTIC_ALONE => (Regime::Chaotic, Why::ChaoticKAlone),
            _ => (Regime::Unresolved, Why::UndecidedKAlone),
        },
    };
    v.regime = regime;
    v.why = why;
    if regime == Regime::Periodic {
        v.period = period;
    }
    v
}
