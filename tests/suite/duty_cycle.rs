//! Quasi-static wear over a duty cycle (`[duty_cycle]`, `wear::duty_cycle`, issue 22): a
//! single bin is the constant-load run bit for bit, a bin of zero share drops out bit for bit,
//! `sequence` and `mixed` differ (and the sequence tends to the mixed run with many repeats),
//! the bins' shares of the wear, the lambda law's per-bin oil temperature, and bad input.

use gearwear::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode, WearLawName};
use gearwear::error::Error;
use gearwear::lubrication::LubricantConfig;
use gearwear::wear::adaptive_history::run_history_adaptive;
use gearwear::wear::duty_cycle::{run_duty_cycle, DutyCycleWear};
use gearwear::wear::{WearHistory, WearState};

/// A smaller stiffness grid than the default 512 keeps the test quick.
fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn bin(torque_nm: f64, rpm: f64, share: f64) -> DutyBinConfig {
    DutyBinConfig {
        torque_nm,
        driven_speed_rpm: rpm,
        share: Some(share),
        cycles: None,
        oil_temperature_c: None,
    }
}

fn with_duty(c: &Config, mode: DutyCycleMode, repeat: u64, bins: Vec<DutyBinConfig>) -> Config {
    let mut c = c.clone();
    c.duty_cycle = Some(DutyCycleConfig {
        mode,
        repeat,
        bin: bins,
        ..DutyCycleConfig::default()
    });
    c.validate().unwrap();
    c
}

fn mid(d: &DutyCycleWear) -> &WearState {
    &d.history.snapshots[0].state
}

fn last(h: &WearHistory) -> &WearState {
    &h.snapshots.last().unwrap().state
}

fn max_depth(s: &WearState) -> f64 {
    s.driving_depth_m
        .iter()
        .chain(&s.driven_depth_m)
        .copied()
        .fold(0.0, f64::max)
}

fn max_diff(a: &WearState, b: &WearState) -> f64 {
    a.driving_depth_m
        .iter()
        .zip(&b.driving_depth_m)
        .chain(a.driven_depth_m.iter().zip(&b.driven_depth_m))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The study's pair with a mineral VG 220 oil at 60 degC and the lambda law (a table wide
/// enough that every node is in its log-linear part).
fn lubricated() -> Config {
    let mut c = config();
    c.lubricant = Some(LubricantConfig {
        oil: Some("mineral-vg220".into()),
        oil_temperature_c: 60.0,
        ..LubricantConfig::default()
    });
    c.wear.law = WearLawName::Lambda;
    c.wear.wear_coefficient_m2_per_n = 5e-17;
    c.wear.lambda_table = Some(vec![[0.01, 5e-17], [100.0, 5e-19]]);
    c.validate().unwrap();
    c
}

/// One bin at the `[operating]` point with share 1, in either mode, is today's constant-load
/// adaptive run bit for bit (same arithmetic: 0 + 1 x rate), report points included; also
/// with the lambda law and the bin's oil temperature equal to `[lubricant]`'s.
#[test]
fn single_bin_is_the_constant_load_run_bit_for_bit() {
    for base in [config(), lubricated()] {
        let reports = [2e6, 5e6];
        let reference = run_history_adaptive(&base, 1e7, &reports, 0.01, false).unwrap();
        for mode in [DutyCycleMode::Mixed, DutyCycleMode::Sequence] {
            let mut b = bin(50.0, 600.0, 1.0);
            if base.lubricant.is_some() {
                b.oil_temperature_c = Some(60.0);
            }
            let c = with_duty(&base, mode, 1, vec![b]);
            let d = run_duty_cycle(&c, Some(1e7), &reports, 0.01, false).unwrap();
            assert_eq!(d.history.snapshots.len(), reference.snapshots.len());
            for (a, r) in d.history.snapshots.iter().zip(&reference.snapshots) {
                assert_eq!(a.cycles, r.cycles);
                assert_eq!(a.state, r.state, "{mode:?}");
                assert_eq!(a.stiffness.kbar_samples, r.stiffness.kbar_samples);
            }
            assert_eq!(d.history.reduction_history, reference.reduction_history);
            assert_eq!(
                d.history.control.as_ref().unwrap().stats,
                reference.control.as_ref().unwrap().stats
            );
            assert_eq!(d.bins[0].wear_share, 1.0);
            assert_eq!(d.bins[0].cycles, 1e7);
        }
    }
}

/// A mixed spectrum of two bins, one of share 0, is the other bin alone bit for bit (the
/// zero bin adds an exact 0 to every rate): here the constant-load run at 80 N m.
#[test]
fn zero_share_bin_drops_out_bit_for_bit() {
    let c = with_duty(
        &config(),
        DutyCycleMode::Mixed,
        1,
        vec![bin(20.0, 300.0, 0.0), bin(80.0, 600.0, 1.0)],
    );
    let d = run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap();
    let mut alone = config();
    alone.operating.torque_nm = 80.0;
    let r = run_history_adaptive(&alone, 1e7, &[], 0.01, false).unwrap();
    assert_eq!(last(&d.history), last(&r));
    assert_eq!(d.history.reduction_history, r.reduction_history);
    assert_eq!(d.bins[0].wear_share, 0.0);
    assert_eq!(d.bins[1].wear_share, 1.0);
}

/// `mixed` and `sequence` differ. Within a pass the sequence has the wear of the bins run so
/// far: halfway through one pass of a 30 / 80 N m spectrum (50 / 50) only the 30 N m bin has
/// run, about 30 / 55 of the mixed run's depth. At the end of a pass, under Archard, they
/// agree: each bin's rate is its torque times one function of the profile, so the wear
/// depends only on `integral T dN`, the same for both (what is left is integration error,
/// below 1e-6 of the depth at `--wear-tol` 2.5e-5; halfway through two passes, at the end of
/// the first, the same). Under the lambda law the bins' rates differ in shape along the path
/// (the film follows load and speed), so the order leaves a difference at the end: small,
/// and the same at two tolerances (converged, not integration error). In `mixed` (Archard)
/// every bin's share of the wear is its share of `share x torque` (30 x 0.5 : 80 x 0.5) to
/// rounding; the speed does not enter Archard's depth per cycle.
#[test]
fn sequence_and_mixed_differ() {
    let bins = vec![bin(30.0, 900.0, 0.5), bin(80.0, 300.0, 0.5)];
    let n = 2e7;
    let at = [n / 2.0];
    let run = |base: &Config, mode, repeat, tol| {
        run_duty_cycle(
            &with_duty(base, mode, repeat, bins.clone()),
            Some(n),
            &at,
            tol,
            false,
        )
        .unwrap()
    };
    let tight = 2.5e-5;
    let mixed = run(&config(), DutyCycleMode::Mixed, 1, tight);
    let (s1, s2) = (
        run(&config(), DutyCycleMode::Sequence, 1, tight),
        run(&config(), DutyCycleMode::Sequence, 2, tight),
    );
    let ratio = max_depth(mid(&s1)) / max_depth(mid(&mixed));
    let scale = max_depth(last(&mixed.history));
    let end1 = max_diff(last(&s1.history), last(&mixed.history)) / scale;
    let mid2 = max_diff(mid(&s2), mid(&mixed)) / max_depth(mid(&mixed));
    let lambda_end = |tol| {
        let m = run(&lubricated(), DutyCycleMode::Mixed, 1, tol);
        let s = run(&lubricated(), DutyCycleMode::Sequence, 1, tol);
        max_diff(last(&s.history), last(&m.history)) / max_depth(last(&m.history))
    };
    let (l4, l25) = (lambda_end(1e-4), lambda_end(tight));
    println!(
        "Archard: halfway sequence/mixed largest depth {ratio:.4}; relative max difference at \
         the end {end1:.3e}, halfway through 2 passes {mid2:.3e}; lambda law at the end: \
         {l4:.4e} (tol 1e-4), {l25:.4e} (tol 2.5e-5)"
    );
    assert!((ratio - 30.0 / 55.0).abs() < 0.02, "{ratio}");
    assert!(end1 < 1e-6, "{end1}");
    assert!(mid2 < 1e-6, "{mid2}");
    assert!(l25 > 1e-7 && (l4 / l25 - 1.0).abs() < 0.1, "{l4} {l25}");
    let expected = 80.0 / 110.0;
    assert!(
        (mixed.bins[1].wear_share - expected).abs() < 1e-9,
        "{:?}",
        mixed.bins
    );
    assert!((mixed.bins[0].wear_share + mixed.bins[1].wear_share - 1.0).abs() < 1e-12);
    for s in [&s1, &s2] {
        assert!((s.bins[0].wear_share + s.bins[1].wear_share - 1.0).abs() < 1e-12);
        assert_eq!(s.bins[0].cycles, 1e7);
    }
}

/// The sequence lands on every bin boundary: 8 passes of 2.5e6 cycles, each bin 1.25e6.
#[test]
fn sequence_lands_on_every_boundary() {
    let bins = vec![bin(30.0, 900.0, 0.5), bin(80.0, 300.0, 0.5)];
    let c = with_duty(&config(), DutyCycleMode::Sequence, 8, bins);
    let s8 = run_duty_cycle(&c, Some(2e7), &[], 0.01, false).unwrap();
    let hist: Vec<f64> = s8.history.reduction_history.iter().map(|r| r.0).collect();
    for k in 1..=16 {
        let b = k as f64 * 1.25e6;
        assert!(hist.contains(&b), "boundary {b} not landed on");
    }
    assert_eq!(s8.history.snapshots.len(), 1);
}

/// Every pass of a sequence runs every bin, the last included, whatever the rounding of the
/// pass length: with shares 0.1 / 0.2 / 0.7 at 40 / 60 / 80 N m the 80 N m bin's share of the
/// wear stays near 0.7 x 80 / 72 for every repeat count (under Archard the wear depends on
/// `integral T dN`).
#[test]
fn every_pass_runs_every_bin() {
    let bins = vec![
        bin(40.0, 600.0, 0.1),
        bin(60.0, 600.0, 0.2),
        bin(80.0, 600.0, 0.7),
    ];
    for repeat in 1..=7 {
        let c = with_duty(&config(), DutyCycleMode::Sequence, repeat, bins.clone());
        let d = run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap();
        let w = d.bins[2].wear_share;
        assert!(
            (w / (56.0 / 72.0) - 1.0).abs() < 0.01,
            "repeat {repeat}: {w}"
        );
    }
}

/// With the lambda law a bin's oil temperature sets its film: the same spectrum with the
/// hot bin hotter wears more, and the hot bin's share of the wear grows.
#[test]
fn a_hotter_bin_wears_more() {
    let run = |t: f64| {
        let mut a = bin(50.0, 600.0, 0.5);
        a.oil_temperature_c = Some(40.0);
        let mut b = bin(50.0, 600.0, 0.5);
        b.oil_temperature_c = Some(t);
        let c = with_duty(&lubricated(), DutyCycleMode::Mixed, 1, vec![a, b]);
        run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap()
    };
    let (cool, hot) = (run(60.0), run(100.0));
    assert!(max_depth(last(&hot.history)) > max_depth(last(&cool.history)));
    assert!(hot.bins[1].wear_share > cool.bins[1].wear_share);
    assert!(cool.bins[1].wear_share > 0.5, "{:?}", cool.bins);
}

/// Bins given in cycles per pass: the shares are their fractions, the run's cycles repeat x
/// their sum, and a --cycles that disagrees is refused.
#[test]
fn bins_in_cycles() {
    let text = r#"
        [stiffness]
        samples_per_period = 64
        [duty_cycle]
        mode = "sequence"
        repeat = 2
        [[duty_cycle.bin]]
        torque_nm = 40.0
        driven_speed_rpm = 600.0
        cycles = 2e6
        [[duty_cycle.bin]]
        torque_nm = 60.0
        driven_speed_rpm = 600.0
        cycles = 3e6
    "#;
    let c = Config::from_toml_str(text).unwrap();
    let d = run_duty_cycle(&c, None, &[], 0.01, false).unwrap();
    assert_eq!(d.cycles, 1e7);
    assert_eq!(d.bins[0].share, 0.4);
    assert_eq!(d.bins[1].cycles, 6e6);
    let e = run_duty_cycle(&c, Some(2e7), &[], 0.01, false).unwrap_err();
    assert!(e.to_string().contains("--cycles"), "{e}");
}

/// `gearwear config` prints a configured duty cycle, and the text parses back to it.
#[test]
fn commented_toml_keeps_the_duty_cycle() {
    let mut b = bin(30.0, 900.0, 0.25);
    b.oil_temperature_c = Some(80.0);
    let mut base = lubricated();
    base.duty_cycle = Some(DutyCycleConfig {
        mode: DutyCycleMode::Sequence,
        repeat: 3,
        bin: vec![b, bin(80.0, 300.0, 0.75)],
        ..DutyCycleConfig::default()
    });
    base.validate().unwrap();
    let text = base.to_commented_toml();
    assert!(text.contains("[[duty_cycle.bin]]"), "{text}");
    let back = Config::from_toml_str(&text).unwrap();
    assert_eq!(back.duty_cycle, base.duty_cycle);
    // Without one nothing is printed for it.
    assert!(!config().to_commented_toml().contains("duty_cycle"));
}

fn refused(body: &str) -> String {
    let text = format!("[duty_cycle]\n{body}");
    match Config::from_toml_str(&text) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

const A: &str = "[[duty_cycle.bin]]\ntorque_nm = 50.0\ndriven_speed_rpm = 600.0\n";

/// Bad input names the key: shares not summing to 1, a negative torque, a zero speed, share
/// and cycles mixed, an oil temperature without an oil or below the pour point, repeat.
#[test]
fn bad_input_names_the_key() {
    let e = refused(&format!("{A}share = 0.5\n{A}share = 0.4\n"));
    assert!(
        e.contains("duty_cycle.bin[*].share") && e.contains("1e-9"),
        "{e}"
    );
    let e =
        refused("[[duty_cycle.bin]]\ntorque_nm = -5.0\ndriven_speed_rpm = 600.0\nshare = 1.0\n");
    assert!(e.contains("duty_cycle.bin[1].torque_nm"), "{e}");
    let e = refused(&format!(
        "{A}share = 0.5\n[[duty_cycle.bin]]\ntorque_nm = 5.0\ndriven_speed_rpm = 0.0\nshare = 0.5\n"
    ));
    assert!(e.contains("duty_cycle.bin[2].driven_speed_rpm"), "{e}");
    let e = refused(&format!("{A}share = 0.5\n{A}cycles = 1e6\n"));
    assert!(e.contains("duty_cycle.bin[2].cycles"), "{e}");
    let e = refused(&format!("{A}share = 0.5\ncycles = 1e6\n"));
    assert!(e.contains("exactly one of share and cycles"), "{e}");
    let e = refused(A);
    assert!(e.contains("exactly one of share and cycles"), "{e}");
    let e = refused(&format!("{A}share = 1.0\noil_temperature_c = 80.0\n"));
    assert!(
        e.contains("duty_cycle.bin[1].oil_temperature_c") && e.contains("[lubricant]"),
        "{e}"
    );
    let e = refused(&format!("repeat = 2\n{A}share = 1.0\n"));
    assert!(e.contains("duty_cycle.repeat"), "{e}");
    let e = refused(&format!(
        "mode = \"sequence\"\nrepeat = 0\n{A}share = 1.0\n"
    ));
    assert!(e.contains("duty_cycle.repeat"), "{e}");
    let e = refused("mode = \"mixed\"\n");
    assert!(e.contains("duty_cycle.bin"), "{e}");
    let e = refused(&format!("{A}share = 1.0\ntorque = 3.0\n"));
    assert!(e.contains("unknown field"), "{e}");
    // An oil temperature below the oil's pour point, found when the bin's pair is built.
    let mut c = lubricated();
    let mut b = bin(50.0, 600.0, 1.0);
    b.oil_temperature_c = Some(-200.0);
    c.duty_cycle = Some(DutyCycleConfig {
        mode: DutyCycleMode::Mixed,
        repeat: 1,
        bin: vec![b],
        ..DutyCycleConfig::default()
    });
    let e = run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput { field, .. } if field == "duty_cycle.bin[1].oil_temperature_c"),
        "{e}"
    );
    // No duty cycle at all.
    assert!(run_duty_cycle(&config(), Some(1e7), &[], 0.01, false).is_err());
}

// ---- `[duty_cycle] csv` (wear::duty_cycle_csv) ----

use gearwear::wear::duty_cycle_csv::{self, bin_time_series};

/// Five intervals by hand (each row holds until the next; the last row only ends the record):
/// [0,1) 10 N m 600 rpm -> 10 cycles; [1,2) the same; [2,3) 30 N m 1200 rpm -> 20 cycles;
/// [3,4) 50 N m 600 rpm -> 10; [4,5) 25 N m 600 rpm -> 10. On torque edges 0, 20, 40, 60:
/// class [0, 20): 2 s, 20 cycles, 10 N m, 600 rpm; class [20, 40): 2 s, 30 cycles, torque
/// (30 x 20 + 25 x 10) / 30, speed 60 x 30 / 2 = 900 rpm; class [40, 60]: 1 s, 10 cycles,
/// 50 N m. Shares of cycles 1/3, 1/2, 1/6 (of time they would be 2/5, 2/5, 1/5).
const SERIES: &str = "time_s,torque_nm,driven_speed_rpm\n\
                      0,10,600\n1,10,600\n2,30,1200\n3,50,600\n4,25,600\n5,55,600\n";

#[test]
fn time_series_binning_against_a_hand_count() {
    let duty = DutyCycleConfig {
        torque_edges_nm: Some(vec![0.0, 20.0, 40.0, 60.0]),
        ..DutyCycleConfig::default()
    };
    let (bins, classes) = duty_cycle_csv::parse(SERIES, &duty, "s.csv").unwrap();
    let classes = classes.unwrap();
    let got: Vec<[f64; 4]> = classes
        .iter()
        .map(|c| [c.time_s, c.cycles, c.torque_nm, c.driven_speed_rpm])
        .collect();
    let want = [
        [2.0, 20.0, 10.0, 600.0],
        [2.0, 30.0, 850.0 / 30.0, 900.0],
        [1.0, 10.0, 50.0, 600.0],
    ];
    for (g, w) in got.iter().zip(&want) {
        for (a, b) in g.iter().zip(w) {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{got:?}");
        }
    }
    assert_eq!(got.len(), 3);
    assert_eq!(classes[1].torque_range_nm, [20.0, 40.0]);
    let shares: Vec<f64> = bins.iter().map(|b| b.share.unwrap()).collect();
    for (s, w) in shares.iter().zip([1.0 / 3.0, 0.5, 1.0 / 6.0]) {
        assert!((s - w).abs() < 1e-15, "{shares:?}");
    }
    // With speed edges the middle class splits by speed (ascending torque, then speed).
    let split = bin_time_series(
        &[
            [0.0, 10.0, 600.0],
            [1.0, 10.0, 600.0],
            [2.0, 30.0, 1200.0],
            [3.0, 50.0, 600.0],
            [4.0, 25.0, 600.0],
            [5.0, 55.0, 600.0],
        ],
        &[0.0, 20.0, 40.0, 60.0],
        Some(&[0.0, 1000.0, 2000.0]),
        None,
        "s",
    )
    .unwrap();
    let got: Vec<[f64; 3]> = split
        .iter()
        .map(|c| [c.cycles, c.torque_nm, c.driven_speed_rpm])
        .collect();
    assert_eq!(
        got,
        vec![
            [20.0, 10.0, 600.0],
            [10.0, 25.0, 600.0],
            [20.0, 30.0, 1200.0],
            [10.0, 50.0, 600.0]
        ]
    );
}

fn csv_refused(text: &str, edges: Option<Vec<f64>>) -> String {
    let duty = DutyCycleConfig {
        torque_edges_nm: edges,
        ..DutyCycleConfig::default()
    };
    match duty_cycle_csv::parse(text, &duty, "d.csv") {
        Err(e) => e.to_string(),
        Ok(b) => panic!("accepted {b:?}"),
    }
}

/// A gap (an empty field, or a step over 10 x the median), non-monotone time, a negative
/// torque, a torque outside the edges, no edges, a table without share or cycles: each an
/// error naming the row and column.
#[test]
fn bad_csv_is_refused() {
    let e = Some(vec![0.0, 100.0]);
    let h = "time_s,torque_nm,driven_speed_rpm\n";
    let m = csv_refused(&format!("{h}0,10,600\n1,,600\n2,10,600\n"), e.clone());
    assert!(m.contains("row 2, torque_nm") && m.contains("gap"), "{m}");
    let m = csv_refused(&format!("{h}0,10,600\n2,10,600\n1,10,600\n"), e.clone());
    assert!(
        m.contains("row 3, time_s") && m.contains("strictly increasing"),
        "{m}"
    );
    let m = csv_refused(
        &format!("{h}0,10,600\n1,10,600\n2,10,600\n30,10,600\n"),
        e.clone(),
    );
    assert!(m.contains("row 4, time_s") && m.contains("gap"), "{m}");
    let m = csv_refused(&format!("{h}0,10,600\n1,-3,600\n2,10,600\n"), e.clone());
    assert!(m.contains("row 2, torque_nm") && m.contains(">= 0"), "{m}");
    let m = csv_refused(&format!("{h}0,10,600\n1,300,600\n2,10,600\n"), e.clone());
    assert!(
        m.contains("row 2, torque_nm") && m.contains("torque_edges_nm"),
        "{m}"
    );
    let m = csv_refused(&format!("{h}0,10,600\n1,10,600\n"), None);
    assert!(m.contains("duty_cycle.torque_edges_nm"), "{m}");
    let m = csv_refused("torque_nm,driven_speed_rpm\n10,600\n", None);
    assert!(m.contains("share") && m.contains("cycles"), "{m}");
    let m = csv_refused(&format!("{h}0,10,600\n1,abc,600\n"), e);
    assert!(
        m.contains("row 2, torque_nm") && m.contains("finite number"),
        "{m}"
    );
}

/// The file route end to end: a configuration naming a time series (relative to its own
/// directory) runs bit for bit as the same bins written out as `[[duty_cycle.bin]]`; a ready
/// table reads into its bins and their checks name `duty_cycle.bin[i]`; csv together with
/// bins is refused.
#[test]
fn csv_file_through_the_configuration() {
    let dir = std::env::temp_dir().join(format!("gearwear-duty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("series.csv"), SERIES).unwrap();
    std::fs::write(
        dir.join("table.csv"),
        "torque_nm,driven_speed_rpm,share\n40,600,0.25\n60,600,0.5\n",
    )
    .unwrap();
    let head = "[stiffness]\nsamples_per_period = 64\n[duty_cycle]\n";
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("{head}{body}")).unwrap();
        Config::load(Some(&p))
    };
    let c = write(
        "a.toml",
        "csv = \"series.csv\"\ntorque_edges_nm = [0.0, 20.0, 40.0, 60.0]\n",
    )
    .unwrap();
    let from_file = run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap();
    assert_eq!(from_file.classes.as_ref().unwrap().len(), 3);
    let (resolved, _) = duty_cycle_csv::resolve(&c).unwrap();
    let mut explicit = config();
    explicit.duty_cycle = resolved.duty_cycle.clone();
    explicit.validate().unwrap();
    let by_hand = run_duty_cycle(&explicit, Some(1e7), &[], 0.01, false).unwrap();
    assert_eq!(last(&from_file.history), last(&by_hand.history));
    assert_eq!(from_file.bins, by_hand.bins);
    // The table's shares sum to 0.75: refused, naming the bins' key.
    let t = write("b.toml", "csv = \"table.csv\"\n").unwrap();
    let e = run_duty_cycle(&t, Some(1e7), &[], 0.01, false).unwrap_err();
    assert!(e.to_string().contains("duty_cycle.bin[*].share"), "{e}");
    let e = write("c.toml", &format!("csv = \"table.csv\"\n{A}share = 1.0\n")).unwrap_err();
    assert!(e.to_string().contains("duty_cycle.csv"), "{e}");
    let e = write(
        "d.toml",
        &format!("torque_edges_nm = [0.0, 1.0]\n{A}share = 1.0\n"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("only with duty_cycle.csv"), "{e}");
    let e = run_duty_cycle(
        &write("e.toml", "csv = \"missing.csv\"\n").unwrap(),
        Some(1e7),
        &[],
        0.01,
        false,
    )
    .unwrap_err();
    assert!(e.to_string().contains("duty_cycle.csv"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---- the equivalent single torque ----

use gearwear::wear::duty_cycle::equivalent_torque;

/// The equivalent torque of one bin is its torque. Of an Archard spectrum it is the
/// cycle-weighted mean torque (here 55 N m): each bin's rate is its torque times one function
/// of the profile, so the wear depends only on `integral T dN`. In `mixed` the run is the
/// constant run at the mean torque (to 1e-9); in `sequence` it is so to the integration error
/// (the step sequences differ). The lambda law (the film depends on load and speed) moves it
/// off the mean. The largest depth is matched.
#[test]
fn equivalent_single_torque() {
    let one = with_duty(
        &config(),
        DutyCycleMode::Mixed,
        1,
        vec![bin(70.0, 600.0, 1.0)],
    );
    let d = run_duty_cycle(&one, Some(1e7), &[], 0.01, false).unwrap();
    let e = equivalent_torque(&one, &d, 0.01).unwrap();
    assert!((e.torque_nm - 70.0).abs() < 1e-6 * 70.0, "{e:?}");
    let bins = vec![bin(30.0, 600.0, 0.5), bin(80.0, 600.0, 0.5)];
    let mixed = with_duty(&config(), DutyCycleMode::Mixed, 1, bins.clone());
    let d = run_duty_cycle(&mixed, Some(1e7), &[], 0.01, false).unwrap();
    let e = equivalent_torque(&mixed, &d, 0.01).unwrap();
    assert_eq!(e.mean_torque_nm, 55.0);
    assert!((e.torque_nm / 55.0 - 1.0).abs() < 1e-9, "{e:?}");
    for (c, near) in [
        (
            with_duty(&config(), DutyCycleMode::Sequence, 1, bins.clone()),
            1e-3,
        ),
        (
            with_duty(&lubricated(), DutyCycleMode::Mixed, 1, bins.clone()),
            0.2,
        ),
    ] {
        let d = run_duty_cycle(&c, Some(1e7), &[], 0.01, false).unwrap();
        let e = equivalent_torque(&c, &d, 0.01).unwrap();
        println!("{e:?}");
        assert!((e.torque_nm / 55.0 - 1.0).abs() < near, "{e:?}");
        assert!(e.relative_mismatch.abs() < 1e-4, "{e:?}");
    }
}
