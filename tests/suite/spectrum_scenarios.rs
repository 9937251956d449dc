//! Scenario ensembles over a duty cycle (`wear::scenarios::spectrum`, issue 22): a zero spread
//! is the unsampled duty-cycle run bit for bit, the draws stay within their stated ranges and
//! follow from the seed and the scenario id alone, a scenario is the duty-cycle run of its
//! drawn spectrum, and bad samples are refused with the field, the value and the range.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::error::Error;
use gearwear::wear::dynamic::adaptive::AdaptiveSpec;
use gearwear::wear::dynamic::{duty, DynamicWearSpec};
use gearwear::wear::scenarios::spectrum::{
    self, SpectrumSampling, SpectrumScenario, SpectrumScenarioSpec,
};

/// The small problem of tests/suite/duty_cycle_dynamic.rs (M = 64, S = 64, 120 periods of
/// which 80 transient, 2e4 cycles at `--wear-tol` 0.05), two bins 0.6 / 0.4 of the
/// `[operating]` torque and twice it.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    let op = c.operating.clone();
    let bin = |t: f64, share: f64| DutyBinConfig {
        torque_nm: t * op.torque_nm,
        driven_speed_rpm: op.driven_speed_rpm,
        share: Some(share),
        cycles: None,
        oil_temperature_c: None,
    };
    c.duty_cycle = Some(DutyCycleConfig {
        mode: DutyCycleMode::Mixed,
        bin: vec![bin(1.0, 0.6), bin(2.0, 0.4)],
        ..DutyCycleConfig::default()
    });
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

fn sampling(texts: &[&str]) -> SpectrumSampling {
    let t: Vec<String> = texts.iter().map(|s| s.to_string()).collect();
    SpectrumSampling::parse(&t, "--sample").unwrap()
}

fn ensemble(n: usize, seed: u64, texts: &[&str]) -> SpectrumScenarioSpec {
    SpectrumScenarioSpec {
        scenarios: n,
        seed,
        sampling: sampling(texts),
        dynamic_factor_threshold: 2.0,
    }
}

/// Every figure of two duty-cycle runs is the same (profiles, records, transitions, counts).
fn assert_same(a: &duty::DutyRun, b: &duty::DutyRun) {
    assert_eq!(a.state.driving_depth_m, b.state.driving_depth_m);
    assert_eq!(a.state.driven_depth_m, b.state.driven_depth_m);
    assert_eq!(a.records, b.records);
    assert_eq!(a.transitions, b.transitions);
    assert_eq!(a.final_states, b.final_states);
    assert_eq!(
        (a.stats.accepted, a.stats.rejected, a.stats.evaluations),
        (b.stats.accepted, b.stats.rejected, b.stats.evaluations)
    );
}

/// A zero spread (every factor exactly 1) is the unsampled duty-cycle run bit for bit, in
/// every scenario; the probabilities are then 0 or 1.
#[test]
fn zero_spread_is_the_duty_cycle_run() {
    let c = config();
    let cpu = CpuBackend::new();
    let plain = duty::run(&c, &spec(), tol(), false, &cpu).unwrap();
    let ss = ensemble(
        2,
        7,
        &[
            "duty_torque_scale=uniform:1:1",
            "duty_speed_scale=lognormal:1:0",
            "duty_share_scale=lognormal:1:0",
        ],
    );
    let r = spectrum::run(&c, &spec(), tol(), &ss, &cpu).unwrap();
    assert_eq!(r.runs.len(), 2);
    for run in &r.runs {
        assert_same(run, &plain.run);
    }
    for (b, bin) in r.bins.iter().zip(&plain.bins) {
        let end = b.grid.last().unwrap();
        assert_eq!(end.cycles, 2e4);
        let periodic = bin.final_class.starts_with("periodic");
        assert_eq!(end.non_periodic, if periodic { 0.0 } else { 1.0 });
        let lost = bin.final_contact_loss_fraction > 0.0;
        assert_eq!(end.contact_loss, if lost { 1.0 } else { 0.0 });
    }
}

/// Sampled values stay within their stated ranges: the uniform factors inside their ends,
/// the shares in [0, 1] summing to 1 (to 1e-12), a zero share stays zero.
#[test]
fn draws_are_within_their_ranges() {
    let mut c = config();
    let d = c.duty_cycle.as_mut().unwrap();
    d.bin[0].share = Some(0.6);
    d.bin[1].share = Some(0.0);
    d.bin.push(DutyBinConfig {
        share: Some(0.4),
        ..d.bin[1].clone()
    });
    let s = sampling(&[
        "duty_torque_scale=uniform:0.8:1.2",
        "duty_speed_scale=uniform:0.95:1.05",
        "duty_share_scale=lognormal:1:0.5",
    ]);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for id in 0..200 {
        let sc = SpectrumScenario::draw(&c, &s, 3, id).unwrap();
        assert!((0.8..=1.2).contains(&sc.torque_scale), "{sc:?}");
        assert!((0.95..=1.05).contains(&sc.speed_scale), "{sc:?}");
        assert!(sc.share_scales.iter().all(|&f| f > 0.0));
        assert!(sc.shares.iter().all(|&x| (0.0..=1.0).contains(&x)));
        assert!(
            (sc.shares.iter().sum::<f64>() - 1.0).abs() < 1e-12,
            "{sc:?}"
        );
        assert_eq!(sc.shares[1], 0.0);
        lo = lo.min(sc.shares[0]);
        hi = hi.max(sc.shares[0]);
        let sampled = sc.config(&c);
        let b = &sampled.duty_cycle.as_ref().unwrap().bin;
        assert_eq!(b[0].torque_nm, c.operating.torque_nm * sc.torque_scale);
        assert_eq!(b[2].share, Some(sc.shares[2]));
    }
    // The shares do vary (sigma 0.5 on each bin's factor).
    assert!(lo < 0.5 && hi > 0.7, "share of bin 1 in [{lo}, {hi}]");
}

/// Scenario `i`'s draws are a function of (seed, i) alone, another seed draws others, and the
/// wear coefficient is the constant-load ensembles' draw of the same stream.
#[test]
fn draws_follow_from_the_seed() {
    let c = config();
    let s = sampling(&[
        "duty_torque_scale=lognormal:1:0.2",
        "duty_share_scale=uniform:0.5:1.5",
        "wear_coefficient=lognormal:5e-17:0.8",
    ]);
    let a = SpectrumScenario::draw(&c, &s, 11, 5).unwrap();
    assert_eq!(a, SpectrumScenario::draw(&c, &s, 11, 5).unwrap());
    assert_ne!(a, SpectrumScenario::draw(&c, &s, 12, 5).unwrap());
    assert_ne!(a, SpectrumScenario::draw(&c, &s, 11, 6).unwrap());
    let k = s.wear_coefficient.as_ref().unwrap();
    assert_eq!(a.wear_coefficient_m2_per_n, k.draw(11, 5).unwrap());
    assert_eq!(a.speed_scale, 1.0);
}

/// A sampled scenario is the duty-cycle run of its drawn spectrum (`SpectrumScenario::config`)
/// bit for bit, whatever the ensemble's size: the run is reproducible from the seed.
#[test]
fn a_scenario_is_the_run_of_its_drawn_spectrum() {
    let c = config();
    let cpu = CpuBackend::new();
    let texts = [
        "duty_torque_scale=uniform:0.9:1.1",
        "duty_share_scale=lognormal:1:0.3",
    ];
    let r = spectrum::run(&c, &spec(), tol(), &ensemble(2, 5, &texts), &cpu).unwrap();
    let sc = &r.scenarios[1].sampled;
    assert_ne!(sc.torque_scale, 1.0);
    let own = duty::run(&sc.config(&c), &spec(), tol(), false, &cpu).unwrap();
    assert_same(&r.runs[1], &own.run);
    assert_eq!(r.scenarios[1].largest_depth_um, 1e6 * max_depth(&own.run));
}

fn max_depth(r: &duty::DutyRun) -> f64 {
    r.state
        .driving_depth_m
        .iter()
        .chain(&r.state.driven_depth_m)
        .fold(0.0, |a, &b| a.max(b))
}

fn invalid(e: Error) -> (String, String, String) {
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } => (field, value, allowed),
        other => panic!("not an input error: {other}"),
    }
}

/// Bad samples are refused with the field, the value and the range; a draw that moves a bin
/// out of the model's range names the scenario and the bin.
#[test]
fn bad_samples_are_refused() {
    let parse = |t: &str| SpectrumSampling::parse(&[t.to_string()], "--sample").unwrap_err();
    let (f, v, a) = invalid(parse("duty_torque_scale=normal:1:0.1"));
    assert_eq!(f, "--sample duty_torque_scale");
    assert_eq!(v, "`normal:1:0.1`");
    assert!(
        a.contains("uniform:LO:HI") && a.contains("no normal"),
        "{a}"
    );
    let (_, _, a) = invalid(parse("duty_speed_scale=uniform:0:1"));
    assert!(a.contains("0.001 <= LO <= HI <= 1000"), "{a}");
    let (f, v, a) = invalid(parse("omega=uniform:0.9:1.1"));
    assert_eq!((f.as_str(), v.as_str()), ("--sample", "`omega`"));
    assert!(a.contains("duty_share_scale"), "{a}");
    let (_, v, _) = invalid(
        SpectrumSampling::parse(
            &[
                "duty_share_scale=lognormal:1:0.1".into(),
                "duty_share_scale=lognormal:1:0.2".into(),
            ],
            "sample",
        )
        .unwrap_err(),
    );
    assert_eq!(v, "`duty_share_scale` twice");
    // 1000 times the torque puts F_m = 40 (light bin) out of the model's range.
    let ss = ensemble(3, 1, &["duty_torque_scale=uniform:1000:1000"]);
    let (f, _, _) = invalid(spectrum::draw_all(&config(), &spec(), &ss).unwrap_err());
    assert!(
        f.starts_with("scenario 0 (duty_torque_scale = 1000") && f.contains("duty_cycle.bin[1]"),
        "{f}"
    );
}
