//! Uniform blocks of the duty cycle's dynamic loop (`wear::dynamic::duty::run_uniform`, issue
//! 22): one bin of share 1 is the single-pair uniform loop (`run_loop`) bit for bit; a
//! sequence whose blocks straddle a segment end weights the bins by their cycles in the block;
//! what the uniform blocks do not take is refused by name.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::error::Error;
use gearwear::wear::dynamic::{block_settings, duty, run_loop, DynamicWearSpec, ForceSource};
use gearwear::wear::dynamic::{LoopSpec, WearLoop};

/// The small problem of tests/suite/duty_cycle_dynamic.rs, in 5 uniform blocks of 4e3 cycles.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn spec() -> DynamicWearSpec {
    DynamicWearSpec {
        cycles: 2e4,
        blocks: 5,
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

fn with_bins(mode: DutyCycleMode, bins: &[(f64, f64)]) -> Config {
    let mut c = config();
    let op = c.operating.clone();
    c.duty_cycle = Some(DutyCycleConfig {
        mode,
        bin: bins
            .iter()
            .map(|&(t, share)| DutyBinConfig {
                torque_nm: t * op.torque_nm,
                driven_speed_rpm: op.driven_speed_rpm,
                share: Some(share),
                cycles: None,
                oil_temperature_c: None,
            })
            .collect(),
        ..DutyCycleConfig::default()
    });
    c
}

/// One bin of share 1 at the `[operating]` load is `run_loop`'s uniform blocks bit for bit.
#[test]
fn single_bin_is_the_uniform_loop() {
    let c = with_bins(DutyCycleMode::Mixed, &[(1.0, 1.0)]);
    let cpu = CpuBackend::new();
    let d = duty::run_spec(&c, &spec(), false, &cpu).unwrap();
    let s = spec();
    let plain = config();
    let one = run_loop(
        &WearLoop::new(&plain).unwrap(),
        &LoopSpec {
            cycles: s.cycles,
            blocks: s.blocks,
            source: ForceSource::Dynamic,
            exact_every: 0,
        },
        &s.params,
        s.psi_rad,
        &block_settings(&s.settings, s.series_periods),
        plain.wear.wear_coefficient_m2_per_n,
        &cpu,
    )
    .unwrap();
    assert_eq!(d.run.records[0], one.blocks);
    assert_eq!(d.run.state.driving_depth_m, one.state.driving_depth_m);
    assert_eq!(d.run.state.driven_depth_m, one.state.driven_depth_m);
    assert_eq!(d.uniform_blocks, Some(5));
    assert!(d.adaptive.is_none());
    assert_eq!(d.run.records[0].len(), 6);
    assert_eq!(d.bins[0].wear_share, 1.0);
}

/// A sequence 0.5 / 0.5 in 5 blocks: block 3 (8e3 to 1.2e4 cycles) straddles the segment end
/// at 1e4, so it runs half at each bin. Its wear is the mean of the two bins' increments, and
/// the heavy bin's share of the wear is above its share of cycles (its force is twice).
#[test]
fn sequence_blocks_straddle_a_segment_end() {
    let c = with_bins(DutyCycleMode::Sequence, &[(1.0, 0.5), (2.0, 0.5)]);
    let d = duty::run_spec(&c, &spec(), false, &CpuBackend::new()).unwrap();
    let (w0, w1) = (d.bins[0].wear_share, d.bins[1].wear_share);
    assert!((w0 + w1 - 1.0).abs() < 1e-12, "{w0} + {w1}");
    assert!(w1 > 0.5 && w0 > 0.0, "{w0}, {w1}");
    // Every bin is solved at every block start: K + 1 records each.
    assert!(d.run.records.iter().all(|r| r.len() == 6));
    // The mixed run of the same bins differs (the order of the wear matters, above).
    let m = duty::run_spec(
        &with_bins(DutyCycleMode::Mixed, &[(1.0, 0.5), (2.0, 0.5)]),
        &spec(),
        false,
        &CpuBackend::new(),
    )
    .unwrap();
    assert_ne!(m.run.state.driving_depth_m, d.run.state.driving_depth_m);
}

/// `--check-convergence` and `--equivalent-torque` with uniform blocks are refused by name.
#[test]
fn uniform_blocks_refuse_the_adaptive_checks() {
    let c = with_bins(DutyCycleMode::Mixed, &[(1.0, 1.0)]);
    let cpu = CpuBackend::new();
    let field = |e: Error| match e {
        Error::InvalidInput { field, .. } => field,
        other => panic!("{other}"),
    };
    let e = duty::run_spec(&c, &spec(), true, &cpu).unwrap_err();
    assert_eq!(field(e), "--equivalent-torque");
    let s = DynamicWearSpec {
        check_convergence: true,
        ..spec()
    };
    assert_eq!(
        field(duty::run_spec(&c, &s, false, &cpu).unwrap_err()),
        "--check-convergence"
    );
}
