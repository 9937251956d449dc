//! The stiffness is physical wherever the input is accepted (issue 13): every design
//! `GearPair::new` accepts has a mean mesh stiffness within `ISO_BAND` of ISO 6336-1's
//! `c_gamma_alpha b`, monotone in the bore as the fillet-foundation model says; designs outside
//! the formulas' ranges are refused with the range, naming the key.

use gearwear::config::Config;
use gearwear::gear::validity::{ISO_BAND, ISO_BAND_STANDARD_RACK, RIM_RATIO_RANGE};
use gearwear::gear::GearPair;
use gearwear::stiffness::iso::iso6336;
use gearwear::stiffness::mesh_curve;
use proptest::prelude::*;

/// Mean mesh stiffness (N/m) and its ratio to ISO's, or `None` when the design is refused.
fn mean_and_ratio(c: &Config) -> Option<(f64, f64)> {
    let p = GearPair::new(c).ok()?;
    // 64 samples per period and 2 panels: within 1e-3 of the defaults' mean (a magnitude check).
    let k = mesh_curve(&p, 64, 2, None).mean_n_per_m();
    Some((k, k / iso6336(&p).mesh_n_per_m))
}

/// A design from tooth counts, shifts, addendum, clearance and rim ratio (bore = r_f / h_f).
fn design_c(z: [i64; 2], x: [f64; 2], ha: f64, c: f64, h_f: f64) -> Config {
    let mut cfg = Config::default();
    for (g, (z, x)) in [&mut cfg.gear.driving, &mut cfg.gear.driven]
        .into_iter()
        .zip(z.into_iter().zip(x))
    {
        g.teeth = z;
        g.profile_shift = x;
        g.addendum_coefficient = ha;
        g.dedendum_coefficient = (ha + c).min(2.5);
        let rf_mm = 3.25 * (z as f64 / 2.0 - g.dedendum_coefficient + x);
        g.bore_radius_mm = rf_mm / h_f;
    }
    cfg
}

/// As [`design_c`] with the standard clearance 0.25.
fn design(z: [i64; 2], x: [f64; 2], ha: f64, h_f: f64) -> Config {
    design_c(z, x, ha, 0.25, h_f)
}

/// Run `test` on `cases` random inputs from `strategy` (with the failures recorded in
/// `stiffness_validity.proptest-regressions` replayed first, as `proptest!` does) and return how
/// many of them were designs `GearPair::new` accepts (`test` returns whether it checked one),
/// of how many cases run (cases outside a `prop_assume!` are not run, as in `proptest!`).
/// A property over refused designs would pass vacuously, so the callers require a count.
fn accepted_of<S: Strategy>(
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) -> (usize, usize) {
    let mut config = ProptestConfig::with_cases(cases);
    config.max_global_rejects = 4 * cases;
    config.source_file = Some(file!());
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let (tried, accepted) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let r = runner.run(&strategy, |v| {
        let checked = test(v)?;
        tried.set(tried.get() + 1);
        accepted.set(accepted.get() + usize::from(checked));
        Ok(())
    });
    if let Err(e) = r {
        panic!("{e}\n{runner}");
    }
    (accepted.get(), tried.get())
}

// Refused designs cost microseconds, accepted ones a few milliseconds: 2048 cases keep the
// binary near a second.
#[test]
fn mean_stiffness_within_the_iso_band_and_monotone_in_the_bore() {
    let designs = (
        (8i64..=1000, 8i64..=1000),
        (-1.5f64..=1.5, -1.5f64..=1.5),
        0.5f64..=2.0,
        0.0f64..=0.5,
        1.4f64..=4.0,
    );
    let (accepted, tried) = accepted_of(
        2048,
        designs,
        |((z1, z2), (x1, x2), ha, clearance, h_f)| {
            let c = design_c([z1, z2], [x1, x2], ha, clearance, h_f);
            let Some((k, ratio)) = mean_and_ratio(&c) else {
                return Ok(false);
            };
            prop_assert!(
            ratio >= ISO_BAND.0 && ratio <= ISO_BAND.1,
            "z {z1}/{z2} x {x1:.3}/{x2:.3} ha {ha:.3} h_f {h_f:.3}: K_m {k:.4e} N/m, {ratio:.3} of ISO"
        );
            // A larger bore (less body between the rigidly held bore and the root, Sainsot's
            // model) is never softer; a smaller one never stiffer.
            let mut big = c.clone();
            big.gear.driving.bore_radius_mm *= (h_f / RIM_RATIO_RANGE.0).min(1.2);
            if let Some((k2, _)) = mean_and_ratio(&big) {
                prop_assert!(k2 >= k * (1.0 - 1e-9), "bore up: {k:.6e} -> {k2:.6e}");
            }
            Ok(true)
        },
    );
    println!("{accepted} of {tried} random designs accepted");
    // About 4.5 % of these random designs are realisable and in the formulas' ranges (measured:
    // 928 of 20 485 over five runs of 4096), so 2048 cases check about 93; the bound is five
    // binomial standard deviations (9.4) below that. (With the 256 cases this test had, about
    // 12 designs were checked.)
    assert!(
        accepted >= 45,
        "only {accepted} of {tried} random designs accepted"
    );
}

#[test]
fn within_isos_own_domain_the_band_is_narrower() {
    let designs = (
        (8i64..=1000, 8i64..=1000),
        -1.5f64..=1.5,
        0.0f64..=3.0,
        1.4f64..=4.0,
    );
    let (accepted, tried) = accepted_of(2048, designs, |((z1, z2), x2, dx, h_f)| {
        // The standard basic rack, x1 >= x2 and -0.5 <= x1 + x2 <= 2 (ISO 6336-1, method B).
        let x1 = (x2 + dx).min(1.5);
        prop_assume!((-0.5..=2.0).contains(&(x1 + x2)));
        let Some((k, ratio)) = mean_and_ratio(&design([z1, z2], [x1, x2], 1.0, h_f)) else {
            return Ok(false);
        };
        prop_assert!(
            ratio >= ISO_BAND_STANDARD_RACK.0 && ratio <= ISO_BAND_STANDARD_RACK.1,
            "z {z1}/{z2} x {x1:.3}/{x2:.3} h_f {h_f:.3}: K_m {k:.4e} N/m, {ratio:.3} of ISO"
        );
        Ok(true)
    });
    println!("{accepted} of {tried} random designs in ISO's domain accepted");
    // About 5 % are accepted (measured: 617 of 12 288 over three runs of 4096), so about 103
    // of 2048; the bound is five binomial standard deviations (9.9) below that.
    assert!(
        accepted >= 50,
        "only {accepted} of {tried} designs in ISO's domain accepted"
    );
}

/// The same over a grid spanning the accepted space (tooth counts 8..1000, shifts, addenda, rim
/// ratios): enough designs are accepted to mean something, and all are in band.
#[test]
fn a_grid_over_the_design_space_stays_in_band() {
    let (mut accepted, mut lo, mut hi) = (0, f64::INFINITY, 0.0f64);
    for z1 in [8i64, 12, 17, 25, 40, 70, 120, 200, 300, 500, 1000] {
        for z2 in [8i64, 17, 40, 120, 300, 1000] {
            for x in [-1.5, -0.6, -0.2, 0.0, 0.3, 0.6, 1.0, 1.5] {
                for ha in [0.5, 0.8, 1.0, 1.2, 1.45, 2.0] {
                    for h_f in [1.4, 2.5, 4.0] {
                        if let Some((_, r)) = mean_and_ratio(&design([z1, z2], [x, x], ha, h_f)) {
                            accepted += 1;
                            (lo, hi) = (lo.min(r), hi.max(r));
                        }
                    }
                }
            }
        }
    }
    assert!(accepted >= 850, "{accepted} of 9504 designs accepted");
    assert!(
        lo >= ISO_BAND.0 && hi <= ISO_BAND.1,
        "ratio to ISO {lo:.3}..{hi:.3}"
    );
}

#[test]
fn designs_outside_the_formulas_ranges_are_refused_with_the_range() {
    // The cases: bores of 1e-300, 1e-3 and 1 mm, a 2.5 um rim, 1000 teeth.
    for (bore, what) in [
        (1e-300, "1e-300"),
        (1e-3, "0.001"),
        (1.0, "1"),
        (46.18, "46.18"),
    ] {
        let mut c = Config::default();
        c.gear.driving.bore_radius_mm = bore;
        let e = GearPair::new(&c).unwrap_err().to_string();
        assert!(
            e.contains("gear.driving.bore_radius_mm") && e.contains(what) && e.contains("[1.4, 4]"),
            "{e}"
        );
        assert!(
            e.contains("11.546, 32.988] mm"),
            "the bores allowed, in mm: {e}"
        );
    }
    let mut c = design([1000, 1000], [0.0, 0.0], 1.0, 2.0);
    c.gear.driven.teeth = 1000;
    let e = GearPair::new(&c).unwrap_err().to_string();
    assert!(
        e.contains("gear.driving.teeth") && e.contains("at most about"),
        "{e}"
    );
    // The study's pair is inside every range.
    let (k, ratio) = mean_and_ratio(&Config::default()).unwrap();
    assert!((k - 2.9482e8).abs() < 2e-3 * 2.9482e8, "{k}");
    assert!((ratio - 0.507).abs() < 0.01, "{ratio}");
}
