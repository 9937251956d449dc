//! The adaptive wear loop (`wear::dynamic::adaptive`): the embedded estimate against the
//! actual error of a fine uniform run, the order in the tolerance, run-in overshoot handled by
//! rejection, the quasi-static special case against `gearwear wear`, located transitions
//! against a fine uniform run, multistable bands, and bad input.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, CALIBRATED_WEAR_COEFFICIENT_M2_PER_N};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::error::Error;
use gearwear::wear::dynamic::adaptive::{
    embedded_step, merge_bands, relative_difference, run_adaptive, AdaptiveSpec, Transition,
};
use gearwear::wear::dynamic::{
    block_settings, class_label, run_loop, ForceSource, LoopSpec, LoopState, WearLoop,
};
use gearwear::wear::run_history;

/// A smaller stiffness grid than the default 512 keeps the tests quick.
fn config(m: usize) -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = m;
    c
}

fn settings(s: u32, periods: u32, transient: u32, series: u32) -> IntegrationSettings {
    block_settings(
        &IntegrationSettings {
            steps_per_period: s,
            periods,
            transient,
            ..IntegrationSettings::default()
        },
        series,
    )
}

/// The smooth dynamic case of `tests/suite/dynamic_wear.rs` (heavy load, periodic-1, a hundredth of
/// the stiffness-calibrated coefficient).
fn smooth() -> (Config, TrajectoryParams, IntegrationSettings) {
    let mut c = config(64);
    c.wear.wear_coefficient_m2_per_n = CALIBRATED_WEAR_COEFFICIENT_M2_PER_N / 100.0;
    let p = TrajectoryParams {
        load: 0.08,
        ..TrajectoryParams::study_light_load()
    };
    (c, p, settings(64, 120, 80, 40))
}

fn max_diff(a: &LoopState, b: &LoopState) -> f64 {
    a.driving_depth_m
        .iter()
        .zip(&b.driving_depth_m)
        .chain(a.driven_depth_m.iter().zip(&b.driven_depth_m))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A uniform run of `k` blocks over `cycles` (the reference: explicit Euler with a step
/// `k` times shorter than the step under test).
fn uniform(
    lp: &WearLoop,
    cycles: f64,
    k: usize,
    source: ForceSource,
    p: &TrajectoryParams,
    s: &IntegrationSettings,
    kw: f64,
) -> LoopState {
    let spec = LoopSpec {
        cycles,
        blocks: k,
        source,
        exact_every: 0,
    };
    run_loop(lp, &spec, p, 0.0, s, kw, &CpuBackend::new())
        .unwrap()
        .state
}

/// The estimate `|D_H - D_E|` of one step against the actual error of its Euler predictor
/// (the Euler step against a uniform run of 64 blocks over the same cycles, whose own error is
/// 1/64 of the step's: explicit Euler is first order) on two cases: the static contact with
/// the study's coefficient (the wear as separation; 2 um of wear over 2e4 cycles) and the
/// smooth dynamic case over 2.5e6 cycles. Stated: the estimate within a factor 2 of the
/// actual error (it is the leading term of the Euler error; measured 1.18 and 1.47), and the
/// Heun solution kept at least 1.5 times closer to the reference than the Euler one (local
/// extrapolation pays; measured 5.5 and 2.1 times).
#[test]
fn estimate_against_the_actual_error_of_a_fine_uniform_run() {
    let cpu = CpuBackend::new();
    let (cd, pd, sd) = smooth();
    let cs = config(64);
    let cases = [
        (
            &cs,
            TrajectoryParams::study_light_load(),
            sd.clone(),
            ForceSource::Contact,
            2e4,
        ),
        (&cd, pd, sd.clone(), ForceSource::Dynamic, 2.5e6),
    ];
    for (c, p, s, source, h) in cases {
        let lp = WearLoop::new(c).unwrap();
        let kw = c.wear.wear_coefficient_m2_per_n;
        let y0 = lp.start([p.x0, p.v0]);
        let st = embedded_step(&lp, &y0, source, &p, 0.0, &s, kw, h, &cpu).unwrap();
        let fine = uniform(&lp, h, 64, source, &p, &s, kw);
        let actual = max_diff(&st.euler, &fine);
        let heun = max_diff(&st.heun, &fine);
        println!(
            "{source:?}: estimate {:.4e} m, actual Euler error {actual:.4e} m (ratio {:.3}), \
             Heun error {heun:.4e} m",
            st.estimate_m,
            st.estimate_m / actual
        );
        assert!(actual > 0.0);
        let ratio = st.estimate_m / actual;
        assert!((0.5..=2.0).contains(&ratio), "{source:?}: ratio {ratio}");
        assert!(
            heun < actual / 1.5,
            "{source:?}: Heun {heun} vs Euler {actual}"
        );
    }
}

fn adaptive(
    lp: &WearLoop,
    cycles: f64,
    source: ForceSource,
    spec: AdaptiveSpec,
    p: &TrajectoryParams,
    s: &IntegrationSettings,
) -> gearwear::wear::dynamic::adaptive::AdaptiveRun {
    let kw = lp.config().wear.wear_coefficient_m2_per_n;
    run_adaptive(
        lp,
        cycles,
        source,
        spec,
        0,
        p,
        0.0,
        s,
        kw,
        &CpuBackend::new(),
    )
    .unwrap()
}

fn tol(t: f64) -> AdaptiveSpec {
    AdaptiveSpec::new(t, 0.02).unwrap()
}

/// Order in the tolerance on the static contact with the study's coefficient over 1e7 cycles
/// (the wear as separation: the run-in where a worn pair unloads): from tolerance 0.04 to 0.01
/// the global error against a run at 1/256 of 0.04 falls at least by a factor 4 (error
/// proportional to the tolerance: the Heun solution is second order in the step and the step
/// goes as the square root of the tolerance; measured 19, 2.2e-2 to 1.2e-3), and the accepted
/// steps grow at most by a factor 3 (the square root gives 2; measured 1.9). Below about
/// 1e-3 the error levels off (measured 8.8e-4 at 0.0025: the kinks of the static contact's
/// load sharing, where pairs leave contact, limit the order), far below the 1 % the verdict
/// asks.
#[test]
fn global_error_is_proportional_to_the_tolerance() {
    let c = config(64);
    let lp = WearLoop::new(&c).unwrap();
    let p = TrajectoryParams::study_light_load();
    let s = settings(64, 120, 80, 40);
    let reference = adaptive(&lp, 1e7, ForceSource::Contact, tol(0.04 / 256.0), &p, &s);
    let run = |t: f64| {
        let r = adaptive(&lp, 1e7, ForceSource::Contact, tol(t), &p, &s);
        let e = relative_difference(&r.state, &reference.state);
        println!(
            "tol {t}: {} steps, {} rejected, error {e:.3e}",
            r.stats.accepted, r.stats.rejected
        );
        (e, r.stats.accepted)
    };
    let (e0, n0) = run(0.04);
    let (e1, n1) = run(0.01);
    assert!(e1 < 0.25 * e0, "{e1} vs {e0}");
    assert!(n1 <= 3 * n0, "{n1} vs {n0}");
    assert!(e1 < 2e-3, "{e1}");
}

/// Run-in overshoot: a first block of 1e6 cycles at the study's coefficient adds, explicitly,
/// far more wear than the mesh deflection (the Euler predictor's depth, checked here, exceeds
/// the floor `delta`), so a worn pair would keep load it has lost. The adaptive run forced to
/// start with that block rejects it (at least once), and its final profile agrees within 1 %
/// of the largest depth with a run at a sixteenth of the tolerance from its own first step.
#[test]
fn run_in_overshoot_is_rejected() {
    let c = config(64);
    let lp = WearLoop::new(&c).unwrap();
    let p = TrajectoryParams::study_light_load();
    let s = settings(64, 120, 80, 40);
    let kw = c.wear.wear_coefficient_m2_per_n;
    let y0 = lp.start([p.x0, p.v0]);
    let big = 1e6;
    let st = embedded_step(
        &lp,
        &y0,
        ForceSource::Contact,
        &p,
        0.0,
        &s,
        kw,
        big,
        &CpuBackend::new(),
    )
    .unwrap();
    let forced = adaptive(
        &lp,
        1e7,
        ForceSource::Contact,
        AdaptiveSpec {
            first_step_cycles: Some(big),
            ..tol(0.01)
        },
        &p,
        &s,
    );
    let euler_depth = st
        .euler
        .driving_depth_m
        .iter()
        .chain(&st.euler.driven_depth_m)
        .fold(0.0f64, |a, &b| a.max(b));
    println!(
        "Euler block: {:.3} um against delta {:.3} um; rejected {}",
        1e6 * euler_depth,
        1e6 * forced.deflection_floor_m,
        forced.stats.rejected
    );
    assert!(euler_depth > 3.0 * forced.deflection_floor_m);
    assert!(forced.stats.rejected >= 1);
    assert!(forced.stats.step_cycles_range[0] < big);
    let fine = adaptive(&lp, 1e7, ForceSource::Contact, tol(0.01 / 16.0), &p, &s);
    let d = relative_difference(&forced.state, &fine.state);
    println!("forced vs tol/16: {d:.3e}");
    assert!(d < 0.01, "{d}");
}

/// The quasi-static special case: the adaptive loop with `gearwear wear`'s load sharing
/// against `gearwear wear`'s history with 200 equal updates (which `docs/dynamic_wear.md`
/// states converged to 1e-8 at 50): the final depths agree within 0.1 % of the largest depth
/// (the adaptive run's default tolerance is 1 % per block; Heun on this smooth rate does
/// far better).
#[test]
fn quasi_static_case_equals_gearwear_wear() {
    let c = config(64);
    let lp = WearLoop::new(&c).unwrap();
    let p = TrajectoryParams::study_light_load();
    let s = settings(64, 120, 80, 40);
    let r = adaptive(
        &lp,
        1e7,
        ForceSource::QuasiStatic,
        AdaptiveSpec::default(),
        &p,
        &s,
    );
    let h = run_history(&c, 1e7, 200, &[]).unwrap();
    let ws = &h.snapshots.last().unwrap().state;
    let want = LoopState {
        cycles: 1e7,
        driving_depth_m: ws.driving_depth_m.clone(),
        driven_depth_m: ws.driven_depth_m.clone(),
        start: r.state.start,
        worn_through_at: None,
    };
    let d = relative_difference(&r.state, &want);
    println!("{} steps, relative difference {d:.3e}", r.stats.accepted);
    assert!(d < 1e-3, "{d}");
    assert!(r.transitions.is_empty());
}

/// Located transitions against a fine uniform run: the study's light load (F_m = 0.04, the
/// default coefficient and dynamics) over the first 3e5 cycles, which hold its three regime
/// changes (periodic-8 -> 4 -> 2 -> 1). The uniform reference has 300 blocks of 1e3 cycles.
/// Every adaptive transition's onset lies within 5 % (plus one reference block) of the uniform
/// run's own transition region (its first block of the new class to its last of the old
/// one); the classes met are the same and in the same order.
#[test]
fn located_transitions_match_a_fine_uniform_run() {
    let c = Config::default();
    let d = &c.dynamics;
    let p = TrajectoryParams {
        load: 0.04,
        ..d.params()
    };
    let s = settings(d.steps_per_period, d.periods, d.transient, 240);
    let lp = WearLoop::new(&c).unwrap();
    let cycles = 3e5;
    let r = adaptive(
        &lp,
        cycles,
        ForceSource::Dynamic,
        AdaptiveSpec::default(),
        &p,
        &s,
    );
    let spec = LoopSpec {
        cycles,
        blocks: 300,
        source: ForceSource::Dynamic,
        exact_every: 0,
    };
    let kw = c.wear.wear_coefficient_m2_per_n;
    let u = run_loop(&lp, &spec, &p, d.psi_rad, &s, kw, &CpuBackend::new()).unwrap();
    let labels: Vec<(f64, String)> = u
        .blocks
        .iter()
        .map(|b| (b.cycles, class_label(&b.class, b.period)))
        .collect();
    let mut seq: Vec<String> = vec![labels[0].1.clone()];
    for (_, l) in &labels {
        if seq.last() != Some(l) && !seq.contains(l) {
            seq.push(l.clone());
        }
    }
    println!("uniform classes {seq:?}; adaptive {:?}", r.transitions);
    let mut aseq = vec![class_label(&r.blocks[0].class, r.blocks[0].period)];
    for t in &r.transitions {
        if !aseq.contains(&t.to) {
            aseq.push(t.to.clone());
        }
    }
    assert_eq!(aseq, seq);
    // The uniform run's own transition region from `a` to `b`: from its first block of `b`
    // to its last of `a` (one block apart for a clean transition; the whole band where the
    // two attractors alternate, e.g. periodic-8 / periodic-4 from 7e3 cycles).
    for t in &r.transitions {
        let first = labels.iter().find(|(_, l)| *l == t.to).unwrap().0;
        let last = labels.iter().rev().find(|(_, l)| *l == t.from).unwrap().0;
        let (lo, hi) = (first.min(last), first.max(last));
        println!(
            "{} -> {}: adaptive [{:.4e}, {:.4e}], uniform region [{lo:.4e}, {hi:.4e}]",
            t.from, t.to, t.cycles_low, t.cycles_high
        );
        assert!(
            t.cycles_low >= 0.95 * lo - 1e3 && t.cycles_low <= 1.05 * hi + 1e3,
            "{t:?} vs [{lo}, {hi}]"
        );
        assert!(
            t.multistable
                || t.cycles_high - t.cycles_low <= (0.02 * t.cycles_high).max(1e-5 * cycles) + 1e-9
        );
    }
}

/// Switches back and forth between two classes are one band (hand-made list).
#[test]
fn alternation_is_one_multistable_band() {
    let t = |a: &str, b: &str, lo: f64, hi: f64| Transition {
        from: a.into(),
        to: b.into(),
        cycles_low: lo,
        cycles_high: hi,
        multistable: false,
        switches: 1,
    };
    let raw = vec![
        t("P8", "P4", 7.5e3, 7.6e3),
        t("P4", "P8", 9e3, 9.1e3),
        t("P8", "P4", 1.2e4, 1.21e4),
        t("P4", "P8", 1.5e4, 1.51e4),
        t("P8", "P4", 1.7e4, 1.71e4),
        t("P4", "P2", 7.5e4, 7.6e4),
    ];
    let m = merge_bands(raw);
    assert_eq!(m.len(), 2, "{m:?}");
    assert_eq!((m[0].from.as_str(), m[0].to.as_str()), ("P8", "P4"));
    assert_eq!((m[0].cycles_low, m[0].cycles_high), (7.5e3, 1.71e4));
    assert!(m[0].multistable && m[0].switches == 5);
    assert!(!m[1].multistable && m[1].switches == 1);
}

/// Bad input names the field, the value and the range.
#[test]
fn bad_tolerance_and_resolution_are_named() {
    let msg = |e: Error| e.to_string();
    for v in [0.0, -0.1, 1.0, 2.0, f64::NAN] {
        let e = msg(AdaptiveSpec::new(v, 0.02).unwrap_err());
        assert!(e.contains("--wear-tol") && e.contains("(0, 1)"), "{e}");
    }
    for v in [0.0, -1.0, f64::INFINITY] {
        let e = msg(AdaptiveSpec::new(0.01, v).unwrap_err());
        assert!(
            e.contains("--regime-resolution") && e.contains("(0, 1)"),
            "{e}"
        );
    }
    let e = msg(AdaptiveSpec::new(-0.5, 0.02).unwrap_err());
    assert!(e.contains("-0.5"), "{e}");
}
