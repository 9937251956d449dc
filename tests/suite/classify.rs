//! The classifier on constructed solutions: the evidence (Poincaré points, series, Lyapunov
//! log sums) is written directly into an `EnsembleSolution`, so each verdict is checked
//! against a known answer without integrating anything.

use gearwear::analysis::{classify, Regime};
use gearwear::backend::{EnsembleSolution, TrajectoryStatus};
use gearwear::dynamics::{EnsembleProblem, IntegrationSettings, StiffnessNodes, TrajectoryParams};
use std::f64::consts::TAU;

const SSP: u32 = 16;

/// A problem of one trajectory (w_h = 1, T = 2 pi) with `points` recorded periods.
fn problem(points: u32) -> EnsembleProblem {
    let settings = IntegrationSettings {
        steps_per_period: 128,
        periods: 2 * points,
        transient: points,
        poincare_points: points,
        series_samples_per_period: SSP,
        series_periods: points.min(256),
        ..IntegrationSettings::default()
    };
    EnsembleProblem::single(
        settings,
        0.0,
        StiffnessNodes::constant(128, 1.0).unwrap(),
        TrajectoryParams::study_light_load(),
    )
}

/// A solution whose trajectory follows `x(t)` (t in mesh periods), with Poincaré points at
/// integer t (v = dx/dt / (2 pi), i.e. per unit tau for w_h = 1) and Lyapunov exponent
/// `lambda` per period.
fn solution(prob: &EnsembleProblem, x: impl Fn(f64) -> f64, lambda: f64) -> EnsembleSolution {
    let s = &prob.settings;
    let k = s.poincare_points as usize;
    let start = s.transient as f64;
    let mut poincare = Vec::new();
    for p in 0..k {
        let t = start + p as f64 + 1.0;
        let d = 1e-6;
        poincare.push(x(t));
        poincare.push((x(t + d) - x(t - d)) / (2.0 * d) / TAU);
    }
    let sp = s.series_periods as usize;
    let first = s.periods as usize - sp;
    let series = (0..sp * SSP as usize)
        .map(|m| x(first as f64 + m as f64 / SSP as f64))
        .collect();
    EnsembleSolution {
        len: 1,
        dim: 2,
        poincare_points: k,
        poincare,
        series_len: s.series_len(),
        series,
        lyapunov_log_sum: vec![lambda * s.recorded_periods() as f64],
        lyapunov_periods: s.recorded_periods(),
        final_state: vec![vec![0.0, 0.0]],
        status: vec![TrajectoryStatus::Finished],
        window_samples: 0,
        stats: vec![],
    }
}

/// Logistic map r = 4 from x0, as a sequence with index p (its exponent is ln 2 per step).
fn logistic(n: usize, x0: f64) -> Vec<f64> {
    let mut x = x0;
    (0..n)
        .map(|_| {
            x = 4.0 * x * (1.0 - x);
            x
        })
        .collect()
}

#[test]
fn one_sine_is_period_one() {
    let prob = problem(500);
    // Damped linear oscillator's steady state: exponent -xi T = -0.314 per period.
    let sol = solution(&prob, |t| 0.6 + 0.2 * (TAU * t + 0.3).sin(), -0.314);
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Periodic, "{}", c.reason);
    assert_eq!(c.period, Some(1));
    // The line sits exactly on a bin (256 periods): frequency 1 w_h to 1e-9.
    assert!((c.dominant_frequency_ratio.unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(c.zero_one_k, Some(0.0));
    assert!((c.lyapunov_per_tau.unwrap() - (-0.314 / TAU)).abs() < 1e-12);
}

#[test]
fn sub_harmonic_sine_is_period_five() {
    let prob = problem(500);
    // The study's "dominant peak at 0.2 w_h": a period-5 orbit.
    let sol = solution(
        &prob,
        |t| 0.6 + 0.05 * (TAU * t).sin() + 0.3 * (TAU * t / 5.0).cos(),
        -0.05,
    );
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.label(), "periodic-5", "{}", c.reason);
    // 256 recorded periods are not a whole number of 5-period cycles: the line falls between
    // bins (51.2) and the parabolic refinement must place it within 0.05 bins.
    let f = c.dominant_frequency_ratio.unwrap();
    assert!((f - 0.2).abs() < 0.05 / 256.0, "{f}");
}

#[test]
fn two_incommensurate_sines_are_quasi_periodic() {
    let prob = problem(500);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    // A torus: the tangent neither grows nor decays on average; a finite-time estimate of
    // 0.002 per period sits inside the zero band (+-0.01 for 500 periods).
    let sol = solution(
        &prob,
        |t| 0.3 * (TAU * t).sin() + 0.5 * (TAU * golden * t).sin(),
        0.002,
    );
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::QuasiPeriodic, "{}", c.reason);
    assert_eq!(c.period, None);
    let k = c.zero_one_k.unwrap();
    assert!(k < 0.2, "0-1 K = {k}");
    // Strongest line: the 0.5-amplitude tone at 0.618 w_h (resolution 1/256 w_h).
    assert!((c.dominant_frequency_ratio.unwrap() - golden).abs() < 1.0 / 256.0);
}

#[test]
fn logistic_map_is_chaotic() {
    let prob = problem(1000);
    let seq = logistic(4000, 0.2345);
    let start = prob.settings.transient as f64;
    // x(t) piecewise linear through the map's iterates; the section picks the iterates.
    let sol = solution(
        &prob,
        |t| {
            let i = (t - start).floor().max(0.0) as usize;
            let f = t - t.floor();
            seq[i] * (1.0 - f) + seq[i + 1] * f
        },
        std::f64::consts::LN_2,
    );
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Chaotic, "{}", c.reason);
    let k = c.zero_one_k.unwrap();
    assert!(k > 0.9, "0-1 K = {k}");
    assert!((c.lyapunov_per_period.unwrap() - std::f64::consts::LN_2).abs() < 1e-12);
}

#[test]
fn two_band_chaos_is_chaotic() {
    // Bands at +-0.4 visited in turn, with logistic motion of size 0.02 inside them: the raw
    // section is dominated by the period-2 hopping; the band removal of the 0-1 test must
    // still see the chaos.
    let prob = problem(1000);
    let seq = logistic(4000, 0.71);
    let start = prob.settings.transient as f64;
    let sol = solution(
        &prob,
        |t| {
            let i = (t - start).round().max(0.0) as usize;
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            sign * 0.4 + 0.02 * seq[i] + 0.1 * (TAU * t).sin()
        },
        0.08,
    );
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Chaotic, "{}", c.reason);
    assert!(c.zero_one_k.unwrap() > 0.9);
}

#[test]
fn disagreement_is_unresolved() {
    let prob = problem(500);
    // A repeating section with a clearly positive exponent cannot both be true.
    let sol = solution(&prob, |t| 0.6 + 0.2 * (TAU * t).sin(), 0.3);
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Unresolved);
    assert!(c.reason.contains("disagrees"), "{}", c.reason);
}

#[test]
fn negative_exponent_without_period_is_unresolved() {
    let prob = problem(500);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let sol = solution(&prob, |t| (TAU * golden * t).sin(), -0.2);
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Unresolved);
    assert!(c.reason.contains("too short"), "{}", c.reason);
}

#[test]
fn short_run_is_unresolved() {
    let prob = problem(20);
    let sol = solution(&prob, |t| 0.6 + 0.2 * (TAU * t).sin(), -0.3);
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Unresolved);
    assert!(c.reason.contains("too short"), "{}", c.reason);
}

#[test]
fn diverged_has_no_numbers_and_no_nan() {
    let prob = problem(500);
    let mut sol = solution(&prob, |t| (TAU * t).sin(), 0.0);
    sol.status[0] = TrajectoryStatus::Diverged;
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Diverged);
    assert_eq!(c.to_string_fields(), (None, None, None, None));
    let json = serde_json::to_string(&c).unwrap();
    assert!(
        !json.contains("NaN") && json.contains("\"diverged\""),
        "{json}"
    );
    // Non-finite data (a backend bug or a hand-made solution) is also never passed on.
    let mut sol = solution(&prob, |t| (TAU * t).sin(), 0.0);
    sol.poincare[7] = f64::NAN;
    assert_eq!(classify(&sol, 0, &prob).regime, Regime::Diverged);
}

trait Fields {
    fn to_string_fields(&self) -> (Option<f64>, Option<f64>, Option<f64>, Option<u32>);
}
impl Fields for gearwear::analysis::Classification {
    fn to_string_fields(&self) -> (Option<f64>, Option<f64>, Option<f64>, Option<u32>) {
        (
            self.lyapunov_per_period,
            self.zero_one_k,
            self.dominant_frequency_ratio,
            self.period,
        )
    }
}

#[test]
fn regime_names() {
    assert_eq!(Regime::QuasiPeriodic.to_string(), "quasi-periodic");
    assert_eq!(
        serde_json::to_string(&Regime::QuasiPeriodic).unwrap(),
        "\"quasi-periodic\""
    );
    assert_eq!(Regime::Periodic.to_string(), "periodic");
    assert_eq!(Regime::Diverged.to_string(), "diverged");
}

#[test]
fn slowly_converging_periodic_orbit_is_unresolved_not_quasi_periodic() {
    // A period-3 orbit next to a bifurcation: a multiplier of modulus 0.995 (exponent -0.005
    // per period, inside the zero band) leaves a slowly rotating, decaying wobble of 1e-3.
    let prob = problem(500);
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let start = prob.settings.transient as f64;
    let sol = solution(
        &prob,
        |t| {
            let k = (t - start).round();
            let base = [0.1, 0.5, -0.2][(k.rem_euclid(3.0)) as usize];
            base + 1e-3 * 0.995f64.powf(k) * (TAU * golden * k).cos() + 0.05 * (TAU * t).sin()
        },
        0.995f64.ln(),
    );
    let c = classify(&sol, 0, &prob);
    assert_eq!(c.regime, Regime::Unresolved, "{}", c.reason);
    assert!(
        c.reason.contains("nearly closes with period 3"),
        "{}",
        c.reason
    );
}
