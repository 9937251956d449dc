//! `gearwear wear`'s adaptive step (`wear::adaptive_history`, the controller of
//! `wear::control` that the wear–dynamics loop uses): its error against a Richardson-
//! extrapolated fine uniform reference, report points landed on exactly, the quarter-tolerance
//! check, the uniform path unchanged, and bad input.

use gearwear::config::Config;
use gearwear::error::Error;
use gearwear::wear::adaptive_history::run_history_adaptive;
use gearwear::wear::{run_history, WearState};

/// A smaller stiffness grid than the default 512 keeps the test quick.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn depths(s: &WearState) -> Vec<f64> {
    s.driving_depth_m
        .iter()
        .chain(&s.driven_depth_m)
        .copied()
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// The default tolerance (1 % per step) against a reference of second order: Richardson's
/// `2 D(2K) - D(K)` from uniform explicit runs of K = 400 and 800 updates (the uniform run is
/// first order; measured C/K with C about 2 um on the default grid). The adaptive run's final
/// profiles lie within 0.1 % of the largest depth of the reference (measured 2e-5 on the
/// default grid), in fewer updates than the old uniform default of 50, whose own error is larger.
#[test]
fn default_tolerance_beats_fifty_uniform_updates() {
    let c = config();
    let n = 1e7;
    let a = run_history_adaptive(&c, n, &[], 0.01, false).unwrap();
    let ctl = a.control.as_ref().unwrap();
    let last = |h: &gearwear::wear::WearHistory| depths(&h.snapshots.last().unwrap().state);
    let (d400, d800) = (
        last(&run_history(&c, n, 400, &[]).unwrap()),
        last(&run_history(&c, n, 800, &[]).unwrap()),
    );
    let reference: Vec<f64> = d400.iter().zip(&d800).map(|(a, b)| 2.0 * b - a).collect();
    let scale = max_abs(&reference);
    let err = |d: &[f64]| {
        let diff: Vec<f64> = d.iter().zip(&reference).map(|(x, y)| x - y).collect();
        max_abs(&diff) / scale
    };
    let e_adaptive = err(&last(&a));
    let e50 = err(&last(&run_history(&c, n, 50, &[]).unwrap()));
    println!(
        "adaptive: {} steps ({} rejected), error {e_adaptive:.3e}; 50 uniform: {e50:.3e}; \
         Richardson 400/800 correction {:.3e}",
        ctl.stats.accepted,
        ctl.stats.rejected,
        err(&d800)
    );
    assert!(e_adaptive < 1e-3, "{e_adaptive}");
    assert!(ctl.stats.accepted < 50, "{}", ctl.stats.accepted);
    assert!(e_adaptive < e50, "{e_adaptive} vs {e50}");
    assert!(ctl.converged);
    assert!(
        ctl.verdict.starts_with("local error per step within"),
        "{}",
        ctl.verdict
    );
}

/// Report points are output times: every snapshot sits exactly on its requested cycles, and
/// the reduction history ends on them; a point inside the first step is reached too.
#[test]
fn report_points_are_landed_on() {
    let c = config();
    let pts = [10.0, 2e6, 6e6, 2.5e6];
    let h = run_history_adaptive(&c, 1e7, &pts, 0.01, false).unwrap();
    let got: Vec<f64> = h.snapshots.iter().map(|s| s.cycles).collect();
    assert_eq!(got, vec![10.0, 2e6, 2.5e6, 6e6, 1e7]);
    for &p in &pts {
        assert!(h.reduction_history.iter().any(|r| r.0 == p), "{p}");
    }
    // The profile at 2e6 cycles agrees with a run that stops there (to 1 % of its depth).
    let direct = run_history_adaptive(&c, 2e6, &[], 0.01, false).unwrap();
    let (a, b) = (
        depths(&h.snapshots[1].state),
        depths(&direct.snapshots[0].state),
    );
    let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
    assert!(max_abs(&diff) < 0.01 * max_abs(&b), "{}", max_abs(&diff));
}

/// `--check-convergence`: the rerun at a quarter of the tolerance agrees within 1 % (measured
/// 5e-6 on the default grid), so the verdict says "converged to".
#[test]
fn quarter_tolerance_check() {
    let h = run_history_adaptive(&config(), 1e7, &[], 0.01, true).unwrap();
    let ctl = h.control.unwrap();
    let k = ctl.check.as_ref().unwrap();
    println!("{}; check {k:?}", ctl.verdict);
    assert_eq!(k.wear_tol, 0.0025);
    assert!(k.profile_relative_difference < 1e-3);
    assert!(ctl.converged && ctl.verdict.starts_with("converged to"));
}

/// No wear (k_w = 0): one step over the whole run, zero depth, zero reduction.
#[test]
fn no_wear_is_one_step() {
    let mut c = config();
    c.wear.wear_coefficient_m2_per_n = 0.0;
    let h = run_history_adaptive(&c, 1e7, &[], 0.01, false).unwrap();
    assert_eq!(h.control.unwrap().stats.accepted, 1);
    assert_eq!(max_abs(&depths(&h.snapshots[0].state)), 0.0);
    assert!(h.reduction_history.iter().all(|r| r.1 == 0.0));
}

/// Bad tolerances and report points are refused, naming the flag.
#[test]
fn bad_input_is_refused() {
    let c = config();
    for tol in [0.0, -0.1, 1.0, f64::NAN, f64::INFINITY] {
        match run_history_adaptive(&c, 1e7, &[], tol, false) {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "--wear-tol"),
            other => panic!("{tol}: {other:?}"),
        }
    }
    match run_history_adaptive(&c, 1e6, &[2e6], 0.01, false) {
        Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "--report-at"),
        other => panic!("{other:?}"),
    }
}
