//! The transition list of the wear–dynamics loop over a duty cycle against its own per-step
//! classes (issue 22's defect: a 70/30 spectrum at 50 / 100 N m listed
//! "unresolved -> unresolved [7.6e3, 3.3e4]" where the accepted steps of bin 1 go
//! periodic-8 -> periodic-4 -> periodic-2). Every listed transition's `from` is the class of
//! the accepted profile at its lower bracket end (the last record at or before `cycles_low`),
//! its `to` that of the first record at or after `cycles_high`, and every change of class
//! between two consecutive records lies inside a listed transition. The same holds for the
//! constant-load adaptive loop, whose transitions a one-bin duty cycle repeats bit for bit.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use gearwear::dynamics::IntegrationSettings;
use gearwear::wear::dynamic::adaptive::{run_adaptive, AdaptiveSpec, Transition};
use gearwear::wear::dynamic::{
    block_settings, class_label, duty, BlockReport, DynamicWearSpec, ForceSource, WearLoop,
};

/// The reproduction of the report: `[stiffness] samples_per_period = 64`, `--cycles 1e6
/// --steps-per-period 64 --periods 120 --transient 80 --series-periods 20`, the default
/// `[dynamics]` (F_m = 0.04 at the 50 N m `[operating]` torque) and tolerances.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn spec(c: &Config) -> DynamicWearSpec {
    DynamicWearSpec {
        cycles: 1e6,
        blocks: 1,
        exact_every: 0,
        params: c.dynamics.params(),
        psi_rad: c.dynamics.psi_rad,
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

fn bin(torque_nm: f64, share: f64) -> DutyBinConfig {
    DutyBinConfig {
        torque_nm,
        driven_speed_rpm: 600.0,
        share: Some(share),
        cycles: None,
        oil_temperature_c: None,
    }
}

fn label(b: &BlockReport) -> String {
    class_label(&b.class, b.period)
}

/// A record at or before `c` cycles (a bracket end is `n0 + t`, the run's last record the
/// run's cycles: one rounding apart at most).
fn at_or_before(rec: &BlockReport, c: f64) -> bool {
    rec.cycles <= c * (1.0 + 1e-12)
}

/// The assertions of the module documentation for one trajectory's `records` and `ts`.
fn assert_labels_match_steps(what: &str, records: &[BlockReport], ts: &[Transition]) {
    for t in ts {
        let before = records
            .iter()
            .rev()
            .find(|r| at_or_before(r, t.cycles_low))
            .expect("a record before the transition");
        let after = records
            .iter()
            .find(|r| r.cycles >= t.cycles_high * (1.0 - 1e-12))
            .expect("a record after the transition");
        assert_eq!(
            (t.from.as_str(), t.to.as_str()),
            (label(before).as_str(), label(after).as_str()),
            "{what}: {t:?} against the records at {} and {} cycles",
            before.cycles,
            after.cycles
        );
        assert!(t.cycles_low < t.cycles_high, "{what}: {t:?}");
    }
    for w in records.windows(2) {
        if label(&w[0]) != label(&w[1]) {
            assert!(
                ts.iter()
                    .any(|t| t.cycles_low <= w[1].cycles && t.cycles_high >= w[0].cycles),
                "{what}: the change {} -> {} between {} and {} cycles is in no transition of {ts:?}",
                label(&w[0]),
                label(&w[1]),
                w[0].cycles,
                w[1].cycles
            );
        }
    }
}

#[test]
fn duty_transitions_are_the_classes_of_the_steps_on_either_side() {
    let mut c = config();
    c.duty_cycle = Some(DutyCycleConfig {
        mode: DutyCycleMode::Mixed,
        bin: vec![bin(50.0, 0.7), bin(100.0, 0.3)],
        ..DutyCycleConfig::default()
    });
    let s = spec(&c);
    let r = duty::run(&c, &s, AdaptiveSpec::default(), false, &CpuBackend::new()).unwrap();
    for (i, b) in r.bins.iter().enumerate() {
        println!(
            "bin {}: steps {:?}",
            i + 1,
            b.steps.iter().map(label).collect::<Vec<_>>()
        );
        for t in &b.transitions {
            println!(
                "  {} -> {} [{:.4e}, {:.4e}] multistable {} switches {}",
                t.from, t.to, t.cycles_low, t.cycles_high, t.multistable, t.switches
            );
        }
        assert_labels_match_steps(&format!("bin {}", i + 1), &b.steps, &b.transitions);
        assert_eq!(b.transitions, r.run.transitions[i]);
    }
    // The case holds the defect's ingredients: the bisection of bin 1 meets classes no
    // accepted profile has (regression pin: quasi-periodic / unresolved midpoints in the
    // run-in), and bin 1's accepted profiles change class.
    let step_labels: Vec<String> = r.bins[0].steps.iter().map(label).collect();
    assert!(
        r.run.located[0]
            .iter()
            .any(|t| !step_labels.contains(&t.to) || !step_labels.contains(&t.from)),
        "no midpoint class outside the steps': the case no longer exercises the defect"
    );
    assert!(!r.bins[0].transitions.is_empty());
}

/// The constant-load loop at the `[operating]` load (bin 1 alone), the same assertions.
#[test]
fn constant_load_transitions_are_the_classes_of_the_steps_on_either_side() {
    let c = config();
    let s = spec(&c);
    let lp = WearLoop::new(&c).unwrap();
    let r = run_adaptive(
        &lp,
        s.cycles,
        ForceSource::Dynamic,
        AdaptiveSpec::default(),
        0,
        &s.params,
        s.psi_rad,
        &block_settings(&s.settings, s.series_periods),
        c.wear.wear_coefficient_m2_per_n,
        &CpuBackend::new(),
    )
    .unwrap();
    assert_labels_match_steps("constant load", &r.blocks, &r.transitions);
    assert!(!r.transitions.is_empty());
}
