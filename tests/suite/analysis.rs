//! Analysis on integrated trajectories of the gear model (CPU backend, f64): Floquet
//! multipliers and Lyapunov exponent of a linear damped case against theory, a pinned chaotic
//! case, the spectrum against a constructed two-tone signal, and reruns giving identical results.

use gearwear::analysis::{analyse, classify, floquet_multipliers, spectrum, Regime};
use gearwear::backend::{cpu::CpuBackend, Backend, EnsembleSolution};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};
use std::f64::consts::TAU;

fn settings(s: u32) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: s,
        periods: 1000,
        transient: 500,
        poincare_points: 500,
        series_samples_per_period: 16,
        series_periods: 256,
        lyapunov: true,
        precision: Precision::F64,
        divergence_bound: 1e6,
        keep_series: true,
    }
}

fn solve(prob: &EnsembleProblem) -> EnsembleSolution {
    CpuBackend::new().solve(prob, &|_| {}).unwrap()
}

/// Zero backlash and constant stiffness: `x'' + 2 xi x' + x = F_m + fh cos(tau)`, a linear
/// damped oscillator with Floquet multipliers `exp((-xi +- i sqrt(1 - xi^2)) T)`.
fn linear_problem() -> EnsembleProblem {
    let p = TrajectoryParams {
        backlash: 0.0,
        ..TrajectoryParams::study_light_load()
    };
    EnsembleProblem::single(
        settings(128),
        0.0,
        StiffnessNodes::constant(128, 1.0).unwrap(),
        p,
    )
}

#[test]
fn linear_damped_floquet_and_lyapunov() {
    let prob = linear_problem();
    let xi = 0.05;
    let t = TAU;
    let expected = (-xi * t).exp();
    // Any start point: the monodromy of a linear system does not depend on the state.
    let f = floquet_multipliers(&prob, 0, &[0.3, -0.1], 1).unwrap();
    // RK4's amplitude error per step is ~y^6/144 (y = h |lambda| = 2 pi / 128): 1.2e-8 over a
    // period; 1e-6 relative leaves a factor of ~100.
    for m in f.moduli {
        assert!(
            ((m - expected) / expected).abs() < 1e-6,
            "{m} vs {expected}"
        );
    }
    let wd = (1.0 - xi * xi).sqrt() * t;
    let arg = f.multipliers[0][1].atan2(f.multipliers[0][0]).abs();
    let want = wd.rem_euclid(TAU).min(TAU - wd.rem_euclid(TAU));
    assert!((arg - want).abs() < 1e-6, "{arg} vs {want}");
    assert!(f.det_error < 1e-6 && f.stable);

    // Lyapunov exponent per unit tau: -xi. The tangent's norm oscillates within a factor
    // (1 +- xi) about its mean decay, so over 500 periods (3142 tau) the estimate is within
    // ln(1.1)/3142 = 3e-5 of -xi.
    let sol = solve(&prob);
    let a = analyse(&sol, 0, &prob);
    let c = &a.classification;
    assert_eq!(c.label(), "periodic-1", "{}", c.reason);
    let lt = c.lyapunov_per_tau.unwrap();
    assert!((lt + xi).abs() < 3e-5, "lambda per tau = {lt}");
    let fl = a.floquet.as_ref().unwrap();
    assert!(((fl.moduli[0] - expected) / expected).abs() < 1e-6);
    assert!(fl.closure_error < 1e-10, "{}", fl.closure_error);
    assert!((c.dominant_frequency_ratio.unwrap() - 1.0).abs() < 1e-9);
}

/// The pinned chaotic case of the gear model, found by a sweep of w_h in [0.3, 1.45],
/// fh in [0.1, 0.8] and F_m in {0.02, 0.05, 0.1}: sinusoidal mesh stiffness
/// `kbar = 1 + 0.2 cos(2 pi Y)`, `F_m = 0.05`, `fh = 0.2`, `w_h = 1`, `b = 0.5`, `xi = 0.05`.
/// Largest exponent measured +0.551 per mesh period (+0.0877 per tau) at S = 128.
fn chaotic_problem(s: u32) -> EnsembleProblem {
    let p = TrajectoryParams {
        load: 0.05,
        fh: 0.2,
        ..TrajectoryParams::study_light_load()
    };
    let k = StiffnessNodes::from_fn(s, |y| 1.0 + 0.2 * (TAU * y).cos()).unwrap();
    EnsembleProblem::single(settings(s), 0.0, k, p)
}

/// The exponent and classes of the pinned case. The value 0.551 is a regression pin (this
/// program's result when the case was found); the physics beside it: the 0-1 test (a method
/// independent of the exponent) says chaotic too, and the exponent equals an independent
/// finite-difference estimate (`chaotic_exponent_equals_a_finite_difference_product`).
#[test]
fn regression_pinned_chaotic_gear_case() {
    for s in [128, 256] {
        let prob = chaotic_problem(s);
        let sol = solve(&prob);
        let c = classify(&sol, 0, &prob);
        assert_eq!(c.regime, Regime::Chaotic, "S = {s}: {}", c.reason);
        let l = c.lyapunov_per_period.unwrap();
        // The finite-time exponent of a chaotic orbit over 500 periods fluctuates by a few
        // per cent with the step (the orbits differ after a few periods): 0.551 +- 0.05.
        assert!((l - 0.551).abs() < 0.05, "S = {s}: lambda = {l}");
        assert!(c.zero_one_k.unwrap() > 0.9);
    }
}

/// An independent implementation of the largest exponent: the one-period map's Jacobian
/// worked out at every recorded Poincaré point by central differences (four one-period
/// trajectories each, step 1e-7), and a unit vector carried through their product, renormalised
/// each period (Benettin et al. 1980): `lambda = (1/N) sum ln |J_k u_k|`. Nothing of the
/// program's tangent integration is used. Both estimate the same finite-time exponent of the
/// same orbit; they differ by the windows (one period of 500 fewer here, and the carried
/// vector starting along x rather than aligned by the transient): one period's log-stretch is of
/// order 1, so by about 1/500 = 2e-3 per period at most (measured 5e-4), 25 times tighter than
/// the regression band.
#[test]
fn chaotic_exponent_equals_a_finite_difference_product() {
    let prob = chaotic_problem(128);
    let sol = solve(&prob);
    let lambda = sol.lyapunov_per_period(0).unwrap();
    let points: Vec<[f64; 2]> = sol.poincare_of(0).collect();
    let h = 1e-7;
    let starts: Vec<f64> = points
        .iter()
        .flat_map(|&[x, v]| [x + h, v, x - h, v, x, v + h, x, v - h])
        .collect();
    let n = points.len() * 4;
    let one_period = EnsembleProblem {
        settings: IntegrationSettings {
            periods: 1,
            transient: 0,
            poincare_points: 1,
            series_periods: 0,
            lyapunov: false,
            keep_series: false,
            ..prob.settings.clone()
        },
        trajectories: vec![prob.trajectories[0]; n],
        initial_states: Some(starts),
        ..prob.clone()
    };
    let maps = solve(&one_period);
    let end = |j: usize| maps.poincare_of(j).next().unwrap();
    let (mut u, mut log_sum) = ([1.0, 0.0], 0.0);
    for k in 0..points.len() - 1 {
        let col = |a: [f64; 2], b: [f64; 2]| [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h)];
        let jx = col(end(4 * k), end(4 * k + 1));
        let jv = col(end(4 * k + 2), end(4 * k + 3));
        let w = [jx[0] * u[0] + jv[0] * u[1], jx[1] * u[0] + jv[1] * u[1]];
        let norm = w[0].hypot(w[1]);
        log_sum += norm.ln();
        u = [w[0] / norm, w[1] / norm];
    }
    let by_hand = log_sum / (points.len() - 1) as f64;
    println!("tangent {lambda:.5}, finite differences {by_hand:.5} per period");
    assert!(
        lambda > 0.0 && (by_hand - lambda).abs() < 2e-3,
        "{lambda} vs {by_hand}"
    );
}

#[test]
fn reruns_are_identical() {
    let prob = chaotic_problem(128);
    let a = solve(&prob);
    let b = solve(&prob);
    assert_eq!(a, b);
    let ca = analyse(&a, 0, &prob);
    let cb = analyse(&b, 0, &prob);
    assert_eq!(ca.classification, cb.classification);
    assert_eq!(
        serde_json::to_string(&ca).unwrap(),
        serde_json::to_string(&cb).unwrap()
    );
}

#[test]
fn spectrum_of_two_tones() {
    // 0.3 at w_h and 0.1 at 0.5 w_h (a period-2 sub-harmonic), 16 samples per period,
    // 256 periods: both lines on bins, amplitudes exact to the window's scalloping (none on a
    // bin), other bins below 1e-12 of the peak (Hann leakage is confined to +-1 bin).
    let x: Vec<f64> = (0..16 * 256)
        .map(|j| {
            let t = j as f64 / 16.0;
            1.0 + 0.3 * (TAU * t).sin() + 0.1 * (TAU * 0.5 * t + 1.0).cos()
        })
        .collect();
    let s = spectrum::spectrum(&x, 16);
    let peaks = s.peaks(1e-3, 12);
    assert_eq!(peaks.len(), 2, "{peaks:?}");
    assert!((peaks[0].frequency_ratio - 1.0).abs() < 1e-9);
    assert!((peaks[0].amplitude - 0.3).abs() < 1e-9);
    assert!((peaks[1].frequency_ratio - 0.5).abs() < 1e-9);
    assert!((peaks[1].amplitude - 0.1).abs() < 1e-9);
    assert!(s.broadband_fraction(4) < 1e-12);
    assert!((s.frequency_ratio.last().unwrap() - 8.0).abs() < 1e-12);
}

#[test]
fn f32_results_get_the_same_classes() {
    // The GPU ensembles run in f32: the classifier's f32 return tolerance (1e-4) must still
    // see the period of a periodic orbit through f32 round-off, and chaos must stay chaos.
    let mut lin = linear_problem();
    lin.settings.precision = Precision::F32;
    let c = classify(&solve(&lin), 0, &lin);
    assert_eq!(c.label(), "periodic-1", "{}", c.reason);
    let mut ch = chaotic_problem(128);
    ch.settings.precision = Precision::F32;
    let c = classify(&solve(&ch), 0, &ch);
    assert_eq!(c.regime, Regime::Chaotic, "{}", c.reason);
    // A periodic orbit of the backlash model (sinusoidal stiffness, F_m = 0.08, w_h = 0.5):
    // the same label in f64 and f32.
    let labels: Vec<String> = [Precision::F64, Precision::F32]
        .into_iter()
        .map(|precision| {
            let mut p = chaotic_problem(128);
            p.settings.precision = precision;
            p.trajectories[0].load = 0.08;
            p.trajectories[0].fh = 0.1;
            p.trajectories[0].omega = 0.5;
            let c = classify(&solve(&p), 0, &p);
            assert_eq!(c.regime, Regime::Periodic, "{precision}: {}", c.reason);
            c.label()
        })
        .collect();
    assert_eq!(labels[0], labels[1]);
}

#[test]
fn the_ensemble_classifier_skips_only_a_zero_one_test_that_cannot_change_the_class() {
    use gearwear::analysis::{classify_with, ZeroOne};
    // Loads over the study's range on a sinusoidal stiffness: periodic, quasi-periodic and
    // chaotic trajectories.
    let k = StiffnessNodes::from_fn(128, |y| 1.0 + 0.2 * (TAU * y).cos()).unwrap();
    let mut prob = EnsembleProblem::single(
        IntegrationSettings {
            periods: 600,
            transient: 300,
            poincare_points: 300,
            ..settings(128)
        },
        0.0,
        k,
        TrajectoryParams::study_light_load(),
    );
    let n = 48;
    prob.trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * i as f64 / (n - 1) as f64,
            fh: 0.2,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    let sol = solve(&prob);
    let (mut skipped, mut kinds) = (0, std::collections::BTreeSet::new());
    for i in 0..n {
        let a = classify_with(&sol, i, &prob, ZeroOne::Always);
        let b = classify_with(&sol, i, &prob, ZeroOne::WhenNeeded);
        assert_eq!(
            (
                a.regime,
                a.period,
                a.lyapunov_per_period,
                a.dominant_frequency_ratio
            ),
            (
                b.regime,
                b.period,
                b.lyapunov_per_period,
                b.dominant_frequency_ratio
            ),
            "trajectory {i}"
        );
        if a.period.is_some() {
            assert_eq!(b.zero_one_k, None);
            skipped += 1;
        } else {
            assert_eq!(a.zero_one_k, b.zero_one_k);
        }
        kinds.insert(a.regime.name());
    }
    println!("{skipped} of {n} skipped the 0-1 test; classes {kinds:?}");
    assert!(skipped > 0 && skipped < n, "{skipped} of {n}");
}
