//! `gearwear runup --check-convergence` (issue 22): the ramp rerun at twice the steps per
//! period, its envelope and jump speeds compared with the run's
//! ([`gearwear::response::runup::check_convergence`]).
//!
//! * At the study's `S = 64` a heavy-load ramp (no jump) is converged: its envelope at `2S`
//!   within 0.09 % of its largest peak-to-peak (tolerance 2 %). A light-load ramp through the
//!   jump to the upper branch (w_h ~ 0.967, tests/suite/runup.rs): the jump's speed moves by 6e-6 at
//!   `2S`; the envelope of the irregular branch below it differs by 3 % window by window at
//!   any `S`, which the check reports as not converged.
//! * The verdict follows the tolerances: an envelope moved by 5 % of the largest peak-to-peak,
//!   a jump missing, or a jump moved by more than its tolerance is "NOT converged".
//! * A table the `2S` rerun cannot interpolate the same (an odd `--table-oversample`) is
//!   refused naming the flag.

use gearwear::config::Config;
use gearwear::dynamics::curve::StiffnessCurve;
use gearwear::dynamics::{ModelKind, StiffnessRepresentation, TrajectoryParams};
use gearwear::response::runup::{
    check_convergence, compare_runs, runup_checked, PhaseCurve, RunupSpec, CONVERGENCE_ENVELOPE_TOL,
};
use gearwear::response::runup_profile::SpeedProfile;
use std::f64::consts::TAU;
use std::sync::Arc;

fn study_curve() -> StiffnessCurve {
    let c = Config::default();
    gearwear::dynamics::curve::study_stiffness(&c, 0.0, StiffnessRepresentation::Fourier, 10)
        .unwrap()
        .0
}

/// A linear ramp `w0 -> w1` over `periods` mesh periods at load `load`, `S = 64`.
fn spec(curve: PhaseCurve, load: f64, w0: f64, w1: f64, periods: f64, settle: u32) -> RunupSpec {
    let t = 2.0 * periods * TAU / (w0 + w1);
    RunupSpec {
        model: ModelKind::Study,
        curve,
        params: TrajectoryParams {
            load,
            ..Config::default().dynamics.params()
        },
        psi_rad: 0.0,
        steps_per_period: 64,
        profile: SpeedProfile::linear(w0, w1, t).unwrap(),
        settle_periods: settle,
        window_periods: 4,
        hop_periods: 2,
        divergence_bound: 1e6,
        initial_state: None,
    }
}

fn exact() -> PhaseCurve {
    let c = study_curve();
    PhaseCurve::Exact(Arc::new(move |y| vec![c.eval(y)]))
}

#[test]
fn the_step_check_on_a_heavy_and_a_light_load_ramp() {
    // Heavy load, w_h 0.75 -> 1 over 250 periods: one periodic-1 branch, no jump.
    let sp = spec(exact(), 0.08, 0.75, 1.0, 250.0, 50);
    let run = runup_checked(&sp, true).unwrap();
    let c = run.convergence.clone().expect("the check");
    eprintln!("heavy: {c:?}");
    assert!(c.converged, "{}", c.verdict);
    assert_eq!((c.steps_per_period, c.steps_per_period_doubled), (64, 128));
    assert_eq!((c.jumps, c.jumps_doubled), (0, 0));
    assert_eq!(c.windows_compared, run.windows.len());
    assert!(c.envelope_relative_difference <= CONVERGENCE_ENVELOPE_TOL);
    assert!(c.verdict.starts_with("converged"), "{}", c.verdict);
    // Light load, w_h 0.80 -> 1.02 over 250 periods after 300 of settling: the jump to the
    // upper branch at w_h 0.9668 moves by 6.1e-6 at 2S (tolerance 4.0e-3: two hops). Below it
    // the branch is irregular and a window's envelope depends on the trajectory's details, not
    // on the step: measured 2.97 % of the largest peak-to-peak at S = 64 against 128, 3.74 %
    // at 128 against 256, 3.55 % at 256 against 512 (regression pins). The check reports it as
    // not converged (beyond the 2 % tolerance) and says so.
    let sp = spec(exact(), 0.04, 0.80, 1.02, 250.0, 300);
    let run = runup_checked(&sp, true).unwrap();
    let c = run.convergence.clone().expect("the check");
    eprintln!("light: {c:?}");
    assert_eq!((c.jumps, c.jumps_doubled), (1, 1), "{c:?}");
    let d = c.jump_max_omega_difference.unwrap();
    assert!(d <= 1e-4 && d <= c.jump_omega_tolerance, "{c:?}");
    assert!(
        (c.envelope_relative_difference - 0.0297).abs() < 0.001,
        "regression pin: {c:?}"
    );
    assert!(
        !c.converged && c.verdict.starts_with("NOT converged"),
        "{c:?}"
    );
    // Without the check: the same run, no convergence field.
    let plain = runup_checked(&sp, false).unwrap();
    assert!(plain.convergence.is_none());
    assert_eq!(plain.windows, run.windows);
}

#[test]
fn the_verdict_follows_the_tolerances() {
    let sp = spec(exact(), 0.04, 0.80, 1.02, 250.0, 300);
    let run = runup_checked(&sp, false).unwrap();
    assert!(!run.jumps.is_empty());
    // Against itself: no difference at all.
    let same = compare_runs(&sp, &run, &run);
    assert_eq!(same.envelope_max_difference, 0.0);
    assert_eq!(same.jump_max_omega_difference, Some(0.0));
    assert!(same.converged);
    // An envelope moved by 5 % of the largest peak-to-peak, in the first window (far from
    // the jump at w_h ~ 0.96).
    let scale = run
        .windows
        .iter()
        .map(|w| w.peak_to_peak())
        .fold(0.0, f64::max);
    let mut moved = run.clone();
    moved.windows[0].x_max += 0.05 * scale;
    let c = compare_runs(&sp, &run, &moved);
    assert!(
        !c.converged && c.verdict.starts_with("NOT converged"),
        "{c:?}"
    );
    assert!((c.envelope_max_difference - 0.05 * scale).abs() <= 1e-12 * scale);
    // A jump missing.
    let mut missing = run.clone();
    missing.jumps.pop();
    let c = compare_runs(&sp, &run, &missing);
    assert!(
        !c.converged && c.jump_max_omega_difference.is_none(),
        "{c:?}"
    );
    // A jump moved by twice its tolerance.
    let tol = same.jump_omega_tolerance;
    let mut late = run.clone();
    late.jumps[0].omega += 2.0 * tol;
    let c = compare_runs(&sp, &run, &late);
    assert!(!c.converged, "{c:?}");
    assert!((c.jump_max_omega_difference.unwrap() - 2.0 * tol).abs() <= 1e-12);
}

#[test]
fn an_odd_table_oversample_is_refused_naming_the_flag() {
    // A table at the run's own 2S nodes (--table-oversample 1).
    let table = study_curve().table(64).unwrap();
    let sp = spec(PhaseCurve::Table(table), 0.08, 0.75, 1.0, 20.0, 0);
    let run = runup_checked(&sp, false).unwrap();
    let e = check_convergence(&sp, &run).unwrap_err().to_string();
    assert!(
        e.contains("--table-oversample") && e.contains("even"),
        "{e}"
    );
}
