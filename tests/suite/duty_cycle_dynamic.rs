//! The wear–dynamics loop over a duty cycle (`wear::dynamic::duty`, issue 22): a single bin is
//! the constant-load adaptive loop bit for bit (at the `[operating]` load and at another one),
//! a bin of share 0 drops out of a mixed spectrum bit for bit, `sequence` and `mixed` differ,
//! and bad bins are refused with the field named.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::error::Error;
use gearwear::wear::dynamic::adaptive::{relative_difference, run_adaptive, AdaptiveSpec};
use gearwear::wear::dynamic::{block_settings, duty, DynamicWearSpec, ForceSource, WearLoop};

/// A small problem: M = 64, S = 64, 120 periods (80 transient, 20 recorded), 2e4 cycles of
/// the light-load run-in (P8 -> quasi-periodic -> P4 there) at coarse tolerances.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn spec() -> DynamicWearSpec {
    DynamicWearSpec {
        cycles: 2e4,
        blocks: 1,
        exact_every: 0,
        params: TrajectoryParams {
            load: 0.04,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 120,
            transient: 80,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        check_convergence: false,
        adaptive: None,
    }
}

fn tol() -> AdaptiveSpec {
    AdaptiveSpec::new(0.05, 0.2).unwrap()
}

fn bin(torque_nm: f64, driven_speed_rpm: f64, share: f64) -> DutyBinConfig {
    DutyBinConfig {
        torque_nm,
        driven_speed_rpm,
        share: Some(share),
        cycles: None,
        oil_temperature_c: None,
    }
}

fn with_bins(mode: DutyCycleMode, bins: Vec<DutyBinConfig>) -> Config {
    let mut c = config();
    c.duty_cycle = Some(DutyCycleConfig {
        mode,
        bin: bins,
        ..DutyCycleConfig::default()
    });
    c
}

/// The constant-load adaptive loop of `c` (no duty cycle) at `params`.
fn constant(
    c: &Config,
    params: &TrajectoryParams,
) -> gearwear::wear::dynamic::adaptive::AdaptiveRun {
    let s = spec();
    let lp = WearLoop::new(c).unwrap();
    run_adaptive(
        &lp,
        s.cycles,
        ForceSource::Dynamic,
        tol(),
        0,
        params,
        s.psi_rad,
        &block_settings(&s.settings, s.series_periods),
        c.wear.wear_coefficient_m2_per_n,
        &CpuBackend::new(),
    )
    .unwrap()
}

fn assert_same_run(
    d: &duty::DutyDynamicResult,
    i: usize,
    one: &gearwear::wear::dynamic::adaptive::AdaptiveRun,
) {
    assert_eq!(d.run.state.driving_depth_m, one.state.driving_depth_m);
    assert_eq!(d.run.state.driven_depth_m, one.state.driven_depth_m);
    assert_eq!(d.run.records[i], one.blocks);
    assert_eq!(d.run.transitions[i], one.transitions);
    let (x, y) = (&d.run.stats, &one.stats);
    assert_eq!((x.accepted, x.rejected), (y.accepted, y.rejected));
    assert_eq!(x.step_cycles_range, y.step_cycles_range);
    assert_eq!(d.run.final_states[i], one.state.start);
}

/// One bin of share 1 at the `[operating]` load is the constant-load run bit for bit: the
/// profiles, every accepted profile's figures, the transitions and the controller's counts.
#[test]
fn single_bin_is_the_constant_run() {
    let base = config();
    let op = base.operating.clone();
    let c = with_bins(
        DutyCycleMode::Mixed,
        vec![bin(op.torque_nm, op.driven_speed_rpm, 1.0)],
    );
    let d = duty::run(&c, &spec(), tol(), false, &CpuBackend::new()).unwrap();
    let one = constant(&base, &spec().params);
    assert_same_run(&d, 0, &one);
    let (x, y) = (&d.run.stats, &one.stats);
    assert_eq!(
        (x.evaluations, x.bisection_evaluations),
        (y.evaluations, y.bisection_evaluations)
    );
    // The case exercises the location of the run-in's regime changes.
    assert!(!one.transitions.is_empty(), "no transition located");
    assert_eq!(d.bins[0].wear_share, 1.0);
}

/// A bin at another torque and speed is the constant run with `[operating]` at that bin and
/// `F_m T_i / T`, `w_h n_i / n`, bit for bit.
#[test]
fn single_bin_off_the_operating_load() {
    let base = config();
    let op = base.operating.clone();
    let (t, n) = (1.5 * op.torque_nm, 0.97 * op.driven_speed_rpm);
    let c = with_bins(DutyCycleMode::Mixed, vec![bin(t, n, 1.0)]);
    let d = duty::run(&c, &spec(), tol(), false, &CpuBackend::new()).unwrap();
    let mut at = base.clone();
    at.operating.torque_nm = t;
    at.operating.driven_speed_rpm = n;
    let p = spec().params;
    let params = TrajectoryParams {
        load: p.load * (t / op.torque_nm),
        omega: p.omega * (n / op.driven_speed_rpm),
        ..p
    };
    assert_same_run(&d, 0, &constant(&at, &params));
}

/// A mixed spectrum whose other bin has share 0 is that bin alone, bit for bit (its profile,
/// records, transitions, step counts); the zero-share bin is still solved at every profile.
#[test]
fn zero_share_bin_drops_out() {
    let op = config().operating;
    let heavy = bin(2.0 * op.torque_nm, op.driven_speed_rpm, 1.0);
    let alone = with_bins(DutyCycleMode::Mixed, vec![heavy.clone()]);
    let two = with_bins(
        DutyCycleMode::Mixed,
        vec![bin(op.torque_nm, op.driven_speed_rpm, 0.0), heavy],
    );
    let cpu = CpuBackend::new();
    let a = duty::run(&alone, &spec(), tol(), false, &cpu).unwrap();
    let b = duty::run(&two, &spec(), tol(), false, &cpu).unwrap();
    assert_eq!(a.run.state.driving_depth_m, b.run.state.driving_depth_m);
    assert_eq!(a.run.state.driven_depth_m, b.run.state.driven_depth_m);
    assert_eq!(a.run.records[0], b.run.records[1]);
    assert_eq!(a.run.transitions[0], b.run.transitions[1]);
    assert_eq!(a.run.final_states[0], b.run.final_states[1]);
    let (x, y) = (&a.run.stats, &b.run.stats);
    assert_eq!((x.accepted, x.rejected), (y.accepted, y.rejected));
    assert_eq!(x.step_cycles_range, y.step_cycles_range);
    assert_eq!(b.run.records[0].len(), b.run.records[1].len());
    assert_eq!(b.bins[0].wear_share, 0.0);
    assert_eq!(b.bins[1].wear_share, 1.0);
    // The zero-share bin runs the light load's dynamics on the heavy load's profile.
    assert_eq!(b.bins[0].load, 0.04);
    assert_eq!(b.bins[1].load, 0.08);
}

/// `sequence` (light, then heavy, one pass) and `mixed` (interleaved) differ: halfway the
/// sequence has only the light bin's wear, and at the end of the pass the order has changed
/// the dynamics each bin met (see docs/duty_cycle.md).
#[test]
fn sequence_and_mixed_differ() {
    let op = config().operating;
    let bins = vec![
        bin(op.torque_nm, op.driven_speed_rpm, 0.5),
        bin(2.0 * op.torque_nm, op.driven_speed_rpm, 0.5),
    ];
    let cpu = CpuBackend::new();
    let m = duty::run(
        &with_bins(DutyCycleMode::Mixed, bins.clone()),
        &spec(),
        tol(),
        false,
        &cpu,
    )
    .unwrap();
    let s = duty::run(
        &with_bins(DutyCycleMode::Sequence, bins),
        &spec(),
        tol(),
        false,
        &cpu,
    )
    .unwrap();
    let rel = relative_difference(&m.run.state, &s.run.state);
    println!("sequence vs mixed at the end: {rel:e} of the largest depth");
    assert!(rel > 1e-3, "{rel:e}");
    // The sequence lands a step on the end of its first bin.
    let half = 0.5 * spec().cycles;
    assert!(s.run.records[0].iter().any(|r| r.cycles == half));
    // Halfway the sequence has only the light bin's wear, the mixed run both bins' (its depth
    // there linear between its accepted profiles).
    let at = |r: &duty::DutyDynamicResult| {
        gearwear::wear::scenarios::adaptive::at_cycles(&r.run.records[0], &[], half)
            .max_wear_depth_um
    };
    let (ds, dm) = (at(&s), at(&m));
    println!("halfway: sequence {ds} um, mixed {dm} um");
    assert!((ds - dm).abs() > 1e-2 * dm, "{ds} {dm}");
    let w: f64 = s.bins.iter().map(|b| b.wear_share).sum();
    assert!((w - 1.0).abs() < 1e-12);
}

/// Bad bins are refused naming the field, the value and the range.
#[test]
fn bad_bins_are_named() {
    let op = config().operating;
    let cpu = CpuBackend::new();
    let err = |c: Config| duty::run(&c, &spec(), tol(), false, &cpu).unwrap_err();
    let e = err(with_bins(
        DutyCycleMode::Mixed,
        vec![bin(-5.0, op.driven_speed_rpm, 1.0)],
    ));
    assert!(
        matches!(&e, Error::InvalidInput { field, .. } if field == "duty_cycle.bin[1].torque_nm"),
        "{e}"
    );
    let e = err(with_bins(
        DutyCycleMode::Mixed,
        vec![bin(op.torque_nm, 0.0, 1.0)],
    ));
    assert!(
        e.to_string().contains("duty_cycle.bin[1].driven_speed_rpm"),
        "{e}"
    );
    let e = err(with_bins(
        DutyCycleMode::Mixed,
        vec![
            bin(op.torque_nm, op.driven_speed_rpm, 0.5),
            bin(op.torque_nm, op.driven_speed_rpm, 0.4),
        ],
    ));
    assert!(e.to_string().contains("share"), "{e}");
    // A speed whose mesh frequency ratio leaves the model's range names the bin.
    let e = err(with_bins(
        DutyCycleMode::Mixed,
        vec![bin(op.torque_nm, 1e6, 1.0)],
    ));
    println!("{e}");
    assert!(e.to_string().contains("duty_cycle.bin[1]"), "{e}");
    // No duty cycle at all.
    let e = err(config());
    assert!(e.to_string().contains("duty_cycle"), "{e}");
}

/// The equivalent single torque's dynamics: the quasi-static equivalent torque of a mixed
/// Archard spectrum is its cycle-weighted mean torque, the dynamic loop is run there, and the
/// comparison with the spectrum is stated (its class, dynamic factor and dynamic depth).
#[test]
fn equivalent_torque_dynamics_are_reported() {
    let op = config().operating;
    let c = with_bins(
        DutyCycleMode::Mixed,
        vec![
            bin(op.torque_nm, op.driven_speed_rpm, 0.7),
            bin(2.0 * op.torque_nm, op.driven_speed_rpm, 0.3),
        ],
    );
    let r = duty::run(&c, &spec(), tol(), true, &CpuBackend::new()).unwrap();
    let e = r.equivalent.as_ref().unwrap();
    let mean = 0.7 * op.torque_nm + 0.3 * 2.0 * op.torque_nm;
    assert!(
        (e.equivalent.torque_nm - mean).abs() < 1e-6 * mean,
        "{}",
        e.equivalent.torque_nm
    );
    assert!((e.load - 0.04 * mean / op.torque_nm).abs() < 1e-15);
    let last = r.run.records[0].last().unwrap();
    assert_eq!(e.spectrum_largest_depth_um, last.max_wear_depth_um);
    assert!(e.largest_depth_um.is_finite() && e.largest_depth_um > 0.0);
    assert!(e.statement.contains(&e.final_class), "{}", e.statement);
    println!("{}", e.statement);
}
